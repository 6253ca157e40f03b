"""The co-design's configuration: its design space, bounds, weights and TOML reader."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import Any

import numpy as np

from jointlab.constants import (
    FAMILIES,
    LOAD_MODELS,
    SCALARISATIONS,
    Family,
    LoadModel,
    Scalarisation,
    Window,
)
from jointlab.errors import ConfigError
from jointlab.files import read_toml
from jointlab.models.arm import Arm
from jointlab.models.references import Sinusoid
from jointlab.sim.simulate import SimOptions
from jointlab.thesis.designs import (
    CUTOFF_HZ,
    POSITION_ALPHA,
    QDD_GEARHEAD,
    QDD_MOTOR,
    SEA_GEARHEAD,
    SEA_MOTOR,
    SEA_SPRING,
    TORQUE_ALPHA,
)

CODESIGN_OBJECTIVES = (
    ("energy_J", "heat + friction of every motor over the steady window", "J"),
    ("rms_error_rad", "RMS position tracking error", "rad"),
    ("mass_kg", "actuator mass (motors, gearheads, spring)", "kg"),
)
"""The three objectives, all minimised: (column, meaning, unit)."""


CODESIGN_WEIGHTS: tuple[tuple[float, float, float], ...] = (
    (1.0, 0.0, 0.0),
    (0.0, 1.0, 0.0),
    (0.0, 0.0, 1.0),
    (0.5, 0.5, 0.0),
    (0.5, 0.0, 0.5),
    (0.0, 0.5, 0.5),
    (1 / 3, 1 / 3, 1 / 3),
)
"""Default weight vectors (energy, error, mass): the simplex lattice of step 1/2 plus its
centre.  One DE run per vector."""


VARIABLES = (
    ("qdd_motor", "QDD motor id"),
    ("qdd_gearhead", "QDD gearhead id"),
    ("sea_motor", "SEA motor id"),
    ("sea_gearhead", "SEA gearhead id"),
    ("spring", "SEA spring id"),
    ("position_alpha", "position-loop α (pole placement on the DD arm, Eq. 3.5) [-]"),
    ("torque_alpha", "SEA torque-loop α (Eq. 3.10) [-]"),
    ("cutoff_hz", "low-pass cutoff of the torque split [Hz]"),
)
"""Design variables: (name, meaning)."""


FAMILY_VARIABLES: dict[str, tuple[str, ...]] = {
    "qdd": ("qdd_motor", "qdd_gearhead", "position_alpha"),
    "sea": ("sea_motor", "sea_gearhead", "spring", "position_alpha", "torque_alpha"),
    "redundant": tuple(name for name, _ in VARIABLES),
}


# component variable -> (config field, catalogue part, default thesis table)
_COMPONENTS = {
    "qdd_motor": ("qdd_motors", "motors", "4.1"),
    "qdd_gearhead": ("qdd_gearheads", "gearheads", "4.1"),
    "sea_motor": ("sea_motors", "motors", "4.3"),
    "sea_gearhead": ("sea_gearheads", "gearheads", "4.4"),
    "spring": ("springs", "springs", "4.4"),
}


_COMPONENT_OPTIONS = tuple(option for option, _, _ in _COMPONENTS.values())


_REALS = {"position_alpha": 1.0, "torque_alpha": 1.0, "cutoff_hz": 0.0}  # exclusive minimum


THESIS_DESIGN: dict[str, Any] = {
    "qdd_motor": QDD_MOTOR,
    "qdd_gearhead": QDD_GEARHEAD,
    "sea_motor": SEA_MOTOR,
    "sea_gearhead": SEA_GEARHEAD,
    "spring": SEA_SPRING,
    "position_alpha": POSITION_ALPHA,
    "torque_alpha": TORQUE_ALPHA,
    "cutoff_hz": CUTOFF_HZ,
}
"""The thesis's hand-tuned design (Table 5.1, Sec. 3.1, 4.2.4, 5.3.1)."""


