"""Physics beyond the thesis (Sec. 7.3): Coulomb friction, voltage envelope, winding
temperature, sensor noise and load disturbances — each switchable, each with its effect."""

import json
import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

import jointlab as jl
from jointlab.cli import main
from jointlab.components.catalog import load_gearheads, load_motors
from jointlab.models.noise import NoiseArrays
from jointlab.models.physics import coulomb_friction_torque, envelope_margin, thermal_step
from jointlab.sim.system import ClosedLoop, pack

SHORT = dict(duration=1.0, steady_from=0.5)


@pytest.fixture(scope="module")
def illustrative():
    return jl.illustrative_catalog(jl.thesis_catalog())


def _case(kind, catalog, physics=None, disturbances=None):
    case = jl.thesis_case(kind, catalog=catalog)
    return replace(case, physics=physics or jl.Physics(), disturbances=disturbances)


def _balance(res):
    """Motor work + load work − (stored-energy change + all friction), and the scale."""
    b = res.batch
    system = ClosedLoop(pack([res.case]))
    stored = (
        system.stored_energy(b.final_state)[0] - system.stored_energy(system.initial_state())[0]
    )
    work = b.integral("work", "full")[0].sum()
    if "load_work" in b.integrals_full:
        work += b.integral("load_work", "full")[0].sum()
    friction = b.friction("full")[0].sum() + b.integral("joint_friction", "full")[0].sum()
    if "coulomb" in b.integrals_full:
        friction += b.coulomb("full")[0].sum()
    return work - stored - friction, abs(stored) + friction


# --- off by default: the thesis's model and the fast path stay -------------------------


def test_physics_is_off_by_default_and_keeps_the_fast_path(catalog):
    case = jl.thesis_case("sea", catalog=catalog)
    assert case.physics == jl.Physics() and not case.physics.active
    assert case.disturbances is None
    res = jl.simulate(case, jl.SimOptions(**SHORT, record=False))
    assert res.method[0] == "etdab4"
    assert "coulomb" not in res.integrals_full and "load_work" not in res.integrals_full
    assert "physics" not in res[0].to_dict() and res[0].notes == ()


# --- Coulomb friction -------------------------------------------------------------------


def test_smoothed_coulomb_torque():
    tau = coulomb_friction_torque(0.01, np.array([-100.0, 0.0, 1e-3, 100.0]), 1.0)
    np.testing.assert_allclose(tau, [-0.01, 0.0, 1e-5, 0.01], rtol=1e-6)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["qdd", "sea"])
def test_coulomb_is_a_loss_in_the_dynamics_and_the_balance_closes(illustrative, kind):
    """Rigid drives reflect it through n to the link, elastic ones act on θ; the energy
    balance (work = ΔE + viscous + Coulomb + joint friction) closes with it."""
    opts = jl.SimOptions(**SHORT, method="rk4", max_step=1e-4)
    base = jl.simulate(_case(kind, illustrative), opts)[0]
    res = jl.simulate(_case(kind, illustrative, jl.Physics(coulomb=True)), opts)[0]
    coulomb = res.batch.coulomb("steady")[0].sum()
    assert coulomb > 0.05
    assert res.energy()["total_J"] > base.energy()["total_J"] + 0.5 * coulomb
    assert res.energy()["coulomb_J"] == pytest.approx(coulomb)
    residual, scale = _balance(res)
    assert abs(residual) < 1e-6 * scale


def test_coulomb_routes_to_rk4_and_is_insensitive_to_the_smoothing(illustrative):
    def total(speed):
        physics = jl.Physics(coulomb=True, coulomb_speed=speed)
        res = jl.simulate(_case("qdd", illustrative, physics), jl.SimOptions(**SHORT))
        assert res.method[0] == "rk4"
        return res.total_loss()[0]

    assert total(0.2) == pytest.approx(total(1.0), rel=1e-4)


def test_coulomb_without_catalogue_values_is_skipped_with_a_note(catalog):
    res = jl.simulate(_case("qdd", catalog, jl.Physics(coulomb=True)), jl.SimOptions(**SHORT))
    assert res[0].energy()["coulomb_J"] == 0.0
    assert any("coulomb skipped for qdd" in n for n in res[0].notes)
    assert res[0].to_dict()["physics"]["skipped"] == list(res[0].notes)


# --- voltage envelope ---------------------------------------------------------------------


