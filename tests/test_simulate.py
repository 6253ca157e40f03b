import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.linalg import expm

import jointlab as jl
from jointlab.sim.system import ClosedLoop, pack
from jointlab.thesis.designs import thesis_reference


@pytest.mark.slow
@pytest.mark.parametrize("method", ["rk4", "etdrk4"])
def test_linear_case_matches_exact_solution(catalog, method):
    """A DD arm without gravity is linear: compare with the closed-form forced response."""
    arm = jl.Arm(com_distance=0.0)
    ref = jl.Sinusoid(1.0, 1.5)
    pd = jl.PositionPD(40.0, 2.0)
    joint = jl.Joint(jl.thesis_actuator("dd", catalog), jl.JointController(pd))
    case = jl.Case(arm, (joint,), ref)
    res = jl.simulate(case, jl.SimOptions(duration=2.0, steady_from=0.0, method=method))[0]
    assert res.batch.method[0] == method
    drive = joint.actuator.rigid
    inertia, damping = arm.link_inertia + drive.inertia, drive.damping
    a = np.array([[0, 1], [-pd.kp / inertia, -(damping + pd.kd) / inertia]])
    b = np.array([0, pd.kp / inertia])
    w = 2 * math.pi * ref.frequency_hz
    g = np.linalg.solve(1j * w * np.eye(2) - a, b)  # x_p(t) = Im(g e^{iwt})
    t = res.batch.time
    xp = np.imag(g[:, None] * np.exp(1j * w * t))
    x = np.stack([expm(a * ti) @ (-xp[:, 0]) for ti in t], axis=1) + xp
    np.testing.assert_allclose(res.batch.series["q"][0, :, 0], x[0], rtol=0, atol=1e-8)
    np.testing.assert_allclose(res.batch.series["dq"][0, :, 0], x[1], rtol=0, atol=1e-6)


@pytest.mark.slow
def test_integrator_is_fourth_order(catalog):
    """Halving the step divides the error by ~16 (steps below the stability bound)."""
    case = jl.thesis_case("redundant", catalog=catalog)
    base = dict(duration=0.4, steady_from=0.0, output_step=0.008, record=False, method="rk4")

    def heat(step):
        res = jl.simulate(case, jl.SimOptions(**base, max_step=step))
        assert res.substeps[0] == round(0.008 / step)  # the step asked for is the one used
        return res.heat("full")[0].sum()

    reference = heat(0.008 / 1024)
    errors = [abs(heat(0.008 / n) - reference) for n in (32, 64, 128)]
    orders = np.log2(np.array(errors[:-1]) / np.array(errors[1:]))
    assert np.all((orders > 3.6) & (orders < 4.4)), orders


@pytest.mark.slow
@pytest.mark.parametrize(("method", "step", "tol"), [("rk4", 5e-5, 1e-8), ("etdrk4", None, 1e-4)])
@pytest.mark.parametrize("kind", ["dd", "qdd", "sea", "redundant"])
def test_energy_balance(catalog, kind, method, step, tol):
    """Σ motor work = stored-energy change + friction, and V·I = heat + work.

    RK4 carries the loss integrals as states (4th order); ETDRK4 integrates them by the
    trapezoidal rule on its 1-ms steps (2nd order), hence the looser tolerance.
    """
    case = jl.thesis_case(kind, catalog=catalog)
    opts = jl.SimOptions(duration=1.0, steady_from=0.5, max_step=step, method=method)
    res = jl.simulate(case, opts)[0]
    b = res.batch
    system = ClosedLoop(pack([res.case]))
    stored = (
        system.stored_energy(b.final_state)[0] - system.stored_energy(system.initial_state())[0]
    )
    work = b.integral("work", "full")[0].sum()
    friction = b.friction("full")[0].sum() + b.integral("joint_friction", "full")[0].sum()
    assert abs(stored) > 1.0 and friction > 0.01  # the balance is not trivially 0 = 0
    assert work == pytest.approx(stored + friction, rel=tol)
    # electrical input from the recorded torque and speed: V I = (R I + Kt ω) I
    s, t = b.series, b.time
    start = b.options.steady_index
    electrical, heat_series = 0.0, 0.0
    for m, (_, drive) in enumerate(res.case.motors):
        kt, r = drive.motor.torque_constant, drive.motor.winding_resistance
        current = s["motor_torque"][0, start:, m] / kt
        volts = r * current + kt * s["motor_speed"][0, start:, m]
        electrical += np.trapezoid(volts * current, t[start:])
        heat_series += np.trapezoid(r * current**2, t[start:])
    heat = b.heat("steady")[0].sum()
    work_steady = b.integral("work", "steady")[0].sum()
    assert heat_series == pytest.approx(heat, rel=1e-4)
    assert electrical == pytest.approx(heat + work_steady, rel=1e-4)


