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
    assert kernel.coverage(system, "rk4", record=True) is None
    assert "etdrk4" in kernel.coverage(system, "etdrk4", record=False)
    # the leg is covered under its squat (tests/test_kernel_chain.py), not under a task
    t = np.linspace(0.0, 1.0, 11)
    task = jl.Task(t, np.zeros((11, 3)) + 0.1 * t[:, None])
    leg = ClosedLoop(pack([leg_case("dd", profile=task)]))
    assert "squat only" in kernel.coverage(leg, "rk4", record=False)
    # a run the kernel does not cover, asked of the compiled backend, is the numpy run,
    # bit for bit
    options = jl.SimOptions(duration=0.3, steady_from=0.1, method="etdrk4")
    ours = jl.simulate([case], replace(options, backend="numba"))
    theirs = jl.simulate([case], replace(options, backend="numpy"))
    np.testing.assert_array_equal(ours.heat(), theirs.heat())
    np.testing.assert_array_equal(ours.series["motor_torque"], theirs.series["motor_torque"])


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

    from jointlab.models import arm, references, task

    source = inspect.getsource(kernel).split("def _build")[0]
    spec = importlib.util.find_spec("jointlab.sim.kernel_numba")
    assert spec is not None and spec.origin is not None
    compiled = Path(spec.origin).read_text()
    assert not re.search(r"np\.(cos|sin|tanh|exp|sqrt)\b", compiled + source)
    for fn in (
        arm.arm_mass,
        arm.arm_bias,
        references.sinusoid_generator_rate,
        references.chirp_signal,
        references.chirp_rate,
        task.piece_value_rate,
    ):
        assert f"{fn.__name__}(" in compiled
    # the numpy path calls the same functions: the packed arm's bias is arm_bias's
    arrays = jl.Arm.pack([jl.Arm()])
    q = np.array([[0.3]])
    np.testing.assert_array_equal(arrays.bias(q, q), arm.arm_bias(arrays.gravity_stiffness, q))


# --- chirps (time-based references) -------------------------------------------------


def test_batched_chirps_equal_each_chirp_and_scipy():
    """_TimeArrays evaluates a mixed batch (linear, logarithmic, constant) at once; each
    row equals its Chirp, and a Chirp equals A · scipy.signal.chirp(..., phi=-90)."""
    from scipy import signal

    chirps = [
        jl.Chirp(1.0, 0.01, 20.0, 2.0),
        jl.Chirp(-0.7, 0.5, 30.0, 3.0, "logarithmic"),
        jl.Chirp(2.0, 4.0, 4.0, 1.0, "logarithmic"),  # f1 = f0: a constant frequency
    ]
    arrays = jl.Chirp.pack(chirps, 2)
    assert sorted(code for code, _ in arrays.groups) == [0, 1, 2]
    for t in (0.0, 0.37, 1.9):
        got, rate = arrays.signal(t, None), arrays.rate(t, None)
        assert got.shape == rate.shape == (3, 2)
        for i, chirp in enumerate(chirps):
            np.testing.assert_allclose(got[i], chirp.value(t), rtol=1e-13, atol=1e-15)
            np.testing.assert_allclose(rate[i], chirp.derivative(t), rtol=1e-13, atol=1e-15)
    for chirp in chirps:
        t = np.linspace(0, chirp.sweep_time, 20001)
        expected = chirp.amplitude * signal.chirp(
            t, chirp.f0, chirp.sweep_time, chirp.f1, method=chirp.method, phi=-90
        )
        np.testing.assert_allclose(chirp.value(t), expected, atol=1e-9)
        # dr/dt by finite differences of the value
        numeric = np.gradient(chirp.value(t), t)[1:-1]
        scale = np.abs(chirp.derivative(t)).max()
        np.testing.assert_allclose(numeric, chirp.derivative(t)[1:-1], atol=1e-3 * scale)


def _compare_energies(a: jl.BatchResult, b: jl.BatchResult, rtol: float = 1e-10) -> None:
    """Like :func:`_assert_same`, but an integral that is zero to rounding on both sides
    (a torque error of a rigid drive with the link locked) compares against the largest
    integral's scale."""
    ia, ib = _all_integrals(a), _all_integrals(b)
    assert ia.keys() == ib.keys()
    floor = max(np.abs(v).max() for v in ib.values()) * 1e-20
    for name in ia:
        tol = rtol * (100 if name.endswith("work") else 1)
        scale = np.maximum(np.abs(ib[name]), floor)
        assert np.all(np.abs(ia[name] - ib[name]) <= tol * scale), name
    np.testing.assert_array_equal(a.status, b.status)


