"""Motor physics beyond the thesis's models (Sec. 7.3, "Future work"), each switchable.

The thesis models motor and gearbox friction as viscous (Eq. 2.1, 2.2), judges a motor by
its stall torque and no-load speed (a box), and ignores heating of the winding beyond
the Joule energy.  Sec. 7.3 names Coulomb friction, disturbances and noise as the
unmodelled factors.  :class:`Physics` switches on, one at a time or together:

* **Coulomb friction** at the motor shaft, τ_c tanh(ω/ω_s), smoothed so the fixed-step
  integrators stay well behaved.  It acts in the dynamics and its power
  τ_c ω tanh(ω/ω_s) ≥ 0 goes to its own accumulator (``BatchResult.coulomb``), so the
  thesis's viscous friction loss keeps its meaning; totals include it.
* **The voltage-limited speed–torque envelope** for feasibility instead of the
  stall/no-load box: at nominal voltage V, the terminal voltage R τ/Kt + Kt ω cannot
  exceed V.  The thesis-style ("symmetric") reading is |ω| ≤ (V − R|τ|/Kt)/Kt, which with
  jointlab's Kt = V/ω_nl, R = Kt V/τ_stall (SPEC-NOTES) is ω_nl (1 − |τ|/τ_stall).
* **A first-order winding thermal model**, T' = (R_th P_heat − (T − T_amb))/τ_th, and,
  for catalogues that give R_th1 and R_th2 but no time constant (MGDB), the two-node
  model's steady state with copper resistance rising with temperature
  (:func:`steady_winding_temperature`, limit from I_nom: :func:`rated_winding_temperature`).

Every default is off, so every thesis number stays as it is.  All three need catalogue
columns the thesis does not give (``coulomb_friction_Nm``, ``thermal_resistance_K_W``,
``thermal_time_constant_s``, ``max_winding_temperature_C``); a motor without them has
the check skipped *with a note* (:func:`physics_notes`), never silently passed.

Temperatures are in °C, the datasheets' unit; only differences enter the model, and a
kelvin difference is a degree-Celsius difference.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from jointlab.constants import (
    ENVELOPE_QUADRANTS,
    MISSING_POLICIES,
    EnvelopeQuadrants,
    MissingPolicy,
)

if TYPE_CHECKING:
    from jointlab.components.actuators import Drive
    from jointlab.components.catalog import Catalog
    from jointlab.components.parts import Gearhead, Motor


def coulomb_friction_torque(friction, speed, smoothing_speed):
    """Smoothed Coulomb friction torque τ_c tanh(ω / ω_s). [N·m]

    Parameters
    ----------
    friction : float or ndarray
        Coulomb friction torque τ_c at the shaft. [N·m]
    speed : float or ndarray
        Shaft speed ω. [rad/s]
    smoothing_speed : float
        ω_s: below it the torque fades linearly to 0 (slope τ_c/ω_s at rest). [rad/s]
    """
    return friction * np.tanh(speed / smoothing_speed)


def envelope_margin(torque, speed, kt, resistance, voltage, quadrants="symmetric"):
    """Speed margin to the voltage-limited speed–torque envelope. [rad/s]

    Symmetric: ``(V − R|τ|/Kt)/Kt − |ω|``; four-quadrant: ``(V − |R τ/Kt + Kt ω|)/Kt``.
    Negative where the nominal voltage cannot drive the operating point.

    Parameters
    ----------
    torque : float or ndarray
        Motor torque τ_m. [N·m]
    speed : float or ndarray
        Motor speed ω_m. [rad/s]
    kt : float or ndarray
        Torque constant. [N·m/A]
    resistance : float or ndarray
        Terminal resistance. [Ω]
    voltage : float or ndarray
        Nominal voltage V. [V]
    quadrants : {"symmetric", "four-quadrant"}
        Reading of the limit (see :data:`EnvelopeQuadrants`).
    """
    drop = resistance * torque / kt
    if quadrants == "symmetric":
        return (voltage - np.abs(drop)) / kt - np.abs(speed)
    return (voltage - np.abs(drop + kt * speed)) / kt


def thermal_step(rise, power, next_power, dt, thermal_resistance, time_constant):
    """Exact step of the first-order winding model with the heat power linear in time.

    ΔT' = (R_th P − ΔT)/τ_th over [0, dt] with P from `power` to `next_power`
    (first-order hold): ΔT(dt) = a ΔT + R_th [(1 − a) P0 + (1 − τ (1 − a)/dt)(P1 − P0)],
    a = exp(−dt/τ).  Exact for piecewise-linear power, unconditionally stable. [K]

    Parameters
    ----------
    rise : ndarray
        Winding temperature above ambient at the start, ΔT. [K]
    power, next_power : ndarray
        Heat power at the start and the end of the step. [W]
    dt : float
        Step. [s]
    thermal_resistance : ndarray
        Winding-to-ambient thermal resistance R_th. [K/W]
    time_constant : ndarray
        Thermal time constant τ_th. [s]
    """
    a = np.exp(-dt / time_constant)
    ramp = 1.0 - time_constant * (1.0 - a) / dt
    return a * rise + thermal_resistance * ((1.0 - a) * power + ramp * (next_power - power))


COPPER_ALPHA = 0.0039
"""Temperature coefficient of copper's resistance, α_Cu: R(T) = R_ref (1 + α (T − T_ref)).
[1/K]"""

REFERENCE_TEMPERATURE = 25.0
"""Temperature of a datasheet's terminal resistance, and the ambient of its nominal
(continuous) current, T_ref (maxon: 25 °C). [°C]"""


def copper_resistance(resistance, temperature, alpha=COPPER_ALPHA):
    """Winding resistance at `temperature`, R(T) = R_ref (1 + α (T − T_ref)). [Ω]

    Parameters
    ----------
    resistance : float or ndarray
        Resistance at :data:`REFERENCE_TEMPERATURE`, R_ref. [Ω]
    temperature : float or ndarray
        Winding temperature T. [°C]
    alpha : float
        Temperature coefficient α. [1/K]
    """
    return resistance * (1.0 + alpha * (np.asarray(temperature) - REFERENCE_TEMPERATURE))


def steady_winding_temperature(
    heat_power, thermal_resistance, ambient=REFERENCE_TEMPERATURE, alpha=COPPER_ALPHA
):
    """Steady winding temperature of the two-node model with R rising with temperature.

    In steady state the housing node carries the whole heat, so T_w − T_amb =
    (R_th1 + R_th2) P(T_w), and the Joule power at the winding's temperature is
    P(T_w) = P_ref (1 + α (T_w − T_ref)), P_ref being the power at R_ref (the
    simulation's heat, whose R is the catalogue's).  Linear in T_w:

        T_w = T_amb + R_th P_ref (1 + α (T_amb − T_ref)) / (1 − α R_th P_ref),

    ``inf`` (thermal runaway: no steady state) where α R_th P_ref ≥ 1. [°C]

    Parameters
    ----------
    heat_power : float or ndarray
        Mean Joule power at the reference resistance, P_ref = ⟨I²⟩ R_ref. [W]
    thermal_resistance : float or ndarray
        Winding to ambient, R_th1 + R_th2. [K/W]
    ambient : float
        T_amb. [°C]
    alpha : float
        α of :func:`copper_resistance`. [1/K]
    """
    rise = np.asarray(thermal_resistance, dtype=float) * np.asarray(heat_power, dtype=float)
    base = 1.0 + alpha * (ambient - REFERENCE_TEMPERATURE)
    denominator = 1.0 - alpha * rise
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(denominator > 0, ambient + rise * base / denominator, np.inf)
    return np.where(np.isnan(rise), np.nan, out)


def rated_winding_temperature(nominal_current, resistance, thermal_resistance, alpha=COPPER_ALPHA):
    """Winding limit that makes I_nom exactly the continuous rating. [°C]

    MGDB gives no winding limit.  The datasheet's nominal current is the largest
    continuous current at :data:`REFERENCE_TEMPERATURE` ambient, so the limit is the
    steady winding temperature it reaches there (:func:`steady_winding_temperature` with
    P_ref = I_nom² R_ref and T_amb = T_ref), the root of
    T_max = T_ref + (R_th1 + R_th2) I_nom² R(T_max):

        T_max = T_ref + R_th I_nom² R_ref / (1 − α R_th I_nom² R_ref).

    A current of RMS I_nom at 25 °C ambient then sits exactly at T_max (margin 0).

    Parameters
    ----------
    nominal_current : float or ndarray
        I_nom. [A]
    resistance : float or ndarray
        R_ref at 25 °C. [Ω]
    thermal_resistance : float or ndarray
        R_th1 + R_th2. [K/W]
    alpha : float
        α of :func:`copper_resistance`. [1/K]
    """
    power = np.asarray(nominal_current, dtype=float) ** 2 * np.asarray(resistance, dtype=float)
    return steady_winding_temperature(power, thermal_resistance, REFERENCE_TEMPERATURE, alpha)


@dataclass(frozen=True)
class Physics:
    """Which extensions of the thesis's motor model a case uses (all off by default).

    Set on :class:`jointlab.Case` (``Case(..., physics=Physics(coulomb=True))``), or
    given to :func:`jointlab.compare_arm`; every case of one :func:`simulate` call must
    use the same ``Physics``.

    Parameters
    ----------
    coulomb : bool
        Smoothed Coulomb friction of motor and gearhead at the motor shaft, in the
        dynamics and as its own loss (``coulomb`` accumulator).
    coulomb_speed : float
        ω_s of the smoothing τ_c tanh(ω/ω_s), at the motor shaft. [rad/s]
    voltage_envelope : bool
        Judge speed by the voltage-limited envelope on every steady-window sample, in
        place of the no-load-speed box (the stall-torque check stays).
    envelope : {"symmetric", "four-quadrant"}
        Reading of the voltage limit (see :data:`EnvelopeQuadrants`).
    thermal : bool
        First-order winding temperature; the peak over the run must stay below the
        catalogue's maximum winding temperature.  For motors with R_th1, R_th2 and I_nom
        (MGDB) also the two-node steady winding temperature from the steady window's
        mean heat power, against the limit derived from I_nom (check "winding").
    ambient_temperature : float
        T_amb, also the winding's temperature at t = 0. [°C]
    missing : {"skip", "fail"}
        What a switched-on check does for a motor without its catalogue parameters.
    """

    coulomb: bool = False
    coulomb_speed: float = 1.0
    voltage_envelope: bool = False
    envelope: EnvelopeQuadrants = "symmetric"
    thermal: bool = False
    ambient_temperature: float = 25.0
    missing: MissingPolicy = "skip"

    def __post_init__(self) -> None:
        checks = [
            ("coulomb_speed", self.coulomb_speed > 0 and math.isfinite(self.coulomb_speed)),
            ("envelope", self.envelope in ENVELOPE_QUADRANTS),
            ("ambient_temperature", -273.15 < self.ambient_temperature < math.inf),
            ("missing", self.missing in MISSING_POLICIES),
        ]
        for name, ok in checks:
            if not ok:
                raise ValueError(f"Physics.{name} is invalid, got {getattr(self, name)!r}")

    @property
    def active(self) -> bool:
        """True when any extension is switched on."""
        return self.coulomb or self.voltage_envelope or self.thermal


def drive_coulomb(drive: Drive) -> float | None:
    """Coulomb friction of motor plus gearhead at the motor shaft, None if neither gives
    one. [N·m]"""
    parts = [drive.motor.coulomb_friction]
    if drive.gearhead is not None:
        parts.append(drive.gearhead.coulomb_friction)
    given = [p for p in parts if p is not None]
    return sum(given) if given else None


def has_thermal_data(motor: Motor) -> bool:
    """True when the motor gives R_th, τ_th and the maximum winding temperature."""
    return None not in (
        motor.thermal_resistance,
        motor.thermal_time_constant,
        motor.max_winding_temperature,
    )


def physics_notes(physics: Physics, motors: tuple[tuple[str, Drive], ...]) -> tuple[str, ...]:
    """What a switched-on extension could not do for these motors, one line each."""
    notes = []
    for name, drive in motors:
        m = drive.motor
        if physics.coulomb:
            if drive_coulomb(drive) is None:
                notes.append(
                    f"coulomb skipped for {name} ({m.name}): no coulomb_friction_Nm "
                    "for its motor or gearhead"
                )
            elif drive.gearhead is not None and drive.gearhead.coulomb_friction is None:
                notes.append(
                    f"coulomb for {name}: gearhead {drive.gearhead.name} gives no "
                    "coulomb_friction_Nm, only the motor's is modelled"
                )
            elif m.coulomb_friction is None:
                notes.append(
                    f"coulomb for {name}: motor {m.name} gives no coulomb_friction_Nm, "
                    "only the gearhead's is modelled"
                )
        if physics.thermal and not has_thermal_data(m):
            verdict = "design failed" if physics.missing == "fail" else "check skipped"
            notes.append(
                f"thermal {verdict} for {name} ({m.name}): the catalogue gives no "
                "thermal_resistance_K_W, thermal_time_constant_s and max_winding_temperature_C"
            )
    return tuple(notes)


ILLUSTRATIVE_SOURCE = (
    "illustrative values, not from the thesis: thermal data of the order of maxon's "
    "EC 45 flat 70 W datasheet (R_th1 2.55 + R_th2 6.64 K/W, tau_w 43.1 s, 125 degC); "
    "EC 90 flat and Coulomb friction guessed"
)
"""Where :func:`illustrative_catalog`'s values come from (they are *not* the thesis's)."""


def illustrative_catalog(catalog: Catalog, coulomb_fraction: float = 0.5) -> Catalog:
    """The catalogue with clearly labelled *illustrative* Coulomb and thermal values.

    The thesis gives none of these parameters.  For demonstrations only:

    * EC 45 flat motors: R_th = 9.2 K/W (winding to ambient), τ_th = 43 s, 125 °C — of the
      order of maxon's EC 45 flat 70 W datasheet (R_th1 2.55 + R_th2 6.64 K/W, winding
      time constant 43.1 s, 125 °C);
    * EC 90 flat (the DD): R_th = 2.0 K/W, τ_th = 60 s, 125 °C — guessed for a motor of
      its size, not from a datasheet;
    * Coulomb friction of each motor: `coulomb_fraction` of its no-load friction torque
      B_m ω_nl (the catalogue's viscous B already carries all of it, so this adds
      friction rather than splitting it); each gearhead 2 mN·m at its input.

    Motors that already give a value keep it.  Every touched row's ``source`` says
    "illustrative".
    """
    from jointlab.components.catalog import Catalog

    def motor(m: Motor) -> Motor:
        big = "EC 90" in m.name
        values = {
            "coulomb_friction": coulomb_fraction * m.viscous_friction * m.no_load_speed,
            "thermal_resistance": 2.0 if big else 9.2,
            "thermal_time_constant": 60.0 if big else 43.0,
            "max_winding_temperature": 125.0,
        }
        keep: dict[str, Any] = {k: v for k, v in values.items() if getattr(m, k) is None}
        return replace(m, **keep, source=f"{m.source}; illustrative physics")

    def gear(g: Gearhead) -> Gearhead:
        if g.coulomb_friction is not None:
            return g
        return replace(g, coulomb_friction=2e-3, source=f"{g.source}; illustrative physics")

    return Catalog(
        tuple(motor(m) for m in catalog.motors),
        tuple(gear(g) for g in catalog.gearheads),
        catalog.springs,
    )
