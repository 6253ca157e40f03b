"""Save the simulator's outputs on a fixed set of runs, or compare two saved sets bit for bit.

For changes that must not move a number (a kernel refactor, a faster packing):

    python benchmarks/outputs.py save before.npz     # on the old tree
    python benchmarks/outputs.py save after.npz      # on the new tree
    python benchmarks/outputs.py compare before.npz after.npz

The runs: 64 Maxon QDDs on both integrators and 8 of them recorded; the thesis arm's
four actuators recorded, on RK4 and (where it applies) ETDAB4, and with Coulomb friction;
the SEA under sensor noise and a load; the SEA and the QDD under a chirp on both
integrators; the DD and the QDD+SEA leg over the first second of their squat.  Each run
keeps its heat and friction, every numeric column of its table and every recorded
series.  ``compare`` prints the groups that differ (NaN equal to NaN) and exits 1 if any
does.
"""

from __future__ import annotations

import sys
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))

import jointlab as jl  # noqa: E402
from run import maxon_qdd_cases  # noqa: E402


def _numbers(batch) -> np.ndarray:
    parts = [batch.heat().ravel(), batch.friction().ravel()]
    table = batch.to_pandas()
    for column in table.columns:
        values = table[column].to_numpy()
        if values.dtype.kind in "fiu":
            parts.append(values.astype(float).ravel())
    for _, series in sorted((batch.series or {}).items()):
        parts.append(np.asarray(series, dtype=float).ravel())
    return np.concatenate(parts)


def outputs() -> dict[str, np.ndarray]:
    """The numbers of every run, by group name."""
    out: dict[str, np.ndarray] = {}
    cases = maxon_qdd_cases(64)
    for method in ("etdab4", "rk4"):
        out[f"maxon-{method}"] = _numbers(
            jl.simulate(cases, jl.SimOptions(record=False, method=method))
        )
    out["maxon-recorded"] = _numbers(jl.simulate(cases[:8], jl.SimOptions(record=True)))
    for kind in ("dd", "qdd", "sea", "redundant"):
        case = jl.thesis_case(kind)
        saturating = any(j.controller.saturate for j in case.joints)
        for method in ("rk4",) if saturating else ("rk4", "etdab4"):
            out[f"{kind}-{method}"] = _numbers(
                jl.simulate([case], jl.SimOptions(record=True, method=method))
            )
        coulomb = replace(case, physics=jl.Physics(coulomb=True))
        out[f"{kind}-coulomb"] = _numbers(
            jl.simulate([coulomb], jl.SimOptions(record=True, duration=1.0))
        )
    sea, qdd = jl.thesis_case("sea"), jl.thesis_case("qdd")
    noise, load = jl.BandLimitedNoise(0.05, 40.0), jl.BandLimitedNoise(0.2, 4.0)
    disturbed = [
        replace(sea, disturbances=jl.Disturbances(seed, torque_noise=noise, load=load))
        for seed in (1, 2)
    ]
    options = jl.SimOptions(method="rk4", duration=0.6, steady_from=0.2, record=True)
    out["sea-disturbed"] = _numbers(jl.simulate(disturbed, options))
    chirp = jl.Chirp(0.1, 0.5, 20.0, 2.0)
    for method in ("rk4", "etdab4"):
        for name, case in (("sea", sea), ("qdd", qdd)):
            options = jl.SimOptions(record=True, method=method, duration=2.0)
            out[f"chirp-{name}-{method}"] = _numbers(
                jl.simulate([replace(case, reference=chirp)], options)
            )
    from jointlab.design.leg import simulate_leg
    from jointlab.thesis.leg import leg_case

    for kind in ("dd", "redundant"):  # the chain's compiled field, under its squat
        out[f"leg-{kind}"] = _numbers(simulate_leg(leg_case(kind), duration=1.0))
    return out


def compare(a: dict, b: dict) -> list[str]:
    """The groups of `a` and `b` that are not equal bit for bit (NaN equal to NaN)."""
    names = sorted(set(a) | set(b))
    return [n for n in names if n not in a or n not in b or not np.array_equal(a[n], b[n], True)]


def main(argv: list[str]) -> int:
    if len(argv) == 2 and argv[0] == "save":
        out = outputs()
        np.savez(argv[1], **out)
        print(f"{len(out)} groups, {sum(v.size for v in out.values()):,} numbers")
        return 0
    if len(argv) == 3 and argv[0] == "compare":
        a, b = dict(np.load(argv[1])), dict(np.load(argv[2]))
        differ = compare(a, b)
        total = sum(v.size for v in a.values())
        print(f"{len(a)} and {len(b)} groups, {total:,} numbers; differ: {differ or 'none'}")
        return 1 if differ else 0
    print(__doc__)
    return 2


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
