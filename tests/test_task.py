"""Tasks from data: CSV parsing and validation, the quintic interpolant, periodicity, and
the task as a reference of the one core (arm, leg, torque demand)."""

from __future__ import annotations

import math
import runpy
from pathlib import Path

import numpy as np
import pytest

import jointlab as jl
from jointlab.errors import TaskError
from jointlab.models.references import Sinusoid
from jointlab.models.task import DutyCycle, Task, load_task
from jointlab.sim.simulate import SimOptions
from jointlab.thesis.leg import leg_case, squat_profile

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"
SINUSOID_CSV = EXAMPLES / "task_sinusoid.csv"


def two_tone(t):
    """q, q̇, q̈ of a two-tone trajectory (not periodic over 1.3 s). [rad, rad/s, rad/s²]"""
    w1, w2 = 2 * np.pi, 6 * np.pi
    q = 0.8 * np.sin(w1 * t) + 0.3 * np.sin(w2 * t + 0.4)
    dq = 0.8 * w1 * np.cos(w1 * t) + 0.3 * w2 * np.cos(w2 * t + 0.4)
    ddq = -0.8 * w1**2 * np.sin(w1 * t) - 0.3 * w2**2 * np.sin(w2 * t + 0.4)
    return q, dq, ddq


def write(path: Path, text: str) -> Path:
    path.write_text(text, encoding="utf-8")
    return path


def lines(*columns) -> str:
    """CSV rows, one per sample, of the given columns (full precision)."""
    table = np.column_stack(columns).tolist()
    return "".join(",".join(repr(v) for v in row) + "\n" for row in table)


def samples(n: int = 8, column: str = "q") -> str:
    t = np.arange(n) * 0.1
    return f"t,{column}\n" + lines(t, np.sin(t))


# -- the thesis sinusoid as samples ------------------------------------------------------


def test_example_script_writes_the_committed_csv(tmp_path):
    module = runpy.run_path(str(EXAMPLES / "make_examples.py"))
    module["main"]([str(tmp_path)])
    assert (tmp_path / "task_sinusoid.csv").read_bytes() == SINUSOID_CSV.read_bytes()


def test_example_csv_is_the_thesis_reference():
    task = load_task(SINUSOID_CSV)
    ref = jl.thesis.thesis_reference()
    assert task.kind == "angle" and task.columns == ("q",) and task.periodic
    assert task.duration == 5.0 and len(task.time) == 5001
    t = np.linspace(0.0, 5.0, 7777)
    assert np.abs(task.value(t)[:, 0] - ref.value(t)).max() < 1e-12
    assert np.abs(task.derivative(t)[:, 0] - ref.derivative(t)).max() < 1e-9
    assert task.bandwidth_hz == pytest.approx(2.0)


@pytest.mark.parametrize("kind", ["qdd", "sea", "redundant"])
def test_sampled_sinusoid_reproduces_builtin_energies(kind, thesis_results):
    """1-kHz samples of Eq. 3.6 give the built-in Sinusoid's losses within 0.5 %."""
    task = load_task(SINUSOID_CSV)
    result = jl.simulate(jl.thesis_case(kind, reference=task))
    assert result.method[0] == "etdab4"  # auto: a 2-Hz input at 1-ms samples
    for window in ("steady", "full"):
        got, want = result[0].energy(window), thesis_results[kind].energy(window)
        for key in ("heat_J", "friction_J", "total_J"):
            assert got[key] == pytest.approx(want[key], rel=5e-3), (window, key)


@pytest.mark.parametrize("method", ["rk4", "etdrk4", "etdab4"])
def test_both_integrator_families_take_a_task(method):
    """The sampled sinusoid on the SEA equals the generator reference under each method,
    including the start, where an input of time used to fool ETDAB4 (rows fed only by
    the reference looked linear at t = 0, and its low-order start missed the kick)."""
    task = load_task(SINUSOID_CSV)
    options = SimOptions(duration=0.2, steady_from=0.1, method=method)
    for window in ("full", "steady"):
        got = jl.simulate(jl.thesis_case("sea", reference=task), options)[0].energy(window)
        want = jl.simulate(jl.thesis_case("sea"), options)[0].energy(window)
        assert got["total_J"] == pytest.approx(want["total_J"], rel=1e-4), window


