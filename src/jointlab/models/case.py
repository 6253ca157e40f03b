"""A case: a robot, one actuator and controller per joint, a reference and physics."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from jointlab.components.actuators import Actuator, Drive
from jointlab.models.arm import Arm
from jointlab.models.chain import PlanarChain
from jointlab.models.control import JointController
from jointlab.models.noise import Disturbances
from jointlab.models.physics import Physics
from jointlab.models.references import Chirp, Sinusoid
from jointlab.models.squat import SquatProfile
from jointlab.models.task import Task

Reference = Sinusoid | Chirp | SquatProfile | Task
"""Every reference a Case may carry: built-in signals, or a task from data."""


class RobotArrays(Protocol):
    """What a packed robot gives the core, batched: arrays of shape (batch, joints)."""

    @property
    def joint_friction(self) -> np.ndarray: ...

    def mass_matrix(self, q: np.ndarray) -> np.ndarray: ...

    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray: ...

    def potential_energy(self, q: np.ndarray) -> np.ndarray: ...


class ReferenceArrays(Protocol):
    """What a packed reference gives the core: its value and rate, from time and/or its
    own generator states (an exosystem, integrated with the loop)."""

    @property
    def n_states(self) -> int: ...

    def initial_states(self) -> np.ndarray: ...

    def state_derivative(self, z: np.ndarray) -> np.ndarray: ...

    def signal(self, t: float, z: np.ndarray) -> np.ndarray: ...

    def rate(self, t: float, z: np.ndarray) -> np.ndarray: ...

    @property
    def bandwidth_hz(self) -> float:
        """Highest frequency the reference contains, as an input of time [Hz]."""
        ...


@dataclass(frozen=True)
class Joint:
    """One joint: its actuator and what commands it."""

    actuator: Actuator
    controller: JointController

    def __post_init__(self) -> None:
        a, c = self.actuator, self.controller
        if a.elastic is not None and c.torque is None:
            raise ValueError(f"a {a.kind} joint needs controller.torque (a TorqueLoop)")
        if a.elastic is None and c.torque is not None:
            raise ValueError(f"controller.torque is set but a {a.kind} joint has no SEA")
        both = a.elastic is not None and a.rigid is not None
        if both and c.split is None:
            raise ValueError("a redundant joint needs controller.split (a LowPassSplit)")
        if not both and c.split is not None:
            raise ValueError(f"controller.split is set but a {a.kind} joint has one drive")


_NO_EXTENSIONS = Physics()
"""The default physics, one shared (frozen) object: a batch's cases then compare theirs
by identity (:func:`jointlab.sim.packing.check_structure`), not field by field."""


@dataclass(frozen=True)
class Case:
    """Everything one simulation needs except timing.

    Parameters
    ----------
    robot : Arm
        The robot.
    joints : tuple of Joint
        One per robot joint.
    reference : Sinusoid, Chirp, SquatProfile or Task
        Joint-angle reference [rad] (or torque demand [N·m] under ``demand="torque"``).
    physics : Physics
        Motor physics beyond the thesis (Coulomb friction, voltage envelope, winding
        temperature); all off by default.
    disturbances : Disturbances or None
        Seeded torque-sensor noise and load disturbance (integrated with RK4).
    """

    robot: Arm | PlanarChain
    joints: tuple[Joint, ...]
    reference: Reference = field(default_factory=Sinusoid)
    physics: Physics = field(default=_NO_EXTENSIONS)
    disturbances: Disturbances | None = None

    def __post_init__(self) -> None:
        if len(self.joints) != self.robot.n_joints:
            raise ValueError(
                f"robot has {self.robot.n_joints} joint(s), got {len(self.joints)} Joint(s)"
            )

    @property
    def motors(self) -> tuple[tuple[str, Drive], ...]:
        """(name, drive) of every motor: all rigid drives by joint, then all elastic ones."""
        return _motor_list(self)


def _motor_list(case: Case) -> tuple[tuple[str, Drive], ...]:
    nj = len(case.joints)
    out = []
    for part in ("rigid", "elastic"):
        for j, joint in enumerate(case.joints):
            drive = getattr(joint.actuator, part)
            if drive is None:
                continue
            name = ("dd" if drive.gearhead is None else "qdd") if part == "rigid" else "sea"
            out.append((name if nj == 1 else f"{name}{j + 1}", drive))
    return tuple(out)
