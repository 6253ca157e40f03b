"""Robots the joints drive.  Here: the 1-DOF arm of thesis Sec. 2.3 (a pendulum).

A robot supplies, batched over candidates, its mass matrix M(q), its bias forces
(gravity, Coriolis) and its potential energy; actuators add their own terms on top.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import ClassVar, get_args

import numpy as np

from jointlab import checks
from jointlab.constants import LoadModel

GRAVITY = 9.81
"""Gravitational acceleration used by the thesis. [m/s²]"""


def arm_mass(inertia, q):
    """The 1-DOF arm's mass M(q) = I about the joint, constant (Eq. 2.3). [kg·m²]

    A pure elementwise function of plain values (arrays or scalars), so that the numpy
    path (:meth:`_ArmArrays.mass_matrix`) and the compiled kernel
    (:mod:`jointlab.sim.kernel`) share it; ``q`` [rad] is the signature of M(q).
    """
    return inertia


def arm_bias(gravity_stiffness, q):
    """The 1-DOF arm's bias force, its gravity moment k cos q (Eq. 2.3, 3.1). [N·m]

    ``gravity_stiffness`` k = (m_l d_l + m_load L) g [N·m/rad], ``q`` [rad]; elementwise,
    shared by the numpy path (:meth:`_ArmArrays.bias`) and the compiled kernel.  The arm
    has no velocity-product terms.
    """
    return gravity_stiffness * np.cos(q)


@dataclass(frozen=True)
class Arm:
    """The 1-DOF arm: one rigid link on a horizontal axis, q = 0 horizontal (Eq. 2.3).

    Parameters
    ----------
    link_mass : float
        Link mass m_l. [kg]
    link_inertia : float
        Link inertia I_l about the joint axis. [kg·m²]
    com_distance : float
        Joint-to-centre-of-mass distance d_l (0.15 m, SPEC-NOTES). [m]
    length : float
        Link length L, where an end-effector load sits. [m]
    joint_friction : float
        Viscous joint friction f_v. [N·m·s/rad]
    load_mass : float
        Mass at the link tip. [kg]
    gravity : float
        Gravitational acceleration. [m/s²]
    load_model : {"gravity", "point_mass"}
        ``"gravity"`` (default): the load adds its weight m g L cos q and no inertia.
        This reading reproduces Sec. 5.3.1 (a single QDD beyond its stall torque, the
        redundant joint within both limits, under half the loss); with the load's
        inertia, the 2-Hz ±90° reference needs about 100 N·m and no actuator of the
        thesis can follow it (docs/thesis.md).  ``"point_mass"`` adds m L² as well.
    """

    link_mass: float = 1.0
    link_inertia: float = 0.03
    com_distance: float = 0.15
    length: float = 0.3
    joint_friction: float = 0.0
    load_mass: float = 0.0
    gravity: float = GRAVITY
    load_model: LoadModel = "gravity"

    n_joints: ClassVar[int] = 1

    def __post_init__(self) -> None:
        for name in ("link_mass", "link_inertia", "length", "gravity"):
            checks.positive(f"Arm.{name}", getattr(self, name))
        for name in ("com_distance", "joint_friction", "load_mass"):
            checks.non_negative(f"Arm.{name}", getattr(self, name))
        checks.choice("Arm.load_model", self.load_model, get_args(LoadModel))
        checks.derived("Arm.load_mass", self.load_mass, self.inertia, "I_l + m_load L²")
        checks.derived("Arm.gravity", self.gravity, self.gravity_stiffness, "(m_l d_l + m L) g")

    @property
    def inertia(self) -> float:
        """Inertia about the joint: I_l, plus m_load L² for a point-mass load. [kg·m²]"""
        load = self.load_mass * self.length**2 if self.load_model == "point_mass" else 0.0
        return self.link_inertia + load

    @property
    def gravity_stiffness(self) -> float:
        """Gravity moment amplitude k = (m_l d_l + m_load L) g (Eq. 3.1). [N·m/rad]"""
        return (self.link_mass * self.com_distance + self.load_mass * self.length) * self.gravity

    @staticmethod
    def pack(arms: Sequence[Arm]) -> _ArmArrays:
        """Batch a sequence of arms for the simulation core."""
        return _ArmArrays(
            inertia=np.array([[a.inertia] for a in arms]),
            gravity_stiffness=np.array([[a.gravity_stiffness] for a in arms]),
            joint_friction=np.array([[a.joint_friction] for a in arms]),
        )


@dataclass(frozen=True)
class _ArmArrays:
    """Batched arm: every array has shape (batch, 1)."""

    inertia: np.ndarray
    gravity_stiffness: np.ndarray
    joint_friction: np.ndarray

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q), shape (batch, 1, 1): constant for the pendulum (:func:`arm_mass`)."""
        return arm_mass(self.inertia, q)[:, :, None]

    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Gravity plus velocity-product terms, shape (batch, 1) (:func:`arm_bias`)."""
        return arm_bias(self.gravity_stiffness, q)

    def potential_energy(self, q: np.ndarray) -> np.ndarray:
        """Gravitational potential energy relative to q = 0, shape (batch,). [J]"""
        return (self.gravity_stiffness * np.sin(q)).sum(axis=1)
