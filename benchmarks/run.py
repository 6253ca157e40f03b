"""Benchmark jointlab's batched simulator against a scipy ``solve_ivp`` loop.

    python benchmarks/run.py [--quick] [--json] [--baseline-subset N]

Each workload simulates its candidates as jointlab batches (one per test scenario) and
as a Python loop of ``scipy.integrate.solve_ivp`` calls on the *same* closed-loop model
(batch of one), in the same run.  The loop is slow, so it is timed on an evenly spaced
subset of the candidates and extrapolated linearly to all of them (printed as such).
Energies are compared on that subset: the largest relative difference of steady-window
heat and friction, over every scenario.
"""

from __future__ import annotations

import argparse
import itertools
import json
import os
import platform
import resource
import sys
import time
from dataclasses import replace

import numpy as np
from scipy.integrate import solve_ivp

import jointlab as jl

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
        cases.append(jl.Case(arm, (joint,), jl.thesis_reference()))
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
    return jl.sea_cases(t46.motors[:n_motors], t46.gearheads, t46.springs)


def solve_ivp_energies(case: jl.Case, options: jl.SimOptions, baseline: dict) -> np.ndarray:
    """Steady-window heat and friction of one case by solve_ivp on the same model."""
    system = jl.ClosedLoop(jl.pack([case]), options.demand, options.locked_link)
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


def run_workload(name, cases, subset, scenarios=MOTION, baseline=BASELINE) -> dict:
    """Time `cases` under each scenario as jointlab batches and as a solve_ivp loop."""
    start = time.perf_counter()
    batches = [jl.simulate(cases, options) for options in scenarios]
    seconds = time.perf_counter() - start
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
    big = np.abs(theirs) > 1e-6  # the locked-link test has (almost) no friction
    rel = np.abs(ours - theirs)[big] / np.abs(theirs)[big]
    return {
        "name": name,
        "candidates": len(cases),
        "simulations": len(cases) * len(scenarios),
        "seconds": seconds,
        "candidates_per_second": len(cases) / seconds,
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
        "speedup_vs_solve_ivp": per_case * len(cases) / seconds,
        "max_rel_energy_error": float(rel.max()),
        "peak_memory_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
    }


def run_map(quick: bool) -> dict:
    """The torque-tracking map (Fig. 5.12) against one-at-a-time simulations of a subset."""
    from jointlab._redundant import _map_group

    freqs = np.logspace(-2, 2, 9 if quick else 17)
    amps = np.linspace(1, 35, 6 if quick else 18)
    cutoffs = jl.MAP_CUTOFFS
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
                jl.TORQUE_ALPHA,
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
        "speedup_vs_one_at_a_time": total / seconds,
        "max_rel_error_vs_one_at_a_time": float(rel),
        "peak_memory_MB": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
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
    args = parser.parse_args(argv)
    n = 100 if args.quick else 1000
    subset = args.baseline_subset or (3 if args.quick else 12)
    workloads = [
        run_workload("arm-qdd", qdd_candidates(n), subset),
        run_workload("arm-redundant", redundant_candidates(min(n, 484)), subset),
        run_workload(
            "sea-selection",
            sea_selection_cases(1 if args.quick else 8),
            max(2, subset // 4),
            SEA_SCENARIOS,
            STIFF_BASELINE,
        ),
        run_map(args.quick),
    ]
    report = {
        "python": sys.version.split()[0],
        "numpy": np.__version__,
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "workloads": workloads,
    }
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    for w in workloads:
        b = w["baseline"]
        if w["name"] == "torque-map":
            print(
                f"{w['name']}: {w['candidates']} grid points in {w['seconds']:.1f} s on "
                f"{w['workers']} workers; one-at-a-time baseline extrapolated "
                f"{b['extrapolated_seconds']:.0f} s ({w['speedup_vs_one_at_a_time']:.0f}x); "
                f"max relative difference {w['max_rel_error_vs_one_at_a_time']:.1e}"
            )
            continue
        print(
            f"{w['name']}: {w['simulations']} simulations of {w['candidates']} candidates in "
            f"{w['seconds']:.2f} s, {'/'.join(w['integrators'])}, "
            f"substeps {w['substeps_per_sample']}"
        )
        print(
            f"  baseline {b['name']}: {b['seconds_per_candidate']:.2f} s per candidate on "
            f"{b['timed_candidates']} candidates, extrapolated {b['extrapolated_seconds']:.0f} s"
        )
        print(
            f"  speed-up {w['speedup_vs_solve_ivp']:.0f}x, max relative energy difference "
            f"{w['max_rel_energy_error']:.2e}, peak RSS {w['peak_memory_MB']:.0f} MB"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
