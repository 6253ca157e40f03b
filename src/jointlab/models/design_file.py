"""Designs by name: an actuator type, its parts' ids and its loop settings, from TOML.

A design file names the parts from the catalogue in use (the thesis's, a user CSV
folder, or an MGDB catalogue such as Maxon's) and the control settings::

    actuator = "qdd"            # "dd" | "qdd" | "sea" | "redundant"

    [qdd]                       # the rigid drive: dd (motor) or qdd (motor, gearhead)
    motor = "M4.1-5"
    gearhead = "G4.1-3"

    [sea]                       # the elastic drive (sea, and redundant with [qdd])
    motor = "M4.3-1"
    gearhead = "G4.4-1"
    spring = "S4.4-10"

    [control]                   # every key optional; the thesis's values by default
    position_alpha = 17.1       # α of the position loop (Sec. 3.1) [-]
    torque_alpha = 5.1          # α of the SEA torque loop (Sec. 4.2.4) [-]
    cutoff_hz = 5.0             # low-pass cutoff of the redundant joint (Sec. 5.3.1) [Hz]
    torque_derivative = "measured"  # "measured" | "error"
    gains_motor = "M3.1-1"      # the DD motor of the position gains' pole placement

The drive tables an actuator needs: dd → ``[dd]`` (motor); qdd → ``[qdd]`` (motor,
gearhead); sea → ``[sea]`` (motor, gearhead, spring); redundant → ``[qdd]`` and ``[sea]``.
A table the actuator does not use, an unknown key, a wrong type or a non-physical value is
a :class:`~jointlab.errors.ConfigError` naming the file and the key; an id that is not in
the catalogue names the key and lists the closest valid ids (``difflib``).

The position gains follow the thesis's rule (Sec. 3.1, Table 5.1): pole placement
(Eq. 3.3) on the arm driven by a DD motor, I = I_l + J_m, d = f_v + B_m, with the same
gains for every actuator type.  The DD motor is ``gains_motor``: by default the design's
own motor for a dd design, else the thesis's DD motor M3.1-1 (looked up in the catalogue
in use, then in the thesis's catalogue, so an MGDB catalogue works too).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from jointlab.components.actuators import (
    Actuator,
    DirectDrive,
    QuasiDirectDrive,
    Redundant,
    SeriesElastic,
)
from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.constants import ACTUATOR_KINDS, TORQUE_DERIVATIVES, ActuatorKind, TorqueDerivative
from jointlab.errors import ConfigError, ParameterError, UnknownComponentError
from jointlab.files import read_toml
from jointlab.models.arm import Arm
from jointlab.models.case import Case, Joint, Reference
from jointlab.models.chain import PlanarChain
from jointlab.models.control import JointController, LowPassSplit, PositionPD, TorqueLoop
from jointlab.models.physics import Physics

DEFAULT_POSITION_ALPHA = 17.1
"""α of the position loop (Sec. 3.1); equals ``jointlab.thesis.designs.POSITION_ALPHA``."""
DEFAULT_TORQUE_ALPHA = 5.1
"""α of the SEA torque loop (Sec. 4.2.4); equals ``thesis.designs.TORQUE_ALPHA``."""
DEFAULT_CUTOFF_HZ = 5.0
"""Cutoff of the redundant joint (Sec. 5.3.1); equals ``thesis.designs.CUTOFF_HZ``. [Hz]"""
DEFAULT_GAINS_MOTOR = "M3.1-1"
"""The thesis's DD motor (Table 5.1), whose rotor the position gains are placed for."""

DRIVES: dict[str, tuple[str, ...]] = {
    "dd": ("motor",),
    "qdd": ("motor", "gearhead"),
    "sea": ("motor", "gearhead", "spring"),
}
"""The parts of each drive table."""
TABLES: dict[str, tuple[str, ...]] = {
    "dd": ("dd",),
    "qdd": ("qdd",),
    "sea": ("sea",),
    "redundant": ("qdd", "sea"),
}
"""The drive tables each actuator type needs."""
_CONTROL = ("position_alpha", "torque_alpha", "cutoff_hz", "torque_derivative", "gains_motor")
CLOSEST = 5
"""How many close ids an unknown-id message suggests."""
ALL_IDS = 12
"""Up to this many ids, an unknown-id message lists them all."""


