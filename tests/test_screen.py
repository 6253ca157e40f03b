"""Screen, then verify (design/screen.py): the screen against the closed loop, its bounds,
and screened selections against brute force."""

from __future__ import annotations

import dataclasses
import itertools
import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import jointlab as jl
from jointlab.components.parts import Gearhead, Motor
from jointlab.design import screen
from jointlab.design.selection import _setup, sea_cases, select_qdd, select_sea
from jointlab.errors import ParameterError
from jointlab.models.control import torque_gains
from jointlab.thesis.designs import SELECTION_TORQUE_ALPHA


@pytest.fixture(scope="module")
def catalog():
    return jl.thesis_catalog()


@pytest.fixture(scope="module")
def qdd_brute(catalog):
    t41 = catalog.from_table("4.1")
    return select_qdd(t41.motors, t41.gearheads)


def _setup_default():
    names = ("arm", "reference", "position", "options")
    return dict(zip(names, _setup(None, None, None, None), strict=True))


def _pairs_by_id(table):
    return list(zip(table["motor_id"], table["gearhead_id"], strict=True))


@pytest.mark.slow
def test_qdd_screen_equals_the_closed_loop_on_the_thesis_catalogue(catalog, qdd_brute):
    """The harmonic balance is the closed loop's periodic steady state: the losses and
    peaks of the 64 pairs of Table 4.1 agree with the simulation's steady window."""
    t41 = catalog.from_table("4.1")
    pairs = list(itertools.product(t41.motors, t41.gearheads))
    found = screen.screen_qdd(pairs, **_setup_default())
    index = {(m.id, g.id): i for i, (m, g) in enumerate(pairs)}
    rows = [index[k] for k in _pairs_by_id(qdd_brute.table)]
    table = qdd_brute.table
    for j, name in enumerate(("E1", "E2", "E3")):
        np.testing.assert_allclose(found.costs[rows, j], table[name], rtol=2e-3)
    np.testing.assert_allclose(found.peak_torque[rows], table["peak_torque_Nm"], rtol=5e-3)
    np.testing.assert_allclose(found.peak_speed[rows], table["peak_speed_rad_s"], rtol=5e-3)
    assert found.converged.all()


@pytest.mark.slow
def test_bounds_are_below_the_closed_loop_and_prove_infeasibility(catalog, qdd_brute):
    """Every proven-infeasible pair is infeasible in the closed loop, and each bound is
    below the closed-loop peak it bounds."""
    t41 = catalog.from_table("4.1")
    pairs = list(itertools.product(t41.motors, t41.gearheads))
    found = screen.screen_qdd(pairs, **_setup_default())
    index = {(m.id, g.id): i for i, (m, g) in enumerate(pairs)}
    rows = np.array([index[k] for k in _pairs_by_id(qdd_brute.table)])
    table = qdd_brute.table
    assert (found.torque_bound[rows] <= table["peak_torque_Nm"].to_numpy()).all()
    assert (found.speed_bound[rows] <= table["peak_speed_rad_s"].to_numpy()).all()
    proven = found.proven_infeasible[rows]
    assert proven.any()  # the bound does prune on this catalogue
    assert not table["feasible"].to_numpy()[proven].any()


@pytest.mark.slow
def test_screened_qdd_selection_has_the_brute_force_winner(catalog, qdd_brute):
    t41 = catalog.from_table("4.1")
    result = select_qdd(t41.motors, t41.gearheads, screen_top=4)
    assert len(result.table) < len(qdd_brute.table)
    for key in ("motor_id", "gearhead_id", "total", "E1", "E2", "E3", "peak_torque_Nm"):
        assert result.chosen[key] == qdd_brute.chosen[key]
    assert result.screening["screened"] == 64
    assert result.to_dict()["screening"]["verified"] == len(result.table)
    assert "screening" not in qdd_brute.to_dict()


def test_top_at_least_the_candidate_count_is_brute_force_exactly(catalog):
    t41 = catalog.from_table("4.1")
    motors, gears = t41.motors[:1], t41.gearheads[:2]
    short = jl.SimOptions(duration=1.0)
    brute = select_qdd(motors, gears, options=short)
    for top in (2, 10):
        result = select_qdd(motors, gears, options=short, screen_top=top)
        assert result.screening is None
        assert result.to_dict() == brute.to_dict()


