"""The user's own task, robot, design and catalogue on the commands (issue 14 §1–3, 15 §1)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from jointlab.cli import main
from jointlab.models.arm import Arm
from jointlab.models.design_file import DesignSpec, design_case, load_design
from jointlab.models.task import load_task
from jointlab.sim.simulate import SimOptions, simulate
from jointlab.thesis.designs import thesis_case

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
TASK = str(EXAMPLES / "task_sinusoid.csv")
ARM = str(EXAMPLES / "arm.toml")
LEG = str(EXAMPLES / "leg.toml")
QDD = str(EXAMPLES / "design_qdd.toml")
SQUAT_START = (1.15965846, 0.82227572, -0.41113786)  # the squat's first posture [rad]


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def user_error(capsys, *argv) -> str:
    """A user mistake: exit 2, nothing on stdout, one message and no traceback."""
    code, out, err = run(capsys, *argv)
    assert code == 2, err
    assert out == "" and "Traceback" not in err and err.startswith("jointlab: error:")
    return err


def sine_task(tmp_path: Path, name: str, amplitude: float, freq: float, duration: float = 1.0):
    """A short angle task: q = A sin 2πft at 200 Hz."""
    t = np.linspace(0.0, duration, round(200 * duration) + 1)
    q = amplitude * np.sin(2 * math.pi * freq * t)
    rows = "\n".join(f"{a:.6f},{b:.12g}" for a, b in zip(t, q, strict=True))
    path = tmp_path / name
    path.write_text("t,q\n" + rows + "\n")
    return path


def torque_task(tmp_path: Path) -> Path:
    t = np.linspace(0.0, 0.6, 121)
    path = tmp_path / "torque.csv"
    path.write_text(
        "t,tau\n" + "\n".join(f"{a:.6f},{0.2 * math.sin(4 * math.pi * a):.12g}" for a in t) + "\n"
    )
    return path


def leg_task(tmp_path: Path, duration: float = 0.6) -> Path:
    t = np.linspace(0.0, duration, round(200 * duration) + 1)
    lines = ["t,q1,q2,q3"]
    for x in t:
        q = [s + 0.05 * math.sin(2 * math.pi * x) for s in SQUAT_START]
        lines.append(f"{x:.6f}," + ",".join(f"{v:.12g}" for v in q))
    path = tmp_path / "leg.csv"
    path.write_text("\n".join(lines) + "\n")
    return path


def energies(data):
    return [data["energy"][w][k] for w in ("full", "steady") for k in ("heat_J", "total_J")]


# --- simulate arm ------------------------------------------------------------------------


@pytest.mark.slow
def test_example_files_reproduce_the_thesis_qdd(capsys):
    """The thesis's task, arm and QDD given as files: energies within 0.5 % (issue 14)."""
    code, out, _ = run(
        capsys, "simulate", "arm", "--task", TASK, "--robot", ARM, "--design", QDD, "--json"
    )
    assert code == 0
    files = json.loads(out)
    code, out, _ = run(capsys, "simulate", "arm", "--actuator", "qdd", "--json")
    thesis = json.loads(out)
    assert files["settings"]["duration_s"] == thesis["settings"]["duration_s"] == 5.0
    for got, expected in zip(energies(files), energies(thesis), strict=True):
        assert got == pytest.approx(expected, rel=5e-3)


def test_example_files_short_run_and_settings(capsys):
    argv = ["simulate", "arm", "--task", TASK, "--robot", ARM, "--design", QDD]
    code, out, _ = run(capsys, *argv, "--duration", "1", "--json")
    assert code == 0
    files = json.loads(out)
    st = files["settings"]
    assert st["tasks"] == [TASK] and st["task_weights"] == [1.0] and st["robot"] == ARM
    assert st["design"] == QDD and st["catalog"] is None and st["duration_s"] == 1.0
    assert st["parts"] == {"qdd": {"motor": "M4.1-5", "gearhead": "G4.1-3"}}
    # the schema of today's keys is unchanged
    code, out, _ = run(capsys, "simulate", "arm", "--actuator", "qdd", "--duration", "1", "--json")
    thesis = json.loads(out)
    assert set(thesis) <= set(files) and set(thesis["settings"]) <= set(st)
    assert thesis["settings"]["tasks"] is None and thesis["settings"]["design"] is None
    for got, expected in zip(energies(files), energies(thesis), strict=True):
        assert got == pytest.approx(expected, rel=5e-3)


