"""Result objects (to_pandas, to_dict, plot), the option sets of jointlab.constants and
the thesis-number table."""

from __future__ import annotations

import dataclasses
import json
import typing

import numpy as np
import pytest

import jointlab as jl
from jointlab import cli, constants
from jointlab.design.leg import LegSummary, LegTuning
from jointlab.design.redundant import MAP_LEVELS, TorqueMap
from jointlab.thesis import numbers

SHORT = jl.SquatProfile(cycle=1.5, moves=(0.5,))


@pytest.fixture(autouse=True)
def _agg():
    matplotlib = pytest.importorskip("matplotlib")
    matplotlib.use("Agg")
    yield
    import matplotlib.pyplot as plt

    plt.close("all")


def test_every_option_set_is_a_literal_with_its_values():
    pairs = [
        (constants.ActuatorKind, constants.ACTUATOR_KINDS, ("dd", "qdd", "sea", "redundant")),
        (constants.JointName, constants.JOINT_NAMES, ("ankle", "knee", "hip")),
        (constants.Window, constants.WINDOWS, ("full", "steady")),
        (constants.LoadModel, constants.LOAD_MODELS, ("gravity", "point_mass")),
        (constants.LegKind, constants.LEG_KINDS, ("dd", "redundant")),
    ]
    for alias, values, expected in pairs:
        assert typing.get_origin(alias) is typing.Literal
        assert typing.get_args(alias) == values == expected
    # the old public names are the same objects
    assert jl.ActuatorKind is constants.ActuatorKind and jl.Window is constants.Window
    assert jl.LoadModel is constants.LoadModel and jl.Method is constants.Method
    assert set(constants.LEG_KINDS) <= set(constants.ACTUATOR_KINDS)
    assert set(constants.FAMILIES) <= set(constants.ACTUATOR_KINDS)


def test_the_checks_and_the_cli_read_the_option_sets():
    with pytest.raises(ValueError, match="dd, qdd, sea, redundant"):
        jl.thesis_actuator("bogus")  # type: ignore[call-overload]
    with pytest.raises(ValueError, match="load_model"):
        jl.Arm(load_model="bogus")  # type: ignore[arg-type]
    parser = cli.build_parser()
    for kind in constants.ACTUATOR_KINDS:
        assert parser.parse_args(["simulate", "arm", "--actuator", kind]).actuator == kind
    for kind in constants.LEG_KINDS:
        assert parser.parse_args(["tune", "leg", "--actuator", kind]).actuator == kind
    with pytest.raises(SystemExit):
        parser.parse_args(["tune", "leg", "--actuator", "qdd"])


def test_thesis_numbers_cite_their_tables_and_agree_with_each_other():
    assert numbers.THESIS_GAINS["position_kp"] == numbers.SEC_3_1["position_kp"] == 428.81
    assert numbers.SEC_3_1["alpha"] == jl.thesis.POSITION_ALPHA
    assert numbers.SEC_4_2_4["alpha"] == jl.thesis.TORQUE_ALPHA
    for kind, e in numbers.THESIS_ENERGY_4_5_S.items():
        assert e["total_J"] == pytest.approx(e["heat_J"] + e["friction_J"], abs=0.011), kind
    dd = numbers.THESIS_ENERGY_4_5_S["dd"]["total_J"]
    for kind, saved in numbers.TABLE_5_3_REDUCTION.items():
        total = numbers.THESIS_ENERGY_4_5_S[kind]["total_J"]
        assert 1 - total / dd == pytest.approx(saved, abs=1e-3), kind
    for t in numbers.THESIS_TABLE_6_2.values():
        assert sum(t["heat_J"]) + sum(t["friction_J"]) == pytest.approx(t["total_J"], abs=0.02)
    assert set(numbers.TABLE_6_1) == set(constants.LEG_KINDS)
    assert all(len(g) == len(constants.JOINT_NAMES) for g in numbers.TABLE_6_1.values())


def _map() -> TorqueMap:
    f = np.array([0.1, 1.0, 10.0])
    a = np.array([5.0, 20.0])
    err = np.linspace(0.0, 0.2, 12).reshape(2, 2, 3)
    return TorqueMap(f, a, np.array([1.0, 3.0]), err, saturate=False)


def test_torque_map_to_dict_is_the_json_of_the_map_command():
    m = _map()
    d = m.to_dict()
    assert d["frequencies_Hz"] == [0.1, 1.0, 10.0] and d["cutoffs_Hz"] == [1.0, 3.0]
    assert d["saturate"] is False and np.array_equal(d["error"], m.error)
    assert list(d["area_below"]) == [f"{lv:g}" for lv in MAP_LEVELS]
    assert d["area_below"]["0.05"] == m.area_below(0.05).tolist()
    json.dumps(d, allow_nan=False)
    frame = m.to_pandas()
    assert len(frame) == m.error.size
    assert m.plot().axes  # a figure, drawn by jointlab.plotting
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.saturate = True  # type: ignore[misc]


def test_leg_summary_and_tuning_are_result_objects():
    case = jl.thesis.leg_case("dd", profile=SHORT)
    batch = jl.simulate_leg(case)
    summary = jl.leg_summary(batch)
    assert isinstance(summary, LegSummary)
    d = summary.to_dict()
    assert list(d) == ["status", "message", "joints", "energy", "feasible", "duration_s"]
    assert [j["joint"] for j in d["joints"]] == list(constants.JOINT_NAMES)
    assert d["energy"]["heat_J"] == pytest.approx(batch.heat("full")[0].sum())
    frame = summary.to_pandas()
    assert list(frame["joint"]) == list(constants.JOINT_NAMES) and "motors" not in frame
    assert frame["heat_J"].sum() == pytest.approx(summary.energy["heat_J"])
    json.dumps(d, allow_nan=False)
    assert summary.plot().axes

    # tolerance 1: any improvement is "marginal", so the first α of the grid is chosen
    tuning = jl.tune_leg("dd", (6.1, 8.1), profile=SHORT, tolerance=1.0)
    assert isinstance(tuning, LegTuning) and tuning.alphas == (6.1, 6.1, 6.1)
    assert tuning.tolerance == 1.0
    td = tuning.to_dict()
    assert td["alphas"] == list(tuning.alphas) and len(td["sweeps"]) == 3
    assert [g["joint"] for g in td["gains"]] == list(constants.JOINT_NAMES)
    frame = tuning.to_pandas()
    assert sorted(set(frame["step"])) == [1, 2, 3] and len(frame) == 6
    json.dumps(td, allow_nan=False)
    assert len(tuning.plot().axes) == 3
