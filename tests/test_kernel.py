"""The compiled backend (jointlab.sim.kernel) against the numpy path: same model, same numbers."""

from __future__ import annotations

import importlib.util
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

import jointlab as jl
from jointlab.design.selection import sea_cases
from jointlab.errors import ParameterError
from jointlab.sim import kernel
from jointlab.sim.system import ClosedLoop, StateName, pack
from jointlab.thesis.leg import leg_case

needs_numba = pytest.mark.skipif(not kernel.available(), reason="numba is not installed")

SHORT = dict(duration=1.0, steady_from=0.2, record=False)


def _all_integrals(batch: jl.BatchResult) -> dict[str, np.ndarray]:
    return {str(k): np.asarray(v) for k, v in batch.integrals_full.items()} | {
        f"steady:{k}": np.asarray(v) for k, v in batch.integrals_steady.items()
    }


def _assert_same(a: jl.BatchResult, b: jl.BatchResult, rtol: float = 1e-10) -> None:
    """Loss energies and squared errors (integrals of non-negative rates) to `rtol`; the
    signed motor work, an integral whose rate changes sign (cancellation), to 100 `rtol`."""
    ia, ib = _all_integrals(a), _all_integrals(b)
    assert ia.keys() == ib.keys()
    for name in ia:
        tol = rtol * (100 if name.endswith("work") else 1)
        scale = np.maximum(np.abs(ia[name]), 1e-300)
        assert np.all(np.abs(ia[name] - ib[name]) <= tol * scale), name
    np.testing.assert_array_equal(a.status, b.status)


@needs_numba
@pytest.mark.parametrize("kind", ["dd", "qdd", "sea", "redundant"])
@pytest.mark.parametrize("method", ["rk4", "etdab4"])
def test_compiled_energies_equal_numpy_on_the_thesis_arm(kind, method):
    """Every accumulator (heat, friction, work, errors), full and steady window, 1e-10."""
    case = jl.thesis_case(kind)
    options = jl.SimOptions(method=method, **SHORT)
    system = ClosedLoop(pack([case]), options.demand)
    assert kernel.coverage(system, method, options.record) is None
    ours = jl.simulate([case], replace(options, backend="numba"))
    theirs = jl.simulate([case], replace(options, backend="numpy"))
    _assert_same(ours, theirs)
    assert ours.heat().min() > 0  # a real run, not zeros on both sides
    np.testing.assert_allclose(ours.peak_torque, theirs.peak_torque, rtol=1e-10)
    np.testing.assert_allclose(ours.peak_speed, theirs.peak_speed, rtol=1e-10)


@pytest.mark.parametrize(
    "options",
    [
        dict(demand="position", locked_link=True),  # torque tracking (E1)
        dict(demand="zero"),  # transparency (E2)
        dict(demand="torque", locked_link=True),
    ],
)
@needs_numba
def test_compiled_equals_numpy_on_the_sea_scenarios_and_a_batch(options):
    """A batch of mixed stiffness (several substep groups), the SEA tests, saturation."""
    cases = sea_cases(
        jl.thesis_catalog().from_table("4.6").motors[:1],
        jl.thesis_catalog().from_table("4.4").gearheads[:2],
        jl.thesis_catalog().from_table("4.4").springs[:3],
    )
    base = jl.SimOptions(**SHORT, **options)
    ours = jl.simulate(cases, replace(base, backend="numba"))
    theirs = jl.simulate(cases, replace(base, backend="numpy"))
    _assert_same(ours, theirs)


@needs_numba
def test_compiled_covers_coulomb_and_the_error_derivative_form():
    case = jl.thesis_case("redundant")
    case = replace(case, physics=jl.Physics(coulomb=True))
    base = jl.SimOptions(method="rk4", **SHORT)
    _assert_same(
        jl.simulate([case], replace(base, backend="numba")),
        jl.simulate([case], replace(base, backend="numpy")),
    )
    sea = jl.thesis_case("sea")
    joint = sea.joints[0]
    torque = replace(joint.controller.torque, derivative="error")
    controller = replace(joint.controller, torque=torque)
    sea = replace(sea, joints=(replace(joint, controller=controller),))
    _assert_same(
        jl.simulate([sea], replace(base, backend="numba")),
        jl.simulate([sea], replace(base, backend="numpy")),
    )