# -- the interpolant ---------------------------------------------------------------------


def observed_order(errors, ratio=2.0):
    return math.log(errors[-2] / errors[-1], ratio)


@pytest.mark.parametrize("jitter", [0.0, 0.3])
def test_spline_converges_at_its_order(jitter):
    """The quintic spline's error falls as h⁶ (value) and h⁵ (rate), uniform or not."""
    length = 1.3
    fine = np.linspace(0.0, length, 20001)
    exact_q, exact_dq, exact_ddq = two_tone(fine)
    rng = np.random.default_rng(1)
    value_errors, rate_errors, acceleration_errors = [], [], []
    for n in (40, 80, 160):
        t = np.linspace(0.0, length, n + 1)
        t[1:-1] += rng.uniform(-jitter, jitter, n - 1) * (length / n)
        task = Task(t, two_tone(t)[0])
        assert not task.periodic
        value_errors.append(np.abs(task.value(fine)[:, 0] - exact_q).max())
        rate_errors.append(np.abs(task.derivative(fine)[:, 0] - exact_dq).max())
        acceleration_errors.append(np.abs(task.acceleration(fine)[:, 0] - exact_ddq).max())
    assert value_errors[0] > value_errors[1] > value_errors[2]
    assert observed_order(value_errors) > 5.5
    assert observed_order(rate_errors) > 4.5
    assert observed_order(acceleration_errors) > 3.5


def test_given_rates_use_the_quintic_hermite():
    """Given q, q̇, q̈: matched exactly at the samples, error O(h⁶); q̇ only: O(h⁶) too."""
    length = 1.3
    fine = np.linspace(0.0, length, 20001)
    exact_q, exact_dq, _ = two_tone(fine)
    errors = {"both": [], "rates": []}
    for n in (40, 80, 160):
        t = np.linspace(0.0, length, n + 1)
        q, dq, ddq = two_tone(t)
        both = Task(t, q, rates=dq, accelerations=ddq)
        np.testing.assert_allclose(both.value(t)[:, 0], q, atol=1e-12)
        np.testing.assert_allclose(both.derivative(t)[:, 0], dq, atol=1e-9)
        np.testing.assert_allclose(both.acceleration(t)[:, 0], ddq, rtol=1e-9, atol=1e-7)
        errors["both"].append(np.abs(both.value(fine)[:, 0] - exact_q).max())
        errors["rates"].append(np.abs(Task(t, q, rates=dq).value(fine)[:, 0] - exact_q).max())
    assert observed_order(errors["both"]) > 5.5
    assert observed_order(errors["rates"]) > 5.0
    t = np.linspace(0.0, length, 41)
    rate_error = np.abs(Task(t, two_tone(t)[0], rates=two_tone(t)[1]).derivative(fine)[:, 0])
    assert (rate_error - np.abs(exact_dq)).max() < 1e-2


def test_simulated_energy_converges_as_sampling_gets_finer():
    """Losses from a sampled sinusoid converge like the spline (h⁶) as the samples get
    finer: against the same task at 1 kHz (one integrator treatment), which itself is
    the exact generator reference's to 1e-5."""
    options = SimOptions(duration=1.0, steady_from=0.5)

    def steady_loss(reference) -> float:
        case = jl.thesis_case("qdd", reference=reference)
        return jl.simulate(case, options)[0].energy("steady")["total_J"]

    def sampled(rate: int) -> Task:
        t = np.arange(rate + 1) / rate
        return Task(t, jl.thesis.thesis_reference().value(t))

    finest = steady_loss(sampled(1000))
    assert finest == pytest.approx(steady_loss(jl.thesis.thesis_reference()), rel=1e-5)
    errors = [abs(steady_loss(sampled(rate)) / finest - 1) for rate in (20, 40, 80)]
    assert errors[0] > errors[1] > errors[2]
    assert observed_order(errors) > 5.0
    assert errors[-1] < 1e-8


# -- periodicity and beyond the end ------------------------------------------------------


