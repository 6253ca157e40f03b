"""Periodic runs (simulate_periods): pinned values, the non-periodic simulator, ROS2."""

import json
from pathlib import Path

import numpy as np
import pytest

from jointlab.sim.periodic import simulate_periods
from periodic_cases import FIELDS, SCENARIOS

PINNED = json.loads((Path(__file__).parent / "data" / "periodic_pinned.json").read_text())
"""PeriodicResult of every scenario, computed by the code before ROS2 became a stepper of
sim/integrate.py (its own loop in sim/periodic.py, commit 5d4c00d)."""


@pytest.mark.parametrize("name", sorted(SCENARIOS))
def test_periodic_runs_keep_their_pinned_values(name):
    make, kwargs = SCENARIOS[name]
    result = simulate_periods(make(), **kwargs)
    pinned = PINNED[name]
    assert list(result.status) == pinned["status"]
    assert list(result.message) == pinned["message"]
    np.testing.assert_array_equal(result.frequency, pinned["frequency"])
    np.testing.assert_array_equal(result.amplitude, pinned["amplitude"])
    np.testing.assert_allclose(result.normalised_error, pinned["normalised_error"], rtol=1e-12)
    for field in FIELDS:
        value = getattr(result, field)
        if pinned[field] is None:
            assert value is None, field
            continue
        # phases of a rigid drive are rounding noise around 0: absolute tolerance there
        np.testing.assert_allclose(value, pinned[field], rtol=1e-12, atol=1e-15, err_msg=field)
