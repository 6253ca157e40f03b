import numpy as np
import pytest

import jointlab as jl
from jointlab.design.tuning import propose_alpha, sweep_position_alpha, sweep_torque_alpha
from jointlab.thesis.numbers import SEC_3_1


def test_propose_alpha_rules_on_a_constructed_sweep():
    alphas = [5, 1, 2, 3, 4]
    errors = [1.0, 10.0, 4.0, 2.0, 1.04]
    assert propose_alpha(alphas, errors, tolerance=0.05) == 4  # 1.04 <= 1.05 × 1.0
    assert propose_alpha(alphas, errors, tolerance=0.0) == 5
    assert propose_alpha(alphas, errors, rule="below", bound=2.0) == 3
    with pytest.raises(ValueError, match="no α in the sweep"):
        propose_alpha(alphas, errors, rule="below", bound=0.5)
    with pytest.raises(ValueError, match="needs a bound"):
        propose_alpha(alphas, errors, rule="below")
    with pytest.raises(ValueError, match="same, non-zero length"):
        propose_alpha([1, 2], [1.0])


def test_position_sweep_reproduces_section_3_1():
    sweep = sweep_position_alpha([5.1, 10.1, SEC_3_1["alpha"], 30.1])
    row = sweep[sweep["alpha"] == SEC_3_1["alpha"]].iloc[0]
    assert row["kp"] == pytest.approx(SEC_3_1["position_kp"], abs=0.005)
    assert row["kd"] == pytest.approx(SEC_3_1["position_kd"], abs=0.005)
    assert row["phase_lag_s"] < SEC_3_1["phase_lag_bound_s"]
    assert row["rms_error_rad"] == pytest.approx(0.23, abs=0.01)
    assert (np.diff(sweep["rms_error_rad"]) < 0).all() and (
        np.diff(sweep["phase_lag_s"]) < 0
    ).all()


def test_torque_sweep_trends_of_fig_3_4(catalog):
    """Higher ratio needs higher α; higher stiffness needs lower α (Sec. 3.2)."""
    motor = catalog.motor("M4.3-1")
    seas = [
        jl.SeriesElastic(motor, catalog.gearhead(g), catalog.spring(s))
        for g, s in (("G4.4-1", "S4.4-1"), ("G4.4-1", "S4.4-11"), ("G4.4-11", "S4.4-11"))
    ]
    sweep = sweep_torque_alpha(
        seas, [3.1, 5.1, 11.1, 25.1], options=jl.SimOptions(duration=1.0, steady_from=0.5)
    )
    err = sweep.pivot_table(
        index="alpha", columns="spring_id", values="relative_error", aggfunc="first"
    )
    assert (np.diff(sweep[sweep["spring_id"] == "S4.4-1"]["rms_torque_error_Nm"]) < 0).all()
    by = {(r.gearhead_id, r.spring_id, r.alpha): r.relative_error for r in sweep.itertuples()}
    assert by[("G4.4-1", "S4.4-11", 5.1)] < by[("G4.4-1", "S4.4-1", 5.1)]  # stiffer is better
    assert by[("G4.4-1", "S4.4-11", 5.1)] < by[("G4.4-11", "S4.4-11", 5.1)]  # lower n is better
    assert err.shape == (4, 2)
    chosen = sweep[(sweep["gearhead_id"] == "G4.4-1") & (sweep["alpha"] == 5.1)]
    assert chosen["kp"].iloc[0] == pytest.approx((5.1**2 - 1) / 26)
