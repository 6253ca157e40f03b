"""The thesis's designs, leg and printed numbers.

The designs and the leg build the thesis's cases (Tables 5.1, 6.1); the numbers are the
thesis's printed results, for the report and the tests to compare against."""

from jointlab.constants import JOINT_NAMES, LegKind
from jointlab.thesis.designs import (
    CUTOFF_HZ,
    DD_MOTOR,
    POSITION_ALPHA,
    QDD_GEARHEAD,
    QDD_MOTOR,
    SEA_GEARHEAD,
    SEA_MOTOR,
    SEA_SPRING,
    SELECTION_TORQUE_ALPHA,
    TORQUE_ALPHA,
    thesis_actuator,
    thesis_case,
    thesis_joint,
    thesis_position_pd,
    thesis_reference,
)
from jointlab.thesis.leg import (
    LEG_ALPHAS,
    LEG_CUTOFFS,
    SPEEDS,
    leg_case,
    squat_profile,
    thesis_leg,
)
from jointlab.thesis.numbers import (
    THESIS_ENERGY_4_5_S,
    THESIS_GAINS,
    THESIS_TABLE_6_2,
)

__all__ = [
    "CUTOFF_HZ",
    "DD_MOTOR",
    "JOINT_NAMES",
    "LEG_ALPHAS",
    "leg_case",
    "LEG_CUTOFFS",
    "LegKind",
    "POSITION_ALPHA",
    "QDD_GEARHEAD",
    "QDD_MOTOR",
    "SEA_GEARHEAD",
    "SEA_MOTOR",
    "SEA_SPRING",
    "SELECTION_TORQUE_ALPHA",
    "SPEEDS",
    "squat_profile",
    "thesis_actuator",
    "thesis_case",
    "THESIS_ENERGY_4_5_S",
    "THESIS_GAINS",
    "thesis_joint",
    "thesis_leg",
    "thesis_position_pd",
    "thesis_reference",
    "THESIS_TABLE_6_2",
    "TORQUE_ALPHA",
]
