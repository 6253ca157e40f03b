"""The selections' batched rows (one pass per check over the batch) against the
per-candidate path they replace: each case's FeasibilityReport and ranking_columns."""

import math
from dataclasses import replace

import numpy as np
import pandas as pd
import pytest

import jointlab as jl
from jointlab.design.selection import ranking_arrays
from jointlab.sim.feasibility import batch_violations
from jointlab.thesis.designs import thesis_position_pd

SHORT = jl.SimOptions(duration=1.0, steady_from=0.5, record=False)
ROW_KEYS = ("rms_torque_Nm", "continuous_torque_Nm", "supply_J", "supply_no_regen_J")


def _same(a, b) -> bool:
    """Equal, None, NaN and <NA> (a missing value) counting as equal to each other."""

    def missing(x) -> bool:
        return x is None or x is pd.NA or (isinstance(x, float) and math.isnan(x))

    return missing(a) and missing(b) if missing(a) or missing(b) else a == b


def ranking_columns(batch, index, window="steady"):
    """One candidate's ranking columns read the per-candidate way (the oracle of
    ranking_arrays): its own result's per-cycle supply and the batch's columns at row
    `index`."""
    per_cycle = batch[index].per_cycle()["supply_per_cycle_J"]
    rated = float(batch.continuous_torque[index, 0])
    return {
        "rms_torque_Nm": float(batch.rms_torque("steady")[index, 0]),
        "continuous_torque_Nm": rated if math.isfinite(rated) else math.nan,
        "supply_J": float(batch.supply(window)[index].sum()),
        "supply_no_regen_J": float(batch.supply_no_regen(window)[index].sum()),
        "supply_per_cycle_J": math.nan if per_cycle is None else per_cycle,
    }


def _per_candidate_rows(result, mass_limit, window="steady"):
    """Re-simulate the table's cases as one batch and read each row the old way."""
    batch = jl.simulate(list(result.cases), result.options)
    return batch, [
        (batch.feasibility(i, mass_limit), ranking_columns(batch, i, window))
        for i in range(len(batch))
    ]


def _assert_rows_match(result, mass_limit, window="steady"):
    batch, expected = _per_candidate_rows(result, mass_limit, window)
    rows = result.table.to_dict("records")
    for i, (row, (report, cols)) in enumerate(zip(rows, expected, strict=True)):
        assert row["violated"] == report.violations, i
        assert bool(row["feasible"]) is report.feasible, i
        for key in (*ROW_KEYS, "supply_per_cycle_J"):
            assert _same(row[key], cols[key]), (i, key, row[key], cols[key])
        actuator = result.cases[i].joints[0].actuator
        assert row["mass_kg"] == actuator.mass
        assert row["stall_torque_Nm"] == actuator.motor.stall_torque
        assert row["no_load_speed_rad_s"] == actuator.motor.no_load_speed
    return batch, rows


def test_select_qdd_rows_are_the_reports_on_a_mixed_batch():
    cat = jl.synthetic_catalog(6, 5, seed=3)
    first = jl.select_qdd(cat.motors, cat.gearheads, options=SHORT)
    budget = float(np.median(first.table["mass_kg"]))
    result = jl.select_qdd(cat.motors, cat.gearheads, options=SHORT, mass_limit=budget)
    _, rows = _assert_rows_match(result, budget)
    violated = [r["violated"] for r in rows]
    assert any(not v for v in violated) and any(violated)  # feasible and infeasible
    assert any(len(v) >= 2 for v in violated)  # several failing checks on one row
    assert {v.split(":")[0] for vs in violated for v in vs} >= {"mass", "qdd speed"}


def test_select_qdd_rows_with_diverged_candidates():
    cat = jl.synthetic_catalog(6, 5, seed=3)
    unstable = jl.PositionPD(thesis_position_pd().kp, -1.0)  # negative damping
    result = jl.select_qdd(cat.motors, cat.gearheads, options=SHORT, position=unstable)
    _, rows = _assert_rows_match(result, None)
    diverged = [r for r in rows if _same(r["total"], None)]
    assert 0 < len(diverged) < len(rows)
    assert all(
        len(r["violated"]) == 1 and r["violated"][0].startswith("diverged: ") for r in diverged
    )


def test_select_sea_rows_are_the_motion_reports():
    cat = jl.synthetic_catalog(3, 3, 2, seed=1)
    first = jl.select_sea(cat.motors, cat.gearheads, cat.springs, options=SHORT)
    budget = float(np.median(first.table["mass_kg"]))
    result = jl.select_sea(
        cat.motors, cat.gearheads, cat.springs, options=SHORT, mass_limit=budget
    )
    # the motion test is result.options; SEA rows add only the other tests' divergence
    batch, rows = _assert_rows_match(result, budget)
    assert any(r["feasible"] for r in rows) and not all(r["feasible"] for r in rows)
    for i, row in enumerate(rows):
        assert row["spring_id"] == result.cases[i].joints[0].actuator.series_spring.id


