import json

import pandas as pd
import pytest

from jointlab.cli import main


def run(capsys, *argv):
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


@pytest.mark.parametrize("kind", ["dd", "redundant"])
def test_simulate_arm_json_schema(capsys, kind):
    code, out, _ = run(capsys, "simulate", "arm", "--actuator", kind, "--duration", "1", "--json")
    assert code == 0
    data = json.loads(out)
    assert isinstance(data["rms_error_rad"], float)
    for window in ("full", "steady"):
        assert set(data["energy"][window]) == {
            "heat_J",
            "friction_J",
            "total_J",
            "supply_J",
            "supply_no_regen_J",
        }
    names = [m["name"] for m in data["motors"]]
    assert names == (["dd"] if kind == "dd" else ["qdd", "sea"])
    for m in data["motors"]:
        for key in (
            "heat_J",
            "friction_J",
            "peak_torque_Nm",
            "stall_torque_Nm",
            "peak_speed_rad_s",
            "no_load_speed_rad_s",
            "feasible",
        ):
            assert key in m


def test_simulate_arm_table_and_trajectory(capsys, tmp_path):
    path = tmp_path / "traj.csv"
    code, out, _ = run(
        capsys,
        "simulate",
        "arm",
        "--actuator",
        "sea",
        "--duration",
        "1",
        "--freq",
        "1",
        "--save-trajectory",
        str(path),
    )
    assert code == 0 and "steady [0.5, 1] s" in out and "sea" in out
    frame = pd.read_csv(path)
    assert list(frame.columns[:4]) == ["t", "q", "dq", "ddq"]
    assert {"joint_torque", "sea_torque", "sea_speed"} <= set(frame.columns)
    assert len(frame) == 1001 and not frame.isna().any().any()


def test_load_makes_qdd_infeasible_and_saturation_is_reported(capsys):
    code, out, _ = run(
        capsys,
        "simulate",
        "arm",
        "--actuator",
        "qdd",
        "--load",
        "3.5",
        "--duration",
        "1",
        "--json",
    )
    qdd = json.loads(out)["motors"][0]
    assert qdd["peak_torque_Nm"] > qdd["stall_torque_Nm"] and not qdd["feasible"]


def test_bad_catalogue_via_cli_names_row_and_writes_nothing(capsys, tmp_path):
    motors = tmp_path / "motors.csv"
    motors.write_text(
        "id,nominal_voltage_V,mass_kg,rotor_inertia_kgm2,viscous_friction_Nms_rad,"
        "no_load_speed_rad_s,stall_torque_Nm\nM3.1-1,60,0.988,5e-4,3e-4,207,-13\n"
    )
    traj = tmp_path / "traj.csv"
    code, _, err = run(
        capsys,
        "simulate",
        "arm",
        "--actuator",
        "dd",
        "--motors",
        str(motors),
        "--save-trajectory",
        str(traj),
    )
    assert code == 2
    assert f"{motors}, row 1, column 'stall_torque_Nm': must be > 0" in err
    assert not traj.exists()


def test_missing_component_lists_valid_ids(capsys, tmp_path):
    motors = tmp_path / "motors.csv"
    motors.write_text(
        "id,nominal_voltage_V,mass_kg,rotor_inertia_kgm2,viscous_friction_Nms_rad,"
        "no_load_speed_rad_s,stall_torque_Nm\nX1,60,0.988,5e-4,3e-4,207,13\n"
    )
    code, _, err = run(capsys, "simulate", "arm", "--actuator", "dd", "--motors", str(motors))
    assert code == 2 and "no motor with id 'M3.1-1'; valid ids: X1" in err


@pytest.mark.parametrize(
    ("flag", "value"), [("--duration", "0"), ("--load", "-1"), ("--freq", "nan")]
)
def test_bad_arguments_are_named(capsys, flag, value):
    with pytest.raises(SystemExit) as info:
        main(["simulate", "arm", "--actuator", "dd", flag, value])
    assert info.value.code == 2
    assert flag in capsys.readouterr().err


def test_catalog_command_lists_a_table(capsys):
    code, out, _ = run(capsys, "catalog", "--table", "4.1", "--json")
    data = json.loads(out)
    assert code == 0 and len(data["motors"]) == 8 and len(data["gearheads"]) == 8
    assert data["motors"][4]["torque_constant"] == pytest.approx(24 / 586.43)


