"""The thesis's 1-DOF designs (Table 5.1), built from the shipped catalogue.

Gains are *computed* by pole placement from the chosen α (17.1 for position, 5.1 for SEA
torque, Sec. 3.1 and 4.2.4); the printed values are only used by tests and reports to
compare against.
"""

from __future__ import annotations

import math
from typing import Literal, get_args, overload

from jointlab import checks
from jointlab.components.actuators import (
    Actuator,
    DirectDrive,
    QuasiDirectDrive,
    Redundant,
    SeriesElastic,
)
from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.constants import ActuatorKind, TorqueDerivative
from jointlab.errors import ParameterError
from jointlab.models.arm import Arm
from jointlab.models.case import Case, Joint, Reference
from jointlab.models.control import JointController, LowPassSplit, PositionPD, TorqueLoop
from jointlab.models.references import Sinusoid

POSITION_ALPHA = 17.1
"""α of the 1-DOF position loop (Sec. 3.1)."""
TORQUE_ALPHA = 5.1
"""α of the SEA torque loop after re-tuning (Sec. 4.2.4)."""
SELECTION_TORQUE_ALPHA = 100.0
"""α of the SEA torque loop during parameter selection (Sec. 3.2)."""
CUTOFF_HZ = 5.0
"""Low-pass cutoff of the 1-DOF redundant joint (Sec. 5.3.1)."""

DD_MOTOR = "M3.1-1"
QDD_MOTOR, QDD_GEARHEAD = "M4.1-5", "G4.1-3"
SEA_MOTOR, SEA_GEARHEAD, SEA_SPRING = "M4.3-1", "G4.4-1", "S4.4-10"


def thesis_reference() -> Sinusoid:
    """q*(t) = (π/2) sin(2π · 2 Hz · t) (Eq. 3.6)."""
    return Sinusoid(math.pi / 2, 2.0)


@overload
def thesis_actuator(kind: Literal["dd"], catalog: Catalog | None = None) -> DirectDrive: ...
@overload
def thesis_actuator(kind: Literal["qdd"], catalog: Catalog | None = None) -> QuasiDirectDrive: ...
@overload
def thesis_actuator(kind: Literal["sea"], catalog: Catalog | None = None) -> SeriesElastic: ...
@overload
def thesis_actuator(kind: Literal["redundant"], catalog: Catalog | None = None) -> Redundant: ...
@overload
def thesis_actuator(kind: ActuatorKind, catalog: Catalog | None = None) -> Actuator: ...


def thesis_actuator(kind: ActuatorKind, catalog: Catalog | None = None) -> Actuator:
    """The actuator of Table 5.1 for `kind` in {"dd", "qdd", "sea", "redundant"}."""
    checks.choice("kind", kind, get_args(ActuatorKind))
    c = catalog or thesis_catalog()
    if kind == "dd":
        return DirectDrive(c.motor(DD_MOTOR))

    def qdd():
        return QuasiDirectDrive(c.motor(QDD_MOTOR), c.gearhead(QDD_GEARHEAD))

    def sea():
        return SeriesElastic(c.motor(SEA_MOTOR), c.gearhead(SEA_GEARHEAD), c.spring(SEA_SPRING))

    return {"qdd": qdd, "sea": sea, "redundant": lambda: Redundant(qdd(), sea())}[kind]()


def thesis_position_pd(
    arm: Arm | None = None, catalog: Catalog | None = None, alpha: float = POSITION_ALPHA
) -> PositionPD:
    """Position gains of Sec. 3.1: pole placement on the DD arm (I = I_l + J_r, d = B_r).

    The same gains drive every actuator in the 1-DOF comparison (Table 5.1).
    """
    arm = arm or Arm()
    dd = thesis_actuator("dd", catalog).rigid
    return PositionPD.from_alpha(
        arm.link_inertia + dd.inertia,
        arm.link_mass * arm.com_distance * arm.gravity,
        arm.joint_friction + dd.damping,
        alpha,
    )


def thesis_joint(
    kind: ActuatorKind,
    *,
    cutoff_hz: float = CUTOFF_HZ,
    saturate: bool = False,
    torque_alpha: float = TORQUE_ALPHA,
    derivative: TorqueDerivative = "measured",
    position: PositionPD | None = None,
    catalog: Catalog | None = None,
) -> Joint:
    """Actuator and controller of the thesis's 1-DOF comparison for one kind.

    Every option is checked whatever the kind (a cutoff of a DD joint is refused too),
    so a bad value never passes silently: ``cutoff_hz`` > 0, ``torque_alpha`` > 1.
    """
    checks.positive("cutoff_hz", cutoff_hz)
    checks.above("torque_alpha", torque_alpha, 1.0, " (α = ω_cl / ω_n)")
    checks.flag("saturate", saturate)
    checks.choice("derivative", derivative, get_args(TorqueDerivative))
    if position is not None and not isinstance(position, PositionPD):
        raise ParameterError("position", position, "must be a PositionPD or None")
    actuator = thesis_actuator(kind, catalog)
    torque = None
    if actuator.elastic is not None and actuator.spring is not None:
        torque = TorqueLoop.from_alpha(
            actuator.elastic, actuator.spring.stiffness, torque_alpha, derivative
        )
    split = LowPassSplit(cutoff_hz) if kind == "redundant" else None
    controller = JointController(
        position or thesis_position_pd(catalog=catalog), torque, split, saturate
    )
    return Joint(actuator, controller)


def thesis_case(
    kind: ActuatorKind,
    *,
    arm: Arm | None = None,
    reference: Reference | None = None,
    **joint_options,
) -> Case:
    """A ready-to-simulate 1-DOF case; keyword options go to :func:`thesis_joint`."""
    return Case(
        arm or Arm(), (thesis_joint(kind, **joint_options),), reference or thesis_reference()
    )
