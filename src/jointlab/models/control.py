"""Controllers: pole-placement gains, position PD, SEA torque loop, low-pass torque split.

Gains follow thesis Ch. 3: linearise, place a critically damped double pole at α times
the open-loop natural frequency (Eq. 3.4–3.5 for position, Eq. 3.9–3.10 for SEA torque).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import get_args

from jointlab import checks
from jointlab.components.actuators import Drive
from jointlab.constants import TorqueDerivative
from jointlab.errors import ParameterError

_ALPHA_WHY = " (α = ω_cl / ω_n; α <= 1 gives Kp <= 0)"


def _check_alpha(alpha: float) -> None:
    checks.above("alpha", alpha, 1.0, _ALPHA_WHY)


def _finite_gains(kp: float, kd: float, alpha: float) -> tuple[float, float]:
    if not (math.isfinite(kp) and math.isfinite(kd)):
        raise ParameterError(
            "alpha", alpha, f"is too large: the gains overflow (Kp {kp}, Kd {kd})"
        )
    return kp, kd


def position_gains(inertia: float, stiffness: float, damping: float, alpha: float):
    """PD gains placing a critically damped double pole at α ω_n (Eq. 3.5).

    Linearised joint: I s² + d s + k with k = m g d_l (Eq. 3.2).

    Parameters
    ----------
    inertia : float
        Total inertia I at the joint. [kg·m²]
    stiffness : float
        Gravitational stiffness k = m g d_l of the linearised pendulum. [N·m/rad]
    damping : float
        Viscous damping d at the joint. [N·m·s/rad]
    alpha : float
        Ratio of closed-loop to open-loop natural frequency, α = ω_cl / ω_n. [-]

    Returns
    -------
    tuple of float
        (Kp [N·m/rad], Kd [N·m·s/rad]).

    Raises
    ------
    ParameterError
        For α <= 1 (a non-positive Kp), a non-positive inertia, a negative stiffness or
        a non-finite value, naming the argument.
    """
    _check_alpha(alpha)
    checks.positive("inertia", inertia)
    checks.non_negative("stiffness", stiffness)
    checks.finite("damping", damping)
    try:
        kp = stiffness * (alpha**2 - 1.0)
        kd = 2.0 * inertia * alpha * math.sqrt(stiffness / inertia) - damping
    except OverflowError:
        kp = kd = math.inf
    return _finite_gains(kp, kd, alpha)


def torque_gains(ratio: float, stiffness: float, inertia: float, damping: float, alpha: float):
    """SEA torque-loop gains with a critically damped double pole at α ω_n (Eq. 3.10).

    ω_n = √(k / (n² J)) is the natural frequency of the motor on the spring with the link
    locked; the loop τ_s = τ*/n + Kp (τ* − τ_e) − Kd τ̇_e has unit DC gain.

    Parameters
    ----------
    ratio : float
        Gear ratio n. [-]
    stiffness : float
        Spring stiffness k. [N·m/rad]
    inertia : float
        Motor plus gear inertia J at the motor shaft. [kg·m²]
    damping : float
        Motor plus gear friction B at the motor shaft. [N·m·s/rad]
    alpha : float
        Closed- to open-loop frequency ratio. [-]

    Returns
    -------
    tuple of float
        (Kp [-], Kd [s]) of the torque loop.

    Raises
    ------
    ParameterError
        For α <= 1, a non-positive ratio or stiffness, a negative inertia or a
        non-finite value, naming the argument.
    """
    _check_alpha(alpha)
    checks.positive("ratio", ratio)
    checks.positive("stiffness", stiffness)
    checks.non_negative("inertia", inertia)
    checks.finite("damping", damping)
    try:
        kp = (alpha**2 - 1.0) / ratio
        kd = (2.0 * alpha * math.sqrt(stiffness * inertia) - ratio * damping) / stiffness
    except OverflowError:
        kp = kd = math.inf
    return _finite_gains(kp, kd, alpha)


@dataclass(frozen=True)
class PositionPD:
    """Position PD without reference derivative: τ* = Kp (q* − q) − Kd q̇ (Fig. 3.1).

    Parameters
    ----------
    kp : float
        Proportional gain. [N·m/rad]
    kd : float
        Derivative gain on the measured joint speed. [N·m·s/rad]
    """

    kp: float
    kd: float

    def __post_init__(self) -> None:
        checks.finite("PositionPD.kp", self.kp)
        checks.finite("PositionPD.kd", self.kd)

    @classmethod
    def from_alpha(cls, inertia: float, stiffness: float, damping: float, alpha: float):
        """Gains by pole placement (Eq. 3.5); see :func:`position_gains`."""
        return cls(*position_gains(inertia, stiffness, damping, alpha))


@dataclass(frozen=True)
class TorqueLoop:
    """SEA torque controller with feed-forward (Eq. 3.8, SPEC-NOTES form).

    Parameters
    ----------
    kp : float
        Proportional gain on the torque error. [-]
    kd : float
        Derivative gain. [s]
    derivative : {"measured", "error"}
        What the derivative acts on.
    """

    kp: float
    kd: float
    derivative: TorqueDerivative = "measured"

    def __post_init__(self) -> None:
        checks.finite("TorqueLoop.kp", self.kp)
        checks.finite("TorqueLoop.kd", self.kd)
        checks.choice("TorqueLoop.derivative", self.derivative, get_args(TorqueDerivative))

    @classmethod
    def from_alpha(
        cls,
        drive: Drive,
        stiffness: float,
        alpha: float,
        derivative: TorqueDerivative = "measured",
    ):
        """Gains by pole placement for this drive and spring (Eq. 3.10)."""
        kp, kd = torque_gains(drive.ratio, stiffness, drive.inertia, drive.damping, alpha)
        return cls(kp, kd, derivative)


@dataclass(frozen=True)
class LowPassSplit:
    """First-order Butterworth torque distribution of the redundant joint (Fig. 5.3).

    The SEA receives the low-pass part ω_c / (s + ω_c) of the joint-torque demand, the QDD
    the rest, so the two demands sum exactly to the total.

    Parameters
    ----------
    cutoff_hz : float
        Cutoff frequency f_c (ω_c = 2π f_c). [Hz]
    """

    cutoff_hz: float

    def __post_init__(self) -> None:
        checks.positive("LowPassSplit.cutoff_hz", self.cutoff_hz)
        checks.derived("LowPassSplit.cutoff_hz", self.cutoff_hz, self.cutoff_rad_s, "2π f_c")

    @property
    def cutoff_rad_s(self) -> float:
        """ω_c. [rad/s]"""
        return 2.0 * math.pi * self.cutoff_hz


@dataclass(frozen=True)
class JointController:
    """Everything that commands one joint.

    Parameters
    ----------
    position : PositionPD
        Outer position loop producing the joint-torque demand τ*.
    torque : TorqueLoop or None
        SEA torque loop; required when the actuator has an elastic drive.
    split : LowPassSplit or None
        Torque distribution; required for the redundant actuator.
    saturate : bool
        Clip every motor torque at its stall torque.
    """

    position: PositionPD
    torque: TorqueLoop | None = None
    split: LowPassSplit | None = None
    saturate: bool = False