@pytest.mark.parametrize("top", [0, -3, 2.5, True, "8"])
def test_screen_top_must_be_a_positive_integer(catalog, top):
    t41 = catalog.from_table("4.1")
    with pytest.raises(ParameterError, match="screen_top"):
        select_qdd(t41.motors[:1], t41.gearheads[:1], screen_top=top)


def test_batched_torque_gains_equal_the_scalar_function(catalog):
    t46 = catalog.from_table("4.6")
    drives = [
        jl.SeriesElastic(m, g, s) for m in t46.motors for g in t46.gearheads for s in t46.springs
    ]
    n = np.array([d.elastic.ratio for d in drives])
    k = np.array([d.series_spring.stiffness for d in drives])
    j = np.array([d.elastic.inertia for d in drives])
    b = np.array([d.elastic.damping for d in drives])
    kp, kd = screen.torque_gains_batch(n, k, j, b, SELECTION_TORQUE_ALPHA)
    want = np.array(
        [torque_gains(*x, SELECTION_TORQUE_ALPHA) for x in zip(n, k, j, b, strict=True)]
    )
    np.testing.assert_allclose(kp, want[:, 0], rtol=1e-14)
    np.testing.assert_allclose(kd, want[:, 1], rtol=1e-12)


def test_parseval_mean_square():
    rng = np.random.default_rng(3)
    x = rng.normal(size=(5, 32))
    np.testing.assert_allclose(screen.mean_square(np.fft.rfft(x, axis=1), 32), (x**2).mean(axis=1))


def test_free_link_motion_is_the_pendulum():
    """The bare link from horizontal swings to the other horizontal and back: period
    4 K(sin 45°) √(I / k) of the 180° pendulum."""
    from scipy.special import ellipk

    arm = jl.Arm()
    period, q = screen.free_link_motion(arm, 0.0, 64)
    expected = 4 * ellipk(0.5) * math.sqrt(arm.inertia / arm.gravity_stiffness)
    assert period == pytest.approx(expected, rel=1e-7)
    assert q.min() == pytest.approx(-math.pi, abs=1e-2)
    assert q[0] == 0.0


@st.composite
def _qdd_pairs(draw):
    count = draw(st.integers(1, 6))
    out = []
    for i in range(count):
        stall = draw(st.floats(0.05, 3.0))
        speed = draw(st.floats(100.0, 1500.0))
        motor = Motor(
            id=f"m{i}",
            name=f"m{i}",
            mass=0.3,
            rotor_inertia=draw(st.floats(5e-7, 5e-4)),
            viscous_friction=draw(st.floats(1e-7, 1e-4)),
            no_load_speed=speed,
            stall_torque=stall,
            nominal_voltage=24.0,
        )
        gear = Gearhead(
            id=f"g{i}",
            name=f"g{i}",
            mass=0.2,
            inertia=draw(st.floats(0.0, 2e-5)),
            ratio=draw(st.floats(1.0, 40.0)),
            efficiency=draw(st.floats(0.6, 1.0)),
        )
        out.append((motor, gear))
    return out


@pytest.mark.slow
@settings(max_examples=4, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_qdd_pairs())
def test_property_qdd_bounds_are_lower_bounds(pairs):
    """On random QDDs: the provable bounds never exceed the closed-loop peaks, and where
    the linear loop's transient has decayed by the steady window (e^(σ t) < 1e-3, σ its
    slowest pole's real part) the screen's estimate of the peaks is within 2 %."""
    setup = _setup_default()
    found = screen.screen_qdd(pairs, **setup)
    cases = [
        jl.Case(
            setup["arm"],
            (jl.Joint(jl.QuasiDirectDrive(m, g), jl.JointController(setup["position"])),),
            setup["reference"],
        )
        for m, g in pairs
    ]
    batch = jl.simulate(cases, setup["options"])
    ok = batch.status == "ok"
    assert (found.torque_bound[ok] <= batch.peak_torque[ok, 0] * (1 + 1e-9)).all()
    assert (found.speed_bound[ok] <= batch.peak_speed[ok, 0] * (1 + 1e-9)).all()
    decayed = np.array([_decayed(setup, m, g) for m, g in pairs]) & ok
    np.testing.assert_allclose(
        found.peak_torque[decayed], batch.peak_torque[decayed, 0], rtol=2e-2
    )
    np.testing.assert_allclose(found.peak_speed[decayed], batch.peak_speed[decayed, 0], rtol=2e-2)


