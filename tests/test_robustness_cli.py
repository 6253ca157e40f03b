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


# --- runs that never end, and tables that do not fit (issue 13, item 3) ---


def cli(capsys, *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out = capsys.readouterr()
    return code, out.out, out.err


STIFF = [
    (
        (
            "simulate arm --actuator redundant --duration 1 --coulomb --coulomb-speed 1e-12 "
            "--illustrative-physics"
        ),
        "--coulomb-speed",
    ),
    ("map --freqs 2 --fmin 1 --fmax 10 --amplitudes 2 --cutoffs 1,5 --torque-alpha 1e6", "Kp"),
    ("bandwidth --sweep-time 1 --cutoffs 5 --torque-alpha 1e6", "--torque-alpha"),
    (
        "robustness --seeds 1 --duration 0.5 --steady-from 0.1 --noise-bandwidth 1e9",
        "--noise-bandwidth",
    ),
    ("simulate arm --actuator qdd --duration 1e7", "--duration"),
]


@pytest.mark.parametrize(("command", "named"), STIFF)
def test_runs_beyond_the_work_budget_are_refused_at_once(capsys, command, named):
    start = time.monotonic()
    code, out, err = cli(capsys, *command.split())
    assert code == 2 and out == ""
    assert named in err and "--max-steps" in err and "over the budget of 2e+08" in err
    assert len(err.strip().splitlines()) == 1
    assert time.monotonic() - start < 60  # each ran past 300 s before


def test_max_steps_moves_the_budget(capsys):
    args = ("simulate", "arm", "--actuator", "qdd", "--duration", "0.2", "--steady-from", "0.1")
    code, _, err = cli(capsys, *args, "--max-steps", "50", "--json")
    assert code == 2 and "over the budget of 50" in err
    code, out, _ = cli(capsys, *args, "--max-steps", "200", "--json")  # 200 steps needed
    assert code == 0 and json.loads(out)["status"] == "ok"


def test_library_budget_and_its_message():
    from jointlab.errors import BudgetError
    from jointlab.sim.simulate import SimOptions, simulate
    from jointlab.thesis.designs import thesis_case

    options = SimOptions(duration=0.1, steady_from=0.05, max_steps=50, record=False)
    with pytest.raises(BudgetError, match=r"SimOptions\(max_steps=100\)"):
        simulate(thesis_case("qdd"), options)
    ok = simulate(thesis_case("qdd"), SimOptions(duration=0.1, steady_from=0.05, max_steps=100))
    assert ok[0].status == "ok"
    with pytest.raises(BudgetError, match="max_steps must be a number > 0"):
        simulate(thesis_case("qdd"), SimOptions(duration=0.1, steady_from=0.05, max_steps=-1))


def test_an_overflowing_step_count_is_clipped_not_one_substep():
    import warnings

    import numpy as np

    from jointlab.sim.integrate import MAX_SUBSTEPS, substeps

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the RuntimeWarning leaked before
        n = substeps(np.array([1e3, 1e30, np.inf, 0.0]), 1e-3, 1.0, None)
    assert n.tolist() == [1, int(MAX_SUBSTEPS), 1, 1]


@pytest.mark.parametrize(
    ("command", "named"),
    [
        ("tune position --alphas 1.1:1e12:1", "--alphas"),
        ("map --freqs 1000 --amplitudes 1000 --cutoffs 1", "--freqs × --amplitudes"),
    ],
)
def test_sweeps_beyond_the_memory_budget_are_refused(capsys, command, named):
    code, _, err = cli(capsys, *command.split())
    assert code == 2 and named in err and "memory budget" in err


def test_huge_synthetic_catalogue_is_refused_and_leaves_no_folder(capsys, tmp_path):
    out = tmp_path / "syn"
    code, _, err = cli(capsys, "catalog", "--synthetic", "1e9,1,1", "--out", str(out))
    assert code == 2 and "--synthetic" in err and "1,000,000" in err
    assert not out.exists()


def test_synthetic_catalog_refuses_a_size_over_the_budget():
    from jointlab.components.synthetic import MAX_PARTS, synthetic_catalog
    from jointlab.errors import BudgetError

    with pytest.raises(BudgetError, match="n_gearheads"):
        synthetic_catalog(1, MAX_PARTS + 1)


# --- silent fallbacks and messages that name no option (item 6) ---


MOTOR_HEADER = (
    "id,name,table,row,power_W,nominal_voltage_V,mass_kg,rotor_inertia_kgm2,"
    "viscous_friction_Nms_rad,no_load_speed_rad_s,stall_torque_Nm\n"
)


@pytest.mark.parametrize(
    ("argv", "named"),
    [
        ("select qdd --catalog {empty}", "--catalog"),
        ("select qdd --motors {header}", "m.csv: no rows below the header"),
        ("simulate arm --actuator qdd --motors {header}", "m.csv: no rows below the header"),
        ("tune position --alphas=", "--alphas is empty"),
        ("select qdd --scheduler=", "--scheduler is empty"),
        ("catalog --table 9.9", "valid tables: 3.1, 4.1, 4.3, 4.4, 4.6"),
        ("simulate arm --actuator qdd --freq 1e308", "--freq"),
    ],
)
def test_nonsense_is_refused_naming_the_option(capsys, tmp_path, argv, named):
    (tmp_path / "empty").mkdir()
    header = tmp_path / "m.csv"
    header.write_text(MOTOR_HEADER)
    argv = argv.format(empty=tmp_path / "empty", header=header)
    code, out, err = cli(capsys, *argv.split())
    assert code == 2 and out == ""
    assert named in err


@pytest.mark.parametrize(
    ("argv", "named"),
    [("map --freqs -1", "--freqs"), ("catalog --seed -1", "--seed")],
)
def test_negative_counts_are_refused_by_the_parser(capsys, argv, named):
    with pytest.raises(SystemExit) as exit_:
        main(argv.split())
    assert exit_.value.code == 2
    assert f"argument {named}: must be an integer" in capsys.readouterr().err


# --- every command's --json is strict JSON on degenerate input (item 4) ---


def no_constant(name: str) -> None:
    raise AssertionError(f"{name} in the JSON")


SHORT = ("--duration", "0.2", "--steady-from", "0.1")
DEGENERATE = [
    ("simulate", "leg", "--actuator", "redundant", "--cutoffs", "1e300,1e300,1e300", "--json"),
    ("simulate", "arm", "--actuator", "redundant", "--cutoff", "1e300", *SHORT, "--json"),
    ("simulate", "arm", "--actuator", "sea", "--amplitude", "0", *SHORT, "--json"),
    ("compare", "arm", "--amplitude", "0", *SHORT, "--json"),
    ("select", "qdd", "--amplitude", "0", *SHORT, "--json"),
    (
        "map --freqs 2 --fmin 1 --fmax 2 --amplitudes 2 --amin 1e200 --amax 1e300 "
        "--cutoffs 5 --no-saturate --json"
    ).split(),
    ("tune", "position", "--alphas", "1.5,1e6", "--json"),
    ("robustness", "--seeds", "1", *SHORT, "--json"),
    ("catalog", "--table", "4.1", "--json"),
]


@pytest.mark.parametrize("argv", DEGENERATE, ids=lambda a: " ".join(a[:2]))
def test_json_is_strict_on_degenerate_input(capsys, argv):
    code, out, err = cli(capsys, *argv)
    assert code in (0, 1, 2), err
    assert "Traceback" not in err
    if code != 2:
        json.loads(out, parse_constant=no_constant)  # NaN / Infinity raise
    else:
        assert out == "" and len(err.strip().splitlines()) == 1


# --- --workers beyond the work (item 6) ---


def test_workers_are_started_only_for_the_chunks_there_are(capsys):
    from jointlab.cli.options import OnDemandPool

    with OnDemandPool(50) as pool:
        assert pool.submit(abs, -3).result(timeout=120) == 3
        assert len(pool._processes) == 1  # not 50
    args = ("select", "qdd", "--workers", "1000", *SHORT, "--json")
    code, out, err = cli(capsys, *args)
    assert code == 0 and json.loads(out)["ranking"]
    assert "--workers 1000: only 1 chunk(s) of work" in err
