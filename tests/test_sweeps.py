"""Sweeps at scale: chunked simulation, executors, the synthetic catalogue."""

from __future__ import annotations

import itertools
import tracemalloc
from concurrent.futures import ProcessPoolExecutor
from dataclasses import replace

import numpy as np
import pytest

import jointlab as jl
from jointlab.components.synthetic import motor_scaling
from jointlab.sim.parallel import map_chunks
from jointlab.thesis.designs import thesis_reference

SHORT = jl.SimOptions(duration=0.2, steady_from=0.1, record=False)


def _qdd_cases(catalog):
    pd, arm, ref = jl.thesis_position_pd(), jl.Arm(), thesis_reference()
    return [
        jl.Case(arm, (jl.Joint(jl.QuasiDirectDrive(m, g), jl.JointController(pd)),), ref)
        for m, g in itertools.product(catalog.motors, catalog.gearheads)
    ]


def test_synthetic_catalog_is_seeded_and_plausible():
    a = jl.synthetic_catalog(50, 30, 5, seed=7)
    assert a == jl.synthetic_catalog(50, 30, 5, seed=7)
    assert a != jl.synthetic_catalog(50, 30, 5, seed=8)
    assert (len(a.motors), len(a.gearheads), len(a.springs)) == (50, 30, 5)
    power = np.array([m.power for m in a.motors])
    assert power.min() >= jl.components.synthetic.POWER_RANGE[0] and power.max() <= 600
    # the power laws are fitted to the thesis's motors: at their powers they predict
    # them within a factor 1.7 (those motors scatter that much: the 60-120 W EC 45 flat
    # share one rotor, so inertia does not follow power among them)
    law = motor_scaling()
    for m in jl.thesis_catalog().motors:
        for name, (coef, exponent) in law.items():
            predicted = coef * (m.power / 100) ** exponent
            assert 1 / 1.7 < getattr(m, name) / predicted < 1.7, (m.id, name)
    ratio = np.array([g.ratio for g in a.gearheads])
    assert ratio.min() >= 3 and ratio.max() <= 100
    assert all(0 < g.efficiency <= 0.9 for g in a.gearheads)
    with pytest.raises(ValueError, match="n_gearheads must be a positive integer"):
        jl.synthetic_catalog(3, 0)


def test_synthetic_catalog_round_trips_through_csv(tmp_path):
    cat = jl.synthetic_catalog(4, 3, 2, seed=1)
    jl.write_catalog(cat, tmp_path)
    back = jl.load_catalog(
        tmp_path / "motors.csv", tmp_path / "gearheads.csv", tmp_path / "springs.csv"
    )

    def strip(items):
        return [replace(x, source="") for x in items]

    assert strip(back.motors) == strip(cat.motors)
    assert strip(back.gearheads) == strip(cat.gearheads)
    assert strip(back.springs) == strip(cat.springs)
    with pytest.raises(FileNotFoundError, match="no such folder"):
        jl.write_catalog(cat, tmp_path / "missing")


def test_chunks_and_executors_do_not_change_results():
    cases = _qdd_cases(jl.synthetic_catalog(6, 5, seed=2))
    whole = jl.simulate(cases, SHORT)
    chunked = jl.simulate(cases, SHORT, chunk_size=7)
    with ProcessPoolExecutor(2) as pool:
        pooled = jl.simulate(cases, SHORT, chunk_size=7, executor=pool)
    for other in (chunked, pooled):
        np.testing.assert_array_equal(other.heat(), whole.heat())
        np.testing.assert_array_equal(other.peak_speed, whole.peak_speed)
        assert list(other.status) == list(whole.status)
        assert other.cases == whole.cases


@pytest.mark.slow
def test_working_memory_is_bounded_by_the_chunk_size():
    """Peak allocations of a 4N-candidate sweep in chunks of N stay near those of N."""
    cases = _qdd_cases(jl.synthetic_catalog(40, 20, seed=0))  # 800 candidates
    jl.simulate(cases[:10], SHORT)  # imports and caches out of the measurement

    def peak(n, chunk):
        tracemalloc.start()
        jl.simulate(cases[:n], SHORT, chunk_size=chunk)
        _, top = tracemalloc.get_traced_memory()
        tracemalloc.stop()
        return top

    one_chunk = peak(200, 200)
    four_chunks = peak(800, 200)
    unchunked = peak(800, 800)
    assert four_chunks < 1.5 * one_chunk
    assert four_chunks < 0.6 * unchunked


def test_chunk_size_and_structure_are_checked_over_all_cases():
    cases = _qdd_cases(jl.synthetic_catalog(2, 2, seed=0))
    with pytest.raises(ValueError, match="chunk_size must be a positive integer"):
        jl.simulate(cases, SHORT, chunk_size=0)
    mixed = [*cases, jl.thesis_case("sea")]
    # the index is the case's own, not its place in a chunk
    with pytest.raises(ValueError, match=r"cases\[4\] has actuator kinds"):
        jl.simulate(mixed, SHORT, chunk_size=2)


def test_map_chunks_keeps_order_and_reports_progress():
    seen = []
    with ProcessPoolExecutor(2) as pool:
        out = map_chunks(pow, [3, 1, 4, 1, 5], 2, executor=pool, progress=seen.append)
    assert out == [9, 1, 16, 1, 25]
    assert seen[-1] == 1.0 and len(seen) == 5
    assert map_chunks(pow, [2, 3], 3) == [8, 27]
