"""Screen, then verify (design/screen.py): the screen against the closed loop, its bounds,
and screened selections against brute force."""

from __future__ import annotations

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