def test_qdd_with_unit_ratio_and_no_gearbox_equals_dd(catalog):
    motor = catalog.motor("M3.1-1")
    ideal = jl.Gearhead("ideal", "no gearbox", mass=0.0, inertia=0.0, ratio=1.0, efficiency=1.0)
    pd = jl.thesis_position_pd(catalog=catalog)
    cases = [
        jl.Case(jl.Arm(), (jl.Joint(a, jl.JointController(pd)),), thesis_reference())
        for a in (jl.DirectDrive(motor), jl.QuasiDirectDrive(motor, ideal))
    ]
    dd, qdd = (jl.simulate(c, jl.SimOptions(duration=1.0)) for c in cases)
    for key in ("q", "motor_torque", "motor_speed", "joint_torque"):
        np.testing.assert_allclose(qdd.series[key], dd.series[key], rtol=1e-13, atol=1e-13)
    np.testing.assert_allclose(qdd.heat("full"), dd.heat("full"), rtol=1e-13)


def test_sea_tends_to_the_rigid_joint_as_stiffness_grows(catalog):
    """As k → ∞ the SEA becomes the QDD of the same motor and gearhead (θ = n q).

    Feed-forward alone (τ_s = τ*/n) under the link PD is unstable: the spring mode has a
    real part of +18 1/s at every k.  A damper on the deflection rate, Kd = c / (n k)
    with c = 1 N·m·s/rad at the link, keeps it stable and vanishes with the deflection.
    """
    from jointlab.sim.integrate import jacobian

    motor, gear = catalog.motor("M4.3-1"), catalog.gearhead("G4.4-1")
    pd = jl.PositionPD(60.0, 2.0)
    ref = jl.Sinusoid(0.5, 1.0)
    opts = jl.SimOptions(duration=1.0, steady_from=0.0)
    rigid = jl.Case(
        jl.Arm(), (jl.Joint(jl.QuasiDirectDrive(motor, gear), jl.JointController(pd)),), ref
    )
    q_rigid = jl.simulate(rigid, opts).series["q"][0, :, 0]
    gaps = []
    for k in (1e3, 1e4, 1e5):
        sea = jl.SeriesElastic(motor, gear, jl.Spring("k", "k", k))
        ctrl = jl.JointController(pd, jl.TorqueLoop(0.0, 1.0 / (gear.ratio * k)))
        case = jl.Case(jl.Arm(), (jl.Joint(sea, ctrl),), ref)
        system = ClosedLoop(pack([case]))
        loop = system.loop_states
        jac = jacobian(system, system.initial_state())[0][np.ix_(loop, loop)]
        assert np.linalg.eigvals(jac).real.max() < 0
        q = jl.simulate(case, opts).series["q"][0, :, 0]
        gaps.append(np.abs(q - q_rigid).max())
    assert gaps[0] > 5 * gaps[1] > 25 * gaps[2]  # the gap shrinks like 1/k
    assert gaps[2] < 1e-3 * np.abs(q_rigid).max()


def _variants(catalog):
    """A heterogeneous batch: other frequencies, amplitudes, cutoffs, loads, springs."""
    out = []
    for f, amp, cut, load, spring in (
        (2.0, 1.5, 5.0, 0.0, "S4.4-10"),
        (1.0, 0.5, 2.0, 0.5, "S4.4-1"),
        (3.0, 1.0, 8.0, 0.0, "S4.4-5"),
        (3.0, 1.0, 8.0, 0.0, "S4.4-5"),
    ):
        case = jl.thesis_case(
            "redundant",
            catalog=catalog,
            cutoff_hz=cut,
            reference=jl.Sinusoid(amp, f),
            arm=jl.Arm(load_mass=load),
        )
        qdd, sea = case.joints[0].actuator.qdd, case.joints[0].actuator.sea
        sea = replace(sea, series_spring=catalog.spring(spring))
        loop = jl.TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, 5.1)
        joint = jl.Joint(jl.Redundant(qdd, sea), replace(case.joints[0].controller, torque=loop))
        out.append(replace(case, joints=(joint,)))
    return out


