"""Benchmark jointlab's batched simulator against two baselines, in the same run.

    python benchmarks/run.py [--quick] [--json] [--baseline-subset N] [--only NAME]

Each workload simulates its candidates as jointlab batches (one per test scenario) and
compares them, in the same run, with

* a loop of ``scipy.integrate.solve_ivp`` calls on the *same* closed-loop model (batch of
  one): RK45 at rtol 1e-8, or Radau for the stiff SEA loop.  It is slow, so it is timed
  on an evenly spaced subset and extrapolated linearly (printed as such); energies are
  compared on that subset (largest relative difference of steady-window heat and
  friction over every scenario);
* a straightforward numpy-vectorised RK4: the whole batch at one fixed step under the
  stability limit of its stiffest candidate (h = 2.5 / |λ|max), every candidate at every
  step.  It is timed on a prefix of the run (and a subset of at most 4096 candidates)
  and extrapolated linearly in simulated time and candidates.

Every workload runs in its own process, so that its peak memory (``ru_maxrss``) is its
own.  The QDD sweep on a synthetic catalogue scales from 10² to 10⁵ candidates (10⁴ with
--quick), and runs once more on a two-worker Dask LocalCluster, whose ranking must equal
the local one.  ``maxon-qdd`` runs every compatible Maxon pair (2000 of them with --quick)
on the default backend (the compiled kernel where numba is installed) and times the numpy
backend on a subset in the same run; ``bandwidth`` does the same for the chirp bandwidth
study of Sec. 5.3.1 (the numpy backend on a 10-s chirp), and ``leg-squat`` for one
squat of the thesis leg per actuator kind (``simulate_leg``, what ``jointlab simulate
leg`` runs).  ``reproduce`` times the whole report with its figures rendered in the
background against ``reproduce(background=False)``, each in a fresh process, alternated.
``mujoco`` times the MuJoCo appendix's table with the native controller against the
Python callback (``native=False``), likewise.
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import replace

import numpy as np
from scipy.integrate import solve_ivp

import jointlab as jl
from jointlab.design.redundant import MAP_CUTOFFS
from jointlab.design.selection import sea_cases
from jointlab.sim.integrate import fastest_pole, linearise, rk4_step
from jointlab.sim.simulate import CHUNK_SIZE
from jointlab.sim.system import ClosedLoop, pack
from jointlab.thesis.designs import SELECTION_TORQUE_ALPHA, TORQUE_ALPHA, thesis_reference

BASELINE = {"method": "RK45", "rtol": 1e-8, "atol": 1e-10}
STIFF_BASELINE = {"method": "Radau", "rtol": 1e-8, "atol": 1e-10}
"""The SEA selection loop at α = 100 (|λ| ≈ 3.5e4 1/s) is stiff: RK45 would crawl."""

MOTION = (jl.SimOptions(record=False),)
SEA_SCENARIOS = (
    jl.SimOptions(record=False, demand="position", locked_link=True),  # E1 torque tracking
    jl.SimOptions(record=False, demand="zero"),  # E2 transparency
    jl.SimOptions(record=False),  # E3, E4 losses
)


def qdd_candidates(n: int) -> list[jl.Case]:
    """QDD designs on the 1-DOF arm: Table 4.1 motor × gearhead pairs × position-loop α."""
    cat = jl.thesis_catalog().from_table("4.1")
    arm, dd = jl.Arm(), jl.thesis_actuator("dd").rigid
    k = arm.link_mass * arm.com_distance * arm.gravity
    alphas = np.linspace(8.0, 24.0, 16)
    cases = []
    for (m, g), alpha in itertools.product(itertools.product(cat.motors, cat.gearheads), alphas):
        pd = jl.PositionPD.from_alpha(arm.link_inertia + dd.inertia, k, dd.damping, alpha)
        joint = jl.Joint(jl.QuasiDirectDrive(m, g), jl.JointController(pd))
        cases.append(jl.Case(arm, (joint,), thesis_reference()))
    return cases[:n]


def redundant_candidates(n: int) -> list[jl.Case]:
    """Redundant joints: Table 4.4 gearhead × spring for the thesis's SEA motor × cutoff."""
    cat = jl.thesis_catalog()
    base = jl.thesis_case("redundant")
    red = base.joints[0].actuator
    t44 = cat.from_table("4.4")
    cases = []
    for g, s, cut in itertools.product(t44.gearheads, t44.springs, (1.0, 3.0, 5.0, 8.0)):
        sea = jl.SeriesElastic(red.sea.motor, g, s)
        ctrl = replace(
            base.joints[0].controller,
            torque=jl.TorqueLoop.from_alpha(sea.elastic, s.stiffness, 5.1),
            split=jl.LowPassSplit(cut),
        )
        cases.append(replace(base, joints=(jl.Joint(jl.Redundant(red.qdd, sea), ctrl),)))
    return cases[:n]


def sea_selection_cases(n_motors: int) -> list[jl.Case]:
    """The SEA selection of Sec. 4.2.5: Table 4.6 motors × Table 4.4 gearheads × springs."""
    t46 = jl.thesis_catalog().from_table("4.6")
    return sea_cases(t46.motors[:n_motors], t46.gearheads, t46.springs)


def solve_ivp_energies(case: jl.Case, options: jl.SimOptions, baseline: dict) -> np.ndarray:
    """Steady-window heat and friction of one case by solve_ivp on the same model."""
    system = ClosedLoop(pack([case]), options.demand, options.locked_link)
    x0 = system.initial_state(options.initial_angle)[0]

    def rhs(t, x):
        return system.evaluate(t, x[None])[0]

    with np.errstate(over="ignore"):  # Radau's numerical Jacobian probes huge steps
        sol = solve_ivp(
            rhs,
            (0.0, options.duration),
            x0,
            t_eval=[options.steady_from, options.duration],
            **baseline,
        )
    if not sol.success:
        raise RuntimeError(sol.message)
    delta = sol.y[:, 1] - sol.y[:, 0]
    s = system.slices
    return np.array([delta[s["heat"]].sum(), delta[s["friction"]].sum()])