@dataclass(frozen=True)
class Levels:
    """A design variable restricted to a few values (an integer index for the optimiser).

    Parameters
    ----------
    values : tuple of float
        The allowed values, in the variable's unit.
    """

    values: tuple[float, ...]

    def __post_init__(self) -> None:
        values = tuple(float(v) for v in self.values)
        if not values or not all(math.isfinite(v) for v in values):
            raise ValueError(f"Levels needs at least one finite value, got {self.values!r}")
        object.__setattr__(self, "values", values)


Bound = float | tuple[float, float] | Levels
"""A real design variable: a fixed value, a (low, high) interval, or :class:`Levels`."""
Components = str | tuple[str, ...] | None
"""A catalogue choice: a thesis table (e.g. ``"4.1"``), a tuple of ids, or None (default)."""


def _check_bound(name: str, value: Any) -> Bound:
    minimum = _REALS[name]
    if isinstance(value, Levels):
        bad = [v for v in value.values if not v > minimum]
        if bad:
            raise ValueError(f"{name} levels must be > {minimum:g}, got {list(value.values)}")
        return value
    if isinstance(value, bool):
        raise ValueError(f"{name} must be a number, a [low, high] pair or levels, got {value!r}")
    if isinstance(value, int | float):
        if not (math.isfinite(value) and value > minimum):
            raise ValueError(f"{name} must be a finite number > {minimum:g}, got {value!r}")
        return float(value)
    if isinstance(value, Sequence) and not isinstance(value, str) and len(value) == 2:
        if not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value):
            raise ValueError(f"{name} bounds must be two numbers, got {list(value)!r}")
        low, high = (float(v) for v in value)
        for v in (low, high):
            if not (math.isfinite(v) and v > minimum):
                raise ValueError(f"{name} bounds must be finite and > {minimum:g}, got {v!r}")
        if low > high:
            raise ValueError(f"{name} needs low <= high, got [{low:g}, {high:g}]")
        return (low, high)
    raise ValueError(f"{name} must be a number, a [low, high] pair or levels, got {value!r}")


def _check_components(name: str, value: Any) -> Components:
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, Sequence) and value and all(isinstance(v, str) for v in value):
        if len(set(value)) != len(value):
            raise ValueError(f"{name} lists an id twice: {list(value)}")
        return tuple(value)
    raise ValueError(f"{name} must be a thesis table like '4.1' or a list of ids, got {value!r}")


MAX_POPSIZE = 1000
"""Largest DE population multiplier: 1000 × (up to 6 free variables) = 6000 simulated
designs a generation, 400 times SciPy's default of 15; beyond it a run cannot finish."""
MAX_MAXITER = 10_000
"""Largest number of DE generations (the thesis-sized run takes 30)."""


def _check_int(name: str, value: Any, minimum: int, maximum: int | None = None) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise ValueError(f"{name} must be an integer >= {minimum}, got {value!r}")
    if maximum is not None and value > maximum:
        raise ValueError(f"{name} must be an integer <= {maximum}, got {value!r}")
    return int(value)


def _check_number(name: str, value: Any, *, minimum: float, strict: bool = False) -> float:
    ok = isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)
    ok = ok and (value > minimum if strict else value >= minimum)
    if not ok:
        rel = ">" if strict else ">="
        raise ValueError(f"{name} must be a finite number {rel} {minimum:g}, got {value!r}")
    return float(value)


def _check_choice(name: str, value: Any, choices: Sequence[str]) -> str:
    if value not in choices:
        raise ValueError(f"{name} must be one of {', '.join(choices)}, got {value!r}")
    return value


def _check_weights(value: Any) -> tuple[tuple[float, float, float], ...]:
    try:
        rows = [tuple(float(w) for w in row) for row in value]
    except (TypeError, ValueError):
        raise ValueError(
            f"weights must be a list of [energy, error, mass] triples, got {value!r}"
        ) from None
    if not rows:
        raise ValueError("weights needs at least one weight vector")
    for row in rows:
        if len(row) != 3 or not all(math.isfinite(w) and w >= 0 for w in row) or sum(row) == 0:
            raise ValueError(
                f"each weight vector needs 3 finite weights >= 0, not all zero; got {list(row)}"
            )
    return tuple((r[0], r[1], r[2]) for r in rows)


