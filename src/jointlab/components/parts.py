"""Motor, gearhead and spring models with the derived quantities of thesis Sec. 2.2.

Pure functions implement the formulas; the frozen dataclasses bundle catalogue parameters
and forward to them.  Everything is SI: N·m, rad/s, kg, kg·m², N·m·s/rad, Ω, V.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from jointlab import checks
from jointlab.errors import CatalogError, ParameterError

MAX_NOMINAL_VOLTAGE = 1.0e4
"""Highest nominal voltage a motor may have. [V]

Ten times the highest bus voltage of industrial servo drives (about 1 kV; the thesis's
Maxon motors run at 12–48 V).  Without a bound, ``nominal_voltage = 1e308`` gives
R = V² / (ω_nl τ_stall) = inf and then a heat of inf or NaN."""


def _check_optional(owner: str, fields: dict[str, tuple[float | None, str]]) -> None:
    """Validate optional datasheet fields: each None (not given) or a number of its kind.

    Kinds: ``"limit"`` > 0 and may be ``math.inf`` (no limit); ``"positive"`` finite and
    > 0; ``"non_negative"`` finite and >= 0.  The error names the part and the field.
    """
    for name, (value, kind) in fields.items():
        if value is None:
            continue
        if isinstance(value, bool) or not isinstance(value, int | float) or math.isnan(value):
            raise CatalogError(owner, None, name, f"must be a number or None, got {value!r}")
        if kind == "limit":
            ok, want = value > 0, "> 0 (inf: no limit)"
        elif kind == "positive":
            ok, want = math.isfinite(value) and value > 0, "finite and > 0"
        else:
            ok, want = math.isfinite(value) and value >= 0, "finite and >= 0"
        if not ok:
            raise CatalogError(owner, None, name, f"must be {want}, got {value!r}")


def torque_constant(nominal_voltage: float, no_load_speed: float) -> float:
    """Torque constant of an ideal DC/EC motor from its no-load point.

    Parameters
    ----------
    nominal_voltage : float
        Nominal terminal voltage. [V]
    no_load_speed : float
        Speed at zero load and nominal voltage. [rad/s]

    Returns
    -------
    float
        Kt = V / ω_nl (SPEC-NOTES, "Components"). [N·m/A]
    """
    return nominal_voltage / no_load_speed


def winding_resistance(nominal_voltage: float, stall_torque: float, kt: float) -> float:
    """Terminal resistance from the stall point: R = Kt V / τ_stall. [Ω]

    Parameters
    ----------
    nominal_voltage : float
        Nominal terminal voltage. [V]
    stall_torque : float
        Torque at zero speed and nominal voltage. [N·m]
    kt : float
        Torque constant. [N·m/A]
    """
    return kt * nominal_voltage / stall_torque


def motor_viscous_friction(kt: float, no_load_current: float, no_load_speed: float) -> float:
    """Viscous friction coefficient from the no-load current (thesis Eq. 2.1).

    τ_f = Kt I_nl = B ω_nl, so B = Kt I_nl / ω_nl. [N·m·s/rad]

    Parameters
    ----------
    kt : float
        Torque constant. [N·m/A]
    no_load_current : float
        Current drawn at no-load speed. [A]
    no_load_speed : float
        Speed at zero load. [rad/s]
    """
    return kt * no_load_current / no_load_speed


def gearbox_viscous_friction(
    efficiency: float, stall_torque: float, no_load_speed: float
) -> float:
    """Gearbox friction as a viscous coefficient on the motor shaft (thesis Eq. 2.2).

    B_g = (1 − η) τ_stall / ω_nl, with the driving motor's stall torque and no-load speed.

    Parameters
    ----------
    efficiency : float
        Gearbox efficiency η in (0, 1]. [-]
    stall_torque : float
        Stall torque of the motor that drives the gearbox. [N·m]
    no_load_speed : float
        No-load speed of that motor. [rad/s]

    Returns
    -------
    float
        Friction coefficient referred to the motor shaft. [N·m·s/rad]
    """
    return (1.0 - efficiency) * stall_torque / no_load_speed


def copper_loss_power(motor_torque, kt, resistance):
    """Joule heating power (τ_m / Kt)² R (thesis Sec. 4.1.1, E3). [W]

    Parameters
    ----------
    motor_torque : float or ndarray
        Torque produced by the motor at its shaft. [N·m]
    kt : float or ndarray
        Torque constant. [N·m/A]
    resistance : float or ndarray
        Winding resistance. [Ω]
    """
    current = motor_torque / kt
    return current * current * resistance


def viscous_loss_power(damping, speed):
    """Power dissipated by viscous friction, B ω². [W]

    Parameters
    ----------
    damping : float or ndarray
        Viscous coefficient. [N·m·s/rad]
    speed : float or ndarray
        Shaft speed at which the coefficient acts. [rad/s]
    """
    return damping * speed * speed


@dataclass(frozen=True)
class Motor:
    """A brushless motor from a catalogue (Maxon-style datasheet values, SI units).

    Parameters
    ----------
    id : str
        Unique catalogue id.
    name : str
        Human-readable name.
    mass : float
        Motor mass. [kg]
    rotor_inertia : float
        Rotor inertia. [kg·m²]
    viscous_friction : float
        Viscous friction coefficient B_m at the shaft. [N·m·s/rad]
    no_load_speed : float
        ω_nl at nominal voltage. [rad/s]
    stall_torque : float
        τ_stall at nominal voltage. [N·m]
    nominal_voltage : float
        Nominal voltage, at most :data:`MAX_NOMINAL_VOLTAGE`. [V]
    power : float
        Nominal power class (informative only; NaN: not given). [W]
    kt : float or None
        Torque constant; None derives it as V / ω_nl. [N·m/A]
    resistance : float or None
        Winding resistance; None derives it as Kt V / τ_stall. [Ω]
    source : str
        Where the row comes from (e.g. "Table 4.1, row 5").
    coulomb_friction : float or None
        Coulomb friction torque at the shaft, for ``Physics(coulomb=True)``; None: not
        given (the thesis gives none). [N·m]
    thermal_resistance : float or None
        Winding-to-ambient thermal resistance R_th, for ``Physics(thermal=True)``. [K/W]
    thermal_time_constant : float or None
        Time constant τ_th of the first-order winding model. [s]
    max_winding_temperature : float or None
        Highest permissible winding temperature. [°C]
    nominal_current : float or None
        Largest continuous (RMS) current I_nom; ``math.inf``: no limit. [A]
    no_load_current : float or None
        Current I_nl at no-load speed (the source of Eq. 2.1). [A]
    max_intermittent_torque : float or None
        Largest intermittent shaft torque; ``math.inf``: no limit. [N·m]
    max_intermittent_speed, max_continuous_speed : float or None
        Speed limits; ``math.inf``: no limit. [rad/s]
    max_continuous_power : float or None
        Largest continuous mechanical power; ``math.inf``: no limit. [W]
    inductance : float or None
        Terminal inductance. [H]
    thermal_resistance_winding_housing : float or None
        Rth1 of a two-node model (MGDB: or a lumped resistance when Rth2 is None). [K/W]
    thermal_resistance_housing_ambient : float or None
        Rth2 of a two-node model. [K/W]
    derived : tuple of str
        The fields the datasheet lacked and the loader derived, each as
        ``"field: formula"`` (e.g. ``"viscous_friction: B = k_t I_nl / ω_nl (Eq. 2.1)"``).

    Every optional field defaults to None, meaning "not given".
    """

    id: str
    name: str
    mass: float
    rotor_inertia: float
    viscous_friction: float
    no_load_speed: float
    stall_torque: float
    nominal_voltage: float
    power: float = float("nan")
    kt: float | None = None
    resistance: float | None = None
    source: str = ""
    coulomb_friction: float | None = None
    thermal_resistance: float | None = None
    thermal_time_constant: float | None = None
    max_winding_temperature: float | None = None
    nominal_current: float | None = None
    no_load_current: float | None = None
    max_intermittent_torque: float | None = None
    max_intermittent_speed: float | None = None
    max_continuous_speed: float | None = None
    max_continuous_power: float | None = None
    inductance: float | None = None
    thermal_resistance_winding_housing: float | None = None
    thermal_resistance_housing_ambient: float | None = None
    derived: tuple[str, ...] = ()

    def _check_limits(self) -> None:
        rth1 = self.thermal_resistance_winding_housing
        rth2 = self.thermal_resistance_housing_ambient
        _check_optional(
            f"motor {self.id!r}",
            {
                "nominal_current": (self.nominal_current, "limit"),
                "no_load_current": (self.no_load_current, "non_negative"),
                "max_intermittent_torque": (self.max_intermittent_torque, "limit"),
                "max_intermittent_speed": (self.max_intermittent_speed, "limit"),
                "max_continuous_speed": (self.max_continuous_speed, "limit"),
                "max_continuous_power": (self.max_continuous_power, "limit"),
                "inductance": (self.inductance, "non_negative"),
                "thermal_resistance_winding_housing": (rth1, "positive"),
                "thermal_resistance_housing_ambient": (rth2, "positive"),
            },
        )

    def __post_init__(self) -> None:
        self._check_limits()
        for name in ("id", "name", "source"):
            checks.text(f"Motor.{name}", getattr(self, name))
        for name in ("mass", "rotor_inertia", "viscous_friction"):
            checks.non_negative(f"Motor.{name}", getattr(self, name))
        for name in ("no_load_speed", "stall_torque"):
            checks.positive(f"Motor.{name}", getattr(self, name))
        voltage = self.nominal_voltage
        checks.positive("Motor.nominal_voltage", voltage)
        if voltage > MAX_NOMINAL_VOLTAGE:
            raise ParameterError(
                "Motor.nominal_voltage", voltage, f"must be <= {MAX_NOMINAL_VOLTAGE:g} V"
            )
        if not (checks.is_number(self.power) and math.isnan(self.power)):  # NaN: not given
            checks.non_negative("Motor.power", self.power)
        for name in ("kt", "resistance", "thermal_resistance", "thermal_time_constant"):
            checks.optional(checks.positive, f"Motor.{name}", getattr(self, name))
        checks.optional(checks.non_negative, "Motor.coulomb_friction", self.coulomb_friction)
        checks.optional(
            checks.above, "Motor.max_winding_temperature", self.max_winding_temperature, -273.15
        )
        # derived from the datasheet point: must stay finite and > 0 (no overflow to inf,
        # no underflow to 0), or heat and friction would be inf or NaN
        derived = (
            ("kt", self.torque_constant, "V / ω_nl"),
            ("resistance", self.winding_resistance, "Kt V / τ_stall"),
        )
        for name, value, formula in derived:
            if not (math.isfinite(value) and value > 0):
                raise ParameterError(
                    f"Motor.{name}",
                    value,
                    f"(derived as {formula}) must be finite and > 0: check nominal_voltage, "
                    "no_load_speed and stall_torque",
                )

    @property
    def torque_constant(self) -> float:
        """Torque constant Kt. [N·m/A]"""
        if self.kt is not None:
            return self.kt
        return torque_constant(self.nominal_voltage, self.no_load_speed)

    @property
    def winding_resistance(self) -> float:
        """Winding resistance R. [Ω]"""
        if self.resistance is not None:
            return self.resistance
        return winding_resistance(self.nominal_voltage, self.stall_torque, self.torque_constant)


@dataclass(frozen=True)
class Gearhead:
    """A planetary gearhead.

    Parameters
    ----------
    id, name : str
        Catalogue id and name.
    mass : float
        Mass. [kg]
    inertia : float
        Inertia at the input (motor) shaft. [kg·m²]
    ratio : float
        Reduction ratio n >= 1 (output speed = input speed / n); n = 1 is the
        direct-drive limit, a speed-up (n < 1) is outside the thesis's model. [-]
    efficiency : float
        Efficiency η in (0, 1]. [-]
    source : str
        Where the row comes from.
    coulomb_friction : float or None
        Coulomb friction torque referred to the input (motor) shaft, for
        ``Physics(coulomb=True)``; None: not given. [N·m]
    max_continuous_torque, max_intermittent_torque : float or None
        Largest continuous and intermittent output torque; ``math.inf``: no limit;
        None: not given. [N·m]
    derived : tuple of str
        What the loader derived, as ``"field: formula"`` (see `Motor`).
    """

    id: str
    name: str
    mass: float
    inertia: float
    ratio: float
    efficiency: float
    source: str = ""
    coulomb_friction: float | None = None
    max_continuous_torque: float | None = None
    max_intermittent_torque: float | None = None
    derived: tuple[str, ...] = ()

    def _check_limits(self) -> None:
        _check_optional(
            f"gearhead {self.id!r}",
            {
                "max_continuous_torque": (self.max_continuous_torque, "limit"),
                "max_intermittent_torque": (self.max_intermittent_torque, "limit"),
            },
        )

    def __post_init__(self) -> None:
        self._check_limits()
        for name in ("id", "name", "source"):
            checks.text(f"Gearhead.{name}", getattr(self, name))
        checks.non_negative("Gearhead.mass", self.mass)
        checks.non_negative("Gearhead.inertia", self.inertia)
        checks.at_least("Gearhead.ratio", self.ratio, 1.0, " (a reduction; 1 is the DD limit)")
        checks.in_interval("Gearhead.efficiency", self.efficiency, 0.0, 1.0, "(0, 1]")
        checks.optional(checks.non_negative, "Gearhead.coulomb_friction", self.coulomb_friction)

    def viscous_friction(self, motor: Motor) -> float:
        """Friction referred to the motor shaft when driven by `motor` (Eq. 2.2). [N·m·s/rad]"""
        return gearbox_viscous_friction(self.efficiency, motor.stall_torque, motor.no_load_speed)


@dataclass(frozen=True)
class Spring:
    """A torsional spring of a series elastic actuator.

    Parameters
    ----------
    id, name : str
        Catalogue id and name.
    stiffness : float
        Torsional stiffness k. [N·m/rad]
    mass : float
        Mass (the thesis neglects it). [kg]
    source : str
        Where the row comes from.
    """

    id: str
    name: str
    stiffness: float
    mass: float = 0.0
    source: str = ""

    def __post_init__(self) -> None:
        for name in ("id", "name", "source"):
            checks.text(f"Spring.{name}", getattr(self, name))
        checks.positive("Spring.stiffness", self.stiffness)
        checks.non_negative("Spring.mass", self.mass)
