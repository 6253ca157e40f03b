"""Sweeps on a real Dask cluster (LocalCluster on loopback): same results, same order,
and a worker lost mid-sweep costs only its chunks."""

from __future__ import annotations

import os
import sys
import time
import uuid
from pathlib import Path

import numpy as np
import pytest

import jointlab as jl
from jointlab.sim.parallel import map_chunks
from jointlab.sim.simulate import simulate_chunk

distributed = pytest.importorskip("distributed")
cloudpickle = pytest.importorskip("cloudpickle")

# the worker-killing chunk function below travels by value: workers cannot import tests/
cloudpickle.register_pickle_by_value(sys.modules[__name__])

OPTIONS = jl.SimOptions(duration=1.0, steady_from=0.5, record=False)


@pytest.fixture(scope="module")
def cluster():
    with (
        distributed.LocalCluster(
            n_workers=2,
            threads_per_worker=1,
            processes=True,
            host="127.0.0.1",
            dashboard_address=None,
        ) as local,
        distributed.Client(local) as client,
    ):
        yield local, client


@pytest.fixture(scope="module")
def catalog():
    return jl.synthetic_catalog(10, 8, 1, seed=3)


@pytest.mark.slow
def test_selection_on_dask_equals_the_local_run(cluster, catalog):
    _, client = cluster
    kw = dict(options=OPTIONS, chunk_size=13)  # 80 candidates in 7 chunks
    local = jl.select_qdd(catalog.motors, catalog.gearheads, **kw)
    remote = jl.select_qdd(catalog.motors, catalog.gearheads, executor=client.get_executor(), **kw)
    assert list(remote.table["motor_id"]) == list(local.table["motor_id"])
    assert list(remote.table["gearhead_id"]) == list(local.table["gearhead_id"])
    for column in ("E1", "E2", "E3", "total", "peak_torque_Nm"):
        # bit for bit: every chunk runs the same code on the same candidates
        np.testing.assert_array_equal(
            remote.table[column].to_numpy(float), local.table[column].to_numpy(float)
        )
    # and chunking itself changes nothing
    whole = jl.select_qdd(catalog.motors, catalog.gearheads, options=OPTIONS)
    np.testing.assert_array_equal(
        whole.table["total"].to_numpy(float), local.table["total"].to_numpy(float)
    )


def _chunk_that_may_die(job, options, log_dir, victim):
    """simulate_chunk, logging each start; chunk `victim` kills its worker the first time."""
    number, cases = job
    log = Path(log_dir)
    (log / f"start-{number}-{os.getpid()}-{uuid.uuid4().hex}").touch()
    killed = log / "killed"
    if number == victim and not killed.exists():
        killed.write_text(str(os.getpid()))
        time.sleep(0.2)
        os._exit(1)  # the worker process dies mid-task
    return simulate_chunk(cases, options)


@pytest.mark.slow
def test_a_lost_worker_costs_only_its_chunks(cluster, catalog, tmp_path):
    _, client = cluster
    cases = jl.select_qdd(catalog.motors, catalog.gearheads, options=OPTIONS).cases
    chunks = [(k, list(cases[i : i + 10])) for k, i in enumerate(range(0, len(cases), 10))]
    victim = 3
    parts = map_chunks(
        _chunk_that_may_die,
        chunks,
        OPTIONS,
        str(tmp_path),
        victim,
        executor=client.get_executor(),
    )
    dead_pid = (tmp_path / "killed").read_text()
    starts: dict[int, list[str]] = {}
    for marker in tmp_path.glob("start-*"):
        _, number, pid, _ = marker.name.split("-")
        starts.setdefault(int(number), []).append(pid)
    assert sorted(starts) == list(range(len(chunks)))
    assert len(starts[victim]) == 2  # recomputed once, elsewhere or on the restarted worker
    for number, pids in starts.items():
        if len(pids) > 1:  # only chunks that had been on the lost worker run again
            assert dead_pid in pids, (number, pids)
    # the results are those of a run without failures, in order
    for (_, chunk), part in zip(chunks, parts, strict=True):
        np.testing.assert_array_equal(part.final, simulate_chunk(chunk, OPTIONS).final)


@pytest.mark.slow
def test_cli_scheduler_option(cluster, capsys):
    import json

    from jointlab.cli import main

    local, _ = cluster
    args = ["select", "qdd", "--duration", "1", "--json", "--chunk-size", "16"]
    assert main(args) == 0
    here = json.loads(capsys.readouterr().out)
    assert main([*args, "--scheduler", local.scheduler_address]) == 0
    there = json.loads(capsys.readouterr().out)
    assert [r["total"] for r in there["ranking"]] == [r["total"] for r in here["ranking"]]
    assert there["chosen"] == here["chosen"]


@pytest.mark.slow
def test_cli_names_an_unreachable_scheduler(capsys):
    from jointlab.cli import main

    assert main(["select", "qdd", "--scheduler", "tcp://127.0.0.1:9", "--json"]) == 2
    assert "--scheduler tcp://127.0.0.1:9: cannot reach it" in capsys.readouterr().err


@pytest.mark.slow
def test_torque_map_on_dask_equals_the_process_pool(cluster):
    _, client = cluster
    grid = dict(frequencies=[1.0, 10.0], amplitudes=[5.0, 30.0], cutoffs=[2.0])
    here = jl.torque_map(**grid)
    there = jl.torque_map(**grid, executor=client.get_executor())
    np.testing.assert_array_equal(there.error, here.error)


def test_a_tls_scheduler_without_tls_configuration_is_a_clear_error(capsys):
    from jointlab.cli import main

    code = main(["select", "qdd", "--scheduler", "tls://127.0.0.1:1", "--json"])
    assert code == 2
    assert "--scheduler tls://127.0.0.1:1: cannot connect" in capsys.readouterr().err
