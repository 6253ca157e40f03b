"""`design_joint` and `jointlab design` over a duty cycle of several tasks."""

import json
import math
from dataclasses import replace

import numpy as np
import pytest

import jointlab as jl
from jointlab.cli import main
from jointlab.components.catalog import thesis_catalog
from jointlab.design import joint as joint_module
from jointlab.design.joint import Candidates, cutoff_grid, design_joint
from jointlab.errors import ParameterError
from jointlab.models.control import PositionPD
from jointlab.models.task import DutyCycle, Task
from jointlab.sim.simulate import SimOptions, simulate
from test_design_joint import short_task, small_candidates, write_parts

WEIGHTS = (0.7, 0.3)


def other_task(duration: float = 1.2) -> Task:
    """A second task: a faster, smaller two-tone motion, sampled at 1 kHz."""
    t = np.arange(round(duration * 1000) + 1) / 1000
    q = 0.8 * np.sin(2 * np.pi * 2.5 * t) + 0.1 * np.sin(2 * np.pi * 5 * t)
    return Task(t, q, source="two-tone")


def write_task(path, task: Task):
    rows = zip(task.time.tolist(), task.values[:, 0].tolist(), strict=True)
    path.write_text("t,q\n" + "\n".join(f"{a!r},{b!r}" for a, b in rows) + "\n")
    return path


def tiny_candidates() -> Candidates:
    """One part per role: the cheapest run through every step."""
    cat = thesis_catalog()
    return Candidates(
        (cat.motor("M3.1-1"),),
        (cat.motor("M4.1-5"),),
        (cat.gearhead("G4.1-3"),),
        (cat.motor("M4.3-1"),),
        (cat.gearhead("G4.4-1"),),
        (cat.spring("S4.4-10"),),
        "tiny",
    )


@pytest.fixture(scope="module")
def duty2():
    duty = DutyCycle((short_task(1.5), other_task()), WEIGHTS)
    return design_joint(duty, jl.Arm(), candidates=small_candidates())


@pytest.mark.slow
def test_a_duty_cycle_of_one_task_gives_the_numbers_of_the_task():
    task = short_task(1.0)
    alone = design_joint(task, jl.Arm(), candidates=tiny_candidates())
    cycle = design_joint(DutyCycle((task,), (3.0,)), jl.Arm(), candidates=tiny_candidates())
    assert cycle.to_dict() == alone.to_dict()
    data = alone.to_dict()
    assert data["tasks"] == [{**data["task"], "weight": 1.0}]
    assert all("tasks" not in d for d in data["designs"])  # one task: the shape of before


@pytest.mark.slow
def test_duty_energies_are_the_weighted_sums_of_each_task_run(duty2):
    tasks = duty2.duty.tasks
    data = duty2.to_dict()
    assert [d["actuator"] for d in data["designs"]] == ["dd", "qdd", "sea", "redundant"]
    checked = 0
    for design, d in zip(duty2.designs, data["designs"], strict=True):
        if design.case is None:
            continue
        checked += 1
        runs = [  # independently: the same case on each task, over the task's own length
            simulate(
                replace(design.case, reference=t),
                SimOptions(duration=t.duration, initial_angle="reference"),
            )[0]
            for t in tasks
        ]
        for window in ("full", "steady"):
            for key in ("heat_J", "friction_J", "total_J"):
                want = math.fsum(
                    w * r.energy(window)[key] for w, r in zip(WEIGHTS, runs, strict=True)
                )
                assert d["energy"][window][key] == pytest.approx(want, rel=1e-9)
        feasible = [r.feasibility().feasible for r in runs]
        assert d["feasible"] == all(feasible) == design.feasible
        assert [t["feasible"] for t in d["tasks"]] == feasible
        assert [t["weight"] for t in d["tasks"]] == pytest.approx(WEIGHTS)
        assert [t["source"] for t in d["tasks"]] == ["short sinusoid", "two-tone"]
        for name, margin in d["margins"].items():  # each margin the worst over the tasks
            check, subject = name.split(":")
            each = [
                c.margin
                for r in runs
                for c in r.feasibility().checks
                if c.name == check and c.subject == subject
            ]
            assert margin["margin"] == pytest.approx(min(each))
    assert checked >= 3
    json.dumps(data, allow_nan=False)


