"""jointlab: design, size and control efficient and powerful robot joints.

Implements the thesis *Design and Control of Efficient and Powerful Robot Joints*:
component catalogues, DD / QDD / SEA / QDD+SEA actuators, pole-placement controllers,
and one batched simulator for all of them.
"""

from ._actuators import (
    AbstractActuator,
    Actuator,
    ActuatorKind,
    DirectDrive,
    Drive,
    QuasiDirectDrive,
    Redundant,
    SeriesElastic,
)
from ._catalog import (
    Catalog,
    load_catalog,
    load_gearheads,
    load_motors,
    load_springs,
    thesis_catalog,
)
from ._components import (
    Gearhead,
    Motor,
    Spring,
    copper_loss_power,
    gearbox_viscous_friction,
    motor_viscous_friction,
    torque_constant,
    viscous_loss_power,
    winding_resistance,
)
from ._control import (
    JointController,
    LowPassSplit,
    PositionPD,
    TorqueDerivative,
    TorqueLoop,
    position_gains,
    torque_gains,
)
from ._errors import CatalogError, InfeasibleDesignError, JointlabError, UnknownComponentError
from ._experiments import compare_arm
from ._metrics import moving_average, phase_lag
from ._references import Sinusoid
from ._results import BatchResult, SimulationResult, Window
from ._robots import GRAVITY, Arm
from ._simulate import SimOptions, simulate
from ._system import Case, ClosedLoop, Demand, Joint, pack
from ._thesis import (
    CUTOFF_HZ,
    POSITION_ALPHA,
    SELECTION_TORQUE_ALPHA,
    THESIS_ENERGY_4_5_S,
    THESIS_GAINS,
    TORQUE_ALPHA,
    thesis_actuator,
    thesis_case,
    thesis_joint,
    thesis_position_pd,
    thesis_reference,
)

__version__ = "0.1.0"

__all__ = [
    "AbstractActuator",
    "Actuator",
    "ActuatorKind",
    "Arm",
    "BatchResult",
    "CUTOFF_HZ",
    "Case",
    "Catalog",
    "CatalogError",
    "ClosedLoop",
    "Demand",
    "DirectDrive",
    "Drive",
    "GRAVITY",
    "Gearhead",
    "InfeasibleDesignError",
    "Joint",
    "JointController",
    "JointlabError",
    "LowPassSplit",
    "Motor",
    "POSITION_ALPHA",
    "PositionPD",
    "QuasiDirectDrive",
    "Redundant",
    "SELECTION_TORQUE_ALPHA",
    "SeriesElastic",
    "SimOptions",
    "SimulationResult",
    "Sinusoid",
    "Spring",
    "THESIS_ENERGY_4_5_S",
    "THESIS_GAINS",
    "TORQUE_ALPHA",
    "TorqueDerivative",
    "TorqueLoop",
    "UnknownComponentError",
    "Window",
    "compare_arm",
    "copper_loss_power",
    "gearbox_viscous_friction",
    "load_catalog",
    "load_gearheads",
    "load_motors",
    "load_springs",
    "motor_viscous_friction",
    "moving_average",
    "pack",
    "phase_lag",
    "position_gains",
    "simulate",
    "thesis_actuator",
    "thesis_case",
    "thesis_catalog",
    "thesis_joint",
    "thesis_position_pd",
    "thesis_reference",
    "torque_constant",
    "torque_gains",
    "viscous_loss_power",
    "winding_resistance",
]
