"""The CLI's one output helper and its boundary: null for NaN, exit 130 and exit 2."""

import argparse
import errno
import json
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import jointlab.cli.catalog as catalog_command
import jointlab.cli.output as output
from jointlab.cli import main

MOTOR_HEADER = (
    "id,nominal_voltage_V,mass_kg,rotor_inertia_kgm2,viscous_friction_Nms_rad,"
    "no_load_speed_rad_s,stall_torque_Nm,power_W\n"
)


def test_to_json_writes_null_for_nan_inf_and_na():
    text = output.to_json(
        {"nan": math.nan, "inf": [np.inf, -np.inf, 1.5], "na": pd.NA, "n": np.int64(3)}
    )
    assert "NaN" not in text and "Infinity" not in text
    assert json.loads(text) == {"nan": None, "inf": [None, None, 1.5], "na": None, "n": 3}


def test_to_json_refuses_nan_that_slips_past_json_ready(monkeypatch):
    monkeypatch.setattr(output, "json_ready", lambda value: value)
    with pytest.raises(ValueError, match="not JSON compliant"):
        output.to_json({"x": math.nan})


def test_records_of_a_nullable_table_are_null():
    frame = pd.DataFrame({"a": [1.0, math.nan]}).astype("Float64")
    assert output.records(frame) == [{"a": 1.0}, {"a": None}]


def test_emit_prints_json_or_text_and_writes_the_out_folder(tmp_path, capsys):
    args = argparse.Namespace(json=True, out=tmp_path / "o")
    table = pd.DataFrame({"x": [1.0, math.nan]})
    output.emit(args, {"x": math.nan}, "never", files={"t.csv": table, "d.json": "{}"})
    assert json.loads(capsys.readouterr().out) == {"x": None}
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["d.json", "t.csv"]
    assert pd.read_csv(tmp_path / "o" / "t.csv")["x"].tolist()[0] == 1.0
    output.emit(argparse.Namespace(json=False, out=None), {}, lambda: "two\nlines")
    assert capsys.readouterr().out == "two\nlines\n"


def test_emit_writes_nothing_when_a_figure_fails(tmp_path, capsys):
    def broken():
        raise RuntimeError("cannot draw")

    out = tmp_path / "o"
    args = argparse.Namespace(json=True, out=out)
    with pytest.raises(RuntimeError, match="cannot draw"):
        output.emit(args, {}, "", files={"t.csv": pd.DataFrame({"x": [1]})}, figures={"f": broken})
    assert not out.exists() and capsys.readouterr().out == ""


def test_catalog_json_has_null_for_an_empty_optional_cell(tmp_path, capsys):
    motors = tmp_path / "m.csv"
    motors.write_text(MOTOR_HEADER + "X1,60,0.988,5e-4,3e-4,207,13,\n")
    assert main(["catalog", "--motors", str(motors), "--json"]) == 0
    text = capsys.readouterr().out
    assert "NaN" not in text and json.loads(text)["motors"][0]["power"] is None


def test_ctrl_c_prints_one_line_and_exits_130(monkeypatch, capsys):
    def interrupted(args):
        raise KeyboardInterrupt

    monkeypatch.setattr(catalog_command, "arm_catalog", interrupted)
    assert main(["catalog", "--json"]) == 130
    out = capsys.readouterr()
    assert out.out == "" and out.err == "jointlab: interrupted\n"


def test_a_closed_pipe_exits_141_without_a_traceback():
    import subprocess
    import sys

    child = subprocess.Popen(
        [
            sys.executable,
            "-c",
            "import jointlab.cli as c; raise SystemExit(c.main(['catalog', '--json']))",
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    child.stdout.close()  # the reader is gone before the child writes
    with child.stderr:
        err = child.stderr.read().decode()
    assert child.wait(timeout=120) == 141
    assert "Traceback" not in err and "BrokenPipe" not in err


def test_an_out_folder_under_a_file_exits_2_naming_the_option(tmp_path, capsys):
    blocker = tmp_path / "file.txt"
    blocker.write_text("keep me")
    out = blocker / "sub"
    argv = ["catalog", "--synthetic", "1,1,1", "--out", str(out)]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"jointlab: error: --out {out}: ") and err.count("\n") == 1
    assert blocker.read_text() == "keep me"


@pytest.mark.parametrize("where", ["file", "under-a-file"])
def test_an_unwritable_out_of_emit_exits_2_naming_the_option(tmp_path, capsys, where):
    blocker = tmp_path / "file.txt"
    blocker.write_text("keep me")
    out = blocker if where == "file" else blocker / "sub"
    assert main(["tune", "position", "--alphas", "15.1", "--out", str(out), "--json"]) == 2
    captured = capsys.readouterr()
    assert captured.out == ""  # nothing printed as if it had worked
    assert captured.err.startswith(f"jointlab: error: --out {out}: ")
    assert captured.err.count("\n") == 1 and blocker.read_text() == "keep me"


def test_a_folder_given_for_a_file_exits_2_naming_the_option(tmp_path, capsys):
    argv = ["simulate", "arm", "--actuator", "dd", "--duration", "0.2", "--steady-from", "0.1"]
    assert main([*argv, "--save-trajectory", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"jointlab: error: --save-trajectory {tmp_path}: ")
    assert list(tmp_path.iterdir()) == []  # no temporary file left


@pytest.mark.parametrize("flag", ["--out", "--motors"])
def test_an_empty_path_is_refused_naming_the_option(capsys, flag):
    with pytest.raises(SystemExit) as info:
        main(["catalog", "--synthetic", "1,1,1", flag, ""])
    assert info.value.code == 2 and f"argument {flag}: must be a path" in capsys.readouterr().err


def test_path_error_names_the_option_of_the_file_or_its_temporary():
    args = argparse.Namespace(out=Path("a/rep"), motors=Path("m.csv"), json=False)
    denied = OSError(errno.EACCES, "Permission denied", "a/.repint.x1")
    assert output.path_error(args, denied) == "--out a/rep: Permission denied: a/.repint.x1"
    inside = OSError(errno.EISDIR, "Is a directory", "a/rep/index.html")
    assert output.path_error(args, inside).startswith("--out a/rep: Is a directory")
    read = OSError(errno.EACCES, "Permission denied", "m.csv")
    assert output.path_error(args, read) == "--motors m.csv: Permission denied"
    assert output.path_error(args, OSError(errno.EACCES, "Permission denied", "/etc/x")) is None
    assert output.path_error(args, OSError(errno.ENOSPC, "No space left on device")) is None
