"""Compare the candidate compiled kernels on the QDD arm (issue 16, part 1).

    python benchmarks/kernel_candidates.py [--sizes 1000 10000 60000] [--json]

The 5-s thesis task (q* = π/2 sin 4πt), the full closed loop, per candidate-step cost:

* ``numpy``: jointlab's numpy path (``SimOptions(backend="numpy")``, ETDAB4, h = 1 ms);
* ``numba-etdab4`` / ``numba-rk4``: the compiled kernel (``backend="numba"``), the model's
  pure functions of :mod:`jointlab.sim.system` compiled by numba, one thread per core;
* ``jax-rk4``: the *same* pure functions run under ``jax.numpy`` (their ``np`` namespace
  swapped for ``jax.numpy``), ``vmap`` over candidates, ``lax.scan`` over time, ``jit``.

Compile time is reported apart (numba's is cached on disk; jax's is paid per process).
Every candidate's steady-window heat is compared with the numpy path's.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import types
from dataclasses import replace

import numpy as np

import jointlab as jl
from jointlab.sim import kernel
from jointlab.sim import system as model
from jointlab.sim.system import ClosedLoop, StateName, pack

sys.path.insert(0, os.path.dirname(__file__))
from run import qdd_candidates  # noqa: E402

OPTIONS = jl.SimOptions(record=False)


def cases_of(n: int) -> list[jl.Case]:
    """n QDD arm candidates: the 4096 thesis ones repeated (same model, same cost)."""
    base = qdd_candidates(4096)
    return [base[i % len(base)] for i in range(n)]


def steps(options: jl.SimOptions) -> int:
    return options.n_samples - 1


REPEAT = 2
"""Each measurement is repeated, interleaved with the others, and the fastest is kept:
the 2-core machine is shared, and its load moves the times by a factor of 2 or more."""


def time_backend(cases, backend: str, method: str = "auto") -> tuple[float, float, np.ndarray]:
    """Wall and CPU seconds of jl.simulate (the fastest of REPEAT runs), and the heat."""
    options = replace(OPTIONS, backend=backend, method=method)
    best = (math.inf, math.inf)
    for _ in range(REPEAT):
        start, cpu = time.perf_counter(), time.process_time()
        batch = jl.simulate(cases, options)
        best = min(best, (time.perf_counter() - start, time.process_time() - cpu))
    return best[0], best[1], batch.heat().sum(axis=1)


def jax_kernel(system: ClosedLoop):
    """An RK4 run of the closed loop in jax from the model's own pure functions."""
    import jax
    import jax.numpy as jnp

    jax.config.update("jax_enable_x64", True)
    ns = dict(vars(model))
    ns["np"] = jnp
    for name in ("_clip", "loop_forces", "loop_rates", "joint_rates", "motor_rates"):
        fn = getattr(model, name)
        ns[name] = types.FunctionType(fn.__code__, ns, fn.__name__, fn.__defaults__)
    tanh = model.coulomb_friction_torque
    ns["coulomb_friction_torque"] = types.FunctionType(tanh.__code__, ns, tanh.__name__)
    loop_forces, loop_rates = ns["loop_forces"], ns["loop_rates"]
    joint_rates, motor_rates = ns["joint_rates"], ns["motor_rates"]
    st = system.structure
    lay, joff, moff = (a.tolist() for a in kernel._layout(system))
    n, n_dyn = system.n_state, system.n_dynamic

    def rate(x, row):
        q, v, s, c = x[lay[0]], x[lay[1]], x[lay[5]], x[lay[5] + 1]
        ref = row[kernel.OFFSET] + s
        gains = model.LoopTerms(*(row[k] for k in range(7)))
        rigid = model.DriveTerms(*(row[kernel.RIGID + k] for k in range(5)))
        f = loop_forces(st, q, v, 0.0, 0.0, 0.0, ref, 0.0, 0.0, 0.0, 0.0, gains, rigid, None)
        mass = row[kernel.INERTIA] + rigid.ratio**2 * rigid.inertia
        accel = (f.force - row[kernel.GRAVITY] * jnp.cos(q)) / mass
        r = loop_rates(st, f, accel, v, 0.0, c, 0.0, gains, rigid, None)
        out = [None] * n
        out[lay[0]], out[lay[1]] = v, accel
        out[lay[5]], out[lay[5] + 1] = c, -(row[kernel.OMEGA] ** 2) * s
        jr = joint_rates(
            ref - q, f.demand - r.joint_torque, r.sea_error, v, gains.joint_friction, 0.0
        )
        for k, col in enumerate(joff):
            if col >= 0:
                out[col] = jr[k]
        kt, res = row[kernel.RIGID + 5], row[kernel.RIGID + 6]
        mr = motor_rates(f.rigid_torque, f.rigid_speed, kt, res, rigid.damping, 0.0)
        for k, col in enumerate(moff):
            if col >= 0:
                out[col] = mr[k]
        return jnp.stack([jnp.asarray(o, dtype=float) for o in out])

    h = OPTIONS.output_step
    steady_at = OPTIONS.steady_index

    def one(x0, row):
        def step(carry, k):
            x, steady = carry
            k1 = rate(x, row)
            k2 = rate(x + 0.5 * h * k1, row)
            k3 = rate(x + 0.5 * h * k2, row)
            k4 = rate(x + h * k3, row)
            x = x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)
            steady = jnp.where(k == steady_at, x[n_dyn:], steady)
            return (x, steady), None

        (x, steady), _ = jax.lax.scan(step, (x0, x0[n_dyn:]), jnp.arange(1, steps(OPTIONS) + 1))
        return x[n_dyn:] - steady

    return jax.jit(jax.vmap(one))