def test_envelope_is_the_speed_torque_line_with_jointlab_constants(catalog):
    m = catalog.motor("M4.3-1")
    tau, w = np.array([0.0, 0.3, -0.6]), np.array([100.0, -50.0, 20.0])
    margin = envelope_margin(
        tau, w, m.torque_constant, m.winding_resistance, m.nominal_voltage, "symmetric"
    )
    expected = m.no_load_speed * (1 - np.abs(tau) / m.stall_torque) - np.abs(w)
    np.testing.assert_allclose(margin, expected, rtol=1e-12)
    four = envelope_margin(
        tau, w, m.torque_constant, m.winding_resistance, m.nominal_voltage, "four-quadrant"
    )
    assert np.all(four >= margin - 1e-12)  # braking is helped by the back-EMF


def test_streamed_envelope_margin_equals_the_recorded_minimum_and_decides_feasibility(
    catalog,
):
    case = _case("sea", catalog, jl.Physics(voltage_envelope=True))
    b = jl.simulate(case, jl.SimOptions(**SHORT))
    m = case.motors[0][1].motor
    start = b.options.steady_index
    tau, w = b.series["motor_torque"][0, start:, 0], b.series["motor_speed"][0, start:, 0]
    ref = envelope_margin(tau, w, m.torque_constant, m.winding_resistance, m.nominal_voltage)
    assert b.envelope_margin[0, 0] == pytest.approx(ref.min(), rel=1e-12)
    # the thesis's SEA passes the stall/no-load box but not the voltage envelope
    assert b.torque_ok[0, 0] and b.speed_ok[0, 0] and b.envelope_margin[0, 0] < 0
    assert not b.feasible[0]
    assert jl.simulate(_case("sea", catalog), jl.SimOptions(**SHORT)).feasible[0]


# --- winding temperature ----------------------------------------------------------------


def test_thermal_step_is_exact_for_constant_and_ramped_power():
    r, tau, dt, n = 2.0, 3.0, 0.01, 500
    rise, t = np.zeros(1), dt * n
    for _ in range(n):
        rise = thermal_step(rise, 5.0, 5.0, dt, r, tau)
    assert rise[0] == pytest.approx(r * 5.0 * (1 - math.exp(-t / tau)), rel=1e-12)
    rise = np.zeros(1)  # P = c t: ΔT = R c (t − τ (1 − e^{−t/τ}))
    for k in range(n):
        rise = thermal_step(rise, k * dt, (k + 1) * dt, dt, r, tau)
    assert rise[0] == pytest.approx(r * (t - tau * (1 - math.exp(-t / tau))), rel=1e-10)


def test_winding_temperature_from_the_streamed_heat_power(illustrative):
    case = _case("qdd", illustrative, jl.Physics(thermal=True, ambient_temperature=20.0))
    b = jl.simulate(case, jl.SimOptions(**SHORT))
    m = case.motors[0][1].motor
    power = (b.series["motor_torque"][0, :, 0] / m.torque_constant) ** 2 * m.winding_resistance
    rise, peak = 0.0, 0.0
    for k in range(1, len(power)):
        rise = thermal_step(
            rise, power[k - 1], power[k], 1e-3, m.thermal_resistance, m.thermal_time_constant
        )
        peak = max(peak, rise)
    assert b.peak_temperature[0, 0] == pytest.approx(20.0 + peak, rel=1e-12)
    assert b.peak_temperature[0, 0] > 25.0
    limited = replace(m, max_winding_temperature=b.peak_temperature[0, 0] - 1.0)
    hot = replace(
        case,
        joints=(
            replace(
                case.joints[0],
                actuator=jl.QuasiDirectDrive(limited, case.joints[0].actuator.gearhead),
            ),
        ),
    )
    assert not jl.simulate(hot, jl.SimOptions(**SHORT)).feasible[0]
    assert jl.simulate(case, jl.SimOptions(**SHORT)).feasible[0]


@pytest.mark.parametrize(("missing", "feasible"), [("skip", True), ("fail", False)])
def test_a_motor_without_thermal_data_says_so(catalog, missing, feasible):
    case = _case("dd", catalog, jl.Physics(thermal=True, missing=missing))
    res = jl.simulate(case, jl.SimOptions(**SHORT))[0]
    assert res.batch.feasible[0] == feasible
    (note,) = res.notes
    assert note.startswith(f"thermal {'check skipped' if feasible else 'design failed'} for dd")
    assert res.motors()[0]["peak_winding_temperature_C"] is None
    assert res.to_dict()["physics"]["skipped"] == [note]