def test_simulate_arm_duty_cycle_is_the_weighted_sum(capsys, tmp_path):
    a = sine_task(tmp_path, "a.csv", 0.8, 1.0, 0.6)
    b = sine_task(tmp_path, "b.csv", 0.3, 3.0, 0.6)
    base = ["simulate", "arm", "--actuator", "qdd", "--steady-from", "0.1", "--json"]
    single = []
    for task in (a, b):
        code, out, _ = run(capsys, *base, "--task", task)
        assert code == 0
        single.append(json.loads(out))
    code, out, _ = run(capsys, *base, "--task", a, "--task", b, "--task-weights", "1,3")
    both = json.loads(out)
    assert both["settings"]["task_weights"] == [0.25, 0.75]
    assert [t["task"] for t in both["tasks"]] == [str(a), str(b)]
    for got, x, y in zip(energies(both), energies(single[0]), energies(single[1]), strict=True):
        assert got == pytest.approx(0.25 * x + 0.75 * y, rel=1e-12)
    peak = max(s["motors"][0]["peak_torque_Nm"] for s in single)
    assert both["motors"][0]["peak_torque_Nm"] == peak


def test_simulate_arm_part_flags_compose_the_design(capsys, tmp_path):
    task = sine_task(tmp_path, "a.csv", 0.5, 2.0, 0.6)
    argv = ["simulate", "arm", "--actuator", "qdd", "--motor", "M4.1-4", "--gearhead", "G4.1-5"]
    code, out, _ = run(capsys, *argv, "--task", task, "--steady-from", "0.1", "--json")
    data = json.loads(out)
    assert data["settings"]["parts"] == {"qdd": {"motor": "M4.1-4", "gearhead": "G4.1-5"}}
    spec = DesignSpec("qdd", {"qdd": {"motor": "M4.1-4", "gearhead": "G4.1-5"}})
    reference = load_task(task)
    case = design_case(spec, reference=reference)
    options = SimOptions(duration=0.6, steady_from=0.1, initial_angle="reference")
    api = simulate(case, options)[0].energy("steady")
    assert data["energy"]["steady"]["total_J"] == pytest.approx(api["total_J"], rel=1e-12)
    assert data["mass_kg"] == pytest.approx(case.joints[0].actuator.mass)


def test_redundant_drive_flags_and_design_alpha_override(capsys, tmp_path):
    design = tmp_path / "r.toml"
    design.write_text(
        'actuator = "redundant"\n[qdd]\nmotor = "M4.1-5"\ngearhead = "G4.1-3"\n'
        '[sea]\nmotor = "M4.3-1"\ngearhead = "G4.4-1"\nspring = "S4.4-10"\n'
        "[control]\ncutoff_hz = 2.0\n"
    )
    argv = ["simulate", "arm", "--design", design, "--sea-spring", "S4.4-5", "--duration", "0.6"]
    code, out, _ = run(capsys, *argv, "--steady-from", "0.1", "--cutoff", "3", "--json")
    data = json.loads(out)
    assert code in (0, 1) and data["actuator"] == "redundant"
    assert data["settings"]["parts"]["sea"]["spring"] == "S4.4-5"
    assert data["settings"]["cutoff_Hz"] == 3.0  # the flag over the file
    assert [m["name"] for m in data["motors"]] == ["qdd", "sea"]


def test_torque_task_runs_as_a_torque_demand(capsys, tmp_path):
    task = torque_task(tmp_path)
    argv = ["simulate", "arm", "--actuator", "dd", "--task", task, "--steady-from", "0.1"]
    code, out, _ = run(capsys, *argv, "--json")
    data = json.loads(out)
    assert code == 0 and data["settings"]["tasks"] == [str(task)]
    case = thesis_case("dd", reference=load_task(task))
    options = SimOptions(duration=0.6, steady_from=0.1, demand="torque")
    api = simulate(case, options)[0].energy("full")
    assert data["energy"]["full"]["heat_J"] == pytest.approx(api["heat_J"], rel=1e-12)


