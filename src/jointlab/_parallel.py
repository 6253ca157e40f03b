"""Running independent chunks of work in order, here or on an executor (Dask included)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from concurrent.futures import Executor, as_completed
from typing import Any, TypeVar

from ._errors import SchedulerError

_R = TypeVar("_R")


def map_chunks(
    function: Callable[..., _R],
    chunks: Sequence[Any],
    *args: Any,
    executor: Executor | None = None,
    progress: Callable[[float], None] | None = None,
) -> list[_R]:
    """[function(chunk, *args) for chunk in chunks], in order.

    Without an executor the chunks run here, one after the other.  With one (a
    ``concurrent.futures`` process pool, or ``distributed.Client.get_executor()``), every
    chunk is submitted at once and each result is fetched as soon as it is done, so a
    worker lost mid-sweep holds no finished result: Dask recomputes only the chunks that
    were running or waiting on it.  `function` and its arguments must pickle.
    """
    total = len(chunks)
    if executor is None:
        out = []
        for k, chunk in enumerate(chunks):
            out.append(function(chunk, *args))
            if progress is not None:
                progress((k + 1) / total)
        return out
    futures = {executor.submit(function, chunk, *args): k for k, chunk in enumerate(chunks)}
    results: dict[int, _R] = {}
    try:
        for future in as_completed(futures):
            results[futures[future]] = future.result()
            if progress is not None:
                progress(len(results) / total)
    finally:
        for future in futures:
            future.cancel()
    return [results[k] for k in range(total)]


def dask_executor(address: str) -> Executor:
    """A ``concurrent.futures`` executor on the Dask scheduler at `address`
    (``tcp://host:port``); needs the optional dependency ``dask[distributed]``."""
    return dask_client(address).get_executor()


def dask_client(address: str, timeout: float = 10.0) -> Any:
    """A ``distributed.Client`` connected to the scheduler at `address`, or a
    SchedulerError naming the address."""
    try:
        from distributed import Client
    except ImportError as error:  # pragma: no cover - depends on the environment
        raise SchedulerError(
            f"--scheduler {address}: needs dask.distributed (pip install 'jointlab[distributed]')"
        ) from error
    try:
        return Client(address, timeout=f"{timeout}s")
    except (OSError, TimeoutError, ValueError) as error:
        raise SchedulerError(f"--scheduler {address}: cannot reach it ({error})") from error