CHIRPS = {
    "linear": jl.Chirp(1.0, 0.01, 20.0, 2.0),
    "logarithmic": jl.Chirp(0.5, 0.5, 10.0, 1.0, "logarithmic"),
}


@needs_numba
@pytest.mark.parametrize("kind", ["qdd", "sea", "redundant"])
@pytest.mark.parametrize("sweep", list(CHIRPS))
@pytest.mark.parametrize("test", ["torque", "position"])
def test_compiled_equals_numpy_on_chirps(kind, sweep, test):
    """A chirp reference on the compiled path: every energy to 1e-10 relative."""
    chirp = CHIRPS[sweep]
    case = replace(jl.thesis_case(kind), reference=chirp)
    scenario = dict(demand="torque", locked_link=True) if test == "torque" else {}
    options = jl.SimOptions(method="rk4", stability_factor=2.0, **SHORT, **scenario)
    system = ClosedLoop(pack([case]), options.demand, options.locked_link)
    assert kernel.coverage(system, "rk4", record=False) is None
    ours = jl.simulate([case], replace(options, backend="numba"))
    theirs = jl.simulate([case], replace(options, backend="numpy"))
    _compare_energies(ours, theirs)
    assert ours.heat().min() > 0
    np.testing.assert_allclose(ours.peak_torque, theirs.peak_torque, rtol=1e-10)


@needs_numba
@pytest.mark.parametrize("method", ["rk4", "etdab4"])
def test_compiled_chirp_in_the_error_derivative_form_and_a_mixed_batch(method):
    """The SEA's error form reads dr/dt (chirp_rate); a batch mixes the sweeps.  ETDAB4
    under a chirp starts with ETDRK4 steps, which the kernel takes too."""
    sea = jl.thesis_case("sea")
    joint = sea.joints[0]
    torque = replace(joint.controller.torque, derivative="error")
    controller = replace(joint.controller, torque=torque)
    sea = replace(sea, joints=(replace(joint, controller=controller),))
    cases = [replace(sea, reference=c) for c in CHIRPS.values()]
    options = jl.SimOptions(method=method, demand="torque", locked_link=True, **SHORT)
    reason = kernel.coverage(ClosedLoop(pack(cases), "torque", True), method, record=False)
    assert reason is None
    _compare_energies(
        jl.simulate(cases, replace(options, backend="numba")),
        jl.simulate(cases, replace(options, backend="numpy")),
    )


# --- recorded series (record=True) ---------------------------------------------------


def _assert_same_series(a: jl.BatchResult, b: jl.BatchResult, rtol: float = 1e-10) -> None:
    """The same series (names, order, shapes) and time grid; each series to `rtol` of its
    own largest magnitude per candidate."""
    assert list(a.series) == list(b.series) and a.series
    np.testing.assert_array_equal(a.time, b.time)
    for name, theirs in b.series.items():
        ours = a.series[name]
        assert ours.shape == theirs.shape, name
        scale = np.maximum(np.abs(theirs).max(axis=1, keepdims=True), 1e-300)
        assert np.all(np.abs(ours - theirs) <= rtol * scale), name


@needs_numba
@pytest.mark.parametrize(
    ("kind", "method"), [("qdd", "rk4"), ("sea", "etdab4"), ("redundant", "rk4")]
)
def test_compiled_records_the_numpy_series(kind, method):
    """record=True on the compiled path: every recorded signal at every sample, and the
    energies, equal the numpy path's (1e-10 relative)."""
    case = jl.thesis_case(kind)
    options = jl.SimOptions(duration=0.5, steady_from=0.1, method=method, record=True)
    assert kernel.coverage(ClosedLoop(pack([case])), method, record=True) is None
    ours = jl.simulate([case, case], replace(options, backend="numba"))
    theirs = jl.simulate([case, case], replace(options, backend="numpy"))
    _assert_same_series(ours, theirs)
    _assert_same(ours, theirs)
    assert np.abs(ours.series["motor_torque"]).max() > 0  # a real run
    expected = {"q", "dq", "ddq", "reference", "demand", "joint_torque", "motor_torque"}
    assert expected <= set(ours.series)


