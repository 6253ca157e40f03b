"""Periodic runs (simulate_periods): pinned values, the non-periodic simulator, ROS2."""

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import expm

import jointlab as jl
from jointlab.sim.integrate import DIVERGENCE_LIMIT, Rosenbrock2, jacobian, nonlinear_rows
from jointlab.sim.periodic import simulate_periods
from jointlab.thesis.designs import thesis_position_pd
from periodic_cases import (
    FIELDS,
    SCENARIOS,
    position_cases,
    redundant_cases,
    sea_cases,
)

PINNED = json.loads((Path(__file__).parent / "data" / "periodic_pinned.json").read_text())
"""PeriodicResult of every scenario, computed by the code before ROS2 became a stepper of
sim/integrate.py (its own loop in sim/periodic.py, commit 5d4c00d)."""


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_periodic_runs_keep_their_pinned_values(name):
    make, kwargs = SCENARIOS[name]
    result = simulate_periods(make(), **kwargs)
    pinned = PINNED[name]
    assert list(result.status) == pinned["status"]
    assert list(result.message) == pinned["message"]
    np.testing.assert_array_equal(result.frequency, pinned["frequency"])
    np.testing.assert_array_equal(result.amplitude, pinned["amplitude"])
    np.testing.assert_allclose(result.normalised_error, pinned["normalised_error"], rtol=1e-12)
    for field in FIELDS:
        value = getattr(result, field)
        if pinned[field] is None:
            assert value is None, field
            continue
        # phases of a rigid drive are rounding noise around 0: absolute tolerance there
        np.testing.assert_allclose(value, pinned[field], rtol=1e-12, atol=1e-15, err_msg=field)


@pytest.mark.parametrize(
    ("make", "demand", "frequency"),
    [
        (sea_cases, "torque", 30.0),
        (redundant_cases, "torque", 30.0),
        (position_cases, "position", 2.0),
    ],
)
def test_periodic_run_matches_the_non_periodic_simulator(make, demand, frequency):
    """Two periods, the last one measured: ROS2 at 400 steps a period against simulate()
    (ETDAB4 or RK4) sampled at the same instants, within ROS2's second-order error."""
    cases = make((frequency,))
    locked = demand == "torque"
    periodic = simulate_periods(
        cases, demand=demand, locked_link=locked, periods=2.0, settle=1.0, steps_per_period=400
    )
    options = jl.SimOptions(
        duration=2.0 / frequency,
        steady_from=1.0 / frequency,
        output_step=1.0 / (400 * frequency),
        demand=demand,
        locked_link=locked,
    )
    batch = jl.simulate(cases, options)
    assert batch.status[0] == periodic.status[0] == "ok"
    rtol = 2e-3
    np.testing.assert_allclose(periodic.rms_torque_error, batch.rms_torque_error("steady"), rtol)
    np.testing.assert_allclose(periodic.rms_sea_error, batch.rms_sea_error("steady"), rtol)
    np.testing.assert_allclose(periodic.peak_torque, batch.peak_torque, rtol)
    # the fundamental of the delivered torque from the recorded samples, trapezoidal rule
    start = options.steady_index
    t = batch.time[start:]
    weights = np.full(len(t), 1.0)
    weights[[0, -1]] = 0.5
    e = np.exp(-1j * 2 * np.pi * frequency * t) * weights  # y = G sin(ωt + φ)

    def fundamental(name):
        return np.sum(batch.series[name][0, start:, 0] * e)

    ratio = fundamental("joint_torque") / fundamental("demand")
    assert periodic.gain[0, 0] == pytest.approx(abs(ratio), rel=rtol)
    assert periodic.phase[0, 0] == pytest.approx(np.angle(ratio), abs=rtol)


def _run_rosenbrock(system, x0, h, steps):
    stepper = Rosenbrock2(system, x0, h)
    x, f = x0, system.evaluate(0.0, x0)
    for _ in range(steps):
        x, f, _ = stepper.step(0.0, x, f)
    return x