@pytest.mark.slow
def test_duty_rules_of_the_position_alpha_dd_and_cutoff(duty2):
    sweep = duty2.sweeps["position_alpha"]
    worst = np.maximum(sweep["phase_lag_s_task1"], sweep["phase_lag_s_task2"])
    assert np.array_equal(sweep["phase_lag_s"], worst)
    meets = sweep["alpha"][sweep["phase_lag_s"] <= 0.020]
    assert duty2.position_alpha == meets.min()  # smallest α meeting the bound on every task
    arm, dd = duty2.robot, duty2.design("dd").case.joints[0].actuator.rigid
    gains = PositionPD.from_alpha(
        arm.link_inertia + dd.inertia, 1.0 * 0.15 * 9.81, dd.damping, duty2.position_alpha
    )
    for d in duty2.designs:
        if d.case is not None:
            assert d.case.joints[0].controller.position == gains
    table = duty2.sweeps["dd"]
    best = table[table["feasible"]].sort_values("loss_steady_J").iloc[0]
    assert duty2.settings["dd_motor"] == best["motor_id"]
    # the cutoff grid from the largest task bandwidth (the two-tone's), the pick as for one
    bandwidths = [t.bandwidth_hz for t in duty2.duty.tasks]
    assert bandwidths[1] > bandwidths[0]
    cut = duty2.sweeps["cutoff"]
    grid = cutoff_grid(max(bandwidths), duty2.settings["sea_bandwidth_Hz"])
    assert np.allclose(cut["cutoff_Hz"], grid)
    pick = cut[cut["feasible"]].sort_values("loss_steady_J").iloc[0]["cutoff_Hz"]
    assert duty2.cutoff_hz == pytest.approx(pick)
    ts = duty2.sweeps["torque_alpha"]
    assert (ts["relative_error"] >= ts["relative_error_task1"]).all()
    assert ts.loc[ts["alpha"] == duty2.torque_alpha, "relative_error"].iloc[0] <= 0.02
    settings = duty2.settings
    assert settings["tasks"] == ["short sinusoid", "two-tone"]
    assert settings["task_weights"] == pytest.approx(WEIGHTS)
    assert set(settings["duty_cycle_rules"]) == {
        "dd",
        "position_alpha",
        "selection",
        "torque_alpha",
        "cutoff",
        "designs",
    }
    assert "every task" in settings["position_alpha_rule"]


@pytest.mark.slow
def test_cli_design_takes_a_duty_cycle_and_reports_it(tmp_path, capsys, duty2):
    a = write_task(tmp_path / "a.csv", short_task(1.5))
    b = write_task(tmp_path / "b.csv", other_task())
    parts = write_parts(tmp_path / "parts")
    out = tmp_path / "report"
    args = ["design", "--task", str(a), "--task", str(b), "--catalog", str(parts)]
    code = main([*args, "--task-weights", "7,3", "--out", str(out), "--json"])
    data = json.loads(capsys.readouterr().out)
    assert code == (0 if data["recommended"]["actuator"] else 1)
    assert data["settings"]["tasks"] == [str(a), str(b)]
    assert data["settings"]["task_weights"] == pytest.approx(WEIGHTS)  # 7,3 is 0.7,0.3
    assert [t["weight"] for t in data["tasks"]] == pytest.approx(WEIGHTS)
    assert data["task"]["source"] == str(a)  # the first task, as for one task
    # the same parts as the API's duty cycle of (0.7, 0.3): the same designs and energies
    api = duty2.to_dict()
    assert data["recommended"]["actuator"] == api["recommended"]["actuator"]
    for got, want in zip(data["designs"], api["designs"], strict=True):
        assert got.get("parts") == want.get("parts")
        if "energy" in want:
            assert got["energy"]["steady"]["total_J"] == pytest.approx(
                want["energy"]["steady"]["total_J"], rel=1e-9
            )
    page = (out / "index.html").read_text()
    summary = page[page.index("Summary") : page.index("Contents")]
    assert "Duty cycle of 2 tasks" in summary and "a.csv (weight 70 %)" in summary
    assert (out / "designs_per_task.csv").is_file()
    assert json.loads((out / "design.json").read_text()) == data


def test_a_duty_cycle_that_needs_a_screen_is_refused_before_running(monkeypatch):
    def no_simulation(*args, **kwargs):
        raise AssertionError("simulated before refusing")

    monkeypatch.setattr(joint_module, "simulate_tasks", no_simulation)
    duty = DutyCycle((short_task(1.0), other_task()), WEIGHTS)
    with pytest.raises(ParameterError, match=r"--task given 2 times.*screened"):
        design_joint(duty, jl.Arm(), candidates=small_candidates(), max_cases=10)
    with pytest.raises(ParameterError, match=r"screen_top=8"):
        design_joint(duty, jl.Arm(), candidates=small_candidates(), screen_top=8)
    with pytest.raises(ParameterError, match="DutyCycle"):
        design_joint([short_task(1.0)], jl.Arm(), candidates=small_candidates())
    torque = Task(short_task(1.0).time, short_task(1.0).values, kind="torque", source="tau.csv")
    with pytest.raises(ValueError, match="tau.csv"):
        design_joint(DutyCycle((short_task(1.0), torque)), jl.Arm())


def test_cli_duty_cycle_over_a_real_catalogue_exits_2(tmp_path, capsys):
    a = write_task(tmp_path / "a.csv", short_task(1.0))
    b = write_task(tmp_path / "b.csv", other_task())
    code = main(["design", "--task", str(a), "--task", str(b), "--catalog", "maxon"])
    err = capsys.readouterr().err
    assert code == 2 and "Traceback" not in err
    assert "--task given 2 times" in err and "cannot be screened" in err
    assert "a.csv" in err and "b.csv" in err
