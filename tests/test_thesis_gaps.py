"""The thesis's remaining gaps (issue 17): what each finding claims, checked against the
thesis's numbers.  docs/thesis.md, "The remaining gaps", has the evidence in full."""

import math

import numpy as np
import pytest

import jointlab as jl
from jointlab.components.catalog import thesis_catalog
from jointlab.design.selection import sea_cases
from jointlab.models.arm import Arm
from jointlab.models.squat import SquatProfile
from jointlab.thesis.designs import thesis_actuator, thesis_case
from jointlab.thesis.leg import (
    FITTED_SQUAT,
    fit_squat_profile,
    leg_case,
    rigid_leg_losses,
    squat_profile,
)
from jointlab.thesis.numbers import THESIS_ENERGY_4_5_S, THESIS_TABLE_6_2

B_R = thesis_actuator("dd").rigid.damping  # Table 3.1: 3.17e-4 N·m·s/rad


# --- item 2 of the issue: the factor 2 in friction ------------------------------------


def test_thesis_leg_friction_keeps_the_reflected_damping_ratio():
    """Table 6.2: redundant over DD friction at ankle and knee is n_s² B_s + n_q² B_q over
    B_r, as when both legs' friction is ∫ B q̇² with the same q̇.  So whatever doubles the
    leg's friction against jointlab doubles DD and redundant alike: a DD-only factor 2
    (f_v = B_r) would halve this ratio."""
    red = thesis_actuator("redundant")
    reflected = red.sea.elastic.reflected_damping + red.qdd.rigid.reflected_damping
    expected = reflected / B_R  # 633
    thesis = np.array(THESIS_TABLE_6_2["redundant"]["friction_J"][:2]) / np.array(
        THESIS_TABLE_6_2["dd"]["friction_J"][:2]
    )
    np.testing.assert_allclose(thesis, expected, rtol=0.015)
    assert np.all(np.abs(thesis / (expected / 2) - 1) > 0.9)


def test_joint_friction_equal_to_b_r_doubles_dd_friction_only():
    """f_v = B_r (Appendix A's B = f_v + B_r): the DD's loss doubles to Table 5.3's
    0.53 J (within 3 %), but as joint friction on every joint it adds the same ∫ B_r q̇²
    to the QDD, which moves it away from the thesis's 9.15 J (today +3.6 %)."""
    arm = Arm(joint_friction=B_R)
    batch = jl.simulate([thesis_case("dd", arm=arm)])
    motor = batch.friction("steady")[0].sum()
    joint = batch.integral("joint_friction", "steady")[0].sum()
    assert joint == pytest.approx(motor, rel=1e-3)
    assert motor + joint == pytest.approx(THESIS_ENERGY_4_5_S["dd"]["friction_J"], rel=0.03)
    qdd = jl.simulate([thesis_case("qdd", arm=arm)])
    total = qdd.friction("steady")[0].sum() + qdd.integral("joint_friction", "steady")[0].sum()
    assert total / THESIS_ENERGY_4_5_S["qdd"]["friction_J"] > 1.05


# --- item 3: Table 4.7's E2 ----------------------------------------------------------


def test_e2_gap_is_not_the_torque_loop_alpha():
    """E2 ≈ n² RMS(J q̈ + B q̇) / α² and E1 ∝ 1/α (Eq. 3.9): the α that would lift E2 to
    Table 4.7's (motor 6: 0.00016 N·m) would put E1 11 % above the thesis's 0.39121."""
    cat = thesis_catalog()
    t44 = cat.from_table("4.4")
    gear = [g for g in t44.gearheads if g.ratio == 26]
    spring = [s for s in t44.springs if s.stiffness == 910]
    motor = [cat.from_table("4.6").motors[5]]
    e1, e2 = {}, {}
    for alpha in (100.0, 90.0):
        cases = sea_cases(motor, gear, spring, alpha=alpha)
        locked = jl.SimOptions(demand="position", locked_link=True, record=False)
        e1[alpha] = jl.simulate(cases, locked).rms_torque_error("steady")[0, 0]
        free = jl.SimOptions(demand="zero", record=False)
        e2[alpha] = jl.simulate(cases, free).rms_torque_error("steady")[0, 0]
    assert e1[90.0] / e1[100.0] == pytest.approx(100 / 90, rel=0.01)
    assert e2[90.0] / e2[100.0] == pytest.approx((100 / 90) ** 2, rel=0.01)
    assert e1[100.0] == pytest.approx(0.39121, rel=0.003)  # Table 4.7, motor 6
    assert e2[100.0] / 0.00016 < 0.87  # Table 4.7, motor 6: the gap stays
    alpha_fit = 100 * math.sqrt(e2[100.0] / 0.00016)
    assert e1[100.0] * 100 / alpha_fit / 0.39121 > 1.08


