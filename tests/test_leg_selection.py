"""Per-joint selection for the leg (thesis Sec. 7.3, future work 1).

Leg simulations are slow, so everything here runs on a short squat: one 2-s cycle with
0.6-s moves.  One selection over the whole thesis catalogue (64 QDDs × 968 SEAs × 5
cutoffs per joint) is shared by the tests that need a simulated leg.
"""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

import jointlab as jl
from jointlab import cli
from jointlab.constants import JOINT_NAMES
from jointlab.design.leg_screen import (
    LEG_SELECTION_CUTOFFS,
    JointLoad,
    _lowpass,
    joint_loads,
    screen_joint,
)
from jointlab.design.leg_selection import (
    LEG_MASS_LIMIT,
    LEG_SELECTION_WEIGHTS,
    thesis_joint_design,
    thesis_leg_candidates,
)
from jointlab.design.selection import normalise, weighted_total
from jointlab.thesis.leg import LEG_CUTOFFS, leg_case
from jointlab.thesis.numbers import THESIS_TABLE_6_2

SHORT = jl.SquatProfile(cycle=2.0, moves=(0.6,))
_THESIS = thesis_joint_design(1.0)
SCREEN_TOLERANCE = 0.10
"""Screen against the closed loop, per joint, relative: heat and friction (measured on
this profile: within 6.4 % for heat and 4.4 % for friction; the 13.5-s squat within
7 % and 3.7 %)."""


@pytest.fixture(scope="module")
def selection():
    return jl.select_leg(profile=SHORT)


def test_lowpass_is_exact_for_piecewise_linear_input():
    from scipy import signal

    t = np.linspace(0.0, 1.0, 201)
    x = np.interp(t, [0.0, 0.3, 0.6, 1.0], [2.0, 5.0, -1.0, 0.5])
    w = 2 * math.pi * 3.0
    expected = signal.lsim(signal.lti([w], [1.0, w]), x, t)[1]
    np.testing.assert_allclose(_lowpass(x, t[1] - t[0], w), expected, atol=1e-9)


def test_screen_of_a_static_load_matches_the_analytic_split():
    # constant link torque, no motion: z = τ (1 − e^{−ωt}), τ_q = τ e^{−ωt} / n, the SEA
    # motor holds z / n at rest (no friction, no speed)
    t = np.linspace(0.0, 2.0, 2001)
    zero = np.zeros_like(t)
    tau = 4.0
    load = JointLoad("knee", t, zero, zero, zero, zero, zero + tau, zero, (0.0, 0.0, 0.0))
    design = thesis_joint_design(1.0)
    row = screen_joint(load, [design.qdd], [design.sea], [1.0]).iloc[0]
    w, n_q, n_s = 2 * math.pi, design.qdd.gearhead.ratio, design.sea.gearhead.ratio
    mq, ms = design.qdd.motor, design.sea.motor
    qdd_heat = mq.winding_resistance / mq.torque_constant**2 * (tau / n_q) ** 2
    qdd_heat *= (1 - math.exp(-2 * w * t[-1])) / (2 * w)
    # the screen integrates by the trapezoidal rule: error (2ωh)² / 12 = 1.3e-5 here
    assert row["qdd_heat_J"] == pytest.approx(qdd_heat, rel=5e-5)
    assert row["qdd_friction_J"] == 0.0
    assert row["qdd_peak_torque_Nm"] == pytest.approx(tau / n_q)
    z = tau * (1 - np.exp(-w * t))
    zdot = w * (tau - z)
    k = design.sea.series_spring.stiffness
    drive = design.sea.elastic
    # τ_s = J θ̈ + B θ̇ + z / n with θ = n z / k
    tau_s = drive.inertia * n_s * (-w * zdot) / k + drive.damping * n_s * zdot / k + z / n_s
    sea_heat = ms.winding_resistance / ms.torque_constant**2 * np.trapezoid(tau_s**2, t)
    assert row["sea_heat_J"] == pytest.approx(sea_heat, rel=1e-6)
    assert row["sea_peak_speed_rad_s"] == pytest.approx(n_s * w * tau / k, rel=1e-9)


def test_per_joint_case_with_the_thesis_design_is_the_one_design_leg():
    designs = [thesis_joint_design(c) for c in LEG_CUTOFFS]
    mine = jl.per_joint_leg_case(designs, profile=SHORT)
    ref = leg_case("redundant", profile=SHORT)
    assert mine.robot == ref.robot
    assert mine.joints == ref.joints