@pytest.mark.parametrize(
    ("extra", "named"),
    [
        (["--task-weights", "1,2"], "--task-weights has 2 weight(s) for 1 --task file(s)"),
        (["--task-weights", "1,-2,3"], "--task-weights must all be finite and > 0"),
        (["--design", "{qdd}", "--actuator", "sea"], "--actuator sea, but --design"),
        (["--actuator", "redundant", "--motor", "M4.1-5"], "--qdd-motor"),
        (["--actuator", "qdd", "--spring", "S4.4-1"], "--spring S4.4-1: a qdd has no spring"),
        (["--actuator", "qdd", "--sea-motor", "M4.3-1"], "--sea-motor: a qdd joint has no SEA"),
        (["--actuator", "qdd", "--motor", "M4.1-55"], "--motor: no motor with id 'M4.1-55'"),
        (["--actuator", "qdd", "--robot", "{leg}"], "this command needs an [arm]"),
        (["--actuator", "qdd", "--robot", "{arm}", "--link-mass", "2"], "leave out --link-mass"),
        (["--actuator", "qdd", "--catalog", "nowhere"], "--catalog nowhere: not a built-in"),
        (["--actuator", "qdd", "--catalog", "tmotor"], "valid ids: TM_AK_60_6, TM_AK_80_6"),
        (["--actuator", "qdd", "--catalog", "maxon"], "(640 motors in the catalogue); closest"),
        (["--actuator", "qdd", "--catalog", "maxon", "--motors", "{task}"], "--motors with"),
        (["--steady-from", "2"], "--steady-from 2"),
    ],
)
def test_simulate_arm_user_mistakes(capsys, tmp_path, extra, named):
    task = sine_task(tmp_path, "a.csv", 0.5, 2.0, 0.6)
    extra = [e.format(qdd=QDD, leg=LEG, arm=ARM, task=task) for e in extra]
    if "--actuator" not in extra and "--design" not in extra:
        extra = ["--actuator", "qdd", *extra]
    err = user_error(capsys, "simulate", "arm", "--task", task, *extra)
    assert named in err


def test_unknown_design_id_names_file_key_and_closest(capsys, tmp_path):
    design = tmp_path / "d.toml"
    design.write_text('actuator = "qdd"\n[qdd]\nmotor = "M4.1-55"\ngearhead = "G4.1-3"\n')
    err = user_error(capsys, "simulate", "arm", "--design", design, "--duration", "1")
    assert f"{design}, key 'qdd.motor': no motor with id 'M4.1-55'" in err
    assert "closest valid ids: M4.1-5" in err


def test_bad_files_name_file_row_and_key(capsys, tmp_path):
    bad_task = tmp_path / "t.csv"
    bad_task.write_text("t,q\n0,0\n0.1,0.1\n0.1,0.2\n0.3,0\n0.4,0\n0.5,0\n0.6,0\n")
    err = user_error(capsys, "simulate", "arm", "--actuator", "dd", "--task", bad_task)
    assert f"{bad_task}, row 4, column 't'" in err
    bad_robot = tmp_path / "r.toml"
    bad_robot.write_text("[arm]\nlink_mass = 1.0\nlink_inertia = 0.03\ncom = 0.1\nlength = 0.3\n")
    err = user_error(capsys, "simulate", "arm", "--actuator", "dd", "--robot", bad_robot)
    assert f"{bad_robot}, key 'arm.com'" in err and "unknown key" in err
    bad_design = tmp_path / "d.toml"
    bad_design.write_text('actuator = "qdd"\n[qdd]\nmotor = "M4.1-5"\ngearhead = "G4.1-3"\nx=1\n')
    err = user_error(capsys, "compare", "arm", "--design", bad_design)
    assert f"{bad_design}, key 'qdd.x'" in err


def test_task_weights_without_task(capsys):
    err = user_error(capsys, "select", "qdd", "--task-weights", "1")
    assert "--task-weights needs --task" in err


# --- compare arm ---------------------------------------------------------------------------


def test_compare_arm_with_design_and_drive_flags(capsys, tmp_path):
    task = sine_task(tmp_path, "a.csv", 0.5, 2.0, 0.6)
    argv = ["compare", "arm", "--task", task, "--steady-from", "0.1", "--robot", ARM]
    code, out, _ = run(capsys, *argv, "--design", QDD, "--sea-spring", "S4.4-5", "--json")
    rows = {r["actuator"]: r for r in json.loads(out)}
    assert code == 0 and set(rows) == {"dd", "qdd", "sea", "redundant"}
    spec = load_design(QDD)
    reference = load_task(task)
    case = design_case(spec, reference=reference)
    options = SimOptions(duration=0.6, steady_from=0.1, initial_angle="reference")
    api = simulate(case, options)[0].energy("steady")
    assert rows["qdd"]["total_J"] == pytest.approx(api["total_J"], rel=1e-12)
    sea = DesignSpec("sea", {"sea": {"motor": "M4.3-1", "gearhead": "G4.4-1", "spring": "S4.4-5"}})
    mass = design_case(sea).joints[0].actuator.mass
    assert rows["sea"]["mass_kg"] == pytest.approx(mass)
    assert rows["redundant"]["mass_kg"] == pytest.approx(mass + rows["qdd"]["mass_kg"])