def test_catalogue_reads_and_validates_the_optional_columns(tmp_path):
    motors = tmp_path / "m.csv"
    head = (
        "id,nominal_voltage_V,mass_kg,rotor_inertia_kgm2,viscous_friction_Nms_rad,"
        "no_load_speed_rad_s,stall_torque_Nm,coulomb_friction_Nm,thermal_resistance_K_W,"
        "thermal_time_constant_s,max_winding_temperature_C\n"
    )
    motors.write_text(head + "a,24,0.1,1e-5,1e-5,600,1,0.004,9.2,43,125\n")
    (m,) = load_motors(motors)
    assert (m.coulomb_friction, m.thermal_resistance) == (0.004, 9.2)
    assert (m.thermal_time_constant, m.max_winding_temperature) == (43.0, 125.0)
    motors.write_text(head + "a,24,0.1,1e-5,1e-5,600,1,-0.004,9.2,43,125\n")
    with pytest.raises(jl.CatalogError, match="row 1, column 'coulomb_friction_Nm'"):
        load_motors(motors)
    gears = tmp_path / "g.csv"
    gears.write_text(
        "id,mass_kg,inertia_kgm2,ratio,efficiency,coulomb_friction_Nm\ng,1,1e-6,6,0.9,\n"
    )
    assert load_gearheads(gears)[0].coulomb_friction is None


def test_illustrative_values_are_labelled(illustrative):
    m = illustrative.motor("M4.1-5")
    assert "illustrative" in m.source and m.source.startswith("Table 4.1,")
    assert illustrative.from_table("4.1").motors  # table selection still works
    assert jl.thesis_catalog().motor("M4.1-5").thermal_resistance is None


def test_compare_arm_reports_each_extension(illustrative):
    physics = jl.Physics(voltage_envelope=True, thermal=True)
    table, _ = jl.compare_arm(
        catalog=illustrative, options=jl.SimOptions(**SHORT), kinds=("qdd",), physics=physics
    )
    row = table.iloc[0]
    assert {"envelope_margin_rad_s", "peak_winding_temperature_C", "checks_skipped"} <= set(
        table.columns
    )
    assert "thesis_total_J" not in table.columns and row["checks_skipped"] == ""


# --- noise and disturbances -------------------------------------------------------------


def test_band_limited_noise_has_its_rms_band_and_exact_derivative():
    spec = jl.BandLimitedNoise(0.2, 50.0)
    d = jl.Disturbances(3, torque_noise=spec, load=spec)
    sensor = NoiseArrays.pack([d], "torque_noise", 1)
    load = NoiseArrays.pack([d], "load", 1)
    assert sensor.omega.max() <= 2 * math.pi * 50.0
    t = np.arange(0, 200.0, 1e-3)
    values = np.array([sensor.value(ti)[0, 0] for ti in t[::7]])
    assert np.sqrt(np.mean(values**2)) == pytest.approx(0.2, rel=0.05)
    h = 1e-6
    fd = (sensor.value(1.0 + h) - sensor.value(1.0 - h)) / (2 * h)
    assert sensor.rate(1.0) == pytest.approx(fd, rel=1e-6)
    assert not np.allclose(sensor.value(0.3), load.value(0.3))  # independent streams
    again = NoiseArrays.pack([jl.Disturbances(3, torque_noise=spec)], "torque_noise", 1)
    other = NoiseArrays.pack([jl.Disturbances(4, torque_noise=spec)], "torque_noise", 1)
    assert again.value(0.3) == sensor.value(0.3) and other.value(0.3) != sensor.value(0.3)


def test_inputs_route_to_rk4_and_refuse_exponential_integrators(catalog):
    noisy = _case(
        "sea", catalog, disturbances=jl.Disturbances(0, load=jl.BandLimitedNoise(0.5, 5.0))
    )
    res = jl.simulate(noisy, jl.SimOptions(**SHORT, record=False))
    assert res.method[0] == "rk4"
    for method in ("etdab4", "etdrk4"):
        with pytest.raises(ValueError, match="cannot follow torque-sensor noise"):
            jl.simulate(noisy, jl.SimOptions(**SHORT, method=method))
    with pytest.raises(ValueError, match="disturbance signals"):
        jl.simulate([noisy, _case("sea", catalog)], jl.SimOptions(**SHORT))