@dataclass(frozen=True)
class CodesignConfig:
    """Task, design space and optimiser budget of a co-design run.

    Parameters
    ----------
    family : {"redundant", "qdd", "sea"}
        The actuator co-designed.
    frequency_hz : float
        Reference frequency f of q* = A sin 2πft (thesis: 2). [Hz]
    amplitude : float
        Reference amplitude A (thesis: π/2). [rad]
    load_mass : float
        Mass at the link tip. [kg]
    load_model : {"gravity", "point_mass"}
        How the load enters the arm (see :class:`jointlab.Arm`).
    duration : float
        Simulated time. [s]
    steady_from : float
        Start of the steady window of energies, peaks and feasibility. [s]
    error_window : {"steady", "full"}
        Window of the RMS tracking error.
    position_alpha, torque_alpha : float, (low, high) or Levels
        α of the position loop (gains by pole placement on the unloaded DD arm, as in
        Table 5.1) and of the SEA torque loop (Eq. 3.10); both must exceed 1. [-]
    cutoff_hz : float, (low, high) or Levels
        Low-pass cutoff of the redundant joint's torque split. [Hz]
    qdd_motors, qdd_gearheads, sea_motors, sea_gearheads, springs : str, tuple or None
        Candidate parts: a thesis table (``"4.1"``), a tuple of ids, or None for the
        defaults (QDD: Table 4.1; SEA: Table 4.3's motor, Table 4.4's gearheads and
        springs).
    maxiter : int
        DE generations per scalarisation (after the initial population).
    popsize : int
        DE population multiplier: popsize × (free variables) designs per run.
    seed : int
        Seed of every DE run (run k uses the seed sequence (seed, k)).
    weights : tuple of (w_energy, w_error, w_mass)
        One DE run per weight vector.
    scalarisation : {"chebyshev", "weighted_sum"}
        Augmented Chebyshev (default) or weighted sum of the scaled objectives.
    rho : float
        Augmentation of the Chebyshev scalarisation. [-]
    scale : (float, float, float) or None
        Objective scales (J, rad, kg); None: the thesis design's objectives.
    """

    family: Family = "redundant"
    frequency_hz: float = 2.0
    amplitude: float = math.pi / 2
    load_mass: float = 0.0
    load_model: LoadModel = "gravity"
    duration: float = 5.0
    steady_from: float = 0.5
    error_window: Window = "steady"
    position_alpha: Bound = (3.0, 60.0)
    torque_alpha: Bound = (1.5, 30.0)
    cutoff_hz: Bound = (0.5, 30.0)
    qdd_motors: Components = None
    qdd_gearheads: Components = None
    sea_motors: Components = None
    sea_gearheads: Components = None
    springs: Components = None
    maxiter: int = 30
    popsize: int = 10
    seed: int = 0
    weights: tuple[tuple[float, float, float], ...] = CODESIGN_WEIGHTS
    scalarisation: Scalarisation = "chebyshev"
    rho: float = 0.01
    scale: tuple[float, float, float] | None = None

    def __post_init__(self) -> None:
        for f in fields(self):
            value = _check_field(f.name, getattr(self, f.name))
            object.__setattr__(self, f.name, value)
        if self.steady_from >= self.duration:
            raise ValueError(
                f"steady_from ({self.steady_from:g}) must be below duration ({self.duration:g})"
            )

    @classmethod
    def from_toml(cls, path: Path | str, **overrides: Any) -> CodesignConfig:
        """Read a configuration file; `overrides` replace what the file says.

        The file has a top-level ``family`` and the sections ``[task]``, ``[bounds]``,
        ``[catalog]`` and ``[optimiser]``, whose keys are this class's field names (see
        the README).  A bound is a number (fixed), ``[low, high]`` or ``{levels = [...]}``.

        Raises
        ------
        ConfigError
            Naming the file and the key, for a syntax error, an unknown key or a bad value.
        """
        path = Path(path)
        data = read_toml(path)
        values: dict[str, Any] = {}
        for key, value in data.items():
            if key in TOML_SECTIONS:
                if not isinstance(value, dict):
                    raise ConfigError(str(path), key, "must be a table ([section])")
                for sub, item in value.items():
                    values[_toml_field(path, key, sub)] = (f"{key}.{sub}", item)
            elif key == "family":
                values["family"] = ("family", value)
            else:
                valid = ", ".join(["family", *(f"[{s}]" for s in TOML_SECTIONS)])
                raise ConfigError(str(path), key, f"unknown key; valid: {valid}")
        kwargs = {}
        for name, (key, value) in values.items():
            if name in _REALS and isinstance(value, dict):
                if set(value) != {"levels"}:
                    raise ConfigError(str(path), key, "a table bound takes only 'levels'")
                try:
                    value = Levels(tuple(value["levels"]))
                except (TypeError, ValueError) as error:
                    raise ConfigError(str(path), key, str(error)) from None
            try:
                kwargs[name] = _check_field(name, value)
            except ValueError as error:
                raise ConfigError(str(path), key, str(error)) from None
        try:
            config = cls(**kwargs)
        except ValueError as error:
            raise ConfigError(str(path), None, str(error)) from None
        return replace(config, **overrides) if overrides else config

    def variables(self) -> tuple[str, ...]:
        """The design variables of this family, in order."""
        return FAMILY_VARIABLES[self.family]

    def arm(self) -> Arm:
        """The arm with the tip load."""
        return Arm(load_mass=self.load_mass, load_model=self.load_model)

    def reference(self) -> Sinusoid:
        """q*(t) = A sin 2πft. [rad]"""
        return Sinusoid(self.amplitude, self.frequency_hz)

    def options(self) -> SimOptions:
        """Simulation options: the task's timing, no recorded series."""
        return SimOptions(duration=self.duration, steady_from=self.steady_from, record=False)


