"""Real limits in the one feasibility report and the supply energy (issue 15, items 2, 3).

Each limit's check on a design built to fail it and one built to pass it, the reasons a
check is skipped (not given / no limit), the winding limit derived from I_nom (exactly at
the limit at I_nom), the supply-energy identities, and JSON without NaN.
"""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

import jointlab as jl
from jointlab.models.physics import (
    COPPER_ALPHA,
    REFERENCE_TEMPERATURE,
    copper_resistance,
    rated_winding_temperature,
    steady_winding_temperature,
)
from jointlab.sim.feasibility import CHECKS

SHORT = jl.SimOptions(duration=1.0, steady_from=0.5, record=False)


def _with_motor(case, **changes):
    """The case with its (only) motor changed; the limits do not change the motion."""
    actuator = case.joints[0].actuator
    actuator = replace(actuator, motor=replace(actuator.motor, **changes))
    return replace(case, joints=(replace(case.joints[0], actuator=actuator),))


def _with_gearhead(case, **changes):
    actuator = case.joints[0].actuator
    actuator = replace(actuator, gearhead=replace(actuator.gearhead, **changes))
    return replace(case, joints=(replace(case.joints[0], actuator=actuator),))


def _report(case, physics=None):
    if physics is not None:
        case = replace(case, physics=physics)
    return jl.simulate(case, SHORT).feasibility(0)


@pytest.fixture(scope="module")
def qdd(catalog):
    case = jl.thesis_case("qdd", catalog=catalog)
    return case, jl.simulate(case, SHORT)


def test_every_new_check_is_in_the_one_list():
    names = [c.__name__ for c in CHECKS]
    for name in (
        "continuous_torque_check",
        "gearbox_continuous_check",
        "gearbox_peak_check",
        "intermittent_speed_check",
        "continuous_speed_check",
        "winding_check",
    ):
        assert name in names


def test_rms_torque_from_the_heat_equals_the_sampled_rms(qdd):
    """∫τ_m² dt = heat K_t²/R is exact in the model; the 1-ms samples agree to 1e-4."""
    case, _ = qdd
    batch = jl.simulate(case, replace(SHORT, record=True))
    start = SHORT.steady_index
    tau = batch.series["motor_torque"][0, start:, 0]
    t = batch.time[start:]
    sampled = math.sqrt(np.trapezoid(tau**2, t) / (t[-1] - t[0]))
    assert batch.rms_torque("steady")[0, 0] == pytest.approx(sampled, rel=1e-4)
    motor = case.joints[0].actuator.motor
    exact = batch.heat("steady")[0, 0] * motor.torque_constant**2 / motor.winding_resistance
    assert batch.rms_torque("steady")[0, 0] ** 2 * (t[-1] - t[0]) == pytest.approx(exact, 1e-12)
    omega = batch.series["motor_speed"][0, start:, 0]
    rms_w = math.sqrt(np.trapezoid(omega**2, t) / (t[-1] - t[0]))
    assert batch.rms_speed("steady")[0, 0] == pytest.approx(rms_w, rel=1e-4)


@pytest.mark.parametrize("factor, passed", [(0.99, False), (1.01, True)])
def test_continuous_torque_fails_below_the_rms_and_passes_above(qdd, factor, passed):
    case, batch = qdd
    rms = float(batch.rms_torque("steady")[0, 0])
    kt = case.joints[0].actuator.motor.torque_constant
    report = _report(_with_motor(case, nominal_current=factor * rms / kt))
    check = report.check("continuous_torque", "qdd")
    assert check.ran and check.passed is passed and report.feasible is passed
    assert check.limit == pytest.approx(factor * rms) and check.value == pytest.approx(rms)
    assert check.margin == pytest.approx((factor - 1) * rms)
    if not passed:
        assert "continuous torque: RMS" in report.violations[0]
        assert "k_t I_nom" in report.violations[0]


def test_not_given_and_no_limit_are_told_apart(qdd):
    case, _ = qdd
    missing = _report(case).check("continuous_torque", "qdd")
    assert not missing.ran and missing.passed and missing.limit is None
    assert missing.skipped_reason == "not given: motor has no nominal_current in the catalogue"
    unlimited = _report(_with_motor(case, nominal_current=math.inf))
    check = unlimited.check("continuous_torque", "qdd")
    assert not check.ran and check.passed and check.limit is None
    assert check.skipped_reason == "no limit: motor nominal_current is Inf in the catalogue"
    gear = _report(_with_gearhead(case, max_continuous_torque=math.inf))
    assert gear.check("gearbox_continuous_torque", "qdd").skipped_reason == (
        "no limit: gearbox max_continuous_torque is Inf in the catalogue"
    )
    assert gear.check("gearbox_peak_torque", "qdd").skipped_reason == (
        "not given: gearbox has no max_intermittent_torque in the catalogue"
    )


