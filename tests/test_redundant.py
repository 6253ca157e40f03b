"""Sec. 5.3: SEA bandwidth, chirp, cutoff, load, and the torque-tracking map."""

import json
import math

import numpy as np
import pytest
from scipy import signal

import jointlab as jl
from jointlab.cli import main
from jointlab.design.redundant import (
    TorqueMap,
    bandwidth_3db,
    frequency_response,
    redundant_joint,
    sea_torque_loop_tf,
    torque_map,
)
from jointlab.sim.integrate import jacobian
from jointlab.sim.system import ClosedLoop, pack


def test_chirp_instantaneous_frequency_and_value():
    for method in ("linear", "logarithmic"):
        chirp = jl.Chirp(2.0, 0.01, 100.0, 100.0, method)
        t = np.linspace(0, 100, 200001)
        f_numeric = np.gradient(chirp.phase(t), t) / (2 * np.pi)
        np.testing.assert_allclose(f_numeric[1:-1], chirp.frequency(t)[1:-1], rtol=1e-5)
        assert chirp.frequency(0) == pytest.approx(0.01) and chirp.frequency(100) == pytest.approx(
            100
        )
        expected = 2.0 * signal.chirp(t, 0.01, 100.0, 100.0, method=method, phi=-90)
        np.testing.assert_allclose(chirp.value(t), expected, atol=1e-9)


@pytest.mark.parametrize("derivative", ["measured", "error"])
def test_analytic_loop_response_dc_bandwidth_and_the_model(derivative):
    sea = jl.thesis_actuator("sea")
    loop = jl.TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, 5.1, derivative)
    tf = sea_torque_loop_tf(sea, loop)
    _, h0 = signal.freqs(tf.num, tf.den, worN=[1e-9])
    assert abs(h0[0]) == pytest.approx(1.0, abs=1e-12)  # unit DC gain
    bw = bandwidth_3db(tf)
    _, hb = signal.freqs(tf.num, tf.den, worN=[2 * np.pi * bw])
    assert 20 * np.log10(abs(hb[0])) == pytest.approx(-3.0103, abs=1e-6)
    # the same transfer function from the simulator's own linearisation (torque demand
    # from the reference generator, link locked)
    case = jl.Case(
        jl.Arm(),
        (jl.Joint(sea, jl.JointController(jl.PositionPD(1, 1), loop)),),
        jl.Sinusoid(1.0, 1.0),
    )
    system = ClosedLoop(pack([case]), demand="torque", locked_link=True)
    jac = jacobian(system, system.initial_state())[0]
    s = system.slices
    motor = np.r_[s["theta"], s["omega"]]
    a = jac[np.ix_(motor, motor)]
    gen = s["generator"].start
    b_value, b_rate = jac[motor, gen], jac[motor, gen + 1]  # ∂ẋ/∂τ*, ∂ẋ/∂τ̇*
    n, k = sea.elastic.ratio, sea.spring.stiffness
    c = np.array([k / n, 0.0])  # τ_e = (k/n) θ with q = 0
    for f in (0.5, 20.0, 150.0):
        w = 2j * np.pi * f
        h_model = c @ np.linalg.solve(w * np.eye(2) - a, b_value + w * b_rate)
        _, h_tf = signal.freqs(tf.num, tf.den, worN=[2 * np.pi * f])
        assert h_model == pytest.approx(h_tf[0], rel=1e-6)


def test_simulated_frequency_response_matches_the_analytic_one():
    fr = frequency_response(frequencies=[0.01, 1.0, 30.0, 100.0, 200.0])
    np.testing.assert_allclose(fr["simulated_gain"], fr["analytic_gain"], rtol=1e-3)
    np.testing.assert_allclose(fr["simulated_phase_rad"], fr["analytic_phase_rad"], atol=1e-3)


@pytest.mark.slow
def test_map_agrees_with_one_at_a_time_simulations():
    """A few grid points against single runs with other timing: a 2-s settle, a whole
    period, RK4 at its default (stability-bound) step."""
    from concurrent.futures import ThreadPoolExecutor

    f, a, c = np.array([0.1, 2.0, 40.0]), np.array([8.0, 30.0]), [2.0, 8.0]
    with ThreadPoolExecutor(2) as pool:  # any concurrent.futures executor will do
        m = torque_map(f, a, c, executor=pool)  # raises if a motor passed its stall torque
    assert m.error.shape == (2, 2, 3)
    assert m.error[:, 1].max() > 0.05 > m.error[:, 0].min()  # saturation shows at 30 N·m
    for ci, ai, fi in ((0, 1, 0), (1, 1, 1), (0, 0, 2)):
        case = jl.Case(
            jl.Arm(), (redundant_joint(c[ci], saturate=True),), jl.Sinusoid(a[ai], f[fi])
        )
        step = min(1e-3, 1 / (200 * f[fi]))
        opts = jl.SimOptions(
            duration=2.0 + 1 / f[fi],
            steady_from=2.0,
            output_step=step,
            demand="torque",
            locked_link=True,
            record=False,
        )
        res = jl.simulate(case, opts)
        assert (res.peak_torque <= res.stall_torque * (1 + 1e-9)).all()
        one = res.rms_torque_error("steady")[0, 0] / a[ai]
        assert m.error[ci, ai, fi] == pytest.approx(one, rel=2e-3, abs=1e-6)