def _decayed(setup, motor, gear) -> bool:
    drive = jl.QuasiDirectDrive(motor, gear).rigid
    arm, pd = setup["arm"], setup["position"]
    poles = np.roots(
        [
            arm.inertia + drive.reflected_inertia,
            arm.joint_friction + drive.reflected_damping + pd.kd,
            pd.kp,
        ]
    )
    return bool(math.exp(poles.real.max() * setup["options"].steady_from) < 1e-3)


@pytest.mark.slow
def test_sea_screen_equals_the_closed_loop_on_one_thesis_motor(catalog):
    """E1..E4 and peaks of one Table 4.6 motor × Table 4.4 gearheads × springs (121 SEAs)
    against the three closed-loop tests (E2 within 6 %: the screen's link swings as if
    the SEA were perfectly transparent); the screened selection picks the same winner."""
    t46 = catalog.from_table("4.6")
    motors = t46.motors[:1]
    brute = select_sea(motors, t46.gearheads, t46.springs)
    pairs = list(itertools.product(motors, t46.gearheads))
    found = screen.screen_sea(pairs, t46.springs, alpha=SELECTION_TORQUE_ALPHA, **_setup_default())
    index = {
        (m.id, g.id, s.id): i
        for i, ((m, g), s) in enumerate(itertools.product(pairs, t46.springs))
    }
    keys = zip(
        brute.table["motor_id"], brute.table["gearhead_id"], brute.table["spring_id"], strict=True
    )
    rows = np.array([index[k] for k in keys])
    for j, (name, rtol) in enumerate((("E1", 1e-3), ("E2", 6e-2), ("E3", 2e-3), ("E4", 2e-3))):
        np.testing.assert_allclose(found.costs[rows, j], brute.table[name], rtol=rtol)
    peak = brute.table["peak_torque_Nm"].to_numpy()
    assert (found.torque_bound[rows] <= peak).all()
    assert not brute.table["feasible"].to_numpy()[found.proven_infeasible[rows]].any()
    screened = select_sea(motors, t46.gearheads, t46.springs, screen_top=4)
    for key in ("motor_id", "gearhead_id", "spring_id", "total", "E1", "E2", "E3", "E4"):
        assert screened.chosen[key] == brute.chosen[key]


def test_select_sea_pairs_equal_the_product(catalog):
    t46 = catalog.from_table("4.6")
    motors, gears, springs = t46.motors[:1], t46.gearheads[:2], t46.springs[:2]
    pairs = list(itertools.product(motors, gears))
    a = sea_cases(motors, gears, springs)
    b = sea_cases((), (), springs, pairs=pairs)
    assert a == b


@pytest.mark.slow
def test_screened_sea_selection_on_the_thesis_catalogue_has_the_brute_force_winner(catalog):
    t46 = catalog.from_table("4.6")
    brute = select_sea(t46.motors, t46.gearheads, t46.springs)
    screened = select_sea(t46.motors, t46.gearheads, t46.springs, screen_top=8)
    assert screened.chosen["total"] == brute.chosen["total"]
    assert (screened.chosen["motor_id"], screened.chosen["spring_id"]) == (
        brute.chosen["motor_id"],
        brute.chosen["spring_id"],
    )


