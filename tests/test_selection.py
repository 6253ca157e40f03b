import numpy as np
import pytest

import jointlab as jl
from jointlab.design.selection import (
    normalise,
    select_qdd,
    select_sea,
    validate_weights,
    weighted_total,
)
from jointlab.thesis.numbers import TABLE_4_5, TABLE_4_7


def test_normalise_and_weight_hand_computed():
    costs = np.array([[2.0, 4.0, 10.0], [1.0, 8.0, 5.0], [4.0, 2.0, 20.0]])
    scaled = normalise(costs)  # each column divided by its minimum
    np.testing.assert_allclose(scaled, [[2, 2, 2], [1, 4, 1], [4, 1, 4]])
    np.testing.assert_allclose(
        weighted_total(scaled, [0.3, 0.2, 0.5]),
        [0.6 + 0.4 + 1.0, 0.3 + 0.8 + 0.5, 1.2 + 0.2 + 2.0],
    )
    np.testing.assert_allclose(normalise(costs, "max")[:, 0], [0.5, 0.25, 1.0])
    np.testing.assert_array_equal(normalise(costs, "none"), costs)


@pytest.mark.parametrize(
    ("weights", "words"),
    [
        ([0.3, 0.2], "needs 3 values, got 2"),
        ([0.3, -0.2, 0.5], "must not be negative"),
        ([0, 0, 0], "all zero"),
        ([0.3, float("nan"), 0.5], "finite"),
    ],
)
def test_bad_weights_are_rejected(weights, words):
    with pytest.raises(ValueError, match=words):
        validate_weights(weights, 3)


def test_normalising_by_a_zero_minimum_is_an_error():
    with pytest.raises(ValueError, match="cost E2 has min 0 over"):
        normalise(np.array([[1.0, 0.0], [2.0, 1.0]]))


@pytest.fixture(scope="module")
def qdd_selection():
    t41 = jl.thesis_catalog().from_table("4.1")
    return select_qdd(t41.motors, t41.gearheads)


def test_qdd_selection_tells_the_thesis_story(qdd_selection):
    """Fig. 4.2-4.3: the cheapest pair breaks its stall torque; the next one is chosen."""
    r = qdd_selection
    top = r.table.iloc[0]
    assert not top["feasible"] and top["violated"][0].startswith("qdd torque: peak")
    assert (r.chosen["motor_id"], r.chosen["gearhead_id"]) == ("M4.1-5", "G4.1-3")  # Table 4.2
    assert [row["rank"] for row in r.passed_over] == [1]
    assert len(r.table) == 64 and list(r.table["rank"]) == list(range(1, 65))
    assert (np.diff(r.table["total"].to_numpy(dtype=float)) >= 0).all()


def test_qdd_costs_are_the_definitions(qdd_selection, catalog):
    """E1 = n²(J_m + J_g); E2, E3 equal a one-at-a-time simulation of the same pair."""
    r = qdd_selection
    row = r.table[(r.table["motor_id"] == "M4.1-7") & (r.table["gearhead_id"] == "G4.1-4")]
    row = row.iloc[0]
    m, g = catalog.motor("M4.1-7"), catalog.gearhead("G4.1-4")
    assert row["E1"] == pytest.approx(12.0**2 * (m.rotor_inertia + g.inertia), rel=1e-12)
    case = r.cases[int(row["rank"]) - 1]
    one = jl.simulate(case, jl.SimOptions(record=False))
    assert row["E2"] == pytest.approx(one.friction()[0, 0], rel=1e-12)
    assert row["E3"] == pytest.approx(one.heat()[0, 0], rel=1e-12)
    assert row["W3E3"] == pytest.approx(0.5 * row["E3"] / r.table["E3"].min(), rel=1e-12)
    peak = one.peak_torque[0, 0]
    assert row["feasible"] == (peak <= m.stall_torque and one.peak_speed[0, 0] <= m.no_load_speed)


def test_mass_limit_and_no_feasible_outcome(catalog):
    t41 = catalog.from_table("4.1")
    few = (t41.motors[4], t41.motors[7]), (t41.gearheads[2], t41.gearheads[3])
    r = select_qdd(*few, mass_limit=0.45, options=jl.SimOptions(duration=1.0))
    heavy = r.table[r.table["mass_kg"] > 0.45]
    assert len(heavy) and all(any(v.startswith("mass:") for v in row) for row in heavy["violated"])
    none = select_qdd(*few, mass_limit=0.1, options=jl.SimOptions(duration=1.0))
    assert none.chosen is None and "no candidate is feasible" in none.reason
    assert "mass (4 of 4)" in none.reason
    assert none.to_dict()["outcome"] == "none_feasible"


@pytest.fixture(scope="module")
def sea_selection():
    cat = jl.thesis_catalog()
    t44 = cat.from_table("4.4")
    return select_sea([cat.motor("M4.3-1")], t44.gearheads, t44.springs)


@pytest.mark.slow
def test_sea_selection_against_the_thesis(sea_selection):
    """Table 4.5 chose n = 26, k = 910.  jointlab also picks n = 26 but k = 1000, because
    E1 falls monotonically with stiffness at fixed ratio while E3, E4 barely change; the
    thesis's pair ranks second, within 1.5 % of the best total (see docs/thesis.md)."""
    r = sea_selection
    t = r.table
    ratio, stiffness = TABLE_4_5["gear_ratio"], TABLE_4_5["stiffness_Nm_rad"]
    assert r.chosen["gear_ratio"] == ratio
    thesis = t[(t["gear_ratio"] == ratio) & (t["stiffness_Nm_rad"] == stiffness)].iloc[0]
    assert thesis["total"] <= 1.015 * r.chosen["total"]
    ratio26 = t[t["gear_ratio"] == ratio].sort_values("stiffness_Nm_rad")
    assert (np.diff(ratio26["E1"].to_numpy(dtype=float)) < 0).all()
    # Table 4.7, motor 6 (the Table 4.3 motor) at n = 26, k = 910
    e1, _, e3, e4 = TABLE_4_7[6]
    assert thesis["E1"] == pytest.approx(e1, rel=0.01)
    assert thesis["E4"] == pytest.approx(e4, rel=0.02)
    assert thesis["E3"] == pytest.approx(e3, rel=0.05)


@pytest.mark.slow
def test_sea_batched_costs_equal_one_at_a_time(sea_selection):
    r = sea_selection
    row = r.table.iloc[7]
    case = r.cases[7]
    opts = jl.SimOptions(record=False)
    tracking = jl.simulate(case, jl.SimOptions(record=False, locked_link=True))
    transparency = jl.simulate(case, jl.SimOptions(record=False, demand="zero"))
    motion = jl.simulate(case, opts)
    assert row["E1"] == pytest.approx(tracking.rms_torque_error("steady")[0, 0], rel=1e-12)
    assert row["E2"] == pytest.approx(transparency.rms_torque_error("steady")[0, 0], rel=1e-12)
    assert row["E3"] == pytest.approx(motion.friction()[0, 0], rel=1e-12)
    assert row["E4"] == pytest.approx(motion.heat()[0, 0], rel=1e-12)


def test_mass_budget_of_the_thesis_pair(catalog):
    from jointlab.design.selection import mass_budget

    budget = mass_budget(jl.thesis_actuator("qdd"), jl.thesis_actuator("sea"), 0.988)
    assert budget["pair_kg"] == pytest.approx(0.8842) and budget["within"]
    assert budget["margin_kg"] == pytest.approx(0.988 - 0.8842)