@pytest.mark.slow
def test_sensor_noise_reaches_only_the_torque_loop_and_the_balance_closes(catalog):
    noise = jl.Disturbances(1, torque_noise=jl.BandLimitedNoise(0.05, 100.0))
    opts = jl.SimOptions(**SHORT, method="rk4", max_step=2.5e-4)
    clean_sea = jl.simulate(_case("sea", catalog), opts)
    noisy_sea = jl.simulate(_case("sea", catalog, disturbances=noise), opts)
    assert noisy_sea.rms_sea_error("steady")[0, 0] > 1.1 * clean_sea.rms_sea_error("steady")[0, 0]
    # the QDD has no torque sensor: the same noise leaves it exactly as it was
    clean_qdd = jl.simulate(_case("qdd", catalog), opts)
    noisy_qdd = jl.simulate(_case("qdd", catalog, disturbances=noise), opts)
    assert noisy_qdd.total_loss()[0] == clean_qdd.total_loss()[0]
    loaded = jl.Disturbances(1, load=jl.BandLimitedNoise(0.5, 5.0))
    res = jl.simulate(_case("redundant", catalog, disturbances=loaded), opts)[0]
    assert abs(res.batch.integral("load_work", "full")[0, 0]) > 1e-3
    residual, scale = _balance(res)
    assert abs(residual) < 1e-6 * scale


@pytest.mark.slow
def test_robustness_is_reproducible_per_seed():
    opts = jl.SimOptions(**SHORT)
    first = jl.robustness([0, 1], kinds=("qdd", "redundant"), options=opts)
    again = jl.robustness([1], kinds=("qdd",), options=opts)
    runs = first.runs.set_index(["actuator", "seed"])
    assert (
        again.runs.set_index(["actuator", "seed"]).loc[("qdd", 1), "total_J"]
        == (runs.loc[("qdd", 1), "total_J"])
    )
    assert runs.loc[("qdd", 0), "total_J"] != runs.loc[("qdd", 1), "total_J"]
    assert runs.loc[("qdd", 0), "total_J"] != runs.loc[("qdd", -1), "total_J"]
    summary = first.summary.set_index("actuator")
    assert summary.loc["qdd", "runs"] == 2 and summary.loc["qdd", "total_std_J"] > 0
    # the QDD has no SEA: its SEA error is missing, never NaN, in tables and JSON
    assert summary.loc["qdd", "rms_sea_error_mean_Nm"] is pd.NA
    json.dumps(first.to_dict(), allow_nan=False)
    assert first.to_dict()["summary"][0]["rms_sea_error_mean_Nm"] is None
    with pytest.raises(ValueError, match="seeds must be >= 1"):
        jl.robustness(0)


@pytest.mark.slow
def test_cli_robustness_and_physics_flags(capsys):
    argv = ["robustness", "--seeds", "2", "--duration", "0.6", "--steady-from", "0.3"]
    assert main([*argv, "--json"]) == 0

    def strict(token):
        raise AssertionError(f"{token} in the JSON")

    out = json.loads(capsys.readouterr().out, parse_constant=strict)
    assert out["settings"]["seeds"] == [0, 1] and len(out["runs"]) == 3 * 3
    argv = ["simulate", "arm", "--actuator", "dd", "--duration", "0.6", "--steady-from", "0.3"]
    assert main([*argv, "--thermal", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["physics"]["thermal"] and "thermal check skipped" in out["physics"]["skipped"][0]
    assert main([*argv, "--thermal", "--illustrative-physics", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["physics"]["skipped"] == [] and out["motors"][0]["peak_winding_temperature_C"]


@pytest.mark.slow
def test_reproduce_has_the_appendices_in_its_report(tmp_path):
    import jointlab.report.reproduce as rep

    keys = {e.key: e for e in rep.EXPERIMENTS}
    assert keys["physics"].quick and keys["robustness"].quick
    out = tmp_path / "report"
    rep.reproduce(out, only=["robustness"], quick=True)
    page = (out / "index.html").read_text()
    assert "appendix_robustness_summary" in page and "<table" in page
    assert (out / "appendix_robustness_runs.csv").exists()