# --- item 1: the squat profile -------------------------------------------------------


def test_shift_and_lean_place_hip_and_trunk():
    """Forward kinematics of the angles: hip at (shift(p), y), trunk at 90° − lean(p)."""
    prof = SquatProfile(shift_high=0.02, shift_low=-0.06, lean_high=0.1, lean_low=0.5)
    t = np.linspace(0.0, prof.duration, 301)
    y = prof.height(t)
    q = prof.value(t)
    p = prof.progress(y)
    phi1, phi2 = q[:, 0], q[:, 0] + q[:, 1]
    x = prof.shank * np.cos(phi1) + prof.thigh * np.cos(phi2)
    np.testing.assert_allclose(x, 0.02 - 0.08 * p, atol=1e-12)
    np.testing.assert_allclose(prof.shank * np.sin(phi1) + prof.thigh * np.sin(phi2), y)
    np.testing.assert_allclose(q.sum(axis=1), np.pi / 2 - (0.1 + 0.4 * p), atol=1e-12)
    assert np.all(prof.shank * np.cos(phi1) > x)  # the knee ahead of the hip


def test_default_squat_is_unchanged():
    """No shift, no lean: the hip-over-ankle formula, and the general inverse kinematics
    agrees with it."""
    t = np.linspace(0.0, 13.5, 541)
    default = SquatProfile().value(t)
    general = SquatProfile(shift_high=1e-300, shift_low=1e-300).value(t)
    np.testing.assert_allclose(general, default, atol=1e-12)
    assert squat_profile() == SquatProfile()


@pytest.mark.parametrize(
    "kwargs",
    [{"lean_low": 1.6}, {"shift_low": 0.5}, {"shift_high": float("nan")}],
)
def test_squat_refuses_impossible_postures(kwargs):
    with pytest.raises(ValueError, match="SquatProfile"):
        SquatProfile(**kwargs)


def test_squat_shape_names():
    assert squat_profile(shape="fitted") == SquatProfile(**FITTED_SQUAT)
    with pytest.raises(ValueError, match="shape"):
        squat_profile(shape="lean")


def test_fitted_shape_reproduces_dd_heat_and_hip_friction():
    """The fitted shape gives Table 6.2's DD heat (fitted, within 0.5 % after rounding the
    parameters) and its hip friction (held out, within 10 %); ankle and knee friction
    stay at about 0.6 of the thesis's, so the profile explains part of the leg's
    factor 2, not all of it (inverse dynamics; the simulation is 5 % lower still)."""
    heat, friction = rigid_leg_losses("dd", squat_profile(shape="fitted"))
    np.testing.assert_allclose(heat, THESIS_TABLE_6_2["dd"]["heat_J"], rtol=0.005)
    ratio = friction / np.array(THESIS_TABLE_6_2["dd"]["friction_J"])
    assert ratio[2] == pytest.approx(1.0, abs=0.1)
    assert np.all((ratio[:2] > 0.55) & (ratio[:2] < 0.7))
    upright = rigid_leg_losses("dd")[0]
    assert upright[2] < 0.01 * THESIS_TABLE_6_2["dd"]["heat_J"][2]


@pytest.mark.slow
def test_fit_recovers_the_shipped_shape():
    profile, info = fit_squat_profile(THESIS_TABLE_6_2["dd"]["heat_J"])
    for name, value in FITTED_SQUAT.items():
        assert info["x"][name] == pytest.approx(value, abs=1e-3)
    assert np.max(np.abs(info["residual"])) < 1e-6
    assert profile.lean_high == 0.0


@pytest.mark.slow
def test_redundant_leg_prediction_with_the_fitted_shape():
    """Held out: the redundant leg on the DD-fitted shape.  Its total comes to 0.72 of
    Table 6.2's 887.76 J (0.64 on the upright squat): better, still short of 10 %."""
    from jointlab.design.leg import simulate_leg

    result = simulate_leg(leg_case("redundant", profile=squat_profile(shape="fitted")))
    total = result[0].energy("full")["total_J"]
    upright = 568.0  # docs/thesis.md, Table 6.2 comparison, upright squat
    assert 0.70 < total / THESIS_TABLE_6_2["redundant"]["total_J"] < 0.75
    assert total > upright