@pytest.mark.slow
@pytest.mark.parametrize("method", ["rk4", "auto"])
def test_batched_equals_one_at_a_time(catalog, method):
    cases = _variants(catalog)
    opts = jl.SimOptions(duration=1.0, steady_from=0.2, method=method)
    batch = jl.simulate(cases, opts)
    if method == "rk4":
        assert len(set(batch.substeps)) > 1  # the batch really is split by stiffness
    else:
        assert set(batch.method) == {"etdab4"}
    for i, case in enumerate(cases):
        one = jl.simulate(case, opts)
        assert one.substeps[0] == batch.substeps[i]
        for name in ("heat", "friction", "work", "pos_err2", "sea_err2"):
            for window in ("full", "steady"):
                np.testing.assert_allclose(
                    batch.integral(name, window)[i], one.integral(name, window)[0], rtol=1e-12
                )
        np.testing.assert_allclose(batch.peak_torque[i], one.peak_torque[0], rtol=1e-12)
        np.testing.assert_allclose(
            batch.series["q"][i], one.series["q"][0], rtol=1e-12, atol=1e-15
        )
    # duplicated candidates give identical results
    np.testing.assert_array_equal(batch.heat()[2], batch.heat()[3])


def _unstable(catalog):
    joint = jl.Joint(jl.thesis_actuator("qdd", catalog), jl.JointController(jl.PositionPD(50, -5)))
    return jl.Case(jl.Arm(), (joint,), thesis_reference())


def test_diverged_candidate_is_marked_not_nan(catalog):
    good = jl.thesis_case("qdd", catalog=catalog)
    res = jl.simulate([good, _unstable(catalog), good], jl.SimOptions(duration=2.0))
    assert list(res.status) == ["ok", "diverged", "ok"]
    assert "diverged at t =" in res.message[1]
    assert np.isfinite(res.heat()[[0, 2]]).all()
    np.testing.assert_array_equal(res.heat()[0], res.heat()[2])
    table = res.to_pandas()
    assert table.loc[1, "status"] == "diverged" and table.loc[1, "heat_steady_J"] is pd_na()
    assert not table.drop(index=1).isna().any().any()  # no NaN anywhere for the good rows
    d = res[1].to_dict()
    assert d["status"] == "diverged" and d["energy"]["steady"]["heat_J"] is None
    assert d["feasible"] is False


def pd_na():
    import pandas as pd

    return pd.NA


def test_saturation_clips_every_motor_at_stall(catalog):
    arm = jl.Arm(load_mass=3.5)
    for kind in ("qdd", "redundant"):
        res = jl.simulate(
            jl.thesis_case(kind, catalog=catalog, arm=arm, saturate=True),
            jl.SimOptions(duration=1.0),
        )
        stall = res.stall_torque[0]
        torque = np.abs(res.series["motor_torque"][0])
        assert (torque <= stall * (1 + 1e-12)).all()
        assert torque.max(axis=0) == pytest.approx(stall)  # the limit is actually reached


def test_peaks_and_feasibility_use_the_steady_window(thesis_results):
    """The start-up spike breaks the limits; the steady window does not (SPEC-NOTES)."""
    sea = thesis_results["sea"]
    series = np.abs(sea.batch.series["motor_torque"][0, :, 0])
    start = sea.batch.options.steady_index
    assert series[:start].max() > sea.batch.stall_torque[0, 0]
    assert sea.batch.peak_torque[0, 0] == pytest.approx(series[start:].max())
    assert sea.to_dict()["feasible"]


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("duration", 0.0),
        ("steady_from", 5.0),
        ("output_step", -1e-3),
        ("stability_factor", 3.0),
        ("demand", "force"),
    ],
)
def test_invalid_options_name_the_field(field, value):
    with pytest.raises(ValueError, match=f"SimOptions.{field}"):
        jl.SimOptions(**{field: value})


def test_mixed_actuator_kinds_are_rejected(catalog):
    with pytest.raises(ValueError, match="one actuator kind per call"):
        jl.simulate(
            [jl.thesis_case("dd", catalog=catalog), jl.thesis_case("qdd", catalog=catalog)]
        )