def test_rosenbrock_is_second_order_on_the_linear_sea_loop():
    """The locked SEA loop with its reference generator is linear, ẋ = A x: exact x(T) =
    e^{AT} x0.  ROS2's error falls as h², and a step per candidate changes nothing else
    (a candidate run alone with its step gives the same bits)."""
    cases = sea_cases((30.0, 5.0))
    system = jl.sim.ClosedLoop(jl.sim.pack(cases), "torque", True)
    x0 = system.initial_state()
    n = system.n_dynamic
    wide = jacobian(system, x0, relative_step=1.0)  # exact on linear rows
    assert len(nonlinear_rows(system, x0, wide)) == 0
    duration = 0.0123  # not a whole period of either reference [s]
    exact = np.stack([expm(wide[b] * duration) @ x0[b, :n] for b in range(2)])
    errors = []
    for steps in (80, 160, 320):
        x = _run_rosenbrock(system, x0, np.full(2, duration / steps), steps)
        errors.append(np.abs(x[:, :n] - exact).max(axis=1) / np.abs(exact).max(axis=1))
    order = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert ((1.85 < order) & (order < 2.15)).all(), order
    # one step per candidate: the second takes half the first's step, twice as many
    both = _run_rosenbrock(system, x0, np.array([duration / 80, duration / 160]), 160)
    alone = jl.sim.ClosedLoop(jl.sim.pack(cases[1:]), "torque", True)
    x1 = _run_rosenbrock(alone, x0[1:], duration / 160, 160)
    np.testing.assert_array_equal(both[1], x1[0])
    error = np.abs(both[1, :n] - exact[1]).max() / np.abs(exact[1]).max()
    assert error == pytest.approx(errors[1][1], rel=1e-9)  # as in the 160-step run above


def test_rosenbrock_is_l_stable_at_steps_far_beyond_the_fastest_pole():
    """h |λ|max ≈ 10⁴: the stiff torque loop is damped, not amplified (L-stability)."""
    cases = sea_cases((0.01,))
    system = jl.sim.ClosedLoop(jl.sim.pack(cases), "torque", True)
    x0 = system.initial_state()
    x = _run_rosenbrock(system, x0, 10.0, 20)
    n = system.n_dynamic
    assert np.isfinite(x).all() and np.abs(x[:, :n]).max() < 10 * np.abs(x0[:, :n]).max()


def test_a_diverging_candidate_is_flagged_by_the_common_limit_and_the_others_unchanged():
    good = sea_cases((1.0, 30.0))
    sea = good[0].joints[0].actuator
    unstable = jl.JointController(thesis_position_pd(), jl.TorqueLoop(-5.0, 0.0))
    bad = jl.Case(jl.Arm(), (jl.Joint(sea, unstable),), jl.Sinusoid(1.0, 30.0))
    mixed = simulate_periods([good[0], bad, good[1]])
    alone = simulate_periods(good)
    assert list(mixed.status) == ["ok", "diverged", "ok"]
    assert mixed.message[1].startswith("diverged at t = ")
    assert f"beyond {DIVERGENCE_LIMIT:g}" in mixed.message[1]
    for field in ("rms_torque_error", "rms_sea_error", "gain", "phase", "peak_torque"):
        value = getattr(mixed, field)
        assert np.isnan(value[1]).all(), field
        np.testing.assert_array_equal(value[[0, 2]], getattr(alone, field), err_msg=field)


@pytest.mark.parametrize(
    ("change", "match"),
    [
        ({"reference": jl.Sinusoid(1.0, 0.0)}, r"cases\[0\]\.reference"),
        ({"reference": jl.Chirp(1.0, 1.0, 10.0, 1.0)}, r"cases\[0\]\.reference"),
        (
            {"disturbances": jl.Disturbances(1, torque_noise=jl.BandLimitedNoise(0.1, 50.0))},
            r"cases\[0\] has disturbances",
        ),
    ],
)
def test_periodic_runs_refuse_what_they_cannot_follow(change, match):
    case = replace(sea_cases((1.0,))[0], **change)
    with pytest.raises(ValueError, match=match):
        simulate_periods([case])


def test_periodic_runs_refuse_saturation_and_bad_windows():
    case = sea_cases((1.0,))[0]
    joint = case.joints[0]
    saturating = replace(
        case, joints=(replace(joint, controller=replace(joint.controller, saturate=True)),)
    )
    with pytest.raises(ValueError, match="saturates"):
        simulate_periods([saturating])
    with pytest.raises(ValueError, match="settle"):
        simulate_periods([case], periods=1.0, settle=1.0)
    with pytest.raises(ValueError, match="steps_per_period"):
        simulate_periods([case], steps_per_period=4)