@needs_numba
def test_uncovered_groups_fall_back_to_numpy_by_the_documented_rule():
    case = jl.thesis_case("qdd")
    system = ClosedLoop(pack([case]))
    assert "record" in kernel.coverage(system, "rk4", record=True)
    assert "etdrk4" in kernel.coverage(system, "etdrk4", record=False)
    leg = ClosedLoop(pack([leg_case("dd")]))
    assert "arm" in kernel.coverage(leg, "rk4", record=False)
    # a recorded run asked of the compiled backend is the numpy run, bit for bit
    options = jl.SimOptions(duration=0.3, steady_from=0.1, record=True)
    ours = jl.simulate([case], replace(options, backend="numba"))
    theirs = jl.simulate([case], replace(options, backend="numpy"))
    np.testing.assert_array_equal(ours.heat(), theirs.heat())


@needs_numba
def test_compiled_flags_a_diverging_candidate_and_spares_the_others():
    good = jl.thesis_case("qdd")
    joint = good.joints[0]
    wild = replace(joint.controller.position, kd=-50.0)  # negative damping: unstable
    controller = replace(joint.controller, position=wild)
    bad = replace(good, joints=(replace(joint, controller=controller),))
    options = jl.SimOptions(method="rk4", backend="numba", **SHORT)
    result = jl.simulate([good, bad], options)
    assert list(result.status) == ["ok", "diverged"]
    assert "diverged at t" in result.message[1]
    alone = jl.simulate([good], replace(options, backend="numpy"))
    np.testing.assert_allclose(result.heat()[:1], alone.heat(), rtol=1e-10)


@needs_numba
def test_backend_option_is_checked():
    with pytest.raises(ParameterError, match="SimOptions.backend"):
        jl.SimOptions(backend="cuda")  # type: ignore[arg-type]
    assert kernel.resolve("auto") == "numba"
    assert kernel.resolve("numpy") == "numpy"


def test_accumulator_tables_name_every_accumulator_slice_once():
    """The pure rate functions' tables and the state layout agree (one rate line each)."""
    from jointlab.sim.system import JOINT_ACCUMULATORS, MOTOR_ACCUMULATORS

    system = ClosedLoop(pack([jl.thesis_case("redundant")]))
    names = set(JOINT_ACCUMULATORS) | set(MOTOR_ACCUMULATORS)
    assert len(names) == len(JOINT_ACCUMULATORS) + len(MOTOR_ACCUMULATORS)
    accumulators = [n for n in StateName if system.slices[n].start >= system.n_dynamic]
    assert names == set(accumulators)


def test_without_numba_auto_runs_numpy_and_numba_is_refused(monkeypatch):
    """The optional dependency: where it is missing, "auto" is numpy and "numba" an error."""
    monkeypatch.setattr(kernel, "available", lambda: False)
    assert kernel.resolve("auto") == "numpy"
    system = ClosedLoop(pack([jl.thesis_case("qdd")]))
    assert "not installed" in kernel.coverage(system, "rk4", record=False)
    with pytest.raises(ParameterError, match="needs numba"):
        jl.SimOptions(backend="numba")
    options = jl.SimOptions(**SHORT)
    ours = jl.simulate([jl.thesis_case("qdd")], options)
    monkeypatch.undo()
    theirs = jl.simulate([jl.thesis_case("qdd")], replace(options, backend="numpy"))
    np.testing.assert_array_equal(ours.heat(), theirs.heat())


def test_the_kernel_keeps_no_physics_of_its_own():
    """The arm, the sinusoid and the loop come from the model's modules (one copy): the
    kernel's source calls their pure functions and has no math function of its own."""
    import inspect
    import re

    from jointlab.models import arm, references

    source = inspect.getsource(kernel).split("def _build")[0]
    spec = importlib.util.find_spec("jointlab.sim.kernel_numba")
    assert spec is not None and spec.origin is not None
    compiled = Path(spec.origin).read_text()
    assert not re.search(r"np\.(cos|sin|tanh|exp|sqrt)\b", compiled + source)
    for fn in (arm.arm_mass, arm.arm_bias, references.sinusoid_generator_rate):
        assert f"{fn.__name__}(" in compiled
    # the numpy path calls the same functions: the packed arm's bias is arm_bias's
    arrays = jl.Arm.pack([jl.Arm()])
    q = np.array([[0.3]])
    np.testing.assert_array_equal(arrays.bias(q, q), arm.arm_bias(arrays.gravity_stiffness, q))