def time_jax(cases) -> tuple[float, float, float, np.ndarray]:
    import jax.numpy as jnp

    system = ClosedLoop(pack(cases))
    run = jax_kernel(system)
    x0 = jnp.asarray(system.initial_state())
    table = jnp.asarray(kernel._pack(system))
    start = time.perf_counter()
    run(x0[:2], table[:2]).block_until_ready()  # compile (shapes differ: compiles again)
    run(x0, table).block_until_ready()
    first = time.perf_counter() - start
    best = (math.inf, math.inf)
    for _ in range(REPEAT):
        start, cpu = time.perf_counter(), time.process_time()
        out = np.asarray(run(x0, table).block_until_ready())
        best = min(best, (time.perf_counter() - start, time.process_time() - cpu))
    heat = system.accumulators[StateName.HEAT]
    return best[0], best[1], first - best[0], out[:, heat].sum(axis=1)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[1000, 10000, 60000])
    parser.add_argument("--numpy-max", type=int, default=10000, help="largest numpy batch")
    parser.add_argument("--json", action="store_true")
    args = parser.parse_args(argv)
    rows = []
    warm = cases_of(4)
    for method in ("etdab4", "rk4"):  # load (or compile) the numba kernels first
        start = time.perf_counter()
        time_backend(warm, "numba", method)
        rows.append(
            {"candidate": f"numba-{method}", "compile_or_load_s": time.perf_counter() - start}
        )
    for n in args.sizes:
        cases = cases_of(n)
        per = n * steps(OPTIONS)
        ref = None
        if n <= args.numpy_max:
            seconds, cpu, ref = time_backend(cases, "numpy")
            rows.append(
                {
                    "candidate": "numpy",
                    "batch": n,
                    "seconds": seconds,
                    "cpu_seconds": cpu,
                    "us_per_candidate_step": 1e6 * seconds / per,
                }
            )
        for method in ("etdab4", "rk4"):
            seconds, cpu, heat = time_backend(cases, "numba", method)
            row = {
                "candidate": f"numba-{method}",
                "batch": n,
                "seconds": seconds,
                "cpu_seconds": cpu,
                "us_per_candidate_step": 1e6 * seconds / per,
            }
            if ref is not None:
                row["max_rel_heat_vs_numpy"] = float(np.max(np.abs(heat - ref) / ref))
            rows.append(row)
        seconds, cpu, compile_s, heat = time_jax(cases)
        row = {
            "candidate": "jax-rk4",
            "batch": n,
            "seconds": seconds,
            "cpu_seconds": cpu,
            "compile_s": compile_s,
            "us_per_candidate_step": 1e6 * seconds / per,
        }
        if ref is not None:
            row["max_rel_heat_vs_numpy"] = float(np.max(np.abs(heat - ref) / ref))
        rows.append(row)
        if not args.json:
            for r in rows:
                if r.get("batch") == n:
                    print(json.dumps(r))
    summary = {"cpus": len(os.sched_getaffinity(0)), "steps": steps(OPTIONS), "rows": rows}
    if args.json:
        print(json.dumps(summary, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