@pytest.mark.slow
@settings(max_examples=3, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(_qdd_pairs(), st.sampled_from([100.0, 280.0, 1000.0]))
def test_property_sea_bounds_are_lower_bounds(pairs, stiffness):
    setup = _setup_default()
    springs = (jl.Spring("s", "s", 0.05, stiffness),)
    found = screen.screen_sea(pairs, springs, alpha=SELECTION_TORQUE_ALPHA, **setup)
    cases = sea_cases((), (), springs, pairs=pairs)
    batch = jl.simulate(cases, setup["options"])
    ok = batch.status == "ok"
    assert (found.torque_bound[ok] <= batch.peak_torque[ok, 0] * (1 + 1e-9)).all()
    assert (found.speed_bound[ok] <= batch.peak_speed[ok, 0] * (1 + 1e-9)).all()


@pytest.mark.slow
def test_cli_screen_top(capsys):
    from jointlab.cli import main

    assert main(["select", "qdd", "--duration", "1", "--json"]) == 0
    brute = json.loads(capsys.readouterr().out)
    assert main(["select", "qdd", "--duration", "1", "--screen-top", "4", "--json"]) == 0
    screened = json.loads(capsys.readouterr().out)
    assert "screening" not in brute
    assert screened["screening"]["screen_top"] == 4
    assert len(screened["ranking"]) == screened["screening"]["verified"] < 64
    for key in ("motor_id", "gearhead_id", "total"):
        assert screened["chosen"][key] == brute["chosen"][key]


def test_cli_screen_top_must_be_positive(capsys):
    from jointlab.cli import main

    with pytest.raises(SystemExit) as stop:
        main(["select", "sea", "--screen-top", "0"])
    assert stop.value.code == 2
    assert "--screen-top" in capsys.readouterr().err


@pytest.mark.slow
def test_screen_quality_on_the_thesis_qdd_catalogue(catalog):
    from jointlab.design.screen_quality import screen_quality

    t41 = catalog.from_table("4.1")
    quality = screen_quality("qdd", list(itertools.product(t41.motors, t41.gearheads)))
    assert quality["has_winner"] and quality["winner_screen_rank"] == 1
    assert quality["in_top"][1] and not quality["winner_proven_infeasible"]
    assert quality["spearman"] > 0.999


def test_a_brute_force_over_the_limit_is_refused_before_it_starts(capsys):
    from jointlab.cli import main
    from jointlab.errors import BudgetError

    cat = jl.thesis_catalog().from_table("4.1")
    with pytest.raises(BudgetError, match=r"64 candidates × 1 run\(s\) = 64 .*--screen-top"):
        jl.select_qdd(cat.motors, cat.gearheads, max_simulations=63)
    # every compatible Maxon SEA: about 2 M simulations, refused in seconds, not run for hours
    assert main(["select", "sea", "--catalog", "maxon", "--json"]) == 2
    err = capsys.readouterr().err
    assert "1,984,719 closed-loop simulations" in err and "--screen-top K" in err


# ---------------------------------------------------------------------------------
# the real limits (screen_limits.py): the report's own checks on the screened figures


def test_rms_bound_is_below_the_rms_of_every_gravity_motion():
    """rms_bound holds whatever the motion: Y = a R + b G with G the harmonics of
    k cos q for random periodic q, random complex a, b; and it is tight (equal) when
    b = 0 and the signal is a pure offset plus fundamental."""
    from jointlab.design.screen_limits import rms_bound

    rng = np.random.default_rng(7)
    n, samples, k = 200, 32, 1.5
    t = np.arange(samples) / samples
    ref_h = np.fft.rfft(0.3 + 1.2 * np.sin(2 * np.pi * t))
    h = samples // 2 + 1
    a = rng.normal(size=(n, 2)) + 1j * rng.normal(size=(n, 2))
    b = (rng.normal(size=(n, h)) + 1j * rng.normal(size=(n, h))) * rng.uniform(0, 2, (n, 1))
    q = np.fft.irfft(rng.normal(size=(n, 5)) * 3 + 0j, n=samples, axis=1) * samples / 4
    g = np.fft.rfft(k * np.cos(q), axis=1)
    y = b * g
    y[:, :2] += a * ref_h[:2]
    rms = np.sqrt(screen.mean_square(y, samples))
    bound = rms_bound((a, b), ref_h, samples, k)
    assert (bound > 0).sum() > 20  # the test bites: many bounds are not trivially 0
    assert (bound <= rms * (1 + 1e-12)).all()
    exact = rms_bound((a, np.zeros_like(b)), ref_h, samples, k)
    y0 = np.zeros_like(y)
    y0[:, :2] = a * ref_h[:2]
    np.testing.assert_allclose(exact, np.sqrt(screen.mean_square(y0, samples)), rtol=1e-12)


def test_window_factors():
    from jointlab.design.screen_limits import window_factors

    assert window_factors(4.5, 0.5) == (1.0, 1.0)  # nine whole periods
    peak, rms = window_factors(4.5, 2.0)  # two periods and a quarter
    assert peak == 1.0 and rms == pytest.approx(math.sqrt(4.0 / 4.5))
    assert window_factors(4.5, 5.0) == (0.0, 0.0)  # not one whole period: nothing proven


def test_the_screen_reads_the_reports_limits():
    """The screen's torque limit is the torque check's (intermittent where given, else
    stall), and a continuous rating that is not given or Inf is skipped as there."""
    from jointlab.design.screen_limits import drive_table, judge

    cat = jl.thesis_catalog().from_table("4.1")
    motor, gear = cat.motors[0], cat.gearheads[0]
    rated = [
        dataclasses.replace(motor, nominal_current=i, max_intermittent_torque=t)
        for i, t in ((None, None), (math.inf, None), (0.5, 0.8 * motor.stall_torque))
    ]
    drives = [jl.QuasiDirectDrive(m, gear).rigid for m in rated]
    table = drive_table(drives)
    stall = np.array([m.stall_torque for m in rated])
    speed = np.array([m.no_load_speed for m in rated])
    big = 0.9 * stall  # within stall, beyond the intermittent torque of the last
    rms = np.full(3, 0.5 * motor.torque_constant * 1.2)  # RMS current 1.2 × 0.5 A
    figures = {
        "peak_torque": big,
        "peak_speed": 0 * speed,
        "rms_torque": rms,
        "rms_speed": 0 * speed,
    }
    yes = np.ones(3, bool)
    zero = {k: 0 * v for k, v in figures.items()}  # bounds that prove nothing
    verdict = judge(table, stall, speed, figures, zero, stable=yes, converged=yes, slack=0.05)
    np.testing.assert_allclose(verdict.torque_limit, [stall[0], stall[1], 0.8 * stall[2]])
    assert verdict.failing["torque"].tolist() == [False, False, True]
    assert verdict.failing["continuous_torque"].tolist() == [False, False, True]
    assert verdict.estimated_feasible.tolist() == [True, True, False]
    assert not verdict.proven_infeasible.any() and not verdict.borderline.any()
    proof = judge(table, stall, speed, figures, figures, stable=yes, converged=yes, slack=0.05)
    assert proof.proven_infeasible.tolist() == [False, False, True]
    assert proof.proving["continuous_torque"].tolist() == [False, False, True]
    assert not proof.failing["torque"].any()  # the estimate is not read where proven
    unstable = judge(
        table, stall, speed, figures, figures, stable=~yes, converged=yes, slack=0.05
    )  # no periodic steady state: neither estimated feasible nor proven infeasible
    assert not unstable.proven_infeasible.any() and not unstable.estimated_feasible.any()


def _maxon_sample(count: int, seed: int = 16):
    from jointlab.components.mgdb import load_mgdb

    cat = load_mgdb("maxon").catalog
    pairs = sorted(cat.pairs(), key=lambda p: (p[0].id, p[1].id))
    rng = np.random.default_rng(seed)
    return cat, [pairs[i] for i in sorted(rng.choice(len(pairs), count, replace=False))]


MAXON_TASKS = {
    "thesis": jl.Sinusoid(),  # π/2 sin 4πt: nothing in Maxon passes the continuous ratings
    "gentle": jl.Sinusoid(0.5, 0.5),  # 0.5 sin πt: a mix of feasible and infeasible
}


@pytest.mark.slow
@pytest.mark.parametrize("task", sorted(MAXON_TASKS))
def test_maxon_qdd_sample_proofs_hold_and_estimates_agree(task):
    """300 random compatible Maxon pairs (seed 16) as QDDs, screened and simulated with
    every check of the report: nothing proven infeasible is feasible in the closed loop,
    each RMS bound is below the closed loop's RMS, and the estimate's verdict agrees
    with the closed loop's on at least 95 % (measured: 100 % on both tasks)."""
    from jointlab.design.screen_limits import BOUND_SLACK, window_factors
    from jointlab.sim.feasibility import batch_feasible

    _, pairs = _maxon_sample(300)
    setup = _setup_default()
    setup["reference"] = MAXON_TASKS[task]
    found = screen.screen_qdd(pairs, **setup)
    cases = [
        jl.Case(
            setup["arm"],
            (jl.Joint(jl.QuasiDirectDrive(m, g), jl.JointController(setup["position"])),),
            setup["reference"],
        )
        for m, g in pairs
    ]
    batch = jl.simulate(cases, setup["options"])
    checks = batch.checks()
    feasible = batch_feasible(checks, batch.ok)
    assert not (found.proven_infeasible & feasible).any()
    # the RMS bounds over the window, as the proof uses them, within the stated slack
    # (the thesis task's transient puts the closed loop up to 0.14 % below its bound)
    window = screen.window_length(setup["options"], "steady")
    rms = window_factors(window, 1 / setup["reference"].frequency_hz)[1]
    ok = batch.ok
    for bound, closed in (
        (found.rms_torque_bound, batch.rms_torque()[:, 0]),
        (found.rms_speed_bound, batch.rms_speed()[:, 0]),
    ):
        assert (bound[ok] * rms <= closed[ok] * (1 + BOUND_SLACK)).all()
        if task == "thesis":  # inertia dominates: the bound bites (gravity makes it loose)
            assert np.median(bound[ok] * rms / closed[ok]) > 0.5
    agreement = (found.estimated_feasible == feasible).mean()
    assert agreement >= 0.95
    by_name = {c.name: c for c in checks}
    read = ~found.proven_infeasible  # where the screen reads its estimate
    for name, fails in found.failing.items():  # per check, the same verdict on most
        closed = by_name[name].ran[:, 0] & ~by_name[name].passed[:, 0]
        assert not read.any() or (fails[read] == closed[read]).mean() >= 0.95, name
    if task == "thesis":
        assert not feasible.any() and found.proven_infeasible.all()
    else:
        assert 0.05 < feasible.mean() < 0.5 and found.proven_infeasible.any()


@pytest.mark.slow
def test_maxon_sea_sample_proofs_hold_and_estimates_agree():
    """30 random Maxon pairs × the 11 thesis springs as SEAs on the gentle task: no
    proven-infeasible candidate is feasible in the three closed-loop tests, the
    estimate agrees on at least 95 % (measured 100 %)."""
    cat, pairs = _maxon_sample(30)
    springs = list(cat.springs)
    setup = _setup_default()
    setup["reference"] = MAXON_TASKS["gentle"]
    found = screen.screen_sea(pairs, springs, alpha=SELECTION_TORQUE_ALPHA, **setup)
    brute = select_sea((), (), springs, pairs=pairs, reference=setup["reference"])
    index = {
        (m.id, g.id, s.id): i for i, ((m, g), s) in enumerate(itertools.product(pairs, springs))
    }
    keys = zip(
        brute.table["motor_id"], brute.table["gearhead_id"], brute.table["spring_id"], strict=True
    )
    rows = np.array([index[k] for k in keys])
    feasible = brute.table["feasible"].to_numpy(bool)
    assert feasible.any() and found.proven_infeasible[rows].any()
    assert not feasible[found.proven_infeasible[rows]].any()
    assert (found.estimated_feasible[rows] == feasible).mean() >= 0.95


@pytest.mark.slow
def test_screened_maxon_selection_puts_the_estimated_feasible_first():
    """On 300 Maxon pairs and the gentle task, the screened selection (K = 8) verifies
    the estimated-feasible candidates first and chooses brute force's winner."""
    _, pairs = _maxon_sample(300)
    motors = list(dict.fromkeys(m for m, _ in pairs))
    gears = list(dict.fromkeys(g for _, g in pairs))
    kw = {
        "reference": MAXON_TASKS["gentle"],
        "compatible": frozenset((m.id, g.id) for m, g in pairs),
    }
    brute = select_qdd(motors, gears, **kw)
    screened = select_qdd(motors, gears, screen_top=8, **kw)
    assert screened.chosen is not None
    for key in ("motor_id", "gearhead_id", "total", "E1", "E2", "E3"):
        assert screened.chosen[key] == brute.chosen[key]
    s = screened.screening
    assert s["verified"] < 300 and s["estimated_feasible"] >= 8
    assert screened.table["feasible"].sum() >= 8  # the K estimated feasible verified so
    assert s["proven_by"]["continuous_torque"] > 0  # a real limit proves infeasibility


def test_window_mean_square_over_part_periods():
    """The mean square over a window of 2.37 periods, against quadrature of the signal
    (its Nyquist term read as a cosine); over whole periods it is Parseval's."""
    from scipy.integrate import quad

    from jointlab.design.screen_limits import window_mean_square

    rng = np.random.default_rng(5)
    samples, f = 16, 0.5
    x = rng.normal(size=(3, samples))
    h = np.fft.rfft(x, axis=1)
    start, stop = 0.5, 0.5 + 2.37 / f
    got = window_mean_square(h, samples, f, start, stop)
    for row, value in zip(h, got, strict=True):

        def y2(t, row=row):
            k = np.arange(len(row))
            weight = np.where((k == 0) | (k == samples // 2), 1.0, 2.0)
            return float((weight * row * np.exp(2j * np.pi * f * k * t)).real.sum() / samples) ** 2

        want = quad(y2, start, stop, limit=400, epsabs=1e-13)[0] / (stop - start)
        assert value == pytest.approx(want, rel=1e-9)
    h[:, -1] = 0.0  # band-limited below Nyquist: the samples' mean is the signal's
    whole = window_mean_square(h, samples, f, 0.25, 0.25 + 3 / f)
    np.testing.assert_allclose(whole, screen.mean_square(h, samples), rtol=1e-12)