def test_periodic_detection_and_repetition():
    t = np.linspace(0.0, 2.0, 201)  # two whole periods of a 1-Hz tone
    q = 0.5 + np.sin(2 * np.pi * t)
    task = Task(t, q)
    assert task.periodic
    probe = np.linspace(0.0, 2.0, 333)
    np.testing.assert_allclose(task.value(probe + 2.0), task.value(probe), atol=1e-12)
    np.testing.assert_allclose(task.value(probe + 6.0), task.value(probe), atol=1e-12)
    # smooth across the seam: left and right of t = 2 s agree in value, rate, acceleration
    for get in (task.value, task.derivative, task.acceleration):
        left, right = get(np.array([2.0 - 1e-9, 2.0 + 1e-9]))[:, 0]
        assert left == pytest.approx(right, abs=1e-5)


def test_not_periodic_when_the_ends_differ():
    t = np.linspace(0.0, 1.25, 126)
    task = Task(t, np.sin(2 * np.pi * t))  # ends at a peak: value differs
    assert not task.periodic
    # ends match in value but not in slope: a half period of sin
    half = Task(np.linspace(0.0, 0.5, 51), np.sin(2 * np.pi * np.linspace(0.0, 0.5, 51)))
    assert not half.periodic
    # a non-periodic task holds its last value beyond the end, with zero rate
    np.testing.assert_allclose(task.value(np.array([3.0, 9.0]))[:, 0], np.sin(2 * np.pi * 1.25))
    assert (task.derivative(np.array([1.3, 9.0])) == 0).all()
    value, rate = task.evaluate(5.0)
    assert value[0] == pytest.approx(1.0) and rate[0] == 0.0


def test_periodic_declared_in_the_file_or_the_call(tmp_path):
    t = np.linspace(0.0, 1.0, 11)
    body = "t,q\n" + lines(t, np.cos(2 * np.pi * t))
    plain = write(tmp_path / "plain.csv", body)
    assert load_task(plain).periodic  # detected
    assert not load_task(plain, periodic=False).periodic
    declared = write(tmp_path / "declared.csv", "# periodic\n" + body)
    assert load_task(declared).periodic
    off = write(tmp_path / "off.csv", "# periodic: false\n" + body)
    assert not load_task(off).periodic
    ramp = write(tmp_path / "ramp.csv", "# periodic\n" + samples())
    with pytest.raises(TaskError, match="declared periodic") as error:
        load_task(ramp)
    assert (error.value.row, error.value.column) == (10, "q")  # the last line of the file


def test_bandwidth_follows_the_spectrum_and_picks_the_integrator():
    t = np.arange(2001) / 1000  # 2 s at 1 kHz
    slow = Task(t, np.sin(2 * np.pi * t) + 0.01 * np.sin(2 * np.pi * 7 * t))
    assert slow.bandwidth_hz == pytest.approx(7.0)  # the 7-Hz tone holds > 0.1 % of q̇²
    assert Task(t, np.sin(2 * np.pi * t)).bandwidth_hz == pytest.approx(1.0)
    assert Task(t, np.full_like(t, 0.3)).bandwidth_hz == 0.0
    fast = Task(t, 0.1 * np.sin(2 * np.pi * 20 * t))  # 20 Hz · 1 ms > SMOOTH_INPUT
    options = SimOptions(duration=0.02, steady_from=0.0)
    methods = [
        jl.simulate(jl.thesis_case("qdd", reference=r), options).method[0] for r in (slow, fast)
    ]
    assert methods == ["etdab4", "rk4"]


# -- the core: torque tasks, the leg, batches --------------------------------------------


def test_torque_task_drives_the_torque_demand(tmp_path):
    t = np.arange(501) / 1000
    tau = 0.5 * np.sin(2 * np.pi * 2 * t)
    path = write(tmp_path / "tau.csv", "t,tau\n" + lines(t, tau))
    task = load_task(path)
    assert task.kind == "torque" and task.columns == ("tau",)
    options = SimOptions(duration=0.5, steady_from=0.1, demand="torque", locked_link=True)
    got = jl.simulate(jl.thesis_case("sea", reference=task), options)[0].energy("full")
    want = jl.simulate(jl.thesis_case("sea", reference=Sinusoid(0.5, 2.0)), options)[0]
    assert got["total_J"] == pytest.approx(want.energy("full")["total_J"], rel=1e-3)


