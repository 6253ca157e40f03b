"""Joint actuators: DD, QDD, SEA and the redundant QDD+SEA (thesis Sec. 2.1, 2.3).

An actuator is a composition of at most two *drives*: a rigid drive that acts on the link
through its gearhead (DD, QDD) and an elastic drive that acts through a spring (SEA).  The
simulation core only ever sees these drives, so one loop serves every actuator: DD is a
rigid drive with ratio 1 and no gearhead, QDD+SEA has both.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar, final

from jointlab.components.parts import Gearhead, Motor, Spring, gearbox_viscous_friction
from jointlab.constants import ActuatorKind


@dataclass(frozen=True)
class Drive:
    """A motor with an optional gearhead, seen from the motor shaft.

    Parameters
    ----------
    motor : Motor
        The motor.
    gearhead : Gearhead or None
        The gearhead; None for a direct drive (ratio 1, no gear inertia or friction).
    """

    motor: Motor
    gearhead: Gearhead | None = None

    @property
    def ratio(self) -> float:
        """Reduction ratio n. [-]"""
        return 1.0 if self.gearhead is None else self.gearhead.ratio

    @property
    def inertia(self) -> float:
        """Rotor plus gear inertia at the motor shaft, J_m + J_g. [kg·m²]"""
        gear = 0.0 if self.gearhead is None else self.gearhead.inertia
        return self.motor.rotor_inertia + gear

    @property
    def gear_friction(self) -> float:
        """Gearbox friction B_g at the motor shaft (Eq. 2.2). [N·m·s/rad]"""
        if self.gearhead is None:
            return 0.0
        m = self.motor
        return gearbox_viscous_friction(self.gearhead.efficiency, m.stall_torque, m.no_load_speed)

    @property
    def damping(self) -> float:
        """Motor plus gearbox viscous friction at the motor shaft, B_m + B_g. [N·m·s/rad]"""
        return self.motor.viscous_friction + self.gear_friction

    @property
    def reflected_inertia(self) -> float:
        """Inertia seen at the joint, n² (J_m + J_g) (Eq. 2.4, cost E1 of Sec. 4.1). [kg·m²]"""
        return self.ratio**2 * self.inertia

    @property
    def reflected_damping(self) -> float:
        """Damping seen at the joint, n² (B_m + B_g) (Eq. 2.4). [N·m·s/rad]"""
        return self.ratio**2 * self.damping

    @property
    def mass(self) -> float:
        """Motor plus gearhead mass. [kg]"""
        return self.motor.mass + (0.0 if self.gearhead is None else self.gearhead.mass)

    @property
    def peak_joint_torque(self) -> float:
        """Largest static torque at the joint, stall torque × ratio. [N·m]"""
        return self.motor.stall_torque * self.ratio


class AbstractActuator(ABC):
    """What every joint actuator declares: its kind, its drives, its spring and its mass.

    Abstract or final: this base declares what varies (``kind`` as a class constant,
    and the abstract ``rigid``, ``elastic``, ``spring`` and ``drives_summary``) and
    writes once what all share (``drives``, ``mass``, ``peak_joint_torque``).  Each
    concrete actuator is final and states all of them, None for a part it lacks.  The
    kind is a property of the class, not an argument: it cannot disagree with the
    structure (which drives and spring there are).
    """

    kind: ClassVar[ActuatorKind]
    """Which actuator this is ("dd", "qdd", "sea", "redundant"), fixed by the class."""

    @property
    @abstractmethod
    def rigid(self) -> Drive | None:
        """The drive geared rigidly to the link, if any."""

    @property
    @abstractmethod
    def elastic(self) -> Drive | None:
        """The drive coupled to the link through the spring, if any."""

    @property
    @abstractmethod
    def spring(self) -> Spring | None:
        """The series spring, if any."""

    @property
    @abstractmethod
    def drives_summary(self) -> str:
        """One line naming the parts, e.g. 'EC 45 flat 120 W 24 V + GP 42 C 6:1'."""

    @property
    def drives(self) -> tuple[tuple[str, Drive], ...]:
        """(name, drive) for each motor, rigid first: names are 'qdd'/'dd' and 'sea'."""
        out = []
        if self.rigid is not None:
            out.append(("dd" if self.rigid.gearhead is None else "qdd", self.rigid))
        if self.elastic is not None:
            out.append(("sea", self.elastic))
        return tuple(out)

    @property
    def mass(self) -> float:
        """Actuator mass: motors, gearheads and spring. [kg]"""
        spring = 0.0 if self.spring is None else self.spring.mass
        return sum(drive.mass for _, drive in self.drives) + spring

    @property
    def peak_joint_torque(self) -> float:
        """Torque capacity at the joint, the sum of stall torque × ratio over drives. [N·m]"""
        return sum(drive.peak_joint_torque for _, drive in self.drives)


@final
@dataclass(frozen=True)
class DirectDrive(AbstractActuator):
    """A motor directly on the joint (Eq. 2.3)."""

    motor: Motor
    kind: ClassVar[ActuatorKind] = "dd"

    @property
    def rigid(self) -> Drive:
        return Drive(self.motor, None)

    @property
    def elastic(self) -> None:
        return None

    @property
    def spring(self) -> None:
        return None

    @property
    def drives_summary(self) -> str:
        return self.motor.name


@final
@dataclass(frozen=True)
class QuasiDirectDrive(AbstractActuator):
    """A motor with a low-ratio gearhead rigidly on the joint (Eq. 2.4)."""

    motor: Motor
    gearhead: Gearhead
    kind: ClassVar[ActuatorKind] = "qdd"

    @property
    def rigid(self) -> Drive:
        return Drive(self.motor, self.gearhead)

    @property
    def elastic(self) -> None:
        return None

    @property
    def spring(self) -> None:
        return None

    @property
    def drives_summary(self) -> str:
        return f"{self.motor.name} + {self.gearhead.name}"


@final
@dataclass(frozen=True)
class SeriesElastic(AbstractActuator):
    """A geared motor driving the joint through a torsional spring (Eq. 2.6, 2.7)."""

    motor: Motor
    gearhead: Gearhead
    series_spring: Spring
    kind: ClassVar[ActuatorKind] = "sea"

    @property
    def rigid(self) -> None:
        return None

    @property
    def elastic(self) -> Drive:
        return Drive(self.motor, self.gearhead)

    @property
    def spring(self) -> Spring:
        return self.series_spring

    @property
    def drives_summary(self) -> str:
        return f"{self.motor.name} + {self.gearhead.name} + {self.series_spring.name}"


@final
@dataclass(frozen=True)
class Redundant(AbstractActuator):
    """QDD and SEA on the same joint (Eq. 2.7, 2.8)."""

    qdd: QuasiDirectDrive
    sea: SeriesElastic
    kind: ClassVar[ActuatorKind] = "redundant"

    @property
    def rigid(self) -> Drive:
        return self.qdd.rigid

    @property
    def elastic(self) -> Drive:
        return self.sea.elastic

    @property
    def spring(self) -> Spring:
        return self.sea.series_spring

    @property
    def drives_summary(self) -> str:
        return f"QDD {self.qdd.drives_summary}; SEA {self.sea.drives_summary}"


Actuator = DirectDrive | QuasiDirectDrive | SeriesElastic | Redundant
