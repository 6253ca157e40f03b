"""Robots, references, controllers and physics: what a case is made of."""

from jointlab.constants import (
    Demand,
    EnvelopeQuadrants,
    LoadModel,
    MissingPolicy,
    TorqueDerivative,
)
from jointlab.models.arm import GRAVITY, Arm
from jointlab.models.case import Case, Joint
from jointlab.models.chain import (
    PlanarChain,
    leg_position_gains,
)
from jointlab.models.control import (
    JointController,
    LowPassSplit,
    PositionPD,
    TorqueLoop,
    position_gains,
    torque_gains,
)
from jointlab.models.noise import (
    BandLimitedNoise,
    Disturbances,
)
from jointlab.models.physics import (
    ILLUSTRATIVE_SOURCE,
    Physics,
    coulomb_friction_torque,
    envelope_margin,
    illustrative_catalog,
    thermal_step,
)
from jointlab.models.references import (
    Chirp,
    Sinusoid,
)
from jointlab.models.robot_file import load_robot
from jointlab.models.squat import (
    SquatProfile,
)
from jointlab.models.task import DutyCycle, Task, TaskKind, load_task

__all__ = [
    "Arm",
    "BandLimitedNoise",
    "Case",
    "Chirp",
    "coulomb_friction_torque",
    "Demand",
    "Disturbances",
    "DutyCycle",
    "envelope_margin",
    "EnvelopeQuadrants",
    "GRAVITY",
    "illustrative_catalog",
    "ILLUSTRATIVE_SOURCE",
    "Joint",
    "JointController",
    "leg_position_gains",
    "load_robot",
    "load_task",
    "LoadModel",
    "LowPassSplit",
    "MissingPolicy",
    "Physics",
    "PlanarChain",
    "position_gains",
    "PositionPD",
    "Sinusoid",
    "SquatProfile",
    "Task",
    "TaskKind",
    "thermal_step",
    "torque_gains",
    "TorqueDerivative",
    "TorqueLoop",
]