def test_chain_task_runs_through_the_leg(tmp_path):
    """The squat, sampled at 1 kHz into q1..q3, gives the squat's leg losses."""
    profile = squat_profile("high")
    t = np.arange(int(profile.duration * 1000) + 1) / 1000
    q = profile.value(t)
    task = load_task(write(tmp_path / "squat.csv", "t,q1,q2,q3\n" + lines(t, q)))
    assert task.columns == ("q1", "q2", "q3") and task.n_joints == 3
    options = SimOptions(duration=2.5, steady_from=0.0, initial_angle="reference", record=False)
    got = jl.simulate(leg_case("dd", profile=task), options)[0].energy("full")
    want = jl.simulate(leg_case("dd", profile=profile), options)[0].energy("full")
    assert got["total_J"] == pytest.approx(want["total_J"], rel=5e-3)
    with pytest.raises(ValueError, match="3 column"):
        jl.simulate(jl.thesis_case("dd", reference=task), options)


def test_a_batch_of_different_tasks_equals_each_alone():
    t = np.arange(301) / 1000
    tasks = [Task(t, a * np.sin(2 * np.pi * 3 * t)) for a in (0.2, 0.4)]
    options = SimOptions(duration=0.3, steady_from=0.1)
    cases = [jl.thesis_case("qdd", reference=r) for r in tasks]
    batch = jl.simulate(cases, options)
    for i, case in enumerate(cases):
        alone = jl.simulate(case, options)[0].energy("full")["total_J"]
        assert batch[i].energy("full")["total_J"] == pytest.approx(alone, rel=1e-12)


# -- validation: file, row and column ----------------------------------------------------


@pytest.mark.parametrize(
    ("text", "row", "column", "message"),
    [
        ("t,q\n0,0\n0.1,1\n0.1,2\n0.3,3\n0.4,4\n0.5,5\n", 4, "t", "strictly increasing"),
        ("t,q\n0,0\n0.1,1\n0.05,2\n0.3,3\n0.4,4\n0.5,5\n", 4, "t", "strictly increasing"),
        ("t,q\n0,0\n0.1,nan\n0.2,2\n0.3,3\n0.4,4\n0.5,5\n", 3, "q", "not a finite number"),
        ("t,q\n0,0\n0.1,inf\n0.2,2\n0.3,3\n0.4,4\n0.5,5\n", 3, "q", "not a finite number"),
        ("t,q\n0,0\n0.1,1\n0.2,abc\n0.3,3\n0.4,4\n0.5,5\n", 4, "q", "not a number"),
        ("t,q\n0,0\n0.1,\n0.2,2\n0.3,3\n0.4,4\n0.5,5\n", 3, "q", "value is missing"),
        ("t,q\n0,0\n0.1\n0.2,2\n0.3,3\n0.4,4\n0.5,5\n", 3, "q", "value is missing"),
        ("t,q\n0,0\n0.1,1,7\n0.2,2\n0.3,3\n0.4,4\n0.5,5\n", 3, None, "more cells"),
        ("# note\nt,q,x\n0,0,0\n", 2, "x", "unknown column"),
        ("t,q,q\n0,0,0\n", 1, "q", "duplicated column"),
        ("t,q,tau\n0,0,0\n", 1, "q", "not both"),
        ("t,q1,q3\n0,0,0\n", 1, "q2", "column is missing"),
        ("t,q,q1\n0,0,0\n", 1, "q", "not both"),
        ("t,q1,q2,dq1\n0,0,0,0\n", 1, "dq2", "must match"),
        ("t,q,ddq\n0,0,0\n", 1, "ddq", "ddq needs dq"),
        ("q\n0\n", 1, "t", "missing"),
        ("t,dq\n0,0\n", 1, "q", "no values"),
        ("t,t1,q\n0,0,0\n", 1, "t1", "unknown column"),
        ("t,q0\n0,0\n", 1, "q0", "unknown column"),
        ("t,tau,dq\n0,0,0\n", 1, "dq", "not both"),
    ],
)
def test_validation_names_file_row_and_column(tmp_path, text, row, column, message):
    path = write(tmp_path / "bad.csv", text)
    with pytest.raises(TaskError, match=message) as error:
        load_task(path)
    assert (error.value.path, error.value.row, error.value.column) == (str(path), row, column)
    assert str(error.value).startswith(str(path))
    if row is not None:
        assert f"row {row}" in str(error.value)
    if column is not None:
        assert f"column '{column}'" in str(error.value)
    assert isinstance(error.value, ValueError)