def test_a_direct_drive_has_no_gearbox_check(catalog):
    report = _report(jl.thesis_case("dd", catalog=catalog))
    for name in ("gearbox_continuous_torque", "gearbox_peak_torque"):
        assert report.check(name, "dd").skipped_reason == "no gearbox"


@pytest.mark.parametrize("factor, passed", [(0.99, False), (1.01, True)])
def test_peak_torque_uses_the_intermittent_torque_where_given(qdd, factor, passed):
    case, batch = qdd
    peak = float(batch.peak_torque[0, 0])
    report = _report(_with_motor(case, max_intermittent_torque=factor * peak))
    check = report.check("torque", "qdd")
    assert check.ran and check.passed is passed
    assert check.limit == pytest.approx(factor * peak)
    if not passed:
        assert "> intermittent" in check.message
    # no limit (Inf): the stall torque bounds the peak, as without the column
    inf = _report(_with_motor(case, max_intermittent_torque=math.inf)).check("torque", "qdd")
    assert inf.limit == case.joints[0].actuator.motor.stall_torque


def test_peak_torque_falls_back_to_stall_with_the_stall_message(qdd):
    case, batch = qdd
    peak = float(batch.peak_torque[0, 0])
    report = _report(_with_motor(case, stall_torque=0.9 * peak))
    assert any("> stall" in v for v in report.violations)


@pytest.mark.parametrize("factor, passed", [(0.99, False), (1.01, True)])
def test_gearbox_output_torque_rms_and_peak(qdd, factor, passed):
    case, batch = qdd
    n = case.joints[0].actuator.gearhead.ratio
    rms = n * float(batch.rms_torque("steady")[0, 0])
    peak = n * float(batch.peak_torque[0, 0])
    cont = _report(_with_gearhead(case, max_continuous_torque=factor * rms))
    check = cont.check("gearbox_continuous_torque", "qdd")
    assert check.ran and check.passed is passed and check.value == pytest.approx(rms)
    inter = _report(_with_gearhead(case, max_intermittent_torque=factor * peak))
    check = inter.check("gearbox_peak_torque", "qdd")
    assert check.ran and check.passed is passed and check.value == pytest.approx(peak)
    if not passed:
        assert "max_int_torque" in check.message


@pytest.mark.parametrize("factor, passed", [(0.99, False), (1.01, True)])
def test_speed_limits_intermittent_peak_and_continuous_rms(qdd, factor, passed):
    case, batch = qdd
    peak = float(batch.peak_speed[0, 0])
    rms = float(batch.rms_speed("steady")[0, 0])
    assert rms < peak
    check = _report(_with_motor(case, max_intermittent_speed=factor * peak)).check(
        "intermittent_speed", "qdd"
    )
    assert check.ran and check.passed is passed and check.value == pytest.approx(peak)
    check = _report(_with_motor(case, max_continuous_speed=factor * rms)).check(
        "continuous_speed", "qdd"
    )
    assert check.ran and check.passed is passed and check.value == pytest.approx(rms)


def test_the_intermittent_speed_runs_under_the_voltage_envelope(qdd):
    case, batch = qdd
    peak = float(batch.peak_speed[0, 0])
    report = _report(
        _with_motor(case, max_intermittent_speed=0.5 * peak), jl.Physics(voltage_envelope=True)
    )
    assert not report.check("speed", "qdd").ran
    assert not report.check("intermittent_speed", "qdd").passed


