"""The compiled planar chain (the 3-DOF leg) against the numpy path, and the chain's and
the squat's shared pure functions against the formulas they replaced."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import jointlab as jl
from jointlab.models.chain import PlanarChain
from jointlab.models.squat import SquatProfile
from jointlab.sim import kernel
from jointlab.sim.system import ClosedLoop, pack
from jointlab.thesis.designs import thesis_joint
from jointlab.thesis.leg import FITTED_SQUAT, leg_case, thesis_leg

needs_numba = pytest.mark.skipif(not kernel.available(), reason="numba is not installed")

QUICK_SQUAT = SquatProfile(cycle=0.8, moves=(0.3, 0.2))
"""Two short squats (rest 0.1 s and 0.2 s, then down, rest, up): a leg that moves."""


def _leg(kind: str, *, derivative="measured", energy_model="consistent", profile=QUICK_SQUAT):
    """The thesis leg with `kind` joints: the DD or redundant leg of Ch. 6, or the
    thesis's QDD / SEA joints with the DD leg's position gains."""
    if kind in ("dd", "redundant") and derivative == "measured":
        return leg_case(kind, profile=profile, energy_model=energy_model)
    base = leg_case("dd", profile=profile, energy_model=energy_model)
    joints = tuple(
        thesis_joint(kind, position=j.controller.position, derivative=derivative)
        for j in base.joints
    )
    return replace(base, joints=joints)


FLOOR = 1e-20
"""Accumulators below it are rounding on both paths: [J], [rad²·s], [N²·m²·s]."""


def _rel(ours, theirs) -> float:
    ours, theirs = np.asarray(ours, dtype=float), np.asarray(theirs, dtype=float)
    return float(np.abs(ours - theirs).max() / max(np.abs(theirs).max(), 1e-300))


def _assert_same(
    a: jl.BatchResult,
    b: jl.BatchResult,
    rtol: float = 1e-10,
    errors: float | None = None,
    peaks: float | None = None,
) -> None:
    """Every accumulator (full and steady window) per element to `rtol` (the signed
    motor work, whose rate changes sign, to 100 `rtol`) above :data:`FLOOR`; peaks; the
    final state.  `errors`, `peaks`: other tolerances for the squared tracking errors,
    and for the peaks and the final state."""
    np.testing.assert_array_equal(a.status, b.status)
    pairs = [(a.integrals_full, b.integrals_full), (a.integrals_steady, b.integrals_steady)]
    for ours, theirs in pairs:
        assert ours.keys() == theirs.keys()
        for name in ours:
            tol = rtol * (100 if str(name).endswith("work") else 1)
            if errors is not None and str(name).endswith("err2"):
                tol = errors
            x, y = np.asarray(ours[name]), np.asarray(theirs[name])
            # a floor for what is rounding on both sides (a DD joint's τ* − τ is ~1e-14)
            assert np.all(np.abs(x - y) <= tol * np.abs(y) + FLOOR), name
    np.testing.assert_allclose(a.peak_torque, b.peak_torque, rtol=peaks or rtol)
    np.testing.assert_allclose(a.peak_speed, b.peak_speed, rtol=peaks or rtol)
    assert _rel(a.final_state, b.final_state) <= (peaks or rtol)


def _both(cases, **options) -> tuple[jl.BatchResult, jl.BatchResult]:
    opts = jl.SimOptions(initial_angle="reference", **options)
    system = ClosedLoop(pack(cases), opts.demand, opts.locked_link)
    assert kernel.coverage(system, "rk4") is None
    assert kernel.coverage(system, "etdab4") is None
    ours = jl.simulate(cases, replace(opts, backend="numba"))
    theirs = jl.simulate(cases, replace(opts, backend="numpy"))
    return ours, theirs


@needs_numba
@pytest.mark.parametrize("kind", ["dd", "qdd", "sea", "redundant"])
def test_compiled_leg_equals_numpy_under_etdab4(kind):
    """The leg's squat under "auto" (ETDAB4 with its ETDRK4 start), every accumulator,
    peak and the final state to 1e-10; the series recorded, each to 1e-10 of its
    largest magnitude."""
    case = _leg(kind)
    ours, theirs = _both([case], duration=1.0, steady_from=0.3, record=True)
    assert set(ours.method) == {"etdab4"}
    _assert_same(ours, theirs)
    assert ours.heat().min() > 0 and ours.status[0] == "ok"  # a real run
    assert list(ours.series) == list(theirs.series)
    np.testing.assert_array_equal(ours.time, theirs.time)
    for name, series in theirs.series.items():
        assert ours.series[name].shape == series.shape, name
        assert _rel(ours.series[name], series) <= 1e-10, name
    moved = theirs.series["q"][0, -1] - theirs.series["q"][0, 0]
    assert np.abs(moved).min() > 1e-4  # every joint followed the squat


@needs_numba
@pytest.mark.parametrize("kind", ["dd", "qdd", "sea", "redundant"])
def test_compiled_leg_equals_numpy_under_rk4(kind):
    """RK4, streamed metrics: the same arithmetic in the same order but for M's sums
    and the Cholesky solve (numpy: LAPACK's LU), so to rounding."""
    ours, theirs = _both([_leg(kind)], duration=0.25, steady_from=0.1, method="rk4")
    _assert_same(ours, theirs)
    assert ours.heat().min() > 0


@needs_numba
def test_compiled_leg_batch_with_the_appendix_energy_and_the_error_form():
    """A batch of legs of two squats (the fitted one, and QUICK_SQUAT), the appendix
    energy model, and SEA joints whose torque loop differentiates the error (it reads
    the squat's rate dq*/dt, a central difference, on both paths)."""
    fitted = replace(QUICK_SQUAT, **FITTED_SQUAT)
    for cases, stiff in (
        ([_leg("dd", energy_model="appendix"), _leg("dd", profile=fitted)], False),
        ([_leg("sea", derivative="error"), _leg("sea", derivative="error", profile=fitted)], True),
        ([_leg("redundant", energy_model="appendix", profile=fitted)], False),
    ):
        ours, theirs = _both(cases, duration=0.8, steady_from=0.2, record=True)
        if stiff:
            # the error form differentiates q* by a central difference (1e-6 s), which
            # turns the last bits of q* (numba's libm against numpy's own arctan2,
            # arccos) into 1e-10 of dq*/dt, and the stiff torque loop amplifies them:
            # the energies to 1e-10, τ* − τ's square and the peaks to 1e-9, 1e-8
            _assert_same(ours, theirs, errors=1e-9, peaks=1e-8)
        else:
            _assert_same(ours, theirs)
        for name, series in theirs.series.items():
            assert _rel(ours.series[name], series) <= (1e-8 if stiff else 1e-10), name


@needs_numba
def test_compiled_chain_of_other_lengths_and_the_locked_link():
    """Another chain (its own links and point masses) and the locked link (τ* tracking
    with the legs held): the kernel reads the chain's parameters, not the thesis's."""
    case = _leg("qdd")
    other = PlanarChain(
        link_masses=(1.5, 2.0, 3.0),
        link_inertias=(0.2, 0.3, 0.4),
        com_distances=(0.12, 0.15, 0.2),
        lengths=(0.3, 0.3, 0.4),
        joint_masses=(0.0, 0.4, 0.6),
        joint_friction=(0.1, 0.2, 0.05),
    )
    ours, theirs = _both([replace(case, robot=other)], duration=0.8, steady_from=0.2)
    _assert_same(ours, theirs)
    ours, theirs = _both([case], duration=0.3, steady_from=0.1, locked_link=True)
    _assert_same(ours, theirs)


@needs_numba
def test_chain_coverage_and_the_field():
    """The chain is covered under its squat (RK4, ETDAB4); what is not stays numpy."""
    leg = ClosedLoop(pack([leg_case("dd")]))
    assert kernel.coverage(leg, "rk4") is None
    assert "etdrk4" in kernel.coverage(leg, "etdrk4")
    arm = ClosedLoop(pack([jl.thesis_case("qdd")]), locked_joints=(True,))
    assert "locked joints" in kernel.coverage(arm, "rk4")
    t = np.linspace(0.0, 1.0, 11)
    task = jl.Task(t, QUICK_SQUAT.value(t))
    assert "squat only" in kernel.coverage(ClosedLoop(pack([leg_case("dd", profile=task)])), "rk4")
    many = replace(QUICK_SQUAT, moves=(0.2,) * (kernel.MAX_CYCLES + 1))
    assert "cycles" in kernel.coverage(ClosedLoop(pack([leg_case("dd", profile=many)])), "rk4")
    assert kernel.field_coverage(leg) is None  # the compiled field called from Python too
    assert kernel.signals(1) == kernel.SIGNALS
    # 2n motors' torque and speed, then 10 signals of each joint: 14 a joint
    assert len(kernel.signals(3)) == 14 * 3
    noisy = leg_case("dd")
    noisy = replace(noisy, disturbances=jl.Disturbances(0, load=jl.BandLimitedNoise(0.1, 5.0)))
    assert "numpy only" in kernel.coverage(ClosedLoop(pack([noisy])), "rk4")


def _old_mass_and_bias(robot, q, v):
    """M(q) and h + G as :class:`_ChainArrays` formed them before the shared functions:
    Jacobians of every centre of mass and joint, then einsum (the reference)."""
    b, n = q.shape
    phi = np.cumsum(q, axis=1)
    e = np.stack([np.cos(phi), np.sin(phi)], axis=-1)
    e_perp = np.stack([-np.sin(phi), np.cos(phi)], axis=-1)
    a = robot.length[:, :, None] * e_perp
    prefix = np.concatenate([np.zeros_like(a[:, :1]), np.cumsum(a, axis=1)], axis=1)
    com = np.zeros((b, n, 2, n))
    joint = np.zeros((b, n, 2, n))
    for k in range(n):
        for i in range(k + 1):
            com[:, k, :, i] = prefix[:, k] - prefix[:, i] + robot.com[:, k, None] * e_perp[:, k]
        for i in range(k):
            joint[:, k, :, i] = prefix[:, k] - prefix[:, i]
    rot = np.tril(np.ones((n, n)))
    m = np.einsum("bk,bkxi,bkxj->bij", robot.mass, com, com)
    m = m + np.einsum("bk,ki,kj->bij", robot.com_inertia, rot, rot)
    m = m + np.einsum("bk,bkxi,bkxj->bij", robot.kinetic_point_mass, joint, joint)
    w = np.cumsum(v, axis=1)
    step = -(robot.length * w**2)[:, :, None] * e
    acc = np.concatenate([np.zeros_like(step[:, :1]), np.cumsum(step, axis=1)], axis=1)
    joint_a = acc[:, :-1]
    com_a = joint_a - (robot.com * w**2)[:, :, None] * e
    h = np.einsum("bk,bkxi,bkx->bi", robot.mass, com, com_a)
    h = h + np.einsum("bk,bkxi,bkx->bi", robot.kinetic_point_mass, joint, joint_a)
    g = np.einsum("bk,bki->bi", robot.mass * robot.gravity, com[:, :, 1, :])
    g = g + np.einsum("bk,bki->bi", robot.point_mass * robot.gravity, joint[:, :, 1, :])
    return m, h + g


angles = st.lists(st.floats(-4.0, 4.0), min_size=3, max_size=3)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    q=st.lists(angles, min_size=1, max_size=4),
    v=angles,
    model=st.sampled_from(["consistent", "appendix"]),
)
def test_chain_mass_and_bias_equal_the_former_formula(q, v, model):
    """M(q) and h + G of the shared functions (chain_kinematics, chain_mass, chain_bias)
    equal the former Jacobian-and-einsum formula to 1e-12, both energy models, with
    point masses; M is symmetric."""
    legs = [
        replace(thesis_leg((0.0, 1.1 + i, 0.7 * i)), energy_model=model) for i in range(len(q))
    ]
    robot = PlanarChain.pack(legs)
    qa = np.array(q)
    va = np.broadcast_to(np.array(v), qa.shape) * (1 + np.arange(len(q)))[:, None]
    mass, bias = robot.mass_matrix(qa), robot.bias(qa, va)
    old_mass, old_bias = _old_mass_and_bias(robot, qa, va)
    assert np.abs(mass - old_mass).max() <= 1e-12 * np.abs(old_mass).max()
    assert np.abs(bias - old_bias).max() <= 1e-12 * np.abs(old_bias).max()
    np.testing.assert_array_equal(mass, mass.transpose(0, 2, 1))


