"""Running independent chunks of work in order, here or on an executor (Dask included)."""

from __future__ import annotations

import pickle
from collections.abc import Callable, Sequence
from concurrent.futures import Executor, as_completed
from typing import Any, TypeVar

from jointlab.errors import SchedulerError

_R = TypeVar("_R")


def map_chunks(
    function: Callable[..., _R],
    chunks: Sequence[Any],
    *args: Any,
    executor: Executor | None = None,
    progress: Callable[[float], None] | None = None,
) -> list[_R]:
    """``[function(chunk, *args) for chunk in chunks]``, in order.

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
    # each chunk travels as one pickled bytes object: handed thousands of Case objects,
    # Dask spent about 2 s per task on them on the worker (measured) before it started
    futures = {
        executor.submit(_on_worker, function, pickle.dumps(chunk), *args): k
        for k, chunk in enumerate(chunks)
    }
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
    except TypeError as error:  # e.g. tls:// without a TLS configuration
        raise SchedulerError(f"--scheduler {address}: cannot connect ({error})") from error


MMAP_THRESHOLD = 16 * 2**20
"""Allocations below this come from the heap in worker processes (glibc's mallopt; its
maximum is 32 MiB on 64-bit)."""
TRIM_THRESHOLD = 256 * 2**20
"""Free heap a worker process keeps before returning it to the system."""
_tuned = False


def _on_worker(function: Callable[..., _R], packed: bytes, *args: Any) -> _R:
    """Run one (pickled) chunk in a worker process, its allocator tuned first (once).

    Dask's nanny starts workers with MALLOC_TRIM_THRESHOLD_=65536, which also freezes
    glibc's mmap threshold at 128 KiB.  A chunk's per-step temporaries (4096 candidates
    × 13 states = 426 kB) then cost an mmap, page faults and an munmap each, and freed
    heap goes back to the system at once: a chunk ran 3.5× slower there than here.
    Raising both thresholds keeps the temporaries on a warm heap.  Only worker processes
    are touched, never the caller's (chunks run here skip this).
    """
    global _tuned
    if not _tuned:
        _tuned = True
        _tune_allocator()
    return function(pickle.loads(packed), *args)


def _tune_allocator() -> None:
    import ctypes
    import ctypes.util
    import sys

    if not sys.platform.startswith("linux"):
        return
    name = ctypes.util.find_library("c")
    if name is None:  # pragma: no cover - not glibc
        return
    try:
        mallopt = ctypes.CDLL(name).mallopt
    except (OSError, AttributeError):  # pragma: no cover - a libc without mallopt (musl)
        return
    m_trim_threshold, m_mmap_threshold = -1, -3  # <malloc.h>
    mallopt(m_trim_threshold, TRIM_THRESHOLD)
    mallopt(m_mmap_threshold, MMAP_THRESHOLD)
