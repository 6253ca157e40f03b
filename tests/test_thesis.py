"""The thesis's 1-DOF numbers (Tables 5.2, 5.3) with stated tolerances.

Steady window [0.5, 5] s of a 5-s run (SPEC-NOTES).  Two comparisons: against the values
SPEC-NOTES reproduced independently (3 %), and against the thesis's printed tables (the
tolerance states how far each is known to differ, and why).
"""

import pytest

import jointlab as jl
from jointlab.thesis.numbers import SEC_3_1, TABLE_5_3_REDUCTION, THESIS_ENERGY_4_5_S

SPEC_NOTES_HEAT = {"dd": 2018, "qdd": 1262, "sea": 261, "redundant": 462}
SPEC_NOTES_FRICTION = {"dd": 0.27, "qdd": 9.5, "sea": 160, "redundant": 170}


@pytest.mark.parametrize("kind", ["dd", "qdd", "sea", "redundant"])
def test_steady_heat_within_3_percent_of_spec_notes(thesis_results, kind):
    e = thesis_results[kind].energy("steady")
    assert e["heat_J"] == pytest.approx(SPEC_NOTES_HEAT[kind], rel=0.03)
    assert e["friction_J"] == pytest.approx(SPEC_NOTES_FRICTION[kind], rel=0.03)


# (kind, quantity, relative tolerance, why)
THESIS = [
    ("dd", "heat_J", 0.015, "rounded Kt/R in the thesis"),
    ("qdd", "heat_J", 0.01, ""),
    ("sea", "heat_J", 0.01, ""),
    ("redundant", "heat_J", 0.03, "unknown details of the thesis's filter implementation"),
    ("qdd", "friction_J", 0.05, ""),
    ("sea", "friction_J", 0.05, ""),
    ("redundant", "friction_J", 0.06, "as for heat"),
    ("qdd", "total_J", 0.01, ""),
    ("sea", "total_J", 0.02, ""),
    ("redundant", "total_J", 0.01, ""),
]


@pytest.mark.parametrize(("kind", "quantity", "tol", "why"), THESIS)
def test_tables_5_2_and_5_3(thesis_results, kind, quantity, tol, why):
    value = thesis_results[kind].energy("steady")[quantity]
    assert value == pytest.approx(THESIS_ENERGY_4_5_S[kind][quantity], rel=tol)


def test_dd_friction_is_half_the_thesis_value(thesis_results):
    """Known, unexplained: B_r ω² integrates to 0.27 J, the thesis prints 0.53 (SPEC-NOTES)."""
    printed = THESIS_ENERGY_4_5_S["dd"]["friction_J"]
    ratio = thesis_results["dd"].energy("steady")["friction_J"] / printed
    assert ratio == pytest.approx(0.51, abs=0.02)


def test_ranking_and_tracking(thesis_results):
    total = {k: r.energy("steady")["total_J"] for k, r in thesis_results.items()}
    assert total["sea"] < total["redundant"] < total["qdd"] < total["dd"]
    for res in thesis_results.values():
        assert res.rms_error("full") == pytest.approx(0.23, abs=0.01)  # "about 0.2 rad"
        assert 0 < res.phase_lag < SEC_3_1["phase_lag_bound_s"]  # "less than 20 ms"
        assert res.to_dict()["feasible"]


@pytest.mark.slow
def test_compare_arm_at_thesis_settings_reports_ratios(thesis_results):
    table, results = jl.compare_arm(reference_energies=THESIS_ENERGY_4_5_S)
    assert list(table["actuator"]) == ["dd", "qdd", "sea", "redundant"]
    for kind, res in thesis_results.items():
        row = table[table["actuator"] == kind].iloc[0]
        assert row["heat_J"] == pytest.approx(res.energy()["heat_J"], rel=1e-12)
        assert row["ratio_total"] == pytest.approx(
            res.energy()["total_J"] / THESIS_ENERGY_4_5_S[kind]["total_J"]
        )
    reduction = table.set_index("actuator")["reduction_vs_dd"]
    assert reduction["redundant"] == pytest.approx(TABLE_5_3_REDUCTION["redundant"], abs=0.01)


def test_compare_arm_is_a_result_object_without_thesis_columns_by_default():
    """The library puts no thesis number in its table; the caller passes them in."""
    opts = jl.SimOptions(duration=1.0, steady_from=0.5)
    comparison = jl.compare_arm(kinds=("dd", "sea"), options=opts)
    assert isinstance(comparison, jl.ArmComparison) and not comparison.thesis_setting
    table, results = comparison
    assert table is comparison.to_pandas() and set(results) == {"dd", "sea"}
    assert not any(c.startswith(("thesis_", "ratio_")) for c in table.columns)
    data = comparison.to_dict()
    assert [r["actuator"] for r in data["rows"]] == ["dd", "sea"]
    assert data["rows"][1]["total_J"] == pytest.approx(results["sea"].energy("steady")["total_J"])
    # off the thesis's settings, reference values are not set beside jointlab's
    other = jl.compare_arm(kinds=("dd",), options=opts, reference_energies=THESIS_ENERGY_4_5_S)
    assert "thesis_total_J" not in other.table.columns


def test_compare_arm_passes_its_controller_options_on():
    """torque_alpha, derivative and position reach the simulated cases (they once did not)."""
    opts = jl.SimOptions(duration=1.0, steady_from=0.5)
    kinds = ("dd", "sea")
    base, _ = jl.compare_arm(kinds=kinds, options=opts)
    stiff, results = jl.compare_arm(kinds=kinds, options=opts, torque_alpha=20.0)
    loop = results["sea"].case.joints[0].controller.torque
    sea = jl.thesis_actuator("sea")
    assert loop == jl.TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, 20.0)
    assert stiff["total_J"].iloc[1] != pytest.approx(base["total_J"].iloc[1], rel=1e-6)
    assert stiff["total_J"].iloc[0] == base["total_J"].iloc[0]  # the DD has no torque loop
    _, results = jl.compare_arm(kinds=kinds, options=opts, derivative="error")
    assert results["sea"].case.joints[0].controller.torque.derivative == "error"
    softer = jl.thesis_position_pd(alpha=10.0)
    _, results = jl.compare_arm(kinds=kinds, options=opts, position=softer)
    assert all(r.case.joints[0].controller.position == softer for r in results.values())