RK4_FACTOR = 2.5
"""The numpy RK4 baseline's step: h = RK4_FACTOR / |λ|max (RK4's real-axis limit 2.785)."""
RK4_MAX_CANDIDATES = 4096
RK4_TIMED_STEPS = 1000


def numpy_rk4_seconds(cases, options: jl.SimOptions) -> dict:
    """Extrapolated time of a straightforward numpy-vectorised RK4 over the batch."""
    picks = cases[:RK4_MAX_CANDIDATES]
    system = ClosedLoop(pack(picks), options.demand, options.locked_link)
    x = system.initial_state(options.initial_angle)
    lam = float(fastest_pole(linearise(system, x)).max())
    h = min(options.output_step, RK4_FACTOR / lam)
    steps_total = math.ceil(options.duration / h)
    steps = min(steps_total, RK4_TIMED_STEPS)
    start = time.perf_counter()
    with np.errstate(all="ignore"):
        for k in range(steps):
            x = rk4_step(system, k * h, x, h)  # four evaluations, the whole batch
    seconds = time.perf_counter() - start
    return {
        "name": f"numpy RK4 over the batch, h = {RK4_FACTOR} / |λ|max = {h:.3g} s",
        "timed_candidates": len(picks),
        "timed_steps": steps,
        "steps": steps_total,
        "extrapolated_seconds": seconds * (steps_total / steps) * (len(cases) / len(picks)),
    }


def max_rel_error(ours, theirs, floor: float) -> float:
    """Largest |ours − theirs| / |theirs| over the entries where |theirs| > floor."""
    ours, theirs = np.asarray(ours), np.asarray(theirs)
    big = np.abs(theirs) > floor
    return float((np.abs(ours - theirs)[big] / np.abs(theirs)[big]).max())


def run_workload(name, cases, subset, scenarios=MOTION, baseline=BASELINE) -> dict:
    """Time `cases` under each scenario as jointlab batches and against both baselines.

    The compiled kernels are loaded (or compiled) first, on two cases per scenario,
    and that time is reported apart (``kernel_load_seconds``), as maxon-qdd and
    leg-squat do: each scenario's structure has kernels of its own, whose loading from
    numba's disk cache is a once-per-process cost, not the batch's."""
    start = time.perf_counter()
    for options in scenarios:
        jl.simulate(cases[:2], options)
    load_seconds = time.perf_counter() - start
    start = time.perf_counter()
    batches = [jl.simulate(cases, options) for options in scenarios]
    seconds = time.perf_counter() - start
    rk4 = [numpy_rk4_seconds(cases, options) for options in scenarios]
    rk4_seconds = sum(r["extrapolated_seconds"] for r in rk4)
    picks = np.unique(np.linspace(0, len(cases) - 1, subset).round().astype(int))
    start = time.perf_counter()
    theirs = np.array(
        [[solve_ivp_energies(cases[i], o, baseline) for o in scenarios] for i in picks]
    )  # (picks, scenarios, 2)
    loop_seconds = time.perf_counter() - start
    ours = np.stack(
        [np.stack([b.heat().sum(axis=1), b.friction().sum(axis=1)], axis=1) for b in batches],
        axis=1,
    )[picks]
    per_case = loop_seconds / len(picks)
    rel = max_rel_error(ours, theirs, 1e-6)  # the locked-link test has (almost) no friction
    return {
        "name": name,
        "candidates": len(cases),
        "simulations": len(cases) * len(scenarios),
        "seconds": seconds,
        "candidates_per_second": len(cases) / seconds,
        "kernel_load_seconds": load_seconds,
        "diverged": int(sum((b.status != "ok").sum() for b in batches)),
        "integrators": sorted({str(m) for b in batches for m in b.method}),
        "substeps_per_sample": sorted({int(n) for b in batches for n in b.substeps}),
        "baseline": {
            "name": f"solve_ivp loop ({baseline['method']}, rtol {baseline['rtol']:g}, "
            f"atol {baseline['atol']:g})",
            "timed_candidates": len(picks),
            "seconds_per_candidate": per_case,
            "extrapolated_seconds": per_case * len(cases),
        },
        "numpy_rk4_baseline": rk4,
        "speedup_vs_solve_ivp": per_case * len(cases) / seconds,
        "speedup_vs_numpy_rk4": rk4_seconds / seconds,
        "max_rel_energy_error": rel,
        "peak_memory_MB": peak_memory_mb(),
    }


def peak_memory_mb() -> float:
    """Peak resident memory of this process so far. [MB]"""
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


SWEEP_SHAPES = {100: (10, 10), 1_000: (40, 25), 10_000: (100, 100), 100_000: (400, 250)}
"""Synthetic catalogue (motors, gearheads) of each QDD sweep size."""


def run_sweep(size: int, subset: int, dask_workers: int = 0) -> dict:
    """select_qdd over a synthetic catalogue of `size` pairs, here or on Dask."""
    n_motors, n_gearheads = SWEEP_SHAPES[size]
    catalog = jl.synthetic_catalog(n_motors, n_gearheads, seed=0)
    options = jl.SimOptions(record=False)
    extra: dict = {}
    executor = client = cluster = None
    if dask_workers:
        from distributed import Client, LocalCluster

        cluster = LocalCluster(
            n_workers=dask_workers,
            threads_per_worker=1,
            host="127.0.0.1",
            dashboard_address=None,
        )
        client = Client(cluster)
        executor = client.get_executor()
    try:
        start = time.perf_counter()
        result = jl.select_qdd(
            catalog.motors, catalog.gearheads, options=options, executor=executor
        )
        seconds = time.perf_counter() - start
        if client is not None:
            workers = client.run(peak_memory_mb)
            extra["workers"] = dask_workers
            extra["worker_peak_memory_MB"] = max(workers.values())
    finally:
        if client is not None:
            client.close()
            cluster.close()
    table = result.table
    cases = list(result.cases)  # in ranking order
    finite = np.flatnonzero(np.isfinite(table["total"].to_numpy(float, na_value=np.nan)))
    rows_at = finite[np.unique(np.linspace(0, len(finite) - 1, subset).round().astype(int))]
    picks = [cases[i] for i in rows_at]
    start = time.perf_counter()
    theirs = np.array([solve_ivp_energies(c, options, BASELINE) for c in picks])
    per_case = (time.perf_counter() - start) / len(picks)
    rows = table.iloc[rows_at]
    ours = np.column_stack([rows["E3"].to_numpy(float), rows["E2"].to_numpy(float)])
    rel = np.abs(ours - theirs) / np.abs(theirs)
    rk4 = numpy_rk4_seconds(cases, options)
    return {
        "name": "qdd-sweep" + ("-dask" if dask_workers else ""),
        "candidates": size,
        "simulations": size,
        "seconds": seconds,
        "candidates_per_second": size / seconds,
        "chunk_size": CHUNK_SIZE,
        "diverged": int((result.table["total"].isna()).sum()),
        "ranking": {
            "chosen": None
            if result.chosen is None
            else [result.chosen["motor_id"], result.chosen["gearhead_id"]],
            "order_digest": _digest(table),
        },
        "baseline": {
            "name": "solve_ivp loop (RK45, rtol 1e-08, atol 1e-10)",
            "timed_candidates": len(picks),
            "seconds_per_candidate": per_case,
            "extrapolated_seconds": per_case * size,
        },
        "numpy_rk4_baseline": [rk4],
        "speedup_vs_solve_ivp": per_case * size / seconds,
        "speedup_vs_numpy_rk4": rk4["extrapolated_seconds"] / seconds,
        "max_rel_energy_error": float(rel.max()),
        "peak_memory_MB": peak_memory_mb(),
        **extra,
    }