@needs_numba
def test_compiled_records_a_diverging_candidate_like_numpy():
    """After divergence both paths hold the state at zero and keep sampling its signals:
    the series, peaks and status agree, the healthy candidate's too."""
    good = jl.thesis_case("qdd")
    joint = good.joints[0]
    wild = replace(joint.controller.position, kd=-50.0)
    controller = replace(joint.controller, position=wild)
    bad = replace(good, joints=(replace(joint, controller=controller),))
    options = jl.SimOptions(duration=1.0, steady_from=0.2, method="rk4", record=True)
    ours = jl.simulate([good, bad], replace(options, backend="numba"))
    theirs = jl.simulate([good, bad], replace(options, backend="numpy"))
    assert list(ours.status) == ["ok", "diverged"]
    assert list(ours.message) == list(theirs.message)
    _assert_same_series(ours, theirs)
    np.testing.assert_allclose(ours.peak_torque, theirs.peak_torque, rtol=1e-10)


@needs_numba
def test_compiled_chirp_tracking_equals_numpy(monkeypatch):
    """The bandwidth study's experiment (chirp torque demand, link locked, RK4 at factor
    2, recorded) on a short chirp: the same series and error-by-frequency table."""
    from jointlab.design.redundant import chirp_tracking

    chirp = jl.Chirp(1.0, 0.01, 20.0, 2.0)
    cases = [jl.thesis_case("sea"), jl.thesis_case("sea", torque_alpha=3.0)]
    system = ClosedLoop(pack([replace(cases[0], reference=chirp)]), "torque", True)
    assert kernel.coverage(system, "rk4", record=True) is None
    ours = chirp_tracking(cases, chirp, bins=10)  # backend "auto": the compiled one
    monkeypatch.setattr(kernel, "available", lambda: False)  # "auto" is numpy now
    theirs = chirp_tracking(cases, chirp, bins=10)
    _assert_same_series(ours.result, theirs.result)
    _assert_same(ours.result, theirs.result)
    assert len(theirs.table) >= 5 and list(ours.table) == list(theirs.table)
    np.testing.assert_allclose(ours.table.to_numpy(), theirs.table.to_numpy(), rtol=1e-10)


# --- sampled tasks -------------------------------------------------------------------


def _tasks():
    from jointlab.models.task import Task

    t = np.linspace(0.0, 1.0, 41)
    periodic = Task(t, 0.5 * np.sin(2 * np.pi * 2 * t)[:, None], periodic=True)
    held = Task(t, (0.3 * t**2)[:, None], periodic=False)  # held beyond t = 1 s
    return periodic, held


