"""One feasibility report (jointlab.sim.feasibility): each check on a design built to
fail it, the one tolerance at its boundary, and skipped checks that say why."""

from dataclasses import replace

import numpy as np
import pytest

import jointlab as jl
from jointlab.sim.feasibility import (
    CHECKS,
    FEASIBILITY_TOLERANCE,
    FeasibilityReport,
    within,
)

SHORT = jl.SimOptions(duration=1.0, steady_from=0.5, record=False)


def _with_motor(case, **changes):
    """The DD case with its motor changed: stall torque and no-load speed only set the
    limits and the winding constants (Kt = V/ω_nl, R = Kt V/τ_stall), not the motion."""
    actuator = case.joints[0].actuator
    motor = replace(actuator.motor, **changes)
    return replace(case, joints=(replace(case.joints[0], actuator=jl.DirectDrive(motor)),))


@pytest.fixture(scope="module")
def dd(catalog):
    case = jl.thesis_case("dd", catalog=catalog)
    return case, jl.simulate(case, SHORT)


def test_within_is_the_one_relative_tolerance():
    assert FEASIBILITY_TOLERANCE == 1e-9
    assert within(1.0 + 0.9e-9, 1.0) and not within(1.0 + 1.1e-9, 1.0)
    assert within(-0.9e-9, 0.0, scale=1.0) and not within(-0.9e-9 + 2e-9, 0.0, scale=1.0)
    assert not within(np.nan, 1.0)  # a diverged peak is never within
    np.testing.assert_array_equal(within([0.5, 2.0], [1.0, 1.0]), [True, False])


def test_a_feasible_design_reports_every_check(dd):
    case, batch = dd
    report = batch.feasibility(0)
    assert isinstance(report, FeasibilityReport) and report.feasible
    assert report.violations == [] and batch.feasible[0]
    names = [(c.name, c.subject) for c in report.checks]
    assert names == [
        ("torque", "dd"),
        ("continuous_torque", "dd"),
        ("gearbox_continuous_torque", "dd"),
        ("gearbox_peak_torque", "dd"),
        ("speed", "dd"),
        ("intermittent_speed", "dd"),
        ("continuous_speed", "dd"),
        ("envelope", "dd"),
        ("thermal", "dd"),
        ("winding", "dd"),
        ("mass", "actuator"),
    ]
    assert len(CHECKS) == 11
    torque = report.check("torque", "dd")
    assert torque.ran and torque.passed and torque.unit == "N·m"
    stall = case.joints[0].actuator.motor.stall_torque
    assert torque.limit == stall and torque.value == pytest.approx(batch.peak_torque[0, 0])
    assert torque.margin == pytest.approx(stall - batch.peak_torque[0, 0], rel=1e-12)
    assert torque.margin > 0
    with pytest.raises(KeyError, match="no check 'torque' of 'sea'"):
        report.check("torque", "sea")


def test_skipped_checks_say_why(dd):
    _, batch = dd
    report = batch[0].feasibility()
    skipped = {c.name: c.skipped_reason for c in report.skipped}
    assert skipped == {
        "continuous_torque": "not given: motor has no nominal_current in the catalogue",
        "gearbox_continuous_torque": "no gearbox",
        "gearbox_peak_torque": "no gearbox",
        "intermittent_speed": "not given: motor has no max_intermittent_speed in the catalogue",
        "continuous_speed": "not given: motor has no max_continuous_speed in the catalogue",
        "envelope": "Physics.voltage_envelope is off",
        "thermal": "Physics.thermal is off",
        "winding": "Physics.thermal is off",
        "mass": "no mass budget given",
    }
    assert all(c.passed and c.margin is None for c in report.skipped)


def test_torque_check_fails_a_motor_weaker_than_its_peak_and_the_tolerance_boundary(dd):
    case, batch = dd
    peak = float(batch.peak_torque[0, 0])
    stalls = [
        peak * (1 - 1e-3),  # clearly beyond
        peak / (1 + 2 * FEASIBILITY_TOLERANCE),  # just beyond the slack
        peak / (1 + 0.5 * FEASIBILITY_TOLERANCE),  # inside the slack: passes
    ]
    weak = jl.simulate([_with_motor(case, stall_torque=s) for s in stalls], SHORT)
    np.testing.assert_array_equal(weak.peak_torque[:, 0], np.full(3, peak))  # same motion
    assert list(weak.feasible) == [False, False, True]
    beyond = weak.feasibility(0)
    check = beyond.check("torque", "dd")
    assert not check.passed and check.ran
    assert check.margin == pytest.approx(-peak * 1e-3, rel=1e-6)
    assert beyond.violations == [f"dd torque: peak {peak:.3f} N·m > stall {stalls[0]:.3f} N·m"]
    assert weak.feasibility(2).check("torque", "dd").margin < 0  # passed within the slack
    assert not weak.torque_ok[1, 0] and weak.torque_ok[2, 0]


def test_speed_check_fails_a_motor_slower_than_its_peak(dd):
    case, batch = dd
    peak = float(batch.peak_speed[0, 0])
    slow = jl.simulate(_with_motor(case, no_load_speed=0.5 * peak), SHORT)
    assert slow.peak_speed[0, 0] == peak
    report = slow.feasibility(0)
    check = report.check("speed", "dd")
    assert not check.passed and check.margin == pytest.approx(-0.5 * peak)
    assert check.unit == "rad/s"
    assert report.violations == [
        f"dd speed: peak {peak:.1f} rad/s > no-load {0.5 * peak:.1f} rad/s"
    ]
    assert not report.feasible and not slow.feasible[0]
    assert slow[0].motors()[0]["feasible"] is False