@pytest.mark.slow
def test_compare_arm_duty_cycle(capsys, tmp_path):
    a = sine_task(tmp_path, "a.csv", 0.8, 1.0, 0.6)
    b = sine_task(tmp_path, "b.csv", 0.3, 3.0, 0.6)
    base = ["compare", "arm", "--steady-from", "0.1", "--json"]
    tables = []
    for argv in (
        ["--task", a],
        ["--task", b],
        ["--task", a, "--task", b, "--task-weights", "3,1"],
    ):
        code, out, _ = run(capsys, *base, *argv)
        assert code == 0
        tables.append({r["actuator"]: r for r in json.loads(out)})
    for kind, row in tables[2].items():
        expected = 0.75 * tables[0][kind]["total_J"] + 0.25 * tables[1][kind]["total_J"]
        assert row["total_J"] == pytest.approx(expected, rel=1e-12)
    assert tables[2]["dd"]["reduction_vs_dd"] == pytest.approx(0.0)


def test_compare_motor_flag_needs_a_design(capsys):
    err = user_error(capsys, "compare", "arm", "--motor", "M4.1-5")
    assert "--design" in err


# --- select ------------------------------------------------------------------------------


def test_select_qdd_mgdb_catalogue_only_compatible_pairs(capsys, tmp_path):
    task = sine_task(tmp_path, "a.csv", 0.3, 1.0, 0.6)
    argv = ["select", "qdd", "--catalog", "tmotor", "--task", task, "--steady-from", "0.1"]
    code, out, _ = run(capsys, *argv, "--json")
    data = json.loads(out)
    pairs = {(r["motor_id"], r["gearhead_id"]) for r in data["ranking"]}
    assert pairs == {("TM_AK_60_6", "TM_AK_60_6_GB"), ("TM_AK_80_6", "TM_AK_80_6_GB")}
    assert data["settings"]["catalog"] == "tmotor" and data["settings"]["tasks"] == [str(task)]
    assert code in (0, 1) and data["outcome"] in ("chosen", "none_feasible")


def test_select_qdd_duty_cycle_and_robot(capsys, tmp_path):
    a = sine_task(tmp_path, "a.csv", 0.3, 1.0, 0.6)
    b = sine_task(tmp_path, "b.csv", 0.2, 2.0, 0.6)
    argv = ["select", "qdd", "--catalog", "tmotor", "--steady-from", "0.1", "--json"]
    costs = []
    for extra in (["--task", a], ["--task", b], ["--task", a, "--task", b]):
        code, out, _ = run(capsys, *argv, "--robot", ARM, *extra)
        data = json.loads(out)
        costs.append({r["motor_id"]: r["E3"] for r in data["ranking"]})
    assert data["settings"]["robot"] == ARM and data["settings"]["task_weights"] == [0.5, 0.5]
    for motor, e3 in costs[2].items():
        assert e3 == pytest.approx(0.5 * costs[0][motor] + 0.5 * costs[1][motor], rel=1e-12)


def test_select_sea_duty_cycle_is_the_weighted_sum(capsys, tmp_path):
    a = sine_task(tmp_path, "a.csv", 0.3, 1.0, 0.6)
    b = sine_task(tmp_path, "b.csv", 0.2, 2.0, 0.6)
    argv = ["select", "sea", "--catalog", "tmotor", "--steady-from", "0.1", "--json"]
    costs = []
    for extra in (
        ["--task", a],
        ["--task", b],
        ["--task", a, "--task", b, "--task-weights", "1,3"],
    ):
        code, out, _ = run(capsys, *argv, *extra)
        data = json.loads(out)
        key = ("motor_id", "gearhead_id", "spring_id")
        costs.append({tuple(r[k] for k in key): (r["E1"], r["E3"]) for r in data["ranking"]})
    assert data["settings"]["task_weights"] == [0.25, 0.75]
    assert len(costs[2]) == 22  # T-motor: 2 compatible pairs × 11 springs
    for cand, (e1, e3) in costs[2].items():
        assert e1 == pytest.approx(0.25 * costs[0][cand][0] + 0.75 * costs[1][cand][0], rel=1e-12)
        assert e3 == pytest.approx(0.25 * costs[0][cand][1] + 0.75 * costs[1][cand][1], rel=1e-12)


