"""Cases of the periodic-run tests, shared with the script that pinned their values."""

from __future__ import annotations

import jointlab as jl
from jointlab.design.redundant import redundant_joint
from jointlab.thesis.designs import TORQUE_ALPHA, thesis_actuator, thesis_position_pd

FREQUENCIES = (0.01, 1.0, 30.0, 200.0)
"""Reference frequencies of the sweeps: slow, thesis, fast and beyond the SEA bandwidth. [Hz]"""


def sea_cases(frequencies=FREQUENCIES, amplitude: float = 1.0, derivative="measured"):
    """The thesis SEA, torque demand, one case per frequency."""
    sea = thesis_actuator("sea")
    loop = jl.TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, TORQUE_ALPHA, derivative)
    ctrl = jl.JointController(thesis_position_pd(), loop)
    return [
        jl.Case(jl.Arm(), (jl.Joint(sea, ctrl),), jl.Sinusoid(amplitude, f)) for f in frequencies
    ]


def redundant_cases(frequencies=FREQUENCIES, cutoff_hz: float = 5.0):
    """The thesis redundant joint (QDD + SEA, low-pass split), torque demand."""
    joint = redundant_joint(cutoff_hz)
    return [jl.Case(jl.Arm(), (joint,), jl.Sinusoid(2.0, f)) for f in frequencies]


def qdd_cases(frequencies=FREQUENCIES):
    """The thesis QDD, torque demand (no torque loop: the drive is rigid)."""
    qdd = thesis_actuator("qdd")
    ctrl = jl.JointController(thesis_position_pd())
    return [jl.Case(jl.Arm(), (jl.Joint(qdd, ctrl),), jl.Sinusoid(3.0, f)) for f in frequencies]


def position_cases(frequencies=(0.5, 2.0)):
    """The thesis SEA tracking a position sinusoid with the link free (gravity: nonlinear)."""
    return [
        jl.Case(c.robot, c.joints, jl.Sinusoid(0.5, c.reference.frequency_hz))
        for c in sea_cases(frequencies)
    ]


SCENARIOS = {
    # name: (cases, keyword arguments of simulate_periods)
    "sea": (sea_cases, {}),
    "sea_error_derivative": (lambda: sea_cases(derivative="error"), {}),
    "sea_long": (sea_cases, {"periods": 4.0, "settle": 3.0, "steps_per_period": 64}),
    "redundant": (redundant_cases, {"periods": 2.0, "settle": 1.0}),
    "qdd": (qdd_cases, {"steps_per_period": 100}),
    "position": (
        position_cases,
        {"demand": "position", "locked_link": False, "periods": 3.0, "settle": 2.0},
    ),
}
"""Periodic runs whose results were pinned from the code before the ROS2 stepper moved."""

FIELDS = ("rms_torque_error", "rms_sea_error", "gain", "phase", "peak_torque", "stall_torque")
"""Numeric fields of PeriodicResult that are pinned."""
