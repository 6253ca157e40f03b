"""Parts, actuators and catalogues: the bottom layer.

A motor, gearhead and spring (Eq. 2.1–2.2), the four actuators built from them, and the
catalogue files they are read from."""

from jointlab.components.actuators import (
    AbstractActuator,
    Actuator,
    DirectDrive,
    Drive,
    QuasiDirectDrive,
    Redundant,
    SeriesElastic,
)
from jointlab.components.catalog import (
    GEARHEAD_COLUMNS,
    MOTOR_COLUMNS,
    SPRING_COLUMNS,
    Catalog,
    load_catalog,
    load_gearheads,
    load_motors,
    load_springs,
    thesis_catalog,
)
from jointlab.components.mgdb import LoadSummary, MGDBLoad, load_mgdb
from jointlab.components.parts import (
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
from jointlab.components.synthetic import (
    motor_scaling,
    synthetic_catalog,
    write_catalog,
)
from jointlab.constants import ActuatorKind

__all__ = [
    "AbstractActuator",
    "Actuator",
    "ActuatorKind",
    "Catalog",
    "copper_loss_power",
    "DirectDrive",
    "Drive",
    "gearbox_viscous_friction",
    "Gearhead",
    "GEARHEAD_COLUMNS",
    "load_catalog",
    "load_gearheads",
    "load_mgdb",
    "load_motors",
    "load_springs",
    "LoadSummary",
    "MGDBLoad",
    "Motor",
    "MOTOR_COLUMNS",
    "motor_scaling",
    "motor_viscous_friction",
    "QuasiDirectDrive",
    "Redundant",
    "SeriesElastic",
    "Spring",
    "SPRING_COLUMNS",
    "synthetic_catalog",
    "thesis_catalog",
    "torque_constant",
    "viscous_loss_power",
    "winding_resistance",
    "write_catalog",
]