def _mixed_batch(catalog):
    """Feasible, infeasible on several checks, and diverged cases, with three
    references (two periods, one without: a constant) and a real catalogue's limits."""
    from jointlab.components.mgdb import load_mgdb

    good = jl.thesis_case("qdd", catalog=catalog)
    joint = jl.Joint(jl.thesis_actuator("qdd", catalog), jl.JointController(jl.PositionPD(50, -5)))
    unstable = jl.Case(jl.Arm(), (joint,), good.reference)
    still = replace(good, reference=jl.Sinusoid(0.3, 0.0, 0.2))  # no period
    slow = replace(good, reference=jl.Sinusoid(0.5, 1.0))
    maxon = load_mgdb("maxon").catalog
    real = [
        replace(good, joints=(replace(good.joints[0], actuator=jl.QuasiDirectDrive(m, g)),))
        for m, g in list(maxon.pairs())[::2000][:6]
    ]
    return [good, unstable, still, *real, unstable, slow, good]


@pytest.mark.parametrize(
    "physics",
    [jl.Physics(), jl.Physics(thermal=True, voltage_envelope=True, missing="fail")],
    ids=["thesis", "thermal-envelope"],
)
def test_batch_violations_are_the_reports(catalog, physics):
    cases = [replace(c, physics=physics) for c in _mixed_batch(catalog)]
    batch = jl.simulate(cases, SHORT)
    budget = 0.5 * float(np.median([c.joints[0].actuator.mass for c in cases]))
    found = {}
    for mass_budget in (None, budget):
        found[mass_budget] = batch_violations(
            batch.checks(mass_budget), batch.status, batch.message
        )
        reports = [batch.feasibility(i, mass_budget) for i in range(len(batch))]
        assert found[mass_budget] == [r.violations for r in reports]
        assert [not v for v in found[mass_budget]] == [r.feasible for r in reports]
    assert list(batch.status).count("diverged") == 2
    assert any(len(v) >= 3 for v in found[None])  # a real motor breaking several limits
    strict = physics.missing == "fail"  # the thesis motor has no thermal data: fails
    assert (found[None][0] == []) is not strict
    assert any(v.startswith("thermal design failed") for v in found[None][0]) is strict
    assert any(v.startswith("mass: ") for v in found[budget][0])


def test_a_report_message_is_the_batched_message(catalog):
    batch = jl.simulate(_mixed_batch(catalog), SHORT)
    kinds = set()
    for check in batch.checks(0.1):
        index, column = np.indices(check.passed.shape).reshape(2, -1)
        records = [check.record(i, m) for i, m in zip(index, column, strict=True)]
        assert check.messages(index, column) == [r.message for r in records]
        kinds |= {(r.ran, r.passed) for r in records}
    assert kinds == {(False, True), (False, False), (True, True), (True, False)}


def test_ranking_arrays_row_is_ranking_columns(catalog):
    batch = jl.simulate(_mixed_batch(catalog), SHORT)
    for window in ("steady", "full"):
        arrays = ranking_arrays(batch, window)
        for i in range(len(batch)):
            cols = ranking_columns(batch, i, window)
            assert set(arrays) == set(cols)
            for key, value in cols.items():
                assert _same(float(arrays[key][i]), value), (window, i, key)
    periodic = ranking_arrays(batch)["supply_per_cycle_J"]
    assert np.isfinite(periodic[[0, -2, -1]]).all() and np.isnan(periodic[[1, 2]]).all()
    assert periodic[-2] != periodic[-1]  # one period per reference


def test_drive_table_reads_each_drive(catalog):
    """DriveTable.of reads each motor and gearhead once; every cell is still its own
    drive's datum (DD without a gearhead, QDD, SEA, QDD+SEA, real Maxon parts)."""
    from jointlab.sim.feasibility import DriveTable

    cases = _mixed_batch(catalog)
    for kinds in (("dd", "qdd"), ("sea",), ("redundant",)):
        table_cases = [jl.thesis_case(k, catalog=catalog) for k in kinds]
        table = DriveTable.of(table_cases * 2)
        for i, case in enumerate(table_cases * 2):
            for k, (_, d) in enumerate(case.motors):
                assert table.kt[i, k] == d.motor.torque_constant
                assert table.damping[i, k] == d.damping and table.ratio[i, k] == d.ratio
                assert table.has_gearbox[i, k] == (d.gearhead is not None)
    table = DriveTable.of(cases)
    for i, case in enumerate(cases):
        (_, d), m, g = case.motors[0], case.motors[0][1].motor, case.motors[0][1].gearhead
        expected = {
            "resistance": m.winding_resistance,
            "nominal_current": m.nominal_current,
            "intermittent_torque": m.max_intermittent_torque,
            "continuous_speed": m.max_continuous_speed,
            "rth2": m.thermal_resistance_housing_ambient,
            "gear_intermittent_torque": g.max_intermittent_torque,
        }
        for name, value in expected.items():
            assert _same(float(getattr(table, name)[i, 0]), value), (i, name)
    assert np.isfinite(table.nominal_current[3:]).any()  # the Maxon parts give limits
