"""A synthetic QDD sweep on a local Dask cluster: wall time, and peak memory per worker.

``python benchmarks/dask_sweep.py MOTORS GEARHEADS [--workers N] [--memory-limit 4GiB]``
runs ``select_qdd`` over ``synthetic_catalog(MOTORS, GEARHEADS, seed=0)`` (every pair,
MOTORS × GEARHEADS candidates) on a ``LocalCluster`` of N one-thread workers and prints
one JSON object: the seconds, the seconds per candidate, the peak RSS of the busiest
worker and of the client, and the winner.  Needs the ``distributed`` extra.
"""

from __future__ import annotations

import argparse
import json
import resource
import time

import numpy as np

import jointlab as jl


def peak_memory_mb() -> float:
    """Peak resident set size of this process. [MB]"""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def sweep(n_motors: int, n_gearheads: int, workers: int, memory_limit: str) -> dict:
    """Run the sweep on a fresh cluster and return its figures."""
    from distributed import Client, LocalCluster

    catalog = jl.synthetic_catalog(n_motors, n_gearheads, seed=0)
    size = n_motors * n_gearheads
    cluster = LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        host="127.0.0.1",
        dashboard_address=None,
        memory_limit=memory_limit,
    )
    client = Client(cluster)
    try:
        start = time.perf_counter()
        result = jl.select_qdd(
            catalog.motors,
            catalog.gearheads,
            options=jl.SimOptions(record=False),
            executor=client.get_executor(),
            max_simulations=size,
        )
        seconds = time.perf_counter() - start
        per_worker = client.run(peak_memory_mb)
    finally:
        client.close()
        cluster.close()
    chosen = result.chosen
    total = result.table["total"].to_numpy(float, na_value=np.nan)
    return {
        "candidates": size,
        "workers": workers,
        "memory_limit_per_worker": memory_limit,
        "seconds": seconds,
        "seconds_per_candidate": seconds / size,
        "worker_peak_memory_MB": max(per_worker.values()),
        "client_peak_memory_MB": peak_memory_mb(),
        "chosen": None if chosen is None else [chosen["motor_id"], chosen["gearhead_id"]],
        "finite_rows": int(np.isfinite(total).sum()),
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("motors", type=int)
    parser.add_argument("gearheads", type=int)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--memory-limit", default="4GiB", help="per worker (Dask syntax)")
    args = parser.parse_args()
    print(json.dumps(sweep(args.motors, args.gearheads, args.workers, args.memory_limit)))


if __name__ == "__main__":
    main()
