"""`design_joint` and `jointlab design`: the thesis's method on a task and arm from files."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

import jointlab as jl
from jointlab.cli import main
from jointlab.components.catalog import thesis_catalog
from jointlab.components.mgdb import load_mgdb
from jointlab.design.joint import Candidates, cutoff_grid, design_joint
from jointlab.design.joint_candidates import screen_rule, task_sinusoid
from jointlab.design.redundant import bandwidth_3db, sea_torque_loop_tf
from jointlab.design.screen import SCREEN_TOP
from jointlab.models.control import PositionPD, TorqueLoop
from jointlab.models.robot_file import load_robot
from jointlab.models.task import Task, load_task
from jointlab.thesis.designs import QDD_GEARHEAD, QDD_MOTOR

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"
DATA = Path(jl.__file__).resolve().parent / "data"
PARTS = {
    "motors": ("M3.1-1", "M4.1-5", "M4.3-1"),
    "gearheads": ("G4.1-3", "G4.4-1"),
    "springs": ("S4.4-10", "S4.4-11"),
}


def short_task(duration: float = 1.5) -> Task:
    """The thesis sinusoid (Eq. 3.6) as 1-kHz samples over `duration`."""
    t = np.arange(round(duration * 1000) + 1) / 1000
    return Task(t, jl.thesis.designs.thesis_reference().value(t), source="short sinusoid")


def write_parts(folder: Path) -> Path:
    """A user catalogue folder: a few rows of the built-in CSVs."""
    folder.mkdir()
    for part, ids in PARTS.items():
        lines = (DATA / f"{part}.csv").read_text("utf-8").splitlines()
        kept = [lines[0], *(line for line in lines[1:] if line.split(",")[0] in ids)]
        (folder / f"{part}.csv").write_text("\n".join(kept) + "\n", "utf-8")
    return folder


def small_candidates() -> Candidates:
    cat = thesis_catalog()
    return Candidates.from_catalog(
        jl.Catalog(
            tuple(cat.motor(i) for i in PARTS["motors"]),
            tuple(cat.gearhead(i) for i in PARTS["gearheads"]),
            tuple(cat.spring(i) for i in PARTS["springs"]),
        ),
        "test parts",
    )


@pytest.fixture(scope="module")
def small():
    return design_joint(
        short_task(), load_robot(EXAMPLES / "arm.toml"), candidates=small_candidates()
    )


def test_example_arm_is_the_thesis_arm():
    assert load_robot(EXAMPLES / "arm.toml") == jl.Arm()


def test_cutoff_grid_spans_the_task_and_stays_below_the_sea_bandwidth():
    grid = cutoff_grid(2.0, 160.0)
    assert grid[0] == pytest.approx(0.5) and grid[-1] == pytest.approx(8.0)
    assert np.all(np.diff(np.log(grid)) == pytest.approx(math.log(16) / 8))
    slow_sea = cutoff_grid(2.0, 3.0)  # the SEA cannot track above 3 Hz
    assert slow_sea[-1] == pytest.approx(3.0) and slow_sea[0] == pytest.approx(3.0 / 16)
    with pytest.raises(ValueError, match="task_bandwidth_hz"):
        cutoff_grid(0.0, 10.0)


@pytest.mark.slow
def test_design_follows_each_stated_rule(small):
    sweep = small.sweeps["position_alpha"]
    # position α: the smallest of the sweep with phase lag <= 20 ms at the task's bandwidth
    lag = dict(zip(sweep["alpha"], sweep["phase_lag_s"], strict=True))
    assert lag[small.position_alpha] <= 0.020
    assert all(lag[a] > 0.020 for a in lag if a < small.position_alpha)
    # gains by pole placement on the DD arm (Eq. 3.5), the same for every design
    arm, dd = small.robot, small.design("dd").case.joints[0].actuator.rigid
    expected = PositionPD.from_alpha(
        arm.link_inertia + dd.inertia, 1.0 * 0.15 * 9.81, dd.damping, small.position_alpha
    )
    for d in small.designs:
        assert d.case.joints[0].controller.position == expected
    # the DD baseline: the heavy motor; the small ones cannot hold the arm
    table = small.sweeps["dd"].set_index("motor_id")
    assert small.settings["dd_motor"] == "M3.1-1"
    assert not table.loc["M4.1-5", "feasible"] and table.loc["M3.1-1", "feasible"]
    # SEA α re-tune: smallest α with relative error <= 2 %
    ts = small.sweeps["torque_alpha"]
    assert ts.loc[ts["alpha"] == small.torque_alpha, "relative_error"].iloc[0] <= 0.02
    assert (ts.loc[ts["alpha"] < small.torque_alpha, "relative_error"] > 0.02).all()
    # the redundant joint: the chosen QDD and SEA, the feasible cutoff with the least loss
    red = small.design("redundant").case.joints[0]
    assert red.actuator.rigid == small.design("qdd").case.joints[0].actuator.rigid
    assert red.actuator.elastic == small.design("sea").case.joints[0].actuator.elastic
    sea = small.design("sea").case.joints[0].actuator
    loop = TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, small.torque_alpha)
    cut = small.sweeps["cutoff"]
    assert cut["cutoff_Hz"].max() <= bandwidth_3db(sea_torque_loop_tf(sea, loop)) + 1e-9
    best = cut[cut["feasible"]].sort_values("loss_steady_J").iloc[0]
    assert red.controller.split.cutoff_hz == pytest.approx(best["cutoff_Hz"])


@pytest.mark.slow
def test_recommendation_is_the_feasible_design_with_the_least_loss(small):
    data = small.to_dict()
    feasible = {
        d["actuator"]: d["energy"]["steady"]["total_J"] for d in data["designs"] if d["feasible"]
    }
    assert data["recommended"]["actuator"] == min(feasible, key=feasible.get)
    for name in ("DD", "QDD", "SEA", "REDUNDANT"):
        assert name in data["recommended"]["why"]
    for d in data["designs"]:
        energy = d["energy"]
        for window in ("full", "steady"):
            e = energy[window]
            assert e["total_J"] == pytest.approx(e["heat_J"] + e["friction_J"])
        assert energy["full"]["total_J"] > energy["steady"]["total_J"] > 0
        assert d["margins"] and all(
            m["passed"] == (m["margin"] >= 0) for m in d["margins"].values()
        )
    json.dumps(data, allow_nan=False)  # no NaN anywhere


@pytest.mark.slow
def test_a_mass_limit_rules_out_the_heavy_designs():
    task, arm = short_task(1.0), jl.Arm()
    result = design_joint(task, arm, candidates=small_candidates(), mass_limit=0.6)
    data = result.to_dict()
    by = {d["actuator"]: d for d in data["designs"]}
    assert not by["dd"]["feasible"] and any("mass" in v for v in by["dd"]["violations"])
    assert data["recommended"]["actuator"] in ("qdd", "sea")
    assert "DD is out" in data["recommended"]["why"]


def test_design_refuses_a_chain_a_torque_task_and_a_huge_catalogue():
    task = short_task(1.0)
    with pytest.raises(ValueError, match="robot"):
        design_joint(task, load_robot(EXAMPLES / "leg.toml"))
    torque = Task(task.time, task.values, kind="torque", source="tau.csv")
    with pytest.raises(ValueError, match="tau.csv"):
        design_joint(torque, jl.Arm())
    with pytest.raises(ValueError, match="3 DD candidate simulations"):
        design_joint(task, jl.Arm(), thesis_catalog(), candidates=small_candidates(), max_cases=2)
    # over max_cases, a task that is no sinusoid cannot be screened: refused before running
    wobble = Task(task.time, task.values[:, 0] + 0.01 * np.sin(12 * np.pi * task.time))
    with pytest.raises(ValueError, match="sinusoidal task"):
        design_joint(wobble, jl.Arm(), candidates=small_candidates(), max_cases=10)


def test_task_sinusoid_finds_the_thesis_sinusoid_and_nothing_else():
    sine = task_sinusoid(load_task(EXAMPLES / "task_sinusoid.csv"))
    assert sine is not None
    assert sine.amplitude == pytest.approx(math.pi / 2, rel=1e-9)
    assert sine.frequency_hz == pytest.approx(2.0, rel=1e-12)
    t = short_task(1.0).time
    assert task_sinusoid(Task(t, 0.3 * np.sin(2 * np.pi * 3 * t))).amplitude == pytest.approx(0.3)
    for q in (np.sin(4 * np.pi * t) + 0.01 * np.sin(12 * np.pi * t), np.cos(4 * np.pi * t)):
        assert task_sinusoid(Task(t, q)) is None  # a harmonic; a phase


def test_screen_rule_screens_above_max_cases_or_when_asked():
    task = short_task(1.0)
    assert screen_rule(100, 100, None, task) == (None, None)
    top, sine = screen_rule(101, 100, None, task)
    assert top == SCREEN_TOP == 64 and sine is not None
    assert (sine.amplitude, sine.frequency_hz) == pytest.approx((math.pi / 2, 2.0))
    assert screen_rule(5, 100, 3, task)[0] == 3


MAXON = DATA / "mgdb" / "maxon"
MINI = {  # a few Maxon rows: compatible pairs 397172 x 260551/260552 and 606793 x 223080
    "motors": ("MM_397172", "MM_606793"),
    "gearboxes": ("MM_260551", "MM_260552", "MM_223080", "MM_110308"),
}


def write_mini_mgdb(folder: Path) -> Path:
    """A small MGDB folder: real Maxon rows, the compatibility rows of its motors."""
    folder.mkdir()
    for part, ids in (*MINI.items(), ("compatibility", MINI["motors"])):
        lines = (MAXON / f"maxon_{part}.csv").read_text("utf-8").splitlines()
        start = 0 if part == "compatibility" else 1  # the compatibility file has no header
        kept = lines[:start] + [x for x in lines[start:] if x.split(",")[0] in ids]
        assert len(kept) - start == len(ids)
        (folder / f"maxon_{part}.csv").write_text("\n".join(kept) + "\n", "utf-8")
    return folder


def test_mgdb_folder_candidates_are_its_compatible_pairs(tmp_path):
    catalog = load_mgdb(write_mini_mgdb(tmp_path / "mini")).catalog
    cand = Candidates.from_catalog(catalog, "mini")
    want = {("MM_397172", "MM_260551"), ("MM_397172", "MM_260552"), ("MM_606793", "MM_223080")}
    assert {(m.id, g.id) for m, g in cand.qdd_pairs()} == want
    assert {(m.id, g.id) for m, g in cand.sea_pairs()} == want
    assert cand.simulations == {"dd": 2, "qdd": 3, "sea": 3 * 3 * 11}  # not 2 x 4 pairs


def test_design_over_an_mgdb_folder_keeps_compatible_pairs_and_screens_the_sea(tmp_path):
    catalog = load_mgdb(write_mini_mgdb(tmp_path / "mini")).catalog
    result = design_joint(short_task(1.0), jl.Arm(), catalog, screen_top=8)
    fits = catalog.compatible
    qdd = result.qdd_selection  # 3 <= K candidates: brute force over the compatible pairs
    assert qdd.screening is None and len(qdd.table) == 3
    assert set(zip(qdd.table["motor_id"], qdd.table["gearhead_id"], strict=True)) <= fits
    sea = result.sea_selection  # 3 pairs x 11 springs > K: screened, then verified
    assert sea.screening is not None and sea.screening["screened"] == 33
    assert set(zip(sea.table["motor_id"], sea.table["gearhead_id"], strict=True)) <= fits
    assert len(sea.table) < 33 and result.settings["screen_top"] == {"qdd": 8, "sea": 8}
    parts = {d["actuator"]: d.get("parts") for d in result.to_dict()["designs"]}
    for role in ("qdd", "sea"):
        if parts[role]:
            assert (parts[role][f"{role}_motor"], parts[role][f"{role}_gearhead"]) in fits


@pytest.mark.slow
def test_thesis_task_and_arm_as_files_choose_the_thesis_qdd_pair():
    task = load_task(EXAMPLES / "task_sinusoid.csv")
    result = design_joint(task, load_robot(EXAMPLES / "arm.toml"))
    assert thesis_catalog().motor(QDD_MOTOR) and thesis_catalog().gearhead(QDD_GEARHEAD)
    parts = result.to_dict()["designs"][1]["parts"]
    assert parts == {"qdd_motor": "M4.1-5", "qdd_gearhead": "G4.1-3"}
    assert result.qdd_selection.chosen["motor_id"] == QDD_MOTOR
    assert result.design("qdd").feasible


@pytest.mark.slow
def test_cli_writes_the_report(tmp_path, capsys):
    task = tmp_path / "task.csv"
    t = np.arange(1501) / 1000
    q = jl.thesis.designs.thesis_reference().value(t)
    task.write_text(
        "t,q\n" + "\n".join(f"{a!r},{b!r}" for a, b in zip(t.tolist(), q.tolist(), strict=True))
    )
    parts = write_parts(tmp_path / "parts")
    out = tmp_path / "report"
    args = ["design", "--task", str(task), "--robot", str(EXAMPLES / "arm.toml")]
    code = main([*args, "--catalog", str(parts), "--out", str(out), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == 0
    assert {"task", "robot", "designs", "recommended", "settings"} <= set(data)
    assert [d["actuator"] for d in data["designs"]] == ["dd", "qdd", "sea", "redundant"]
    for d in data["designs"]:
        assert {"actuator", "parts", "gains", "energy", "motors", "feasible", "margins"} <= set(d)
        assert set(d["energy"]) == {"full", "steady"}
        assert set(d["energy"]["steady"]) == {
            "heat_J",
            "friction_J",
            "total_J",
            "supply_J",
            "supply_no_regen_J",
        }
    assert data["recommended"]["actuator"] in ("dd", "qdd", "sea", "redundant")
    assert json.loads((out / "design.json").read_text()) == data
    for name in ("index.html", "designs.csv", "margins.csv", "qdd_ranking.csv", "energy.png"):
        assert (out / name).is_file()
    page = (out / "index.html").read_text()
    assert page.index("Summary") < page.index("Contents") < page.index("Step 1")
    assert "Recommended" in page


def test_cli_errors_name_the_file_and_keep_foreign_folders(tmp_path, capsys):
    bad = tmp_path / "bad.csv"
    bad.write_text("t,q\n0,0\n0.1,0\n0.1,1\n0.3,0\n0.4,0\n0.5,0\n0.6,0\n")
    assert main(["design", "--task", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "bad.csv" in err and "row" in err and "Traceback" not in err
    assert main(["design", "--task", str(tmp_path / "none.csv")]) == 2
    assert "none.csv" in capsys.readouterr().err
    leg = ["design", "--task", str(EXAMPLES / "task_sinusoid.csv")]
    assert main([*leg, "--robot", str(EXAMPLES / "leg.toml")]) == 2
    assert "--robot" in capsys.readouterr().err
    two = [*leg, "--task", str(EXAMPLES / "task_sinusoid.csv")]
    assert main([*two, "--task-weights", "1"]) == 2
    assert "--task-weights has 1 weight(s) for 2 --task" in capsys.readouterr().err
    assert main([*leg, "--task-weights", "1,2"]) == 2
    assert "--task-weights has 2 weight(s) for 1 --task" in capsys.readouterr().err
    precious = tmp_path / "mine"
    precious.mkdir()
    (precious / "notes.txt").write_text("keep me")
    assert main([*leg, "--out", str(precious)]) == 2
    assert "not a jointlab report" in capsys.readouterr().err
    assert (precious / "notes.txt").read_text() == "keep me"