def test_the_winding_limit_makes_i_nom_exactly_the_continuous_rating():
    i_nom, r, rth = 3.0, 0.5, 4.0
    top = float(rated_winding_temperature(i_nom, r, rth))
    # the root of T = T_ref + R_th I² R(T)
    hot = copper_resistance(r, top)
    assert top == pytest.approx(REFERENCE_TEMPERATURE + rth * i_nom**2 * hot, rel=1e-14)
    assert hot == pytest.approx(r * (1 + COPPER_ALPHA * (top - REFERENCE_TEMPERATURE)))
    # a run at RMS I_nom and 25 °C ambient reaches exactly that temperature
    assert steady_winding_temperature(i_nom**2 * r, rth) == pytest.approx(top, rel=1e-14)
    # warmer ambient: hotter, and R at the ambient counts
    warm = float(steady_winding_temperature(i_nom**2 * r, rth, ambient=40.0))
    assert warm > top + 15
    assert warm == pytest.approx(40 + rth * i_nom**2 * copper_resistance(r, warm), rel=1e-14)
    # runaway: α R_th P ≥ 1 has no steady state
    assert steady_winding_temperature(1.0, 1.0 / COPPER_ALPHA) == math.inf


@pytest.mark.parametrize("factor, passed", [(0.99, False), (1.0, True), (1.01, True)])
def test_winding_check_at_i_nom_is_at_its_limit(qdd, factor, passed):
    """With I_nom equal to the run's RMS current the winding sits on its limit (margin 0
    to rounding); 1 % less current allowed fails, 1 % more passes."""
    case, batch = qdd
    kt = case.joints[0].actuator.motor.torque_constant
    i_rms = float(batch.rms_torque("steady")[0, 0]) / kt
    designed = _with_motor(
        case,
        nominal_current=factor * i_rms,
        thermal_resistance_winding_housing=0.1,  # α R_th P ≈ 0.4: no runaway
        thermal_resistance_housing_ambient=0.3,
    )
    report = _report(designed, jl.Physics(thermal=True))
    check = report.check("winding", "qdd")
    assert check.ran and check.passed is passed and check.unit == "°C"
    if factor == 1.0:
        assert check.value == pytest.approx(check.limit, rel=1e-9)
        assert abs(check.margin) < 1e-6
    # the two-node check agrees with the continuous-torque check at 25 °C ambient
    assert report.check("continuous_torque", "qdd").passed is passed
    assert "thermal_time_constant" in report.check("thermal", "qdd").skipped_reason


def test_winding_check_skips_without_thermal_data_and_fails_a_runaway(qdd):
    case, batch = qdd
    physics = jl.Physics(thermal=True)
    check = _report(_with_motor(case, nominal_current=1.0), physics).check("winding", "qdd")
    assert not check.ran and check.passed
    assert "thermal_resistance_winding_housing" in check.skipped_reason
    assert _report(case).check("winding", "qdd").skipped_reason == "Physics.thermal is off"
    power = float(batch.heat("steady")[0, 0]) / (SHORT.duration - SHORT.steady_from)
    runaway = _with_motor(
        case, nominal_current=1e-3, thermal_resistance_winding_housing=2.0 / (COPPER_ALPHA * power)
    )
    check = _report(runaway, physics).check("winding", "qdd")
    assert check.ran and not check.passed and check.value is None
    assert "thermal runaway" in check.message


@pytest.fixture(scope="module")
def thesis_runs(catalog):
    kinds = ("dd", "qdd", "sea", "redundant")
    return {k: jl.simulate(jl.thesis_case(k, catalog=catalog), SHORT)[0] for k in kinds}


@pytest.mark.parametrize("kind", ["dd", "qdd", "sea", "redundant"])
def test_supply_with_regeneration_is_heat_plus_work(thesis_runs, kind):
    res = thesis_runs[kind]
    b, i = res.batch, res.index
    for window in ("full", "steady"):
        heat, work = b.heat(window)[i], b.integral("work", window)[i]
        np.testing.assert_allclose(b.supply(window)[i], heat + work, rtol=1e-14)
        assert np.all(b.supply_no_regen(window)[i] >= b.supply(window)[i])
        e = res.energy(window)
        assert e["supply_J"] == pytest.approx(float((heat + work).sum()), rel=1e-14)
    # the steady window of the periodic motion: supply = losses (stored energy repeats)
    e = res.energy("steady")
    assert e["supply_J"] == pytest.approx(e["total_J"], rel=2e-3)