def test_per_joint_case_puts_each_actuator_and_its_mass_on_its_joint(catalog):
    light = jl.JointDesign(
        jl.QuasiDirectDrive(catalog.motor("M4.1-1"), catalog.gearhead("G4.1-1")),
        jl.SeriesElastic(
            catalog.motor("M4.6-1"), catalog.gearhead("G4.4-1"), catalog.spring("S4.4-1")
        ),
        2.0,
    )
    heavy = thesis_joint_design(5.0)
    case = jl.per_joint_leg_case([heavy, light, heavy], profile=SHORT)
    assert case.robot.joint_masses == (0.0, light.mass, heavy.mass)
    assert case.joints[1].actuator == light.actuator
    assert [j.controller.split.cutoff_hz for j in case.joints] == [5.0, 2.0, 5.0]


@pytest.mark.slow
def test_screen_agrees_with_the_closed_loop_for_the_thesis_design(selection):
    sim = selection.summaries()["one_design"]
    for j, joint in enumerate(JOINT_NAMES):
        screen = selection.screen_one_design[joint]
        simulated = sim["joints"][j]
        assert screen["heat_J"] == pytest.approx(simulated["heat_J"], rel=SCREEN_TOLERANCE)
        assert screen["friction_J"] == pytest.approx(simulated["friction_J"], rel=SCREEN_TOLERANCE)


@pytest.mark.slow
def test_chosen_designs_are_feasible_in_the_full_simulation(selection):
    assert selection.designs is not None
    s = selection.summaries()["per_joint"]
    assert s["status"] == "ok"
    assert s["feasible"]
    assert all(joint["feasible"] for joint in s["joints"])
    assert all(d.mass <= LEG_MASS_LIMIT for d in selection.designs)
    # the chosen rows are feasible in the screen too, and the screen was honest there
    for j, joint in enumerate(JOINT_NAMES):
        row = selection.chosen_row(joint)
        assert row["feasible"]
        assert row["heat_J"] == pytest.approx(s["joints"][j]["heat_J"], rel=SCREEN_TOLERANCE)


@pytest.mark.slow
def test_per_joint_losses_come_from_the_simulation(selection):
    table = selection.to_pandas()
    mine = table[table["design"] == "per_joint"].set_index("joint")
    batch = selection.batch
    heat = batch.heat("full")[1]
    friction = batch.friction("full")[1]
    assert mine.loc["total", "heat_J"] == pytest.approx(heat.sum(), rel=1e-12)
    assert mine.loc["total", "loss_J"] == pytest.approx(heat.sum() + friction.sum(), rel=1e-12)
    for j, joint in enumerate(JOINT_NAMES):
        motors = [m for m, name in enumerate(batch.motor_names) if name.endswith(str(j + 1))]
        assert mine.loc[joint, "heat_J"] == pytest.approx(heat[motors].sum(), rel=1e-12)
        # the screen's estimate is reported beside it, and is a different number
        assert mine.loc[joint, "screen_heat_J"] != mine.loc[joint, "heat_J"]
    # no Table 6.2 rows on a profile that is not the thesis's
    assert "table_6_2" not in set(table["design"])


@pytest.mark.slow
def test_selection_ranks_by_normalised_weighted_costs(selection):
    table = selection.rankings["knee"]
    assert len(table) == 64 * 968 * len(LEG_SELECTION_CUTOFFS)
    assert (np.diff(table["total"].to_numpy()) >= 0).all()
    costs = table[["E1", "E2", "E3", "E4"]].to_numpy()
    expected = weighted_total(normalise(costs), selection.weights)
    np.testing.assert_allclose(table["total"].to_numpy(), expected, rtol=1e-12)
    assert table["loss_J"].to_numpy() == pytest.approx(
        (table["heat_J"] + table["friction_J"]).to_numpy()
    )


@pytest.mark.slow
def test_cli_json_schema_and_out_files(tmp_path, monkeypatch, capsys):
    import jointlab.cli.select as select_command

    monkeypatch.setattr(select_command, "squat_profile", lambda speed: SHORT)  # keep it short
    out = tmp_path / "sel"
    code = cli.main(["select", "leg", "--cutoffs", "1,5", "--json", "--out", str(out)])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    assert data["outcome"] == "chosen"
    assert data["weights"] == list(LEG_SELECTION_WEIGHTS)
    assert data["cutoff_candidates_Hz"] == [[1.0, 5.0]] * 3
    assert data["mass_limit_kg"] == LEG_MASS_LIMIT
    assert [c["name"] for c in data["costs"]] == ["E1", "E2", "E3", "E4"]
    assert set(data["energy"]) == {"one_design", "per_joint"}
    assert set(data["energy"]["per_joint"]) == {
        "heat_J",
        "friction_J",
        "total_J",
        "supply_J",
        "supply_no_regen_J",
    }
    assert data["feasible"] == {"one_design": True, "per_joint": True}
    assert data["thesis_total_J"] is None
    assert [j["joint"] for j in data["joints"]] == ["ankle", "knee", "hip"]
    for j in data["joints"]:
        assert j["chosen"]["cutoff_Hz"] in (1.0, 5.0)
        assert {"qdd_motor_id", "sea_gearhead_id", "spring_id", "mass_kg", "rank"} <= set(
            j["chosen"]
        )
        assert set(j["screen"]) == {"heat_J", "friction_J"}
        assert {"heat_J", "friction_J", "feasible", "motors"} <= set(j["per_joint"])
        assert len(j["top"]) == 10
    names = sorted(p.name for p in out.iterdir())
    assert names == [
        "leg_comparison.csv",
        "leg_selection.json",
        "leg_selection.png",
        "ranking_ankle.csv",
        "ranking_hip.csv",
        "ranking_knee.csv",
    ]
    assert json.loads((out / "leg_selection.json").read_text())["outcome"] == "chosen"