def _digest(table) -> str:
    """A hash of the ranking (ids in order, totals bit for bit)."""
    import hashlib

    text = table[["motor_id", "gearhead_id"]].to_csv(index=False)
    text += ",".join(float(v).hex() for v in table["total"].to_numpy(float))
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def run_map(quick: bool) -> dict:
    """The torque-tracking map (Fig. 5.12) against one-at-a-time simulations of a subset."""
    from jointlab.design.redundant import _map_group

    freqs = np.logspace(-2, 2, 9 if quick else 17)
    amps = np.linspace(1, 35, 6 if quick else 18)
    cutoffs = MAP_CUTOFFS
    start = time.perf_counter()
    grid = jl.torque_map(freqs, amps, cutoffs)
    seconds = time.perf_counter() - start
    # baseline: the same runs one candidate at a time (one process), on a few points
    rng = np.random.default_rng(0)
    picks = [
        (int(rng.integers(len(cutoffs))), int(rng.integers(len(amps))), int(fi))
        for fi in rng.choice(np.arange(3, len(freqs)), 3, replace=False)
    ]
    start = time.perf_counter()
    single = [
        _map_group(
            (
                float(freqs[fi]),
                [float(amps[ai])],
                [cutoffs[ci]],
                True,
                None,
                TORQUE_ALPHA,
                0.25,
                0.5,
            )
        )[0]
        for ci, ai, fi in picks
    ]
    loop_seconds = time.perf_counter() - start

    # extrapolate by simulated time: each point costs its settling plus half a period
    def sim_time(f):
        return max(min(0.25 / f, 1.0), 8.0 / (2 * np.pi * min(cutoffs))) + 0.5 / f

    per_sim_second = loop_seconds / sum(sim_time(freqs[fi]) for _, _, fi in picks)
    total = per_sim_second * len(cutoffs) * len(amps) * sum(sim_time(f) for f in freqs)
    rel = max(
        abs(grid.error[ci, ai, fi] - v) / max(v, 1e-12)
        for (ci, ai, fi), v in zip(picks, single, strict=True)
    )
    return {
        "name": "torque-map",
        "candidates": int(grid.error.size),
        "simulations": int(grid.error.size),
        "seconds": seconds,
        "candidates_per_second": grid.error.size / seconds,
        "workers": os.cpu_count(),
        "baseline": {
            "name": "the same RK4 runs one candidate at a time in one process",
            "timed_candidates": len(picks),
            "seconds_per_candidate": loop_seconds / len(picks),
            "extrapolated_seconds": total,
        },
        "speedup_vs_solve_ivp": None,
        "speedup_vs_numpy_rk4": None,
        "speedup_vs_one_at_a_time": total / seconds,
        "max_rel_energy_error": None,
        "max_rel_error_vs_one_at_a_time": float(rel),
        "peak_memory_MB": peak_memory_mb(),
    }


BANDWIDTH_QUICK_CHIRP = (1.0, 0.01, 20.0, 10.0)
"""The chirp (A, f0, f1, T) the bandwidth workload times both backends on: 10 s of the
100-s thesis chirp's sweep rate, to 20 Hz."""


def run_bandwidth(quick: bool) -> dict:
    """The bandwidth study of Sec. 5.3.1 (``bandwidth_study``: the SEA and 8 redundant
    cutoffs tracking a chirp, link locked, RK4 at factor 2, recorded), on the default
    backend (the compiled kernel where numba is installed), against the numpy backend on
    the quick chirp in the same run (extrapolated by simulated time to the full one)."""
    from jointlab.design.redundant import bandwidth_study
    from jointlab.sim import kernel

    quick_chirp = jl.Chirp(*BANDWIDTH_QUICK_CHIRP)
    chirp = quick_chirp if quick else jl.Chirp()

    def timed(chirp, numpy: bool):
        saved = kernel.available
        if numpy:  # "auto" resolves to numpy
            kernel.available = lambda: False  # type: ignore[assignment]
        try:
            start = time.perf_counter()
            study = bandwidth_study(chirp=chirp)
            return study, time.perf_counter() - start
        finally:
            kernel.available = saved

    timed(jl.Chirp(1.0, 0.01, 20.0, 0.05), numpy=False)  # load the kernels (disk cache)
    study, seconds = timed(chirp, numpy=False)
    fast, fast_seconds = (study, seconds) if quick else timed(quick_chirp, numpy=False)
    slow, numpy_seconds = timed(quick_chirp, numpy=True)
    scale = chirp.sweep_time / quick_chirp.sweep_time
    rel = 0.0
    for ours, theirs in ((fast.single, slow.single), (fast.sweep, slow.sweep)):
        a, b = ours.result.integrals_full, theirs.result.integrals_full
        for key in b:
            x, y = np.asarray(a[key]), np.asarray(b[key])
            rel = max(rel, float(np.max(np.abs(x - y) / np.maximum(np.abs(y), 1e-300))))
    n = len(study.sweep.result.status) + len(study.single.result.status)
    return {
        "name": "bandwidth",
        "candidates": n,
        "simulations": n,
        "seconds": seconds,
        "candidates_per_second": n / seconds,
        "chirp_seconds": chirp.sweep_time,
        "backend": kernel.resolve("auto"),
        "baseline": {
            "name": "the numpy backend on the quick chirp, same run",
            "chirp_seconds": quick_chirp.sweep_time,
            "seconds": numpy_seconds,
            "default_backend_seconds": fast_seconds,
            "extrapolated_seconds": numpy_seconds * scale,
        },
        "speedup_vs_numpy_backend": numpy_seconds / fast_seconds,
        "speedup_vs_solve_ivp": None,
        "speedup_vs_numpy_rk4": None,
        "max_rel_energy_error": rel,
        "peak_memory_MB": peak_memory_mb(),
    }