def _old_squat_value(p: SquatProfile, t: np.ndarray) -> np.ndarray:
    """q*(t) as SquatProfile formed it before the shared functions (the reference)."""
    index = np.clip((t // p.cycle).astype(int), 0, len(p.moves) - 1)
    move = np.asarray(p.moves)[index]
    local = np.where(t >= p.duration, p.cycle, t - index * p.cycle)
    rest = 0.5 * (p.cycle - 2 * move)

    def blend(x):
        x = np.clip(x, 0.0, 1.0)
        return x**3 * (10 - 15 * x + 6 * x**2)

    y = p.high - (p.high - p.low) * (
        blend((local - rest) / move) - blend((local - 2 * rest - move) / move)
    )
    l1, l2 = p.shank, p.thigh
    progress = (p.high - y) / (p.high - p.low)
    lean = p.lean_high + (p.lean_low - p.lean_high) * progress
    x = p.shift_high + (p.shift_low - p.shift_high) * progress
    r2 = x**2 + y**2
    if p.shift_high == 0.0 and p.shift_low == 0.0:
        ky = (y**2 + l1**2 - l2**2) / (2 * y)
        kx = np.sqrt(l1**2 - ky**2)
        q1, thigh = np.arctan2(ky, kx), np.arctan2(y - ky, -kx)
    else:
        q1 = np.arctan2(y, x) - np.arccos((l1**2 + r2 - l2**2) / (2 * l1 * np.sqrt(r2)))
        thigh = np.arctan2(y - l1 * np.sin(q1), x - l1 * np.cos(q1))
    return np.stack([q1, thigh - q1, np.pi / 2 - lean - thigh], axis=-1)


@pytest.mark.parametrize(
    "profile", [SquatProfile(), replace(SquatProfile(), **FITTED_SQUAT), QUICK_SQUAT]
)
def test_squat_value_equals_the_former_formula(profile):
    """The shared squat functions give the former q*(t) bit for bit, before, inside and
    after the profile (where it rests standing)."""
    t = np.concatenate([np.linspace(-0.5, profile.duration + 1.0, 20001), [profile.duration]])
    np.testing.assert_array_equal(profile.value(t), _old_squat_value(profile, t))


@needs_numba
def test_compiled_leg_diverging_beside_a_healthy_one():
    """A leg whose ankle loop pushes away (negative gains) diverges at the same sample on
    both paths, its series sampled as on numpy after that; the healthy leg beside it
    agrees to 1e-10."""
    from jointlab.models.control import PositionPD

    base = _leg("dd")
    ankle = base.joints[0]
    pushed = replace(ankle.controller, position=PositionPD(kp=-2000.0, kd=-50.0))
    bad = replace(base, joints=(replace(ankle, controller=pushed), *base.joints[1:]))
    opts = jl.SimOptions(
        duration=0.3, steady_from=0.05, initial_angle="reference", record=True, method="rk4"
    )
    ours = jl.simulate([bad, base], replace(opts, backend="numba"))
    theirs = jl.simulate([bad, base], replace(opts, backend="numpy"))
    assert list(ours.status) == ["diverged", "ok"]
    np.testing.assert_array_equal(ours.message, theirs.message)
    for name in ("heat", "friction"):
        x, y = getattr(ours, name)()[1], getattr(theirs, name)()[1]
        np.testing.assert_allclose(x, y, rtol=1e-10)
    for name, series in theirs.series.items():
        assert _rel(ours.series[name][1], series[1]) <= 1e-10, name
        dead = theirs.time >= 0.12  # after the divergence: the zero state's signals
        np.testing.assert_allclose(ours.series[name][0, dead], series[0, dead], atol=1e-12)


@needs_numba
@pytest.mark.parametrize("lock", [(False, True, True), (False, False, True)])
def test_compiled_leg_with_locked_joints_equals_numpy(lock):
    """The three-step tuning's runs (tune_leg): the held joints stay at their initial
    angle (q̈ = 0 there: M's row and column the identity), on both paths, to 1e-10."""
    cases = [_leg("dd"), _leg("redundant")]
    for case in cases:
        opts = jl.SimOptions(duration=0.6, steady_from=0.0, initial_angle="reference")
        system = ClosedLoop(pack([case]), locked_joints=lock)
        assert kernel.coverage(system, "etdab4") is None
        runs = [
            jl.simulate([case], replace(opts, locked_joints=lock, backend=b, record=True))
            for b in ("numba", "numpy")
        ]
        _assert_same(*runs)
        q = runs[0].series["q"][0]
        held = np.array(lock)
        start = np.broadcast_to(q[0, held], q[:, held].shape)
        np.testing.assert_allclose(q[:, held], start, rtol=0, atol=1e-12)  # ETDAB4's rounding
        assert np.ptp(q[:, ~held], axis=0).min() > 1e-4  # the free joints move
        for name, series in runs[1].series.items():
            assert _rel(runs[0].series[name], series) <= 1e-10, name