def test_file_level_errors(tmp_path):
    few = write(tmp_path / "few.csv", samples(5))
    with pytest.raises(TaskError, match="at least 6 samples") as error:
        load_task(few)
    assert error.value.path == str(few)
    with pytest.raises(TaskError, match="empty"):
        load_task(write(tmp_path / "empty.csv", "# only a comment\n\n"))
    latin = tmp_path / "latin.csv"
    latin.write_bytes("# température\nt,q\n".encode("latin-1"))
    with pytest.raises(TaskError, match="not UTF-8") as error:
        load_task(latin)
    assert error.value.path == str(latin)
    with pytest.raises(TaskError, match="cannot read"):
        load_task(tmp_path / "missing.csv")


def test_bom_spaces_comments_and_chains_are_read(tmp_path):
    text = "\ufeff# a recorded squat\n t , q1 , q2 \n" + "".join(
        f"{k / 10!r}, {k!r} ,{-k!r}\n# a comment between rows\n" for k in range(8)
    )
    task = load_task(write(tmp_path / "bom.csv", text))
    assert task.columns == ("q1", "q2")
    np.testing.assert_allclose(task.value(np.array([0.35]))[0], [3.5, -3.5])
    assert task.rows == (3, 5, 7, 9, 11, 13, 15, 17)


def test_time_starts_at_the_first_sample():
    task = Task(np.arange(10) * 0.1 + 12.0, np.arange(10.0))
    assert task.time[0] == 0.0 and task.duration == pytest.approx(0.9)
    assert task.value(0.45)[0] == pytest.approx(4.5)


def test_array_errors_name_the_sample():
    with pytest.raises(TaskError, match="strictly increasing") as error:
        Task(np.array([0.0, 0.1, 0.2, 0.2, 0.4, 0.5]), np.zeros(6), source="mine")
    assert (error.value.path, error.value.row, error.value.column) == ("mine", 4, "t")
    with pytest.raises(TaskError, match="not finite") as error:
        Task(np.arange(6.0), np.array([[0, 0], [0, 1], [0, 2], [0, np.nan], [0, 4], [0, 5]]))
    assert (error.value.row, error.value.column) == (4, "q2")
    with pytest.raises(TaskError, match="takes no rates"):
        Task(np.arange(6.0), np.zeros(6), rates=np.zeros(6), kind="torque")
    with pytest.raises(TaskError, match="kind"):
        Task(np.arange(6.0), np.zeros(6), kind="speed")  # type: ignore[arg-type]


# -- duty cycles -------------------------------------------------------------------------


def test_duty_cycle_weights_are_relative_and_combine_as_a_weighted_sum():
    t = np.arange(8) * 0.1
    walk, stairs = Task(t, np.sin(t)), Task(t, np.cos(t))
    cycle = DutyCycle((walk, stairs), (7, 3))
    assert cycle.weights == pytest.approx((0.7, 0.3))
    assert DutyCycle((walk, stairs)).weights == (0.5, 0.5)
    assert cycle.combine([10.0, 20.0]) == pytest.approx(13.0)
    energies = [{"heat_J": 1.0, "total_J": 2.0}, {"heat_J": 3.0, "total_J": 6.0}]
    assert cycle.combine(energies) == pytest.approx({"heat_J": 1.6, "total_J": 3.2})
    nested = [{"full": {"total_J": 1.0}}, {"full": {"total_J": 2.0}}]
    assert cycle.combine(nested) == {"full": {"total_J": pytest.approx(1.3)}}
    assert cycle.combine([1.0, None]) is None
    for weights in ((0.7, 0.0), (0.7, -0.3), (0.7, math.nan), (1.0,), (True, 1.0)):
        with pytest.raises(ValueError, match="weights"):
            DutyCycle((walk, stairs), weights)
    with pytest.raises(ValueError, match="keys"):
        cycle.combine([{"a": 1.0}, {"b": 1.0}])
    with pytest.raises(ValueError, match="2 results"):
        cycle.combine([1.0])