def test_supply_integrals_match_the_sampled_electrical_power(catalog):
    case = jl.thesis_case("qdd", catalog=catalog)
    batch = jl.simulate(case, replace(SHORT, record=True))
    motor = case.joints[0].actuator.motor
    tau = batch.series["motor_torque"][0, :, 0]
    omega = batch.series["motor_speed"][0, :, 0]
    current = tau / motor.torque_constant
    voltage = motor.winding_resistance * current + motor.torque_constant * omega
    power = voltage * current
    assert power.min() < 0  # the arm does regenerate
    t = batch.time
    assert batch.supply("full")[0, 0] == pytest.approx(np.trapezoid(power, t), rel=1e-3)
    assert batch.supply_no_regen("full")[0, 0] == pytest.approx(
        np.trapezoid(np.maximum(power, 0), t), rel=1e-3
    )
    assert batch.supply_no_regen("full")[0, 0] > batch.supply("full")[0, 0]


def test_without_negative_power_both_supplies_are_equal(catalog):
    """A locked link: ω_m = 0, so V·I = I²R ≥ 0 and both supplies equal the heat."""
    case = jl.thesis_case("qdd", catalog=catalog)
    batch = jl.simulate(case, replace(SHORT, locked_link=True))
    heat = batch.heat("full")[0, 0]
    assert heat > 0
    assert batch.supply("full")[0, 0] == pytest.approx(heat, rel=1e-12)
    assert batch.supply_no_regen("full")[0, 0] == pytest.approx(heat, rel=1e-12)


def test_supply_per_cycle_and_the_keys_of_every_result(thesis_runs):
    res = thesis_runs["sea"]
    d = res.to_dict()
    steady = d["energy"]["steady"]
    assert d["energy"]["period_s"] == 0.5
    assert d["energy"]["supply_per_cycle_J"] == pytest.approx(steady["supply_J"] / 1.0)
    for key in ("supply_J", "supply_no_regen_J"):
        assert key in d["energy"]["full"] and key in steady
    motor = d["motors"][0]
    for key in ("supply_J", "supply_no_regen_J", "rms_torque_Nm", "continuous_torque_Nm"):
        assert key in motor
    assert motor["continuous_torque_Nm"] is None  # the thesis catalogue gives no I_nom
    row = res.summary_row()
    assert row["sea_supply_J"] == motor["supply_J"]
    assert row["supply_per_cycle_J"] == d["energy"]["supply_per_cycle_J"]
    assert row["sea_rms_torque_Nm"] == motor["rms_torque_Nm"]
    json.dumps(d, allow_nan=False)


def test_a_chirp_has_no_period(catalog):
    case = replace(jl.thesis_case("dd", catalog=catalog), reference=jl.Chirp(1.0, 0.5, 2.0, 1.0))
    d = jl.simulate(case, SHORT)[0].to_dict()
    assert d["energy"]["period_s"] is None and d["energy"]["supply_per_cycle_J"] is None
    json.dumps(d, allow_nan=False)


def test_selection_and_compare_rows_carry_the_new_columns(catalog):
    motors = catalog.motors[:2]
    gear = catalog.gearheads[:1]
    sel = jl.select_qdd(motors, gear, options=SHORT)
    row = sel.table.to_dict("records")[0]
    for key in ("rms_torque_Nm", "continuous_torque_Nm", "supply_J", "supply_no_regen_J"):
        assert key in row
    assert row["supply_no_regen_J"] >= row["supply_J"] > 0
    data = sel.to_dict()
    assert data["ranking"][0]["continuous_torque_Nm"] is None
    json.dumps(data, allow_nan=False)


def test_a_real_maxon_pair_runs_the_real_checks():
    from jointlab.components.mgdb import load_mgdb

    cat = load_mgdb("maxon").catalog
    motor, gear = next(iter(cat.pairs()))
    case = jl.Case(
        jl.Arm(),
        (jl.Joint(jl.QuasiDirectDrive(motor, gear), jl.JointController(jl.PositionPD(40, 2))),),
        jl.thesis.thesis_reference(),
        physics=jl.Physics(thermal=True),
    )
    res = jl.simulate(case, SHORT)[0]
    report = res.feasibility()
    cont = report.check("continuous_torque", "qdd")
    assert cont.ran and cont.limit == pytest.approx(motor.torque_constant * motor.nominal_current)
    assert report.check("gearbox_continuous_torque", "qdd").ran
    assert report.check("intermittent_speed", "qdd").ran
    assert report.check("continuous_speed", "qdd").skipped_reason.startswith("no limit")
    assert report.check("winding", "qdd").ran
    d = res.to_dict()
    assert d["motors"][0]["continuous_torque_Nm"] == pytest.approx(cont.limit)
    json.dumps(d, allow_nan=False)
    json.dumps(report.to_dict(), allow_nan=False)