def test_phase_lag_and_moving_average():
    t = np.linspace(0, 2, 2001)
    lag = jl.sim.phase_lag(
        t, np.sin(2 * np.pi * 2 * t), 0.3 + np.sin(2 * np.pi * 2 * (t - 0.017)), 2
    )
    assert lag == pytest.approx(0.017, abs=1e-9)
    smoothed = jl.sim.moving_average(np.r_[np.zeros(5), np.ones(5)], 3)
    np.testing.assert_allclose(smoothed[3:7], [0, 1 / 3, 2 / 3, 1])


def test_series_table_and_power_curves(thesis_results):
    res = thesis_results["redundant"]
    frame = res.to_pandas()
    for col in (
        "t",
        "q",
        "dq",
        "ddq",
        "joint_torque",
        "qdd_torque",
        "qdd_speed",
        "sea_torque",
        "sea_speed",
    ):
        assert col in frame.columns
    power = res.power()
    start = res.batch.options.steady_index
    heat = np.trapezoid(power["sea_heat_W"][start:], power["t"][start:])
    assert heat == pytest.approx(res.batch.heat()[0, 1], rel=1e-4)
    smooth = res.power(window_s=0.25)
    assert smooth["sea_heat_W"].std() < power["sea_heat_W"].std()


def test_consistent_across_frequency_amplitude_and_cutoff(catalog):
    opts = jl.SimOptions(duration=2.0, record=False)
    # SEA friction is viscous at a motor speed proportional to the amplitude
    sea = jl.simulate(
        [jl.thesis_case("sea", catalog=catalog, reference=jl.Sinusoid(a, 2.0)) for a in (0.5, 1)],
        opts,
    )
    assert sea.friction()[1, 0] / sea.friction()[0, 0] == pytest.approx(4.0, rel=1e-3)
    # a higher cutoff moves torque from the QDD to the SEA
    red = jl.simulate(
        [jl.thesis_case("redundant", catalog=catalog, cutoff_hz=f) for f in (1, 2, 5, 8)], opts
    )
    qdd_heat, sea_heat = red.heat()[:, 0], red.heat()[:, 1]
    assert np.all(np.diff(qdd_heat) < 0) and np.all(np.diff(sea_heat) > 0)
    assert np.all(np.diff(red.total_loss()) < 0)
    # faster references are tracked worse
    qdd = jl.simulate(
        [jl.thesis_case("qdd", catalog=catalog, reference=jl.Sinusoid(1, f)) for f in (1, 2, 3)],
        opts,
    )
    assert np.all(np.diff(qdd.rms_error()[:, 0]) > 0)


@pytest.mark.slow
@pytest.mark.parametrize("method", ["etdrk4", "etdab4"])
def test_exponential_integrator_on_the_stiff_selection_loop(catalog, method):
    """α = 100 (|λ| ≈ 3.5e4 1/s): one step per ms against Radau at rtol 1e-9.

    The reference runs as a linear exosystem inside the exactly integrated part; without
    it (the reference as a frozen input) the heat was off by up to 0.6 %.
    """
    from scipy.integrate import solve_ivp

    case = jl.thesis_case("sea", catalog=catalog, torque_alpha=100.0)
    opts = jl.SimOptions(duration=1.0, steady_from=0.5, record=False, method=method)
    res = jl.simulate(case, opts)
    assert res.method[0] == method and res.substeps[0] == 1
    system = ClosedLoop(pack([case]))
    with np.errstate(over="ignore"):  # scipy's numerical Jacobian probes huge steps
        sol = solve_ivp(
            lambda t, x: system.evaluate(t, x[None])[0],
            (0, 1.0),
            system.initial_state()[0],
            method="Radau",
            rtol=1e-9,
            atol=1e-9,
            t_eval=[0.5, 1.0],
        )
    delta = sol.y[:, 1] - sol.y[:, 0]
    for name in ("heat", "friction"):
        assert res.integral(name)[0].sum() == pytest.approx(
            delta[system.slices[name]].sum(), rel=1e-5
        )
    rms = np.sqrt(delta[system.slices["torque_err2"]][0] / 0.5)
    assert res.rms_torque_error("steady")[0, 0] == pytest.approx(rms, rel=1e-5)


@pytest.mark.parametrize("method", ["etdrk4", "etdab4"])
def test_exponential_integrator_refuses_saturation(catalog, method):
    case = jl.thesis_case("qdd", catalog=catalog, saturate=True)
    with pytest.raises(ValueError, match="cases\\[0\\] saturates"):
        jl.simulate(case, jl.SimOptions(duration=0.1, steady_from=0.0, method=method))
    res = jl.simulate(case, jl.SimOptions(duration=0.1, steady_from=0.0, method="auto"))
    assert res.method[0] == "rk4"