TOML_SECTIONS: dict[str, tuple[str, ...]] = {
    "task": (
        "frequency_hz",
        "amplitude",
        "load_mass",
        "load_model",
        "duration",
        "steady_from",
        "error_window",
    ),
    "bounds": ("position_alpha", "torque_alpha", "cutoff_hz"),
    "catalog": ("qdd_motors", "qdd_gearheads", "sea_motors", "sea_gearheads", "springs"),
    "optimiser": ("maxiter", "popsize", "seed", "weights", "scalarisation", "rho", "scale"),
}
"""The sections of a co-design TOML file and the keys each takes."""


def _toml_field(path: Path, section: str, key: str) -> str:
    if key not in TOML_SECTIONS[section]:
        valid = ", ".join(TOML_SECTIONS[section])
        raise ConfigError(str(path), f"{section}.{key}", f"unknown key; valid: {valid}")
    return key


def _check_field(name: str, value: Any) -> Any:
    """Validate and normalise one :class:`CodesignConfig` field (errors name it)."""
    if name == "family":
        return _check_choice(name, value, FAMILIES)
    if name == "load_model":
        return _check_choice(name, value, LOAD_MODELS)
    if name == "error_window":
        return _check_choice(name, value, ("steady", "full"))
    if name == "scalarisation":
        return _check_choice(name, value, SCALARISATIONS)
    if name in ("frequency_hz", "duration"):
        return _check_number(name, value, minimum=0.0, strict=True)
    if name in ("load_mass", "steady_from", "rho"):
        return _check_number(name, value, minimum=0.0)
    if name == "amplitude":
        return _check_number(name, value, minimum=-math.inf)
    if name in _REALS:
        return _check_bound(name, value)
    if name in _COMPONENT_OPTIONS:
        return _check_components(name, value)
    if name == "maxiter":
        return _check_int(name, value, 0, MAX_MAXITER)
    if name == "popsize":
        return _check_int(name, value, 1, MAX_POPSIZE)
    if name == "seed":
        return _check_int(name, value, 0)
    if name == "weights":
        return _check_weights(value)
    if name == "scale":
        if value is None:
            return None
        if isinstance(value, str) or not isinstance(value, Sequence) or len(value) != 3:
            raise ValueError(f"scale must be three numbers (J, rad, kg), got {value!r}")
        return tuple(_check_number(name, v, minimum=0.0, strict=True) for v in value)
    raise ValueError(f"unknown co-design option {name!r}")  # pragma: no cover
