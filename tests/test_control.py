import math

import numpy as np
import pytest
from scipy import signal

import jointlab as jl
from jointlab.sim.integrate import jacobian
from jointlab.sim.system import ClosedLoop, pack
from jointlab.thesis.numbers import SEC_3_1, SEC_4_2_4


def test_position_gains_reproduce_section_3_1(catalog):
    pd = jl.thesis_position_pd(catalog=catalog)
    assert pd.kp == pytest.approx(SEC_3_1["position_kp"], abs=0.005)
    assert pd.kd == pytest.approx(SEC_3_1["position_kd"], abs=0.005)


def test_torque_gains_reproduce_section_4_2_4(catalog):
    sea = jl.thesis_actuator("sea", catalog)
    loop = jl.TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, SEC_4_2_4["alpha"])
    assert loop.kp == pytest.approx(SEC_4_2_4["torque_kp"], abs=0.005)
    assert loop.kd == pytest.approx(SEC_4_2_4["torque_kd"], abs=0.05e-3)


def _char_poly(jac):
    return np.real(np.poly(np.linalg.eigvals(jac)))


def test_position_loop_poles_are_where_placed(catalog):
    """Linearised about the hanging pose, the DD loop has a double pole at -α ω_n."""
    case = jl.thesis_case("dd", catalog=catalog)
    system = ClosedLoop(pack([case]))
    x = system.initial_state(angle=-math.pi / 2)
    loop = system.loop_states
    jac = jacobian(system, x)[0][np.ix_(loop, loop)]
    arm, drive = case.robot, case.joints[0].actuator.rigid
    inertia = arm.link_inertia + drive.inertia
    w_cl = 17.1 * math.sqrt(arm.gravity_stiffness / inertia)
    assert _char_poly(jac) == pytest.approx([1, 2 * w_cl, w_cl**2], rel=1e-5)


@pytest.mark.parametrize("derivative", ["measured", "error"])
def test_torque_loop_poles_are_where_placed(catalog, derivative):
    """With the link locked, the SEA loop has a double pole at -α √(k / (n² J))."""
    case = jl.thesis_case("sea", catalog=catalog, torque_alpha=5.1, derivative=derivative)
    system = ClosedLoop(pack([case]), demand="torque", locked_link=True)
    jac = jacobian(system, system.initial_state())[0]
    s = system.slices
    motor = np.r_[s["theta"], s["omega"]]
    sub = jac[np.ix_(motor, motor)]
    drive, k = case.joints[0].actuator.elastic, 910.0
    w_cl = 5.1 * math.sqrt(k / (drive.ratio**2 * drive.inertia))
    assert _char_poly(sub) == pytest.approx([1, 2 * w_cl, w_cl**2], rel=1e-5)


def _sinusoid_steady_state(result, key, frequency):
    t = result.batch.time
    start = len(t) // 2
    y = result.batch.series[key][result.index, start:, 0]
    w = 2 * math.pi * frequency
    basis = np.column_stack([np.sin(w * t[start:]), np.cos(w * t[start:])])
    (a, b), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return math.hypot(a, b), math.atan2(b, a)


def test_split_is_first_order_butterworth_and_sums_to_demand(catalog):
    cutoff = 5.0
    case = jl.thesis_case(
        "redundant", catalog=catalog, cutoff_hz=cutoff, reference=jl.Sinusoid(1.0, cutoff)
    )
    opts = jl.SimOptions(duration=2.0, steady_from=0.0, demand="torque", locked_link=True)
    res = jl.simulate(case, opts)[0]
    gain, phase = _sinusoid_steady_state(res, "sea_demand", cutoff)
    b, a = signal.butter(1, 2 * math.pi * cutoff, analog=True)
    _, h = signal.freqs(b, a, worN=[2 * math.pi * cutoff])
    assert gain == pytest.approx(abs(h[0]), rel=1e-4)  # -3 dB at the cutoff
    assert phase == pytest.approx(np.angle(h[0]), abs=1e-3)
    s = res.batch.series
    rigid_part = s["motor_torque"][0, :, 0] * case.joints[0].actuator.rigid.ratio
    np.testing.assert_allclose(
        rigid_part + s["sea_demand"][0, :, 0], s["demand"][0, :, 0], rtol=0, atol=1e-12
    )


def test_error_derivative_form_kicks_the_motor_at_the_start_up_step(catalog):
    """Same poles (above); but the reference speed jumps to 19.7 rad/s at t = 0, the
    demand rate jumps with it, and only the error form passes that to the motor."""
    peaks = {}
    for form in ("measured", "error"):
        case = jl.thesis_case("sea", catalog=catalog, derivative=form)
        opts = jl.SimOptions(duration=0.1, steady_from=0.0)
        peaks[form] = jl.simulate(case, opts).peak_torque[0, 0]
    assert peaks["error"] > 2 * peaks["measured"]


def test_joint_requires_matching_controller(catalog):
    sea = jl.thesis_actuator("sea", catalog)
    with pytest.raises(ValueError, match="needs controller.torque"):
        jl.Joint(sea, jl.JointController(jl.PositionPD(1, 1)))
    red = jl.thesis_actuator("redundant", catalog)
    loop = jl.TorqueLoop(1, 0)
    with pytest.raises(ValueError, match="needs controller.split"):
        jl.Joint(red, jl.JointController(jl.PositionPD(1, 1), loop))
    with pytest.raises(ValueError, match="has no SEA"):
        jl.Joint(jl.thesis_actuator("qdd", catalog), jl.JointController(jl.PositionPD(1, 1), loop))
