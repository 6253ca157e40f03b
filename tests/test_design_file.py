"""Designs by name (models/design_file.py) and duty cycles (design/duty.py)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.components.mgdb import load_mgdb
from jointlab.design.duty import combine_frames, combine_summaries, task_options
from jointlab.design.selection import select_qdd
from jointlab.errors import ConfigError, ParameterError, TaskError, UnknownComponentError
from jointlab.models.arm import Arm
from jointlab.models.design_file import (
    DEFAULT_CUTOFF_HZ,
    DEFAULT_GAINS_MOTOR,
    DEFAULT_POSITION_ALPHA,
    DEFAULT_TORQUE_ALPHA,
    DesignSpec,
    design_actuator,
    design_case,
    design_joint,
    design_position,
    gains_motor,
    load_design,
)
from jointlab.models.references import Sinusoid
from jointlab.models.task import DutyCycle, Task
from jointlab.sim.simulate import SimOptions
from jointlab.thesis import designs
from jointlab.thesis.designs import thesis_actuator, thesis_joint, thesis_position_pd
from jointlab.thesis.leg import thesis_leg

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
THESIS_PARTS = {
    "dd": {"dd": {"motor": designs.DD_MOTOR}},
    "qdd": {"qdd": {"motor": designs.QDD_MOTOR, "gearhead": designs.QDD_GEARHEAD}},
    "sea": {
        "sea": {
            "motor": designs.SEA_MOTOR,
            "gearhead": designs.SEA_GEARHEAD,
            "spring": designs.SEA_SPRING,
        }
    },
}
THESIS_PARTS["redundant"] = THESIS_PARTS["qdd"] | THESIS_PARTS["sea"]


def write(tmp_path: Path, text: str, name: str = "design.toml") -> Path:
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    return path


def test_defaults_are_the_thesis_constants():
    assert DEFAULT_POSITION_ALPHA == designs.POSITION_ALPHA
    assert DEFAULT_TORQUE_ALPHA == designs.TORQUE_ALPHA
    assert DEFAULT_CUTOFF_HZ == designs.CUTOFF_HZ
    assert DEFAULT_GAINS_MOTOR == designs.DD_MOTOR


def test_example_is_the_thesis_qdd():
    spec = load_design(EXAMPLES / "design_qdd.toml")
    assert spec.actuator == "qdd"
    assert spec.parts == {"qdd": {"motor": "M4.1-5", "gearhead": "G4.1-3"}}
    assert design_actuator(spec) == thesis_actuator("qdd")
    assert thesis_catalog().motor("M4.1-5").name.startswith("EC 45 flat 120 W")
    assert "6:1" in thesis_catalog().gearhead("G4.1-3").name


@pytest.mark.parametrize("kind", ["dd", "qdd", "sea", "redundant"])
def test_thesis_parts_compose_the_thesis_joint(kind):
    spec = DesignSpec(kind, THESIS_PARTS[kind])
    assert design_joint(spec) == thesis_joint(kind)


def test_position_gains_are_pole_placement_on_the_dd_arm():
    arm = Arm(link_mass=2.0, link_inertia=0.1, com_distance=0.2, length=0.4)
    spec = DesignSpec("qdd", THESIS_PARTS["qdd"], position_alpha=9.0)
    assert design_position(spec, arm) == thesis_position_pd(arm, alpha=9.0)
    # a dd design places the gains for its own motor
    dd = DesignSpec("dd", {"dd": {"motor": "M4.1-5"}})
    assert gains_motor(dd).id == "M4.1-5"
    assert gains_motor(spec).id == designs.DD_MOTOR


def test_full_design_file_round_trip(tmp_path):
    path = write(
        tmp_path,
        'actuator = "redundant"\n[qdd]\nmotor = "M4.1-4"\ngearhead = "G4.1-2"\n'
        '[sea]\nmotor = "M4.3-1"\ngearhead = "G4.4-1"\nspring = "S4.4-10"\n'
        "[control]\nposition_alpha = 12\ntorque_alpha = 3.5\ncutoff_hz = 2.5\n"
        'torque_derivative = "error"\ngains_motor = "M3.1-1"\n',
    )
    spec = load_design(path)
    assert (spec.position_alpha, spec.torque_alpha, spec.cutoff_hz) == (12.0, 3.5, 2.5)
    joint = design_joint(spec)
    assert joint.actuator.rigid.gearhead.id == "G4.1-2"
    assert joint.controller.split.cutoff_hz == 2.5
    assert joint.controller.torque.derivative == "error"
    assert spec.to_dict()["parts"]["sea"]["spring"] == "S4.4-10"


DD = 'actuator = "dd"\n[dd]\nmotor = "M3.1-1"\n'
QDD = 'actuator = "qdd"\n[qdd]\nmotor = "M4.1-5"\n'
BAD_DESIGNS = [
    (QDD + 'gearhead = "G4.1-3"\ncolour = 1\n', "qdd.colour", "unknown key"),
    (DD + "colour = 1\n", "dd.colour", "unknown key"),
    ('colour = 1\nactuator = "dd"\n', "colour", "unknown key"),
    ('[qdd]\nmotor = "M4.1-5"\n', "actuator", "required key is missing"),
    ('actuator = "hydraulic"\n', "actuator", "must be one of dd, qdd, sea, redundant"),
    ('actuator = "qdd"\n', "qdd", "needs a [qdd] table"),
    (QDD, "qdd.gearhead", "required key is missing"),
    (QDD + 'gearhead = "G4.1-3"\nspring = "S4.4-1"\n', "qdd.spring", "unknown key"),
    ('actuator = "qdd"\n[qdd]\nmotor = 5\ngearhead = "G"\n', "qdd.motor", "must be an id"),
    (DD + '[sea]\nmotor = "x"\n', "sea", "has no [sea] drive"),
    (DD + '[control]\nposition_alpha = "fast"\n', "control.position_alpha", "must be a number"),
    (DD + "[control]\ntorque_alpha = 0.5\n", "control.torque_alpha", "must be a number > 1"),
    (DD + "[control]\ncutoff_hz = -1\n", "control.cutoff_hz", "> 0"),
    (DD + '[control]\ntorque_derivative = "x"\n', "control.torque_derivative", "measured, error"),
    (DD + "[control]\ngain = 1\n", "control.gain", "unknown key"),
    ('actuator = "dd"\ndd = 3\n', "dd", "must be a table"),
]


@pytest.mark.parametrize(("text", "key", "problem"), BAD_DESIGNS)
def test_bad_design_names_file_and_key(tmp_path, text, key, problem):
    path = write(tmp_path, text)
    with pytest.raises(ConfigError) as error:
        load_design(path)
    assert error.value.path == str(path) and error.value.key == key
    assert str(path) in str(error.value) and f"key '{key}'" in str(error.value)
    assert problem in str(error.value)


def test_unreadable_files_name_the_file(tmp_path):
    for name, data in (("bad.toml", b'actuator = "qdd\n'), ("latin.toml", b"actuator = '\xe9'\n")):
        path = tmp_path / name
        path.write_bytes(data)
        with pytest.raises(ConfigError, match=str(path)):
            load_design(path)
    with pytest.raises(ConfigError, match="cannot read file"):
        load_design(tmp_path / "missing.toml")


def test_unknown_id_names_key_and_lists_the_closest(tmp_path):
    path = write(tmp_path, 'actuator = "qdd"\n[qdd]\nmotor = "M4.1-9"\ngearhead = "G4.1-3"\n')
    with pytest.raises(UnknownComponentError) as error:
        design_actuator(load_design(path))
    message = str(error.value)
    assert f"{path}, key 'qdd.motor'" in message
    assert "no motor with id 'M4.1-9'" in message and "closest valid ids: M4.1-" in message
    assert len(message.split("closest valid ids: ")[1].split(", ")) == 5  # not all 18 motors


def test_mgdb_ids_compatibility_and_gains_fallback(tmp_path):
    catalog = load_mgdb("tmotor").catalog
    ok = DesignSpec("qdd", {"qdd": {"motor": "TM_AK_60_6", "gearhead": "TM_AK_60_6_GB"}})
    assert design_actuator(ok, catalog).rigid.gearhead.id == "TM_AK_60_6_GB"
    # the thesis's DD motor for the gains comes from the thesis catalogue
    assert gains_motor(ok, catalog).id == designs.DD_MOTOR
    bad = DesignSpec("qdd", {"qdd": {"motor": "TM_AK_60_6", "gearhead": "TM_AK_80_6_GB"}})
    with pytest.raises(ConfigError, match="does not fit motor 'TM_AK_60_6'.*TM_AK_60_6_GB"):
        design_actuator(bad, catalog)
    typo = DesignSpec("dd", {"dd": {"motor": "TM_G40_KV07"}})
    with pytest.raises(UnknownComponentError, match="TM_G40_KV070"):
        design_actuator(typo, catalog)


def test_design_case_on_a_chain_needs_gains():
    spec = DesignSpec("dd", THESIS_PARTS["dd"])
    with pytest.raises(ParameterError, match="position"):
        design_case(spec, robot=thesis_leg())
    gains = thesis_position_pd()
    case = design_case(spec, robot=thesis_leg(), position=gains)
    assert len(case.joints) == 3 and case.joints[2].controller.position == gains


def test_design_case_drops_the_load_from_the_gains_only():
    arm = Arm(load_mass=0.5)
    case = design_case(DesignSpec("qdd", THESIS_PARTS["qdd"]), robot=arm)
    assert case.robot.load_mass == 0.5
    assert case.joints[0].controller.position == thesis_position_pd(Arm())


# --- duty cycles -----------------------------------------------------------------------


def _task(kind: str = "angle", duration: float = 1.0) -> Task:
    t = np.linspace(0.0, duration, 201)
    return Task(t, 0.5 * np.sin(2 * math.pi * t), kind=kind, source=f"{kind}.csv")


def test_task_options():
    angle = task_options(_task(), steady_from=0.2)
    assert (angle.duration, angle.initial_angle, angle.demand) == (1.0, "reference", "position")
    torque = task_options(_task("torque"), steady_from=0.2, duration=0.5)
    assert (torque.duration, torque.initial_angle, torque.demand) == (0.5, 0.0, "torque")
    kept = task_options(_task(), base=SimOptions(method="rk4"))
    assert kept.method == "rk4"
    with pytest.raises(ParameterError, match="angle.csv"):
        task_options(_task(), steady_from=1.0)


def test_combine_summaries_weights_peaks_and_flags():
    a = {"status": "ok", "energy": {"heat_J": 1.0}, "motors": [{"peak_torque_Nm": 2.0,
         "stall_torque_Nm": 5.0, "feasible": True}], "phase_lag_s": None}  # fmt: skip
    b = {"status": "diverged", "energy": {"heat_J": 3.0}, "motors": [{"peak_torque_Nm": 1.0,
         "stall_torque_Nm": 5.0, "feasible": False}], "phase_lag_s": 0.1}  # fmt: skip
    duty = DutyCycle((_task(), _task()), (1.0, 3.0))
    out = combine_summaries(duty, [a, b])
    assert out["energy"]["heat_J"] == pytest.approx(0.25 * 1 + 0.75 * 3)
    assert out["motors"][0] == {"peak_torque_Nm": 2.0, "stall_torque_Nm": 5.0, "feasible": False}
    assert out["status"] == "diverged" and out["phase_lag_s"] is None
    assert combine_summaries([1, 3], [a, b]) == out
    with pytest.raises(ValueError, match="2 results need 2 weights"):
        combine_summaries([1.0], [a, b])


def test_combine_frames():
    f1 = pd.DataFrame({"alpha": [2.0, 3.0], "rms": [1.0, 2.0], "status": ["ok", "ok"]})
    f2 = pd.DataFrame({"alpha": [2.0, 3.0], "rms": [3.0, 4.0], "status": ["ok", "diverged"]})
    out = combine_frames([1, 1], [f1, f2], ["rms"])
    assert list(out["rms"]) == [2.0, 3.0] and list(out["status"]) == ["ok", "diverged"]
    assert list(out["alpha"]) == [2.0, 3.0]


def test_select_qdd_candidates_are_the_compatible_pairs():
    c = thesis_catalog().from_table("4.1")
    motors, gearheads = c.motors[:2], c.gearheads[:2]
    pairs = frozenset({(motors[0].id, gearheads[1].id), (motors[1].id, gearheads[0].id)})
    options = SimOptions(duration=0.6, steady_from=0.1)
    result = select_qdd(motors, gearheads, options=options, compatible=pairs)
    got = {(r["motor_id"], r["gearhead_id"]) for r in result.table.to_dict("records")}
    assert got == set(pairs)
    assert list(Catalog(motors, gearheads, compatible=pairs).pairs()) == [
        (motors[0], gearheads[1]),
        (motors[1], gearheads[0]),
    ]
    with pytest.raises(ValueError, match="no compatible"):
        select_qdd(motors, gearheads, options=options, compatible=frozenset())


def test_select_qdd_duty_cycle_is_the_weighted_sum():
    c = thesis_catalog().from_table("4.1")
    motors, gearheads = c.motors[4:5], c.gearheads[1:3]
    slow, fast = _task(duration=0.6), Task(
        np.linspace(0, 0.6, 121), 0.3 * np.sin(6 * math.pi * np.linspace(0, 0.6, 121)),
        source="fast.csv",
    )  # fmt: skip
    options = SimOptions(duration=0.6, steady_from=0.1)
    one = [
        select_qdd(motors, gearheads, reference=t, options=task_options(t, steady_from=0.1))
        for t in (slow, fast)
    ]
    both = select_qdd(
        motors, gearheads, options=options, duty=DutyCycle((slow, fast), (0.25, 0.75))
    )
    key = ["motor_id", "gearhead_id"]
    tables = [r.table.set_index(key).sort_index() for r in (*one, both)]
    for cost in ("E2", "E3"):
        expected = 0.25 * tables[0][cost] + 0.75 * tables[1][cost]
        np.testing.assert_allclose(tables[2][cost], expected, rtol=1e-12)
    np.testing.assert_allclose(tables[2]["E1"], tables[0]["E1"])


def test_task_error_still_names_row_and_column(tmp_path):
    path = tmp_path / "t.csv"
    path.write_text("t,q\n0,0\n0.1,x\n")
    from jointlab.models.task import load_task

    with pytest.raises(TaskError, match=r"t.csv, row 3, column 'q'"):
        load_task(path)


def test_sinusoid_reference_untouched():
    spec = DesignSpec("qdd", THESIS_PARTS["qdd"])
    assert design_case(spec).reference == Sinusoid(math.pi / 2, 2.0)