@pytest.mark.parametrize(
    ("argv", "name"),
    [
        (["--cutoffs", "1,2/3"], "--cutoffs"),
        (["--cutoffs", "1,-2"], "--cutoffs"),
        (["--weights", "0.3,0.2,0.5"], "--weights"),
        (["--weights", "0,0,0,0"], "--weights"),
        (["--mass-limit", "heavy"], "--mass-limit"),
    ],
)
def test_cli_rejects_bad_input_naming_the_option(tmp_path, capsys, argv, name):
    out = tmp_path / "never"
    assert cli.main(["select", "leg", *argv, "--out", str(out)]) == 2
    assert name in capsys.readouterr().err
    assert not out.exists()  # nothing written


@pytest.mark.parametrize(
    ("call", "name"),
    [
        (lambda: jl.select_leg(cutoffs=[[1.0], [2.0]]), "cutoffs"),
        (lambda: jl.select_leg(cutoffs=[]), "cutoffs"),
        (lambda: jl.select_leg(weights=(1.0, 1.0)), "weights"),
        (lambda: jl.select_leg(mass_limit=-1.0), "mass_limit"),
        (lambda: jl.select_leg(alphas=(7.1, 7.1)), "alphas"),
        (lambda: jl.select_leg(one_design_cutoffs=(1.0, 1.0)), "one_design_cutoffs"),
        (lambda: jl.per_joint_leg_case([thesis_joint_design(1.0)] * 2), "designs"),
        (lambda: joint_loads(SHORT, (0.0, 1.0)), "joint_masses"),
        (lambda: joint_loads(SHORT, bandwidths=(1.0, -1.0, 1.0)), "bandwidths"),
        (lambda: jl.JointDesign(_THESIS.qdd, _THESIS.sea, 0.0), "cutoff_hz"),
    ],
)
def test_library_rejects_bad_input_naming_the_argument(call, name):
    with pytest.raises(ValueError, match=name):
        call()


def test_nothing_feasible_is_reported_not_raised():
    qdds, seas = thesis_leg_candidates()
    result = jl.select_leg(qdds[:2], seas[:3], profile=SHORT, mass_limit=0.3, simulate_legs=False)
    assert result.designs is None
    assert "no feasible candidate at the hip" in result.reason
    assert "mass 30 of 30" in result.reason  # 2 QDDs × 3 SEAs × 5 cutoffs
    data = result.to_dict()
    assert data["outcome"] == "none_feasible"
    assert [j["chosen"] for j in data["joints"]] == [None, None, None]
    json.dumps(data)  # serialisable


def test_table_6_2_enters_only_as_the_reference_the_caller_passes(selection):
    """The library holds no thesis number: Table 6.2 is shown for the 13.5-s squat only,
    and only when the report or the CLI passes it in."""
    t62 = THESIS_TABLE_6_2["redundant"]
    assert "table_6_2" not in set(selection.to_pandas(t62)["design"])  # a short squat
    assert selection.to_dict(t62)["thesis_total_J"] is None
    full = dataclasses.replace(selection, profile=jl.SquatProfile())
    assert "table_6_2" not in set(full.to_pandas()["design"])
    assert full.to_dict()["thesis_total_J"] is None
    rows = full.to_pandas(t62).set_index(["design", "joint"]).loc["table_6_2"]
    assert rows.loc["knee", "heat_J"] == t62["heat_J"][1]
    assert rows.loc["total", "loss_J"] == pytest.approx(t62["total_J"], abs=0.02)
    data = full.to_dict(t62)
    assert data["thesis_total_J"] == t62["total_J"]
    assert data["joints"][2]["table_6_2"] == {"heat_J": 29.96, "friction_J": 2.62}