def test_mass_check_against_a_budget_and_its_boundary(dd):
    case, batch = dd
    mass = case.joints[0].actuator.mass
    light = batch.feasibility(0, mass_budget=0.5 * mass)
    assert not light.feasible
    assert light.violations == [f"mass: {mass:.4f} kg > limit {0.5 * mass:.4f} kg"]
    assert light.check("mass", "actuator").margin == pytest.approx(-0.5 * mass)
    slack = mass / (1 + 0.5 * FEASIBILITY_TOLERANCE)
    assert batch.feasibility(0, mass_budget=slack).feasible
    assert not batch.feasibility(0, mass_budget=mass / (1 + 2 * FEASIBILITY_TOLERANCE)).feasible
    assert not batch.feasible_with(0.5 * mass)[0] and batch.feasible[0]  # budget is opt-in


def test_envelope_replaces_the_speed_check(catalog):
    case = replace(
        jl.thesis_case("sea", catalog=catalog), physics=jl.Physics(voltage_envelope=True)
    )
    batch = jl.simulate(case, SHORT)
    report = batch.feasibility(0)
    speed = report.check("speed", "sea")
    # the thesis's SEA is inside the no-load box but outside the voltage envelope
    assert not speed.ran and speed.passed and speed.margin > 0
    assert speed.skipped_reason == "replaced by the voltage envelope (Physics.voltage_envelope)"
    envelope = report.check("envelope", "sea")
    assert envelope.ran and not envelope.passed and envelope.unit == "rad/s"
    assert envelope.margin == pytest.approx(batch.envelope_margin[0, 0])
    assert report.violations == [
        f"sea envelope: {-envelope.margin:.1f} rad/s beyond the voltage-limited speed"
    ]
    assert not batch.feasible[0]
    assert batch[0].motors()[0]["envelope_ok"] is False


def test_thermal_check_fails_a_motor_hotter_than_its_limit(catalog):
    illustrative = jl.illustrative_catalog(catalog)
    case = replace(jl.thesis_case("qdd", catalog=illustrative), physics=jl.Physics(thermal=True))
    batch = jl.simulate(case, SHORT)
    peak = float(batch.peak_temperature[0, 0])
    assert batch.feasibility(0).check("thermal", "qdd").passed
    qdd = case.joints[0].actuator
    hot_motor = replace(qdd.motor, max_winding_temperature=peak - 1.0)
    hot = replace(
        case,
        joints=(replace(case.joints[0], actuator=jl.QuasiDirectDrive(hot_motor, qdd.gearhead)),),
    )
    report = jl.simulate(hot, SHORT).feasibility(0)
    check = report.check("thermal", "qdd")
    assert check.ran and not check.passed
    assert check.margin == pytest.approx(-1.0, rel=1e-9)
    assert report.violations == [
        f"qdd thermal: peak winding {peak:.1f} °C > limit {peak - 1.0:.1f} °C"
    ]


@pytest.mark.parametrize(("missing", "passed"), [("skip", True), ("fail", False)])
def test_missing_thermal_data_is_skipped_or_failed_with_the_reason(catalog, missing, passed):
    case = replace(
        jl.thesis_case("dd", catalog=catalog), physics=jl.Physics(thermal=True, missing=missing)
    )
    report = jl.simulate(case, SHORT).feasibility(0)
    check = report.check("thermal", "dd")
    assert not check.ran and check.passed is passed and report.feasible is passed
    assert "catalogue gives no thermal_resistance_K_W" in check.skipped_reason
    assert (report.violations == []) is passed


def test_a_diverged_run_runs_no_check(catalog):
    joint = jl.Joint(jl.thesis_actuator("qdd", catalog), jl.JointController(jl.PositionPD(50, -5)))
    unstable = jl.Case(jl.Arm(), (joint,), jl.thesis.thesis_reference())
    batch = jl.simulate(unstable, jl.SimOptions(duration=2.0, record=False))
    report = batch.feasibility(0)
    assert report.status == "diverged" and not report.feasible
    assert report.violations == [f"diverged: {batch.message[0]}"]
    assert all(not c.ran and not c.passed for c in report.checks)
    assert report.checks[0].skipped_reason == "not run: the simulation diverged"


def test_every_reader_agrees_with_the_report(catalog):
    cases = [jl.thesis_case("redundant", catalog=catalog)]
    batch = jl.simulate(cases * 2, SHORT)
    for i in range(len(batch)):
        report = batch.feasibility(i)
        assert batch.feasible[i] == report.feasible == batch[i].to_dict()["feasible"]
        for motor in batch[i].motors():
            assert motor["feasible"] == report.subject_feasible(motor["name"])
    d = batch.feasibility(0).to_dict()
    assert d["feasible"] is True and {c["name"] for c in d["checks"]} == {
        "torque",
        "continuous_torque",
        "gearbox_continuous_torque",
        "gearbox_peak_torque",
        "speed",
        "intermittent_speed",
        "continuous_speed",
        "envelope",
        "thermal",
        "winding",
        "mass",
    }