def test_select_refuses_a_torque_task_and_an_unknown_motor(capsys, tmp_path):
    task = torque_task(tmp_path)
    err = user_error(capsys, "select", "qdd", "--task", task)
    assert f"--task {task}: a torque task" in err
    a = sine_task(tmp_path, "a.csv", 0.3, 1.0, 0.6)
    err = user_error(capsys, "select", "sea", "--motor", "M4.3-7", "--task", a)
    assert "--motor: no motor with id 'M4.3-7'" in err


def test_select_catalog_folder_with_both_formats(capsys, tmp_path):
    (tmp_path / "motors.csv").write_text("id\n")
    (tmp_path / "x_motors.csv").write_text("id\n")
    err = user_error(capsys, "select", "qdd", "--catalog", tmp_path)
    assert "keep one format per folder" in err


# --- tune ----------------------------------------------------------------------------------


def test_tune_position_and_torque_take_a_task(capsys, tmp_path):
    task = sine_task(tmp_path, "a.csv", 0.5, 2.0, 0.8)
    code, out, _ = run(
        capsys, "tune", "position", "--alphas", "5,17.1", "--task", task, "--robot", ARM, "--json"
    )
    data = json.loads(out)
    assert code == 0 and len(data["sweep"]) == 2
    assert data["settings"]["tasks"] == [str(task)] and data["settings"]["robot"] == ARM
    code, out, _ = run(
        capsys, "tune", "torque", "--alphas", "5,20", "--rule", "within", "--task", task,
        "--task", task, "--json",
    )  # fmt: skip
    data = json.loads(out)
    assert code == 0 and data["settings"]["task_weights"] == [0.5, 0.5]
    err = user_error(capsys, "tune", "position", "--task", torque_task(tmp_path))
    assert "a torque task" in err
    err = user_error(capsys, "tune", "position", "--task", task, "--rule", "lag")
    assert "--rule lag with --task" in err


# --- the leg -------------------------------------------------------------------------------


def test_simulate_leg_task_and_robot(capsys, tmp_path):
    task = leg_task(tmp_path)
    base = ["simulate", "leg", "--actuator", "dd", "--task", task, "--json"]
    code, out, _ = run(capsys, *base)
    plain = json.loads(out)
    assert code == 0 and plain["duration_s"] == pytest.approx(0.6)
    assert plain["settings"]["tasks"] == [str(task)] and "thesis_total_J" not in plain
    code, out, _ = run(capsys, *base, "--robot", LEG)
    robot = json.loads(out)
    assert robot["settings"]["robot"] == LEG
    assert robot["energy"]["total_J"] == pytest.approx(plain["energy"]["total_J"], rel=1e-9)
    err = user_error(capsys, "simulate", "leg", "--actuator", "dd", "--robot", ARM)
    assert "needs a chain" in err
    one = sine_task(tmp_path, "a.csv", 0.5, 2.0, 0.6)
    err = user_error(capsys, "simulate", "leg", "--actuator", "dd", "--task", one)
    assert "needs 3 (q1..q3)" in err


def test_tune_leg_takes_a_task(capsys, tmp_path):
    task = leg_task(tmp_path, 0.4)
    code, out, _ = run(
        capsys,
        "tune",
        "leg",
        "--actuator",
        "dd",
        "--alphas",
        "5,7.1",
        "--tolerance",
        "0.99",
        "--task",
        task,
        "--json",
    )
    data = json.loads(out)
    assert code == 0 and len(data["alphas"]) == 3
    assert data["settings"]["tasks"] == [str(task)]
    err = user_error(capsys, "tune", "leg", "--actuator", "dd", "--task", task, "--task", task)
    assert "tune leg takes one task" in err


# --- catalog and export --------------------------------------------------------------------


def test_catalog_counts(capsys, tmp_path):
    code, out, _ = run(capsys, "catalog", "--catalog", "maxon", "--json")
    data = json.loads(out)
    assert code == 0
    assert data["counts"] == {
        "motors": 640,
        "gearheads": 1897,
        "springs": 11,
        "compatible_pairs": 60143,
    }
    assert len(data["motors"]) == 640
    code, out, _ = run(capsys, "catalog", "--json")
    assert json.loads(out)["counts"]["compatible_pairs"] == 18 * 19
    (tmp_path / "springs.csv").write_text("id,stiffness_Nm_rad\nSa,910\n")
    code, out, _ = run(capsys, "catalog", "--catalog", tmp_path, "--json")
    assert json.loads(out)["counts"]["springs"] == 1