MAXON_QDD_NUMPY_SUBSET = 1000
"""Candidates the jointlab numpy backend is timed on in the maxon-qdd workload."""


def maxon_qdd_cases(limit: int | None = None) -> list[jl.Case]:
    """Every compatible Maxon motor × gearhead pair as a QDD on the thesis arm (Sec. 4.1:
    the thesis's position gains and motion), or `limit` pairs evenly spaced among them."""
    from jointlab.components.mgdb import load_mgdb
    from jointlab.thesis.designs import thesis_position_pd

    pairs = list(load_mgdb("maxon").catalog.pairs())
    if limit is not None and limit < len(pairs):
        picks = np.unique(np.linspace(0, len(pairs) - 1, limit).round().astype(int))
        pairs = [pairs[i] for i in picks]
    arm, reference, position = jl.Arm(), thesis_reference(), thesis_position_pd()
    controller = jl.JointController(position)
    return [
        jl.Case(arm, (jl.Joint(jl.QuasiDirectDrive(m, g), controller),), reference)
        for m, g in pairs
    ]


def run_maxon_qdd(subset: int, limit: int | None = None) -> dict:
    """maxon-qdd: every compatible Maxon pair, 5-s thesis task, full closed loop, on the
    default backend (the compiled kernel where installed), against the numpy backend and
    the numpy RK4 on subsets, and solve_ivp on `subset` candidates, all in this run."""
    from jointlab.sim import kernel

    cases = maxon_qdd_cases(limit)
    options = jl.SimOptions(record=False)
    backend = kernel.resolve(options.backend)
    start = time.perf_counter()
    jl.simulate(cases[:2], options)  # load (or compile) the compiled kernels
    load_seconds = time.perf_counter() - start
    start = time.perf_counter()
    batch = jl.simulate(cases, options)
    seconds = time.perf_counter() - start
    step = max(1, len(cases) // MAXON_QDD_NUMPY_SUBSET)
    numpy_picks = cases[::step][:MAXON_QDD_NUMPY_SUBSET]
    start = time.perf_counter()
    jl.simulate(numpy_picks, replace(options, backend="numpy"))
    numpy_seconds = (time.perf_counter() - start) * len(cases) / len(numpy_picks)
    rk4 = numpy_rk4_seconds(cases[::step], options)
    rk4["extrapolated_seconds"] *= len(cases) / len(cases[::step])
    ok = np.flatnonzero(batch.status == "ok")
    picks = ok[np.unique(np.linspace(0, len(ok) - 1, subset).round().astype(int))]
    start = time.perf_counter()
    theirs = np.array([solve_ivp_energies(cases[i], options, BASELINE) for i in picks])
    per_case = (time.perf_counter() - start) / len(picks)
    ours = np.column_stack([batch.heat().sum(axis=1), batch.friction().sum(axis=1)])[picks]
    rel = max_rel_error(ours, theirs, 1e-9)
    return {
        "name": "maxon-qdd",
        "candidates": len(cases),
        "simulations": len(cases),
        "seconds": seconds,
        "candidates_per_second": len(cases) / seconds,
        "backend": backend,
        "kernel_load_seconds": load_seconds,
        "diverged": int((batch.status != "ok").sum()),
        "integrators": sorted({str(m) for m in batch.method}),
        "substeps_per_sample": sorted({int(n) for n in batch.substeps}),
        "numpy_backend": {
            "timed_candidates": len(numpy_picks),
            "extrapolated_seconds": numpy_seconds,
        },
        "speedup_vs_numpy_backend": numpy_seconds / seconds,
        "baseline": {
            "name": "solve_ivp loop (RK45, rtol 1e-08, atol 1e-10)",
            "timed_candidates": len(picks),
            "seconds_per_candidate": per_case,
            "extrapolated_seconds": per_case * len(cases),
        },
        "numpy_rk4_baseline": [rk4],
        "speedup_vs_solve_ivp": per_case * len(cases) / seconds,
        "speedup_vs_numpy_rk4": rk4["extrapolated_seconds"] / seconds,
        "max_rel_energy_error": rel,
        "peak_memory_MB": peak_memory_mb(),
    }


MAXON_SCREEN_TOP = 64
"""K of the maxon-sea workload (the default :data:`jointlab.design.screen.SCREEN_TOP`)."""
RECALL_SUBSETS = {True: (2, 4), False: (6, 16)}
"""(random subsets, pairs per subset) of the screen-quality check, quick and full."""


def _maxon_sea_inputs(quick: bool):
    from jointlab.components.mgdb import load_mgdb

    start = time.perf_counter()
    catalog = load_mgdb("maxon").catalog
    pairs = list(catalog.pairs())
    if quick:
        pairs = pairs[::50]
    return catalog, pairs, time.perf_counter() - start


QUALITY_TASK = jl.Sinusoid(0.5, 0.5)
"""The motion of the screen-quality subsets, 0.5 sin πt: on the thesis's motion no Maxon SEA
meets the continuous ratings, so a brute-force winner (what recall measures) needs a
gentler task; this one leaves a mix of feasible and infeasible candidates."""


def maxon_sea_quality(catalog, pairs, subsets: int, size: int, seed: int = 0) -> dict:
    """Screen against brute force on random subsets of the Maxon pairs (× every spring),
    on :data:`QUALITY_TASK`.

    Subsets are drawn from the pairs that are not proven infeasible with every spring
    (those the screen excludes by proof are no test of its ranking).
    """
    from jointlab.design import screen as scr
    from jointlab.design.screen_quality import screen_quality
    from jointlab.design.selection import _setup

    arm, _, position, options = _setup(None, None, None, None)
    reference = QUALITY_TASK
    found = scr.screen_sea(
        pairs,
        catalog.springs,
        alpha=SELECTION_TORQUE_ALPHA,
        arm=arm,
        reference=reference,
        position=position,
        options=options,
    )
    open_pairs = np.flatnonzero(
        ~found.proven_infeasible.reshape(len(pairs), len(catalog.springs)).all(axis=1)
    )
    rng = np.random.default_rng(seed)
    tops = (1, 4, 16, MAXON_SCREEN_TOP)
    runs = []
    for _ in range(subsets):
        picks = rng.choice(open_pairs, size=min(size, len(open_pairs)), replace=False)
        chosen = [pairs[i] for i in sorted(picks)]
        runs.append(screen_quality("sea", chosen, catalog.springs, tops=tops, reference=reference))
    won = [r for r in runs if r["has_winner"]]
    rhos = [r["spearman"] for r in runs if r["spearman"] is not None]
    return {
        "task": f"{reference.amplitude:g} sin(2π·{reference.frequency_hz:g} t) [rad]",
        "subsets": subsets,
        "pairs_per_subset": size,
        "candidates_per_subset": size * len(catalog.springs),
        "subsets_with_a_feasible_winner": len(won),
        "recall_at": {
            str(k): (sum(r["in_top"][k] for r in won) / len(won) if won else None) for k in tops
        },
        "winner_screen_ranks": [r["winner_screen_rank"] for r in runs],
        "winner_proven_infeasible": any(r["winner_proven_infeasible"] for r in runs),
        "spearman_min": min(rhos) if rhos else None,
        "spearman_mean": float(np.mean(rhos)) if rhos else None,
        "spearman_costs_min": [
            min(
                (r["spearman_costs"][j] for r in runs if r["spearman_costs"][j] is not None),
                default=None,
            )
            for j in range(4)
        ],
    }


def run_maxon_sea(quick: bool, subset: int) -> dict:
    """select_sea over Maxon pairs × the thesis's springs, screened then verified."""
    from jointlab.design.selection import _sea_case, _setup

    catalog, pairs, load_seconds = _maxon_sea_inputs(quick)
    springs = catalog.springs
    options = jl.SimOptions(record=False)
    start = time.perf_counter()
    result = jl.select_sea(
        (), (), springs, pairs=pairs, options=options, screen_top=MAXON_SCREEN_TOP
    )
    seconds = time.perf_counter() - start
    count = len(pairs) * len(springs)
    screening = result.screening or {}
    # baselines, for brute force over every candidate and test
    arm, reference, position, _ = _setup(None, None, None, None)
    sample = np.unique(np.linspace(0, count - 1, min(count, 512)).round().astype(int))
    sample_cases = [
        _sea_case(
            arm,
            reference,
            position,
            SELECTION_TORQUE_ALPHA,
            *pairs[i // len(springs)],
            springs[i % len(springs)],
        )
        for i in sample
    ]
    rk4 = [numpy_rk4_seconds(sample_cases, o) for o in SEA_SCENARIOS]
    for r in rk4:  # timed on an even sample of the candidates: scale to all of them
        r["sampled_candidates"] = len(sample_cases)
        r["extrapolated_seconds"] *= count / len(sample_cases)
    rk4_seconds = sum(r["extrapolated_seconds"] for r in rk4)
    table = result.table
    verified = list(result.cases)
    # solve_ivp (Radau) needs minutes on the stiffest Maxon SEAs (|λ| up to 5e6 1/s):
    # it is timed on the `subset` least stiff verified candidates (an underestimate of
    # its brute-force time, so the speedup is a lower bound)
    loop = ClosedLoop(pack(verified), "position", False)
    lam = fastest_pole(linearise(loop, loop.initial_state(0.0)))
    finite = np.isfinite(table["total"].to_numpy(float, na_value=np.nan))
    rows_at = np.array([i for i in np.argsort(lam, kind="stable") if finite[i]][:subset])
    clock = time.perf_counter()
    theirs = np.array(
        [[solve_ivp_energies(verified[i], o, STIFF_BASELINE) for o in SEA_SCENARIOS]
         for i in rows_at]
    )  # fmt: skip
    per_case = (time.perf_counter() - clock) / len(rows_at)
    rows = table.iloc[rows_at]
    ours = np.column_stack([rows["E4"].to_numpy(float), rows["E3"].to_numpy(float)])
    motion = theirs[:, 2, :]  # the motion test gives E3 (friction) and E4 (heat)
    rel = np.abs(ours - motion) / np.abs(motion)
    subsets, size = RECALL_SUBSETS[quick]
    quality = maxon_sea_quality(catalog, pairs, subsets, size)
    chosen = result.chosen
    return {
        "name": "maxon-sea",
        "candidates": count,
        "simulations": len(table) * len(SEA_SCENARIOS),
        "seconds": seconds,
        "candidates_per_second": count / seconds,
        "load_seconds": load_seconds,
        "screen_seconds": screening.get("screen_seconds"),
        "screen_top": MAXON_SCREEN_TOP,
        "screening": screening,
        "chosen": None
        if chosen is None
        else [chosen["motor_id"], chosen["gearhead_id"], chosen["spring_id"]],
        "brute_force_simulations": count * len(SEA_SCENARIOS),
        "baseline": {
            "name": "solve_ivp loop (Radau, rtol 1e-08, atol 1e-10), brute force, timed "
            "on the least stiff verified candidates",
            "timed_candidates": len(rows_at),
            "seconds_per_candidate": per_case,
            "extrapolated_seconds": per_case * count,
        },
        "numpy_rk4_baseline": rk4,
        "speedup_vs_solve_ivp": per_case * count / seconds,
        "speedup_vs_numpy_rk4": rk4_seconds / seconds,
        "max_rel_energy_error": float(rel.max()),
        "recall_top_k": quality["recall_at"][str(MAXON_SCREEN_TOP)],
        "spearman": quality["spearman_min"],
        "screen_quality": quality,
        "peak_memory_MB": peak_memory_mb(),
    }


LEG_KINDS = {True: ("dd",), False: ("dd", "redundant")}
"""The leg actuators of the leg-squat workload (the thesis leg's: DD and QDD+SEA), quick
and full."""


def run_leg(quick: bool) -> dict:
    """leg-squat: one squat of the thesis leg (``simulate_leg``, what ``jointlab simulate
    leg`` runs: the whole 13.5-s profile, series recorded) per actuator kind, on the
    default backend (the compiled kernel where installed) against the numpy backend and
    the numpy RK4, in this run.  Energies are compared with the numpy backend's (a
    solve_ivp of the 13.5-s stiff leg takes tens of minutes: not run)."""
    from jointlab.design.leg import simulate_leg
    from jointlab.sim import kernel
    from jointlab.thesis.leg import leg_case

    cases = [leg_case(kind) for kind in LEG_KINDS[quick]]
    backend = kernel.resolve("auto")
    start = time.perf_counter()
    simulate_leg(cases[0], duration=0.01)  # load (or compile) the compiled kernels
    load_seconds = time.perf_counter() - start
    per_kind, ours, theirs, numpy_seconds = {}, [], [], 0.0
    for kind, case in zip(LEG_KINDS[quick], cases, strict=True):
        start = time.perf_counter()
        fast = simulate_leg(case)
        seconds = time.perf_counter() - start
        options = fast.options
        start = time.perf_counter()
        slow = jl.simulate(case, replace(options, backend="numpy"))
        numpy_kind = time.perf_counter() - start
        numpy_seconds += numpy_kind
        per_kind[kind] = {"seconds": seconds, "numpy_backend_seconds": numpy_kind}
        ours.append([fast.heat().sum(), fast.friction().sum()])
        theirs.append([slow.heat().sum(), slow.friction().sum()])
    seconds = sum(k["seconds"] for k in per_kind.values())
    rk4s = [numpy_rk4_seconds([c], replace(options, record=False)) for c in cases]
    rk4 = {
        "name": "numpy RK4 on each squat, h = 2.5 / |λ|max of that leg",
        "steps": [r["steps"] for r in rk4s],
        "extrapolated_seconds": sum(r["extrapolated_seconds"] for r in rk4s),
    }
    rel = max_rel_error(ours, theirs, 1e-9)
    return {
        "name": "leg-squat",
        "candidates": len(cases),
        "simulations": len(cases),
        "seconds": seconds,
        "seconds_per_squat": seconds / len(cases),
        "per_kind": per_kind,
        "backend": backend,
        "kernel_load_seconds": load_seconds,
        "numpy_backend": {"seconds": numpy_seconds},
        "speedup_vs_numpy_backend": numpy_seconds / seconds,
        "baseline": {
            "name": "the numpy backend, same cases, same run (the energies' reference)",
            "seconds": numpy_seconds,
        },
        "numpy_rk4_baseline": [rk4],
        "speedup_vs_solve_ivp": None,
        "speedup_vs_numpy_rk4": rk4["extrapolated_seconds"] / seconds,
        "max_rel_energy_error": rel,
        "peak_memory_MB": peak_memory_mb(),
    }


def _child(arguments: list[str]) -> dict:
    """Run this Python with `arguments` in a fresh process; the JSON of its last line."""
    done = subprocess.run([sys.executable, *arguments], check=True, capture_output=True, text=True)
    return json.loads(done.stdout.strip().splitlines()[-1])


def _pairs(w: dict) -> str:
    """A workload's alternated pairs, "baseline → ours" each."""
    return ", ".join(f"{a:.1f} → {b:.1f}" for a, b in w["pairs_seconds"])


REPRODUCE_RUN = """
import json, resource, sys, time
from jointlab.report.reproduce import reproduce
start = time.perf_counter()
summary = reproduce(sys.argv[1], quick=sys.argv[2] == "1", background=sys.argv[3] == "1")
seconds = time.perf_counter() - start
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
print(json.dumps({"seconds": seconds, "peak_memory_MB": peak, "children_MB": children, **summary}))
"""
"""One `reproduce` in a fresh process (argv: out, quick, background); one JSON line."""


def run_reproduce(quick: bool, pairs: int) -> dict:
    """`jointlab reproduce` with its figures rendered in the background against the
    former path (every figure in process, ``background=False``), each in a fresh process
    (the kernels loaded from numba's cache), alternated `pairs` times."""
    runs: dict[str, list[dict]] = {"background": [], "in_process": []}
    with tempfile.TemporaryDirectory(prefix="jointlab-bench-") as folder:
        for k in range(pairs):
            for key, flag in (("in_process", "0"), ("background", "1")):
                out = os.path.join(folder, f"{key}{k}")
                runs[key].append(_child(["-c", REPRODUCE_RUN, out, "1" if quick else "0", flag]))
    ours, theirs = runs["background"], runs["in_process"]
    same = all(
        (a["numbers"], a["within_1pct"], a["within_5pct"], a["beyond_5pct"])
        == (b["numbers"], b["within_1pct"], b["within_5pct"], b["beyond_5pct"])
        for a, b in zip(ours, theirs, strict=True)
    )
    seconds = min(r["seconds"] for r in ours)
    baseline = min(r["seconds"] for r in theirs)
    return {
        "name": "reproduce",
        "candidates": None,
        "simulations": None,
        "seconds": seconds,
        "quick": quick,
        "pairs_seconds": [[b["seconds"], a["seconds"]] for a, b in zip(ours, theirs, strict=True)],
        "experiments_seconds": min(ours, key=lambda r: r["seconds"])["experiments"],
        "numbers": ours[0]["numbers"],
        "same_thesis_counts": same,
        "baseline": {
            "name": "reproduce(background=False): every figure rendered in process, "
            "alternated with the timed runs, each in a fresh process",
            "seconds": baseline,
        },
        "speedup_vs_baseline": baseline / seconds,
        "speedup_vs_numpy_rk4": None,
        "speedup_vs_solve_ivp": None,
        "max_rel_energy_error": None,
        "peak_memory_MB": max(r["peak_memory_MB"] for r in ours),
        # the largest child process's: the figure renderer or a torque-map worker
        "children_peak_memory_MB": max(r["children_MB"] for r in ours),
        "baseline_peak_memory_MB": max(r["peak_memory_MB"] for r in theirs),
    }


MUJOCO_RUN = """
import json, resource, sys, time
from jointlab.report.mujoco_appendix import cross_check_table
from jointlab.sim import kernel
kernel._build()  # the kernels loaded from numba's cache before the clock starts
start = time.perf_counter()
table = cross_check_table(quick=sys.argv[1] == "1", native=None if sys.argv[2] == "1" else False)
seconds = time.perf_counter() - start
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"seconds": seconds, "peak_memory_MB": peak, "table": table.to_dict("list")}))
"""
"""One MuJoCo appendix table in a fresh process (argv: quick, native); one JSON line."""


def run_mujoco(quick: bool, pairs: int) -> dict:
    """The MuJoCo appendix's table (`cross_check_table`: four arms and the DD leg, each
    run on MuJoCo and on jointlab) with the controller as a native ``mjcb_control``
    against the Python callback (``native=False``), each in a fresh process (kernels
    loaded first), alternated `pairs` times; the tables' largest relative difference."""
    runs: dict[str, list[dict]] = {"native": [], "python": []}
    for _ in range(pairs):
        for key, flag in (("python", "0"), ("native", "1")):
            runs[key].append(_child(["-c", MUJOCO_RUN, "1" if quick else "0", flag]))
    ours, theirs = runs["native"], runs["python"]
    a, b = ours[0]["table"], theirs[0]["table"]
    columns = ("heat_mujoco_J", "friction_mujoco_J")
    differences = {
        c: float(np.max(np.abs(np.subtract(a[c], b[c])) / np.abs(b[c]))) for c in columns
    }
    seconds = min(r["seconds"] for r in ours)
    baseline = min(r["seconds"] for r in theirs)
    return {
        "name": "mujoco",
        "candidates": len(a["design"]),
        "simulations": 2 * len(a["design"]),
        "seconds": seconds,
        "quick": quick,
        "pairs_seconds": [[y["seconds"], x["seconds"]] for x, y in zip(ours, theirs, strict=True)],
        "designs": a["design"],
        "max_rel_difference_to_baseline": differences,
        "baseline": {
            "name": "cross_check_table(native=False): MuJoCo's controller as a Python "
            "callback of the compiled field, alternated with the timed runs, each in a "
            "fresh process",
            "seconds": baseline,
        },
        "speedup_vs_baseline": baseline / seconds,
        "speedup_vs_numpy_rk4": None,
        "speedup_vs_solve_ivp": None,
        "max_rel_energy_error": max(differences.values()),
        "peak_memory_MB": max(r["peak_memory_MB"] for r in ours),
        "baseline_peak_memory_MB": max(r["peak_memory_MB"] for r in theirs),
    }


def plan(quick: bool, subset: int) -> list[tuple[str, dict]]:
    """The workloads of a run, as (name, arguments of `run_one`)."""
    n = 100 if quick else 1000
    sizes = [100, 1_000, 10_000] + ([] if quick else [100_000])
    out = [
        ("arm-qdd", {"n": n, "subset": subset}),
        ("arm-redundant", {"n": min(n, 484), "subset": subset}),
        ("sea-selection", {"motors": 1 if quick else 8, "subset": max(2, subset // 4)}),
        ("torque-map", {"quick": quick}),
        ("bandwidth", {"quick": quick}),
        ("leg-squat", {"quick": quick}),
    ]
    out.append(("maxon-qdd", {"subset": subset, "limit": 2000 if quick else None}))
    out += [("qdd-sweep", {"size": size, "subset": 3}) for size in sizes]
    out.append(("qdd-sweep-dask", {"size": sizes[-1], "subset": 3}))
    out.append(("maxon-sea", {"quick": quick, "subset": 1}))
    out.append(("mujoco", {"quick": quick, "pairs": 1 if quick else 2}))
    out.append(("reproduce", {"quick": quick, "pairs": 1 if quick else 2}))
    return out


def run_one(name: str, kw: dict) -> dict:
    if name == "arm-qdd":
        return run_workload(name, qdd_candidates(kw["n"]), kw["subset"])
    if name == "arm-redundant":
        return run_workload(name, redundant_candidates(kw["n"]), kw["subset"])
    if name == "sea-selection":
        cases = sea_selection_cases(kw["motors"])
        return run_workload(name, cases, kw["subset"], SEA_SCENARIOS, STIFF_BASELINE)
    if name == "torque-map":
        return run_map(kw["quick"])
    if name == "bandwidth":
        return run_bandwidth(kw["quick"])
    if name == "leg-squat":
        return run_leg(kw["quick"])
    if name == "maxon-qdd":
        return run_maxon_qdd(kw["subset"], kw.get("limit"))
    if name == "qdd-sweep":
        return run_sweep(kw["size"], kw["subset"])
    if name == "qdd-sweep-dask":
        return run_sweep(kw["size"], kw["subset"], dask_workers=2)
    if name == "maxon-sea":
        return run_maxon_sea(kw["quick"], kw["subset"])
    if name == "reproduce":
        return run_reproduce(kw["quick"], kw["pairs"])
    if name == "mujoco":
        return run_mujoco(kw["quick"], kw["pairs"])
    raise ValueError(f"unknown workload {name!r}")


def scaling(workloads: list[dict]) -> dict:
    """Exponent b of seconds ∝ candidates^b over the QDD sweeps (1: linear)."""
    sweeps = [w for w in workloads if w["name"] == "qdd-sweep"]
    n = np.array([w["candidates"] for w in sweeps], dtype=float)
    t = np.array([w["seconds"] for w in sweeps])
    big = n >= 1000  # below that, fixed per-step costs dominate
    b = float(np.polyfit(np.log(n[big]), np.log(t[big]), 1)[0]) if big.sum() >= 2 else None
    return {
        "candidates": n.astype(int).tolist(),
        "seconds": t.tolist(),
        "candidates_per_second": (n / t).tolist(),
        "peak_memory_MB": [w["peak_memory_MB"] for w in sweeps],
        "exponent_from_1000": b,
    }


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="small batches and subsets")
    parser.add_argument("--json", action="store_true", help="print one JSON object")
    parser.add_argument(
        "--baseline-subset",
        type=int,
        default=None,
        help="candidates the solve_ivp loop is timed on (default 12, quick 3)",
    )
    parser.add_argument("--only", metavar="NAME", help="run one workload here (internal)")
    parser.add_argument("--kwargs", default="{}", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.only:
        print(json.dumps(run_one(args.only, json.loads(args.kwargs))))
        return 0
    subset = args.baseline_subset or (3 if args.quick else 12)
    workloads = []
    for name, kw in plan(args.quick, subset):
        workloads.append(_child([__file__, "--only", name, "--kwargs", json.dumps(kw)]))
        if not args.json:
            report(workloads[-1])
    local = [w for w in workloads if w["name"] == "qdd-sweep"][-1]
    remote = [w for w in workloads if w["name"] == "qdd-sweep-dask"][-1]
    summary = {
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "workloads": workloads,
        "scaling": scaling(workloads),
        "dask_same_ranking": remote["ranking"] == local["ranking"],
    }
    if args.json:
        print(json.dumps(summary, indent=2))
        return 0
    sc = summary["scaling"]
    print(
        f"scaling: {sc['candidates']} candidates in "
        f"{', '.join(f'{x:.1f}' for x in sc['seconds'])} s; exponent from 10^3: "
        f"{sc['exponent_from_1000']:.2f}; peak RSS "
        f"{', '.join(f'{x:.0f}' for x in sc['peak_memory_MB'])} MB"
    )
    print(f"Dask ranking equals the local one: {summary['dask_same_ranking']}")
    return 0


def report(w: dict) -> None:
    """One workload in words."""
    b = w["baseline"]
    if w["name"] == "torque-map":
        print(
            f"{w['name']}: {w['candidates']} grid points in {w['seconds']:.1f} s on "
            f"{w['workers']} workers; one-at-a-time baseline extrapolated "
            f"{b['extrapolated_seconds']:.0f} s ({w['speedup_vs_one_at_a_time']:.0f}x); "
            f"max relative difference {w['max_rel_error_vs_one_at_a_time']:.1e}"
        )
        return
    if w["name"] == "bandwidth":
        print(
            f"{w['name']}: {w['simulations']} chirp runs of {w['chirp_seconds']:g} s in "
            f"{w['seconds']:.1f} s ({w['backend']}); numpy backend on the "
            f"{b['chirp_seconds']:g}-s chirp {b['seconds']:.1f} s against "
            f"{b['default_backend_seconds']:.1f} s ({w['speedup_vs_numpy_backend']:.1f}x), "
            f"extrapolated to this chirp {b['extrapolated_seconds']:.0f} s; max relative "
            f"energy difference {w['max_rel_energy_error']:.1e}"
        )
        return
    if w["name"] == "reproduce":
        pairs = _pairs(w)
        print(
            f"{w['name']}{' (quick)' if w['quick'] else ''}: {w['seconds']:.1f} s with the "
            f"figures in the background, {b['seconds']:.1f} s in process "
            f"({w['speedup_vs_baseline']:.2f}x; pairs {pairs}); the same thesis counts: "
            f"{w['same_thesis_counts']}; peak RSS {w['peak_memory_MB']:.0f} MB"
        )
        return
    if w["name"] == "mujoco":
        pairs = _pairs(w)
        print(
            f"{w['name']}{' (quick)' if w['quick'] else ''}: the appendix's {w['candidates']} "
            f"cross-checks in {w['seconds']:.1f} s with the native controller, "
            f"{b['seconds']:.1f} s with the Python callback ({w['speedup_vs_baseline']:.2f}x; "
            f"pairs {pairs}); MuJoCo's heat and friction within "
            f"{w['max_rel_energy_error']:.1e} (relative) of the baseline's"
        )
        return
    if w["name"] == "leg-squat":
        kinds = ", ".join(
            f"{k} {v['seconds']:.2f} s (numpy {v['numpy_backend_seconds']:.1f} s)"
            for k, v in w["per_kind"].items()
        )
        print(
            f"{w['name']}: one squat each, {kinds} ({w['backend']}; "
            f"{w['speedup_vs_numpy_backend']:.0f}x the numpy backend, "
            f"{w['speedup_vs_numpy_rk4']:.0f}x the numpy RK4); max relative energy "
            f"difference to numpy {w['max_rel_energy_error']:.1e}"
        )
        return
    rk4 = sum(r["extrapolated_seconds"] for r in w["numpy_rk4_baseline"])
    print(
        f"{w['name']}: {w['simulations']} simulations of {w['candidates']} candidates in "
        f"{w['seconds']:.2f} s ({w['candidates_per_second']:.0f} candidates/s)"
        + (f" on {w['workers']} Dask workers" if "workers" in w else "")
    )
    print(
        f"  solve_ivp loop: {b['seconds_per_candidate']:.2f} s per candidate on "
        f"{b['timed_candidates']} candidates, extrapolated {b['extrapolated_seconds']:.0f} s "
        f"({w['speedup_vs_solve_ivp']:.0f}x)"
    )
    print(f"  numpy RK4: extrapolated {rk4:.0f} s ({w['speedup_vs_numpy_rk4']:.1f}x)")
    print(
        f"  max relative energy difference {w['max_rel_energy_error']:.2e}, "
        f"peak RSS {w['peak_memory_MB']:.0f} MB"
    )
    if "recall_top_k" in w:
        report_screen(w)


def report_screen(w: dict) -> None:
    """The screen's figures of a screened workload."""
    q = w["screen_quality"]
    print(
        f"  screened {w['candidates']} in {w['screen_seconds']:.1f} s, verified "
        f"{w['screening']['verified']} (K = {w['screen_top']}); on {q['subsets']} random "
        f"subsets of {q['candidates_per_subset']}: recall {q['recall_at']}, Spearman "
        f"min {q['spearman_min']}"
    )


if __name__ == "__main__":
    raise SystemExit(main())