@dataclass(frozen=True)
class DesignSpec:
    """A design by name: the actuator type, its parts' ids and its loop settings.

    Parameters
    ----------
    actuator : {"dd", "qdd", "sea", "redundant"}
        The actuator type (Ch. 2).
    parts : mapping of str to mapping of str to str
        Part ids per drive table, e.g. ``{"qdd": {"motor": "M4.1-5", "gearhead":
        "G4.1-3"}}`` (see :data:`TABLES`, :data:`DRIVES`).
    position_alpha, torque_alpha : float
        α of the position loop and of the SEA torque loop, each > 1. [-]
    cutoff_hz : float
        Low-pass cutoff of the redundant joint. [Hz]
    torque_derivative : {"measured", "error"}
        The SEA loop's derivative form.
    gains_motor : str or None
        The DD motor of the position gains' pole placement; None: see the module.
    source : str
        Where the design came from (a file path), named in errors.
    """

    actuator: ActuatorKind
    parts: Mapping[str, Mapping[str, str]]
    position_alpha: float = DEFAULT_POSITION_ALPHA
    torque_alpha: float = DEFAULT_TORQUE_ALPHA
    cutoff_hz: float = DEFAULT_CUTOFF_HZ
    torque_derivative: TorqueDerivative = "measured"
    gains_motor: str | None = None
    source: str = "<design>"

    def __post_init__(self) -> None:
        name = self.source
        if self.actuator not in ACTUATOR_KINDS:
            raise ConfigError(
                name,
                "actuator",
                f"must be one of {', '.join(ACTUATOR_KINDS)}, got {self.actuator!r}",
            )
        for table in self.parts:
            if table not in TABLES[self.actuator]:
                raise ConfigError(
                    name,
                    table,
                    f"a {self.actuator} design has no [{table}] drive; it takes "
                    + ", ".join(f"[{t}]" for t in TABLES[self.actuator]),
                )
        for table in TABLES[self.actuator]:
            given = self.parts.get(table)
            if given is None:
                raise ConfigError(name, table, f"a {self.actuator} design needs a [{table}] table")
            for key in given:
                if key not in DRIVES[table]:
                    raise ConfigError(
                        name, f"{table}.{key}", f"unknown key; valid: {', '.join(DRIVES[table])}"
                    )
            for key in DRIVES[table]:
                value = given.get(key)
                if value is None:
                    raise ConfigError(name, f"{table}.{key}", "required key is missing")
                if not isinstance(value, str) or not value.strip():
                    raise ConfigError(name, f"{table}.{key}", f"must be an id, got {value!r}")
        for key in ("position_alpha", "torque_alpha"):
            value = getattr(self, key)
            if not _number(value) or not value > 1:
                raise ConfigError(name, f"control.{key}", f"must be a number > 1, got {value!r}")
        if not _number(self.cutoff_hz) or not self.cutoff_hz > 0:
            raise ConfigError(
                name, "control.cutoff_hz", f"must be a number > 0 [Hz], got {self.cutoff_hz!r}"
            )
        if self.torque_derivative not in TORQUE_DERIVATIVES:
            raise ConfigError(
                name,
                "control.torque_derivative",
                f"must be one of {', '.join(TORQUE_DERIVATIVES)}, got {self.torque_derivative!r}",
            )
        if self.gains_motor is not None and (
            not isinstance(self.gains_motor, str) or not self.gains_motor.strip()
        ):
            raise ConfigError(
                name, "control.gains_motor", f"must be an id, got {self.gains_motor!r}"
            )
        object.__setattr__(
            self,
            "parts",
            {t: dict(p) for t, p in self.parts.items() if t in TABLES[self.actuator]},
        )

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: actuator, parts, and the control settings."""
        return {
            "actuator": self.actuator,
            "parts": {t: dict(p) for t, p in self.parts.items()},
            "position_alpha": self.position_alpha,
            "torque_alpha": self.torque_alpha,
            "cutoff_hz": self.cutoff_hz,
            "torque_derivative": self.torque_derivative,
            "gains_motor": self.gains_motor,
            "source": self.source,
        }


def _number(value: Any) -> bool:
    return not isinstance(value, bool) and isinstance(value, int | float) and math.isfinite(value)


def load_design(path: Path | str) -> DesignSpec:
    """Read and validate a design TOML (see the module for its keys).

    Raises
    ------
    ConfigError
        Naming the file and the key: unreadable or invalid TOML, an unknown key or
        table, a missing one, a wrong type or a non-physical value.
    """
    name = str(path)
    data = read_toml(path)
    valid = ("actuator", "dd", "qdd", "sea", "control")
    for key in data:
        if key not in valid:
            raise ConfigError(name, key, f"unknown key; valid: {', '.join(valid)}")
    if "actuator" not in data:
        raise ConfigError(name, "actuator", "required key is missing")
    parts: dict[str, dict[str, str]] = {}
    for table in DRIVES:
        if table in data:
            if not isinstance(data[table], dict):
                raise ConfigError(name, table, "must be a table")
            parts[table] = data[table]
    control = data.get("control", {})
    if not isinstance(control, dict):
        raise ConfigError(name, "control", "must be a table")
    for key in control:
        if key not in _CONTROL:
            raise ConfigError(name, f"control.{key}", f"unknown key; valid: {', '.join(_CONTROL)}")
    actuator = data["actuator"]
    if not isinstance(actuator, str) or actuator not in ACTUATOR_KINDS:
        raise ConfigError(
            name, "actuator", f"must be one of {', '.join(ACTUATOR_KINDS)}, got {actuator!r}"
        )
    numbers = {
        k: control[k] for k in ("position_alpha", "torque_alpha", "cutoff_hz") if k in control
    }
    for key, value in numbers.items():
        if not _number(value):
            raise ConfigError(
                name, f"control.{key}", f"must be a number, got {type(value).__name__} {value!r}"
            )
    options: dict[str, Any] = {k: float(v) for k, v in numbers.items()}
    options |= {k: control[k] for k in ("torque_derivative", "gains_motor") if k in control}
    return DesignSpec(actuator=actuator, parts=parts, source=name, **options)


def with_parts(spec: DesignSpec, table: str, **ids: str | None) -> DesignSpec:
    """`spec` with some part ids of one drive table replaced (None keeps the old id)."""
    given = {k: v for k, v in ids.items() if v is not None}
    if not given:
        return spec
    parts = {t: dict(p) for t, p in spec.parts.items()}
    parts.setdefault(table, {}).update(given)
    return replace(spec, parts=parts)


# -- composing a design from a catalogue ---------------------------------------------------


def find_part(catalog: Catalog, kind: str, part_id: str, where: str) -> Any:
    """The motor/gearhead/spring with this id; else an error naming `where` with the
    closest valid ids.

    Raises
    ------
    UnknownComponentError
        ``"<where>: no motor 'M4.1-9' in the catalogue; closest: M4.1-5, M4.1-4, …"``.
    """
    items: tuple[Any, ...] = {
        "motor": catalog.motors,
        "gearhead": catalog.gearheads,
        "spring": catalog.springs,
    }[kind]
    for item in items:
        if item.id == part_id:
            return item
    raise UnknownComponentError(f"{where}: {unknown_id(kind, part_id, (i.id for i in items))}")


def unknown_id(kind: str, part_id: str, valid: Iterable[str]) -> str:
    """The message of an unknown id: every valid id when there are at most
    :data:`ALL_IDS`, else the :data:`CLOSEST` closest ones (``difflib``)."""
    ids = list(valid)
    if not ids:
        return f"no {kind} with id {part_id!r}: the catalogue has no {kind}s"
    if len(ids) <= ALL_IDS:
        return f"no {kind} with id {part_id!r}; valid ids: {', '.join(ids)}"
    close = difflib.get_close_matches(part_id, ids, n=CLOSEST, cutoff=0.0)
    return (
        f"no {kind} with id {part_id!r} ({len(ids)} {kind}s in the catalogue); "
        f"closest valid ids: {', '.join(close)}"
    )


def _where(spec: DesignSpec, key: str) -> str:
    return f"{spec.source}, key '{key}'"


def design_actuator(spec: DesignSpec, catalog: Catalog | None = None) -> Actuator:
    """The actuator of `spec`, its parts looked up in `catalog` (default: the thesis's).

    A (motor, gearhead) pair that the catalogue's compatibility list excludes is refused.
    """
    catalog = catalog or thesis_catalog()

    def part(table: str, kind: str) -> Any:
        return find_part(catalog, kind, spec.parts[table][kind], _where(spec, f"{table}.{kind}"))

    def pair(table: str) -> tuple[Any, Any]:
        motor, gearhead = part(table, "motor"), part(table, "gearhead")
        if catalog.compatible is not None and (motor.id, gearhead.id) not in catalog.compatible:
            fits = sorted(g for m, g in catalog.compatible if m == motor.id)
            raise ConfigError(
                spec.source,
                f"{table}.gearhead",
                f"gearhead {gearhead.id!r} does not fit motor {motor.id!r} in the catalogue's "
                f"compatibility list; it fits {len(fits)}: "
                + (
                    ", ".join(difflib.get_close_matches(gearhead.id, fits, CLOSEST, 0.0)) or "none"
                ),
            )
        return motor, gearhead

    def qdd() -> QuasiDirectDrive:
        return QuasiDirectDrive(*pair("qdd"))

    def sea() -> SeriesElastic:
        return SeriesElastic(*pair("sea"), part("sea", "spring"))

    if spec.actuator == "dd":
        return DirectDrive(part("dd", "motor"))
    if spec.actuator == "qdd":
        return qdd()
    if spec.actuator == "sea":
        return sea()
    return Redundant(qdd(), sea())


def gains_motor(spec: DesignSpec, catalog: Catalog | None = None) -> Any:
    """The DD motor of the position gains' pole placement (see the module)."""
    catalog = catalog or thesis_catalog()
    part_id = spec.gains_motor
    if part_id is None:
        part_id = spec.parts["dd"]["motor"] if spec.actuator == "dd" else DEFAULT_GAINS_MOTOR
    for source in (catalog, thesis_catalog()):
        for motor in source.motors:
            if motor.id == part_id:
                return motor
    where = _where(spec, "control.gains_motor")
    raise UnknownComponentError(
        f"{where}: {unknown_id('motor', part_id, (m.id for m in catalog.motors))}"
    )


def design_position(
    spec: DesignSpec, robot: Arm | None = None, catalog: Catalog | None = None
) -> PositionPD:
    """Position gains by pole placement on the DD arm (Sec. 3.1, Eq. 3.3).

    I = I_l + J_m, K_g = m_l d_l g, d = f_v + B_m of :func:`gains_motor`, at
    ``spec.position_alpha``.  The arm is taken without its tip load (Table 5.1).
    """
    arm = robot or Arm()
    motor = gains_motor(spec, catalog)
    dd = DirectDrive(motor).rigid
    assert dd is not None
    return PositionPD.from_alpha(
        arm.link_inertia + dd.inertia,
        arm.link_mass * arm.com_distance * arm.gravity,
        arm.joint_friction + dd.damping,
        spec.position_alpha,
    )


def design_joint(
    spec: DesignSpec,
    catalog: Catalog | None = None,
    *,
    position: PositionPD | None = None,
    robot: Arm | None = None,
    saturate: bool = False,
) -> Joint:
    """The joint of `spec`: its actuator and controller (position PD, SEA loop, split).

    `position` overrides the pole-placed gains of :func:`design_position` on `robot`.
    """
    actuator = design_actuator(spec, catalog)
    torque = None
    if actuator.elastic is not None and actuator.spring is not None:
        torque = TorqueLoop.from_alpha(
            actuator.elastic, actuator.spring.stiffness, spec.torque_alpha, spec.torque_derivative
        )
    split = LowPassSplit(spec.cutoff_hz) if spec.actuator == "redundant" else None
    pd = position or design_position(spec, robot, catalog)
    return Joint(actuator, JointController(pd, torque, split, saturate))


def design_case(
    spec: DesignSpec,
    catalog: Catalog | None = None,
    *,
    robot: Arm | PlanarChain | None = None,
    reference: Reference | None = None,
    position: PositionPD | None = None,
    saturate: bool = False,
    physics: Physics | None = None,
) -> Case:
    """A ready-to-simulate case: `spec` on `robot` (default the thesis's arm) tracking
    `reference` (default the thesis's sinusoid, Eq. 3.6).

    A chain gets the same design at every joint; its position gains must then be given
    (`position`), since the pole placement here is the 1-DOF arm's.
    """
    robot = robot if robot is not None else Arm()
    if isinstance(robot, PlanarChain):
        if position is None:
            raise ParameterError(
                "position", None, "must be given for a chain (the pole placement is the arm's)"
            )
        joint = design_joint(spec, catalog, position=position, saturate=saturate)
        joints: tuple[Joint, ...] = (joint,) * robot.n_joints
    else:
        unloaded = replace(robot, load_mass=0.0)
        joints = (
            design_joint(spec, catalog, position=position, robot=unloaded, saturate=saturate),
        )
    kwargs: dict[str, Any] = {}
    if reference is not None:
        kwargs["reference"] = reference
    return Case(robot, joints, physics=physics or Physics(), **kwargs)


__all__ = [
    "CLOSEST",
    "DEFAULT_CUTOFF_HZ",
    "DEFAULT_GAINS_MOTOR",
    "DEFAULT_POSITION_ALPHA",
    "DEFAULT_TORQUE_ALPHA",
    "DRIVES",
    "TABLES",
    "DesignSpec",
    "design_actuator",
    "design_case",
    "design_joint",
    "design_position",
    "find_part",
    "gains_motor",
    "load_design",
    "unknown_id",
    "with_parts",
]