@pytest.mark.slow
def test_compare_arm_writes_tables_with_thesis_ratios(capsys, tmp_path):
    code, out, _ = run(
        capsys, "compare", "arm", "--duration", "1", "--out", str(tmp_path), "--json"
    )
    rows = json.loads(out)
    assert code == 0 and [r["actuator"] for r in rows] == ["dd", "qdd", "sea", "redundant"]
    assert "thesis_heat_J" not in rows[0]  # 1-s run: not the thesis's setting
    frame = pd.read_csv(tmp_path / "arm_comparison.csv")
    assert len(frame) == 4 and not frame.isna().any().any()


def test_simulate_arm_plot(capsys, tmp_path):
    path = tmp_path / "fig.png"
    code, _, _ = run(
        capsys,
        "simulate",
        "arm",
        "--actuator",
        "qdd",
        "--duration",
        "0.5",
        "--steady-from",
        "0.1",
        "--plot",
        str(path),
    )
    assert code == 0 and path.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_steady_window_beyond_duration_is_rejected(capsys):
    code, _, err = run(
        capsys, "simulate", "arm", "--actuator", "dd", "--duration", "1", "--steady-from", "2"
    )
    assert code == 2 and "--steady-from (2.0) must be below --duration (1.0)" in err


def test_select_qdd_json_schema(capsys):
    code, out, err = run(capsys, "select", "qdd", "--duration", "1", "--json")
    data = json.loads(out)
    assert code == 0 and err == ""  # no progress bar under --json
    assert data["outcome"] == "chosen" and len(data["ranking"]) == 64
    row = data["ranking"][0]
    for key in (
        "rank",
        "motor_id",
        "motor_name",
        "gearhead_id",
        "gearhead_name",
        "gear_ratio",
        "mass_kg",
        "E1",
        "E2",
        "E3",
        "W1E1",
        "W2E2",
        "W3E3",
        "total",
        "feasible",
        "violated",
    ):
        assert key in row
    assert data["chosen"]["feasible"] and data["mass_budget"]["within"]


@pytest.mark.parametrize(
    ("weights", "words"),
    [
        ("0.3,0.2", "needs 3 values"),
        ("0.3,-1,0.5", "negative"),
        ("0,0,0", "all zero"),
        ("a,b,c", "numbers"),
    ],
)
def test_select_rejects_bad_weights(capsys, weights, words):
    code, _, err = run(capsys, "select", "qdd", "--weights", weights)
    assert code == 2 and "--weights" in err and words in err


@pytest.mark.slow
def test_select_with_no_feasible_candidate_is_an_outcome(capsys, tmp_path):
    code, out, _ = run(
        capsys,
        "select",
        "qdd",
        "--duration",
        "1",
        "--mass-limit",
        "0.1",
        "--json",
        "--out",
        str(tmp_path),
    )
    data = json.loads(out)
    assert code == 1 and data["outcome"] == "none_feasible" and data["chosen"] is None
    assert "mass" in data["reason"]
    assert (tmp_path / "ranking.csv").exists() and (tmp_path / "cost_maps.png").exists()


def test_select_sea_user_catalogue(capsys, tmp_path):
    (tmp_path / "gearheads.csv").write_text(
        "id,mass_kg,inertia_kgm2,ratio,efficiency\nGa,0.36,9.1e-7,26,0.81\nGb,0.46,1.4e-6,126,0.72\n"
    )
    (tmp_path / "springs.csv").write_text("id,stiffness_Nm_rad\nSa,910\n")
    code, out, _ = run(
        capsys, "select", "sea", "--catalog", str(tmp_path), "--duration", "1", "--json"
    )
    data = json.loads(out)
    assert code == 0 and len(data["ranking"]) == 2
    assert {r["gearhead_id"] for r in data["ranking"]} == {"Ga", "Gb"}
    assert data["per_motor"][0]["motor_id"] == "M4.3-1"


@pytest.mark.slow
def test_tune_commands(capsys, tmp_path):
    code, out, _ = run(capsys, "tune", "position", "--alphas", "10.1,15.1,17.1,20.1", "--json")
    data = json.loads(out)
    assert code == 0 and data["proposed_alpha"] == 15.1 and len(data["sweep"]) == 4
    code, out, _ = run(
        capsys,
        "tune",
        "torque",
        "--sea",
        "M4.3-1,G4.4-1,S4.4-10",
        "--alphas",
        "1.1:9.1:2",
        "--json",
        "--out",
        str(tmp_path),
    )
    data = json.loads(out)
    assert code == 0 and data["proposed"][0]["alpha"] == 5.1
    assert (tmp_path / "torque_alpha_sweep.png").exists()
    code, _, err = run(capsys, "tune", "torque", "--alphas", "0.5:3:1")
    assert code == 2 and "--alphas" in err