def test_export_mjcf_robot_and_design(capsys, tmp_path):
    files, thesis = tmp_path / "a.xml", tmp_path / "b.xml"
    code, _, _ = run(capsys, "export", "mjcf", "--design", QDD, "--robot", ARM, "--out", files)
    assert code == 0
    code, _, _ = run(capsys, "export", "mjcf", "--actuator", "qdd", "--out", thesis)
    assert code == 0 and files.read_text() == thesis.read_text()
    heavy = tmp_path / "heavy.toml"
    heavy.write_text(ARM_TEXT.replace("link_mass = 1.0", "link_mass = 1.2"))
    code, _, _ = run(
        capsys, "export", "mjcf", "--actuator", "qdd", "--robot", heavy, "--out", files
    )
    assert code == 0 and files.read_text() != thesis.read_text()
    code, _, err = run(capsys, "export", "mjcf", "--leg", "--actuator", "dd", "--design", QDD,
                       "--out", files)  # fmt: skip
    assert code == 2 and "--design with --leg" in err


ARM_TEXT = (EXAMPLES / "arm.toml").read_text()


def test_python_api_reaches_the_same_design():
    spec = load_design(QDD)
    case = design_case(spec, robot=Arm(), reference=load_task(TASK))
    assert case.joints[0] == thesis_case("qdd").joints[0]


# --- tune leg --robot ----------------------------------------------------------------------


def test_tune_leg_runs_on_the_chain_of_robot(capsys, tmp_path):
    task = leg_task(tmp_path, 0.4)
    base = ["tune", "leg", "--actuator", "dd", "--alphas", "5,7.1", "--tolerance", "0.99"]
    base += ["--task", task, "--json"]
    code, out, _ = run(capsys, *base)
    thesis = json.loads(out)
    code_same, out, _ = run(capsys, *base, "--robot", LEG)  # leg.toml is the thesis's leg
    same = json.loads(out)
    assert code == code_same == 0
    assert same["gains"] == thesis["gains"] and same["sweeps"] == thesis["sweeps"]
    assert same["settings"]["robot"] == LEG
    heavy = tmp_path / "heavy.toml"
    heavy.write_text((EXAMPLES / "leg.toml").read_text().replace("mass = 1.0", "mass = 1.3"))
    code, out, _ = run(capsys, *base, "--robot", heavy)
    moved = json.loads(out)
    assert code == 0
    # the gains are placed on the heavier chain, and the runs are on it: other errors
    for mine, theirs in zip(moved["gains"], thesis["gains"], strict=True):
        assert mine["kp"] > theirs["kp"]
    errors = [r["rms_error_rad"] for s in moved["sweeps"] for r in s]
    assert errors != [r["rms_error_rad"] for s in thesis["sweeps"] for r in s]
    err = user_error(capsys, *base, "--robot", ARM)
    assert "--robot" in err and "needs a chain" in err
    two = tmp_path / "two.toml"
    two.write_text("\n\n".join((EXAMPLES / "leg.toml").read_text().split("\n\n")[:2]))
    err = user_error(capsys, *base, "--robot", two)
    assert "2 link(s); the leg needs 3" in err


# --- compare arm --json names its task -----------------------------------------------------


def test_compare_arm_rows_name_the_task_and_weights(capsys, tmp_path):
    a = sine_task(tmp_path, "a.csv", 0.5, 2.0, 0.4)
    b = sine_task(tmp_path, "b.csv", 0.3, 3.0, 0.4)
    base = ["compare", "arm", "--steady-from", "0.1", "--json"]
    code, out, _ = run(capsys, *base, "--duration", "0.4")
    rows = json.loads(out)
    assert code == 0 and len(rows) == 4
    assert all(r["task"] == "sinusoid" and "task_weights" not in r for r in rows)
    code, out, _ = run(capsys, *base, "--task", a)
    rows = json.loads(out)
    assert all(r["task"] == str(a) and "task_weights" not in r for r in rows)
    out_dir = tmp_path / "cmp"
    code, out, _ = run(capsys, *base, "--task", a, "--task", b, "--task-weights", "3,1",
                       "--out", out_dir)  # fmt: skip
    rows = json.loads(out)
    assert code == 0 and [r["actuator"] for r in rows] == ["dd", "qdd", "sea", "redundant"]
    for r in rows:
        assert r["task"] == [str(a), str(b)]
        assert r["task_weights"] == pytest.approx([0.75, 0.25])
    assert json.loads((out_dir / "arm_comparison.json").read_text()) == rows