@pytest.mark.slow
def test_half_a_period_gives_the_rms_of_a_whole_one():
    """The locked loop is odd, so its periodic response is half-wave symmetric."""
    f, a, c = np.array([0.5, 7.0]), np.array([12.0, 30.0]), [2.0]
    half = torque_map(f, a, c, window=0.5, settle=1.0)
    whole = torque_map(f, a, c, window=1.0, settle=1.0)
    assert half.error.max() > 0.05  # saturating cases are in the check
    np.testing.assert_allclose(half.error, whole.error, rtol=2e-3)


def test_recommend_cutoff_on_a_constructed_map():
    f = np.array([0.1, 1.0, 10.0])
    a = np.array([5.0, 20.0])
    err = np.zeros((3, 2, 3))
    err[0] = [[0.01, 0.01, 0.30], [0.02, 0.05, 0.40]]  # cutoff 1 Hz: bad at 10 Hz
    err[1] = [[0.02, 0.02, 0.02], [0.03, 0.04, 0.06]]  # cutoff 3 Hz: even
    err[2] = [[0.00, 0.09, 0.01], [0.00, 0.20, 0.01]]  # cutoff 8 Hz: bad at 1 Hz
    m = TorqueMap(f, a, np.array([1.0, 3.0, 8.0]), err)
    assert m.recommend((0.1, 1.0), 5.0)["cutoff_Hz"] == 1.0
    assert m.recommend((1.0, 10.0), (5.0, 20.0))["cutoff_Hz"] == 3.0
    assert m.recommend((10.0, 10.0), 20.0)["cutoff_Hz"] == 8.0
    best = m.recommend((0.1, 10.0), 20.0)
    assert best["mean_error_by_cutoff"]["3"] == pytest.approx((0.03 + 0.04 + 0.06) / 3)
    with pytest.raises(ValueError, match="no grid point in band"):
        m.recommend((20.0, 50.0), 5.0)
    np.testing.assert_allclose(m.area_below(0.05), [3 / 6, 5 / 6, 4 / 6])  # strictly below


def _arm_json(capsys, *argv):
    assert main(["simulate", "arm", *argv, "--json"]) in (0, 1)
    return json.loads(capsys.readouterr().out)


@pytest.mark.slow
def test_extra_load_qdd_infeasible_redundant_within_both_limits(capsys):
    """Sec. 5.3.1, Fig. 5.10-5.11: 3.5 kg at the tip (thesis reading: its weight)."""
    qdd = _arm_json(capsys, "--actuator", "qdd", "--load", "3.5")
    red = _arm_json(capsys, "--actuator", "redundant", "--load", "3.5")
    q = qdd["motors"][0]
    assert q["peak_torque_Nm"] > 1.69 and not q["feasible"] and not qdd["feasible"]
    assert red["feasible"] and all(m["feasible"] for m in red["motors"])
    assert red["motors"][0]["peak_torque_Nm"] < q["peak_torque_Nm"]
    assert red["energy"]["steady"]["total_J"] < 0.5 * qdd["energy"]["steady"]["total_J"]
    # with the load's inertia no thesis actuator can follow the 2-Hz reference
    heavy = _arm_json(
        capsys,
        "--actuator",
        "redundant",
        "--load",
        "3.5",
        "--load-model",
        "point-mass",
        "--duration",
        "1",
    )
    assert not heavy["feasible"]


@pytest.mark.slow
def test_map_and_bandwidth_commands(capsys, tmp_path):
    code = main(
        [
            "map",
            "--freqs",
            "3",
            "--amplitudes",
            "2",
            "--cutoffs",
            "1,5",
            "--band",
            "0.5,5",
            "--amplitude",
            "10",
            "--json",
            "--out",
            str(tmp_path),
        ]
    )
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and np.asarray(data["error"]).shape == (2, 2, 3)
    assert data["recommendation"]["cutoff_Hz"] in (1.0, 5.0)
    assert (tmp_path / "torque_map.png").exists() and (tmp_path / "torque_map.csv").exists()
    code = main(["bandwidth", "--sweep-time", "2", "--f1", "20", "--cutoffs", "1,5", "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and data["bandwidth_3dB_Hz"] == pytest.approx(159.67, rel=1e-3)
    errors = [row["rms_error_per_amplitude"] for row in data["cutoff_sweep"]]
    assert errors[0] < errors[1]  # a lower cutoff leaves more to the QDD: smaller error
    assert math.isfinite(data["sea_chirp_rms_error"])
