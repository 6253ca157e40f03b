"""The command line under careless or hostile use (issue 13): interruptions, runs too big
to finish, silent fallbacks, and strict JSON on degenerate inputs."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from jointlab.cli import main

SRC = str(Path(__file__).resolve().parents[1] / "src")

# A driver that signals when the CLI is past its imports; with PAUSE set, atomic writes
# stop once their temporary file holds the content, so a signal lands mid-write.
DRIVER = """
import os, sys, time
import jointlab.files as files
from jointlab.cli import main
if os.environ.get("PAUSE"):
    def paused(path):
        print("writing", file=sys.stderr, flush=True)
        time.sleep(60)
    files.default_mode = paused
print("ready", file=sys.stderr, flush=True)
sys.exit(main(sys.argv[1:]))
"""


def start(cwd: Path, *argv: str, pause: bool = False) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=SRC)
    env.pop("JOINTLAB_DEBUG", None)
    if pause:
        env["PAUSE"] = "1"
    return subprocess.Popen(
        [sys.executable, "-c", DRIVER, *argv],
        cwd=cwd,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def wait_for(proc: subprocess.Popen, word: str) -> None:
    assert proc.stderr is not None
    line = proc.stderr.readline()
    while line and line.strip() != word:
        line = proc.stderr.readline()
    assert line.strip() == word, f"the run ended before {word!r}"


def finish(proc: subprocess.Popen) -> tuple[int, str]:
    _, err = proc.communicate(timeout=120)
    return proc.returncode, err


SIGNALS = [(signal.SIGINT, 130, "interrupted"), (signal.SIGTERM, 143, "terminated")]


@pytest.mark.parametrize(("sig", "code", "word"), SIGNALS)
def test_signal_during_a_write_leaves_no_temporary_file(tmp_path, sig, code, word):
    args = ("simulate", "arm", "--actuator", "qdd", "--duration", "0.2", "--steady-from", "0.1")
    proc = start(tmp_path, *args, "--save-trajectory", "F.csv", pause=True)
    wait_for(proc, "writing")
    assert [p.name for p in tmp_path.iterdir() if p.name.endswith(".tmp")]  # mid-write
    proc.send_signal(sig)
    rc, err = finish(proc)
    assert rc == code
    assert err.strip().splitlines() == [f"jointlab: {word}"]  # one line, no traceback
    assert list(tmp_path.iterdir()) == []  # neither F.csv nor .F.csv.*.tmp


@pytest.mark.parametrize(("sig", "code", "word"), SIGNALS)
def test_signal_during_reproduce_leaves_no_build_folder(tmp_path, sig, code, word):
    (tmp_path / "keep.txt").write_text("user's file")
    proc = start(tmp_path, "reproduce", "--quick", "--out", "D")
    wait_for(proc, "ready")
    deadline = time.monotonic() + 120
    while not any(p.name.startswith(".D.") for p in tmp_path.iterdir()):
        assert proc.poll() is None and time.monotonic() < deadline, "no build folder made"
        time.sleep(0.05)
    proc.send_signal(sig)
    rc, err = finish(proc)
    assert rc == code
    assert err.strip().splitlines()[-1] == f"jointlab: {word}"
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.txt"]


def test_sigterm_handler_is_restored_after_main(capsys):
    before = signal.getsignal(signal.SIGTERM)
    assert main(["catalog", "--table", "4.1", "--json"]) == 0
    assert signal.getsignal(signal.SIGTERM) is before
    json.loads(capsys.readouterr().out)