@pytest.mark.parametrize("order", [1, 2, 3, 4])
def test_exponential_adams_weights_are_exact_for_polynomial_forcing(order):
    """ẋ = λ x + t^m is integrated exactly by ETD-AB of order p for every m < p."""
    from scipy.integrate import quad

    from jointlab.sim.integrate import adams_weights, phi_functions

    lam, h = np.array([[[-30.0]]]), 0.05
    phis = phi_functions(h * lam, order)
    betas = adams_weights(phis[1:], order)
    t_n = 1.0
    for m in range(order):
        past = [(t_n - j * h) ** m for j in range(order)]  # N_n, N_(n−1), …
        step = h * sum(b[0, 0, 0] * v for b, v in zip(betas, past, strict=True))
        # exact: x(t_n + h) − e^{λh} x(t_n) = ∫_0^h e^{λ(h−s)} (t_n + s)^m ds
        exact = quad(lambda s, m=m: np.exp(lam[0, 0, 0] * (h - s)) * (t_n + s) ** m, 0, h)[0]
        assert step == pytest.approx(exact, rel=1e-10, abs=1e-14)


@pytest.mark.slow
def test_exponential_adams_converges_at_fourth_order(catalog):
    """Final link state of the QDD arm (nonlinear remainder: gravity) against RK4 at a
    64 times finer step.  (Energies are trapezoidal, order 2, by design.)"""
    case = jl.thesis_case("qdd", catalog=catalog)

    def final(step, method="etdab4"):
        opts = jl.SimOptions(
            duration=0.5, steady_from=0.1, record=False, method=method, max_step=step
        )
        return jl.simulate(case, opts).final_state[0, :2]

    ref = final(1e-3 / 64, "rk4")
    errors = np.array([np.abs(final(1e-3 / n) - ref).max() for n in (1, 2, 4)])
    orders = np.log2(errors[:-1] / errors[1:])
    assert np.all(orders > 3.5), orders


def test_nonlinear_rows_are_found_by_probing(catalog):
    from jointlab.sim.integrate import jacobian, nonlinear_rows

    def rows(case, **kw):
        system = ClosedLoop(pack([case]), **kw)
        x0 = system.initial_state()
        names = [k for k, sl in system.slices.items() for _ in range(sl.start, sl.stop)]
        wide = jacobian(system, x0, relative_step=1.0)
        return {names[i] for i in nonlinear_rows(system, x0, wide)}

    sea = jl.thesis_case("sea", catalog=catalog)
    assert rows(sea) == {"v"}  # gravity acts on the link acceleration only
    assert rows(sea, locked_link=True) == set()  # the locked torque test is linear
    # a reference offset is a constant input: it shows wherever the demand goes
    offset = replace(sea, reference=jl.Sinusoid(1.0, 2.0, offset=0.3))
    assert rows(offset, locked_link=True) == {"omega"}


@pytest.mark.slow
def test_auto_uses_etdab4_for_slow_time_inputs_only(catalog):
    """The squat (a slow input of time) goes to ETDAB4 and matches a fine RK4; a 100-Hz
    chirp stays with RK4."""
    from jointlab.thesis.leg import leg_case

    profile = jl.SquatProfile(cycle=1.5, moves=(0.5,))
    case = replace(leg_case("redundant"), reference=profile)
    opts = jl.SimOptions(duration=1.5, steady_from=0.0, initial_angle="reference", record=False)
    auto = jl.simulate(case, opts)
    fine = jl.simulate(case, replace(opts, method="rk4", max_step=1e-3 / 8))
    assert auto.method[0] == "etdab4"
    total = auto.total_loss("full")[0]
    assert total == pytest.approx(fine.total_loss("full")[0], rel=1e-5)
    np.testing.assert_allclose(auto.final_state[0, :6], fine.final_state[0, :6], atol=1e-8)
    chirp = jl.thesis_case("sea", catalog=catalog, reference=jl.Chirp(1.0, 0.1, 100.0, 1.0))
    res = jl.simulate(chirp, jl.SimOptions(duration=0.1, steady_from=0.0, demand="torque"))
    assert res.method[0] == "rk4"