def test_piece_value_rate_is_the_task_evaluation():
    """One (value, rate) function for both paths: Task.evaluate is it, joint by joint, and
    it matches the spline's value and slope, wraps a periodic task and holds the other."""
    from jointlab.models.task import Task, piece_value_rate

    periodic, held = _tasks()
    t = np.linspace(0.0, 1.0, 41)
    two = Task(t, np.stack([np.sin(3 * t), t**3], axis=1))
    for task in (periodic, held, two):
        p = task._pieces
        for time in (-0.2, 0.0, 0.013, 0.5, 0.99, 1.0, 1.7):
            value, rate = task.evaluate(time)
            for j in range(task.n_joints):
                got = piece_value_rate(
                    time, p.breaks, p.mid, p.coefficients[:, :, j], p.duration, p.periodic
                )
                assert got == (value[j], rate[j])
            np.testing.assert_allclose(value, task.value(time), rtol=1e-12, atol=1e-14)
            np.testing.assert_allclose(rate, task.derivative(time), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(periodic.evaluate(1.3)[0], periodic.evaluate(0.3)[0], atol=1e-12)
    value, rate = held.evaluate(1.7)
    np.testing.assert_array_equal(value, held.evaluate(1.0)[0])
    np.testing.assert_array_equal(rate, [0.0])
    assert held.evaluate(1.0)[1][0] > 0.5  # 0.6 t at the end: the hold drops it


@needs_numba
@pytest.mark.parametrize("kind", ["qdd", "sea", "redundant"])
def test_compiled_equals_numpy_on_tasks(kind):
    """Sampled tasks (periodic and held; one shared, one distinct) under RK4, recorded:
    the same series and energies to 1e-10 (RK4: bit for bit)."""
    periodic, held = _tasks()
    cases = [replace(jl.thesis_case(kind), reference=r) for r in (periodic, held, periodic)]
    options = jl.SimOptions(duration=1.5, steady_from=0.2, method="rk4", record=True)
    assert kernel.coverage(ClosedLoop(pack(cases)), "rk4", record=True) is None
    ours = jl.simulate(cases, replace(options, backend="numba"))
    theirs = jl.simulate(cases, replace(options, backend="numpy"))
    _assert_same_series(ours, theirs)
    _assert_same(ours, theirs)
    assert ours.heat().min() > 0
    # ETDAB4 under a task starts with ETDRK4 steps, covered too (the tests below)
    assert kernel.coverage(ClosedLoop(pack(cases)), "etdab4", record=True) is None


# --- ETDAB4 under an input of time: the ETDRK4 start ------------------------------------


def _etdab4_pair(cases, **options):
    """The same ETDAB4 run on both backends, recorded; checks the kernel covers it and
    that the reference is an input of time (no generator states: ExponentialAdams then
    starts with ETDRK4)."""
    o = jl.SimOptions(method="etdab4", record=True, **options)
    system = ClosedLoop(pack(cases), o.demand, o.locked_link)
    assert kernel.coverage(system, "etdab4", record=True) is None
    assert system.params.reference.n_states == 0
    return jl.simulate(cases, replace(o, backend="numba")), jl.simulate(
        cases, replace(o, backend="numpy")
    )


@needs_numba
@pytest.mark.parametrize("kind", ["qdd", "sea", "redundant"])
@pytest.mark.parametrize("test", ["torque", "position"])
def test_compiled_etdab4_under_a_chirp_starts_with_etdrk4_like_numpy(kind, test):
    """ETDAB4 under a chirp: the kernel takes ExponentialAdams's ETDRK4 start (its
    starter's matrices) while the history fills; series and energies to 1e-10."""
    scenario = dict(demand="torque", locked_link=True) if test == "torque" else {}
    cases = [replace(jl.thesis_case(kind), reference=c) for c in CHIRPS.values()]
    ours, theirs = _etdab4_pair(cases, duration=0.6, steady_from=0.1, **scenario)
    _assert_same_series(ours, theirs)
    _compare_energies(ours, theirs)
    assert ours.heat().min() > 0
    np.testing.assert_allclose(ours.peak_torque, theirs.peak_torque, rtol=1e-10)


@needs_numba
@pytest.mark.parametrize("kind", ["qdd", "sea", "redundant"])
def test_compiled_etdab4_on_tasks_equals_numpy(kind):
    """ETDAB4 under sampled tasks (periodic and held beyond their end; one shared): the
    same series and energies as numpy, to 1e-10."""
    periodic, held = _tasks()
    cases = [replace(jl.thesis_case(kind), reference=r) for r in (periodic, held, periodic)]
    ours, theirs = _etdab4_pair(cases, duration=1.5, steady_from=0.2)
    _assert_same_series(ours, theirs)
    _assert_same(ours, theirs)
    assert ours.heat().min() > 0
    np.testing.assert_allclose(ours.peak_speed, theirs.peak_speed, rtol=1e-10)


@needs_numba
def test_compiled_etdab4_start_is_what_makes_it_agree(monkeypatch):
    """Without the ETDRK4 start (a kernel run as under a generated reference) the task's
    energies are off by far more than 1e-10: the test above does see the start."""
    periodic, _ = _tasks()
    case = replace(jl.thesis_case("sea"), reference=periodic)
    options = jl.SimOptions(duration=0.5, steady_from=0.1, method="etdab4")
    theirs = jl.simulate([case], replace(options, backend="numpy"))
    run = kernel.run_group

    def without_start(system, x0, nsub, stepper, options, record=None):
        stepper.starter = None
        return run(system, x0, nsub, stepper, options, record)

    monkeypatch.setattr(kernel, "run_group", without_start)
    ours = jl.simulate([case], replace(options, backend="numba"))
    with pytest.raises(AssertionError):
        _assert_same(ours, theirs)


@needs_numba
@pytest.mark.parametrize("envelope", ["symmetric", "four-quadrant"])
def test_compiled_physics_checks_equal_numpy(envelope):
    """The voltage-envelope margin and the winding temperature (Physics(voltage_envelope,
    thermal)), which read every sample, are taken in the compiled loop as the numpy
    collector takes them: QDDs on Maxon parts and SEAs on the thesis parts, with a winding
    model set, both integrators."""
    from jointlab.components.mgdb import load_mgdb
    from jointlab.thesis.designs import thesis_position_pd

    catalog = load_mgdb("maxon").catalog
    # the catalogues give the two-node thermal data only; a first-order winding model
    # (R_th, τ_th) is set on each motor, different per motor
    pairs = [
        (
            replace(
                m,
                thermal_resistance=1.5 + k,
                thermal_time_constant=20.0 + 5 * k,
                max_winding_temperature=125.0,
            ),
            g,
        )
        for k, (m, g) in enumerate(list(catalog.pairs())[::20000][:2])
    ]
    physics = jl.Physics(voltage_envelope=True, envelope=envelope, thermal=True)
    controller = jl.JointController(thesis_position_pd())
    qdd = [
        jl.Case(
            jl.Arm(), (jl.Joint(jl.QuasiDirectDrive(m, g), controller),), jl.Sinusoid(0.5, 0.5)
        )
        for m, g in pairs
    ]
    t46 = jl.thesis_catalog().from_table("4.6")  # the thesis's SEA parts (not stiff)
    motor = replace(
        t46.motors[0],
        thermal_resistance=2.0,
        thermal_time_constant=25.0,
        max_winding_temperature=125.0,
    )
    sea = sea_cases([motor], t46.gearheads[:2], t46.springs[:1])
    for cases in (qdd, sea):
        cases = [replace(c, physics=physics) for c in cases]
        for method in ("rk4", "etdab4"):
            options = jl.SimOptions(method=method, **SHORT)
            system = ClosedLoop(pack(cases), options.demand)
            assert kernel.coverage(system, method, options.record) is None
            ours = jl.simulate(cases, replace(options, backend="numba"))
            theirs = jl.simulate(cases, replace(options, backend="numpy"))
            _assert_same(ours, theirs)
            assert ours.peak_temperature is not None and theirs.peak_temperature is not None
            assert ours.envelope_margin is not None and theirs.envelope_margin is not None
            assert np.all(
                theirs.peak_temperature > physics.ambient_temperature
            )  # heat flowed: a real comparison
            np.testing.assert_allclose(ours.peak_temperature, theirs.peak_temperature, rtol=1e-9)
            np.testing.assert_allclose(
                ours.envelope_margin, theirs.envelope_margin, rtol=1e-9, atol=1e-9
            )


@needs_numba
def test_compiled_disturbances_equal_numpy():
    """Torque-sensor noise and load disturbances (jointlab.models.noise) in the compiled
    field: SEAs with both, QDDs with a load, two seeds each; energies, the load
    work, and the recorded measured torque and load equal numpy's (RK4: the exponential
    integrators refuse fast inputs of time)."""
    method = "rk4"
    noise = jl.BandLimitedNoise(0.05, 40.0)
    load = jl.BandLimitedNoise(0.2, 4.0)
    sea, qdd = jl.thesis_case("sea"), jl.thesis_case("qdd")
    batches = (  # one batch shares its signals (pack refuses a mix)
        [
            replace(sea, disturbances=jl.Disturbances(s, torque_noise=noise, load=load))
            for s in (1, 2)
        ],
        [replace(qdd, disturbances=jl.Disturbances(s, load=load)) for s in (3, 4)],
    )
    for cases in batches:
        options = jl.SimOptions(method=method, duration=0.6, steady_from=0.2, record=True)
        system = ClosedLoop(pack(cases), options.demand)
        assert kernel.coverage(system, method, options.record) is None
        ours = jl.simulate(cases, replace(options, backend="numba"))
        theirs = jl.simulate(cases, replace(options, backend="numpy"))
        _assert_same(ours, theirs)
        assert np.abs(theirs.integrals_full["load_work"][0]).max() > 0  # a real load
        for name in ("load_torque", "measured_spring_torque", "motor_torque"):
            if name in theirs.series:
                np.testing.assert_allclose(
                    ours.series[name], theirs.series[name], rtol=1e-9, atol=1e-12
                )
    assert "measured_spring_torque" in theirs.series or "load_torque" in theirs.series
