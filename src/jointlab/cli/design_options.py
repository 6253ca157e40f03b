"""Designs by name on the command line: --design, the part flags and their precedence.

The thesis's part ids are the default; a design file (``--design``,
:func:`jointlab.models.design_file.load_design`) replaces those of its drive tables; the
part flags (``--motor``, ``--qdd-motor``, ...) replace single ids; the loop settings come
from an explicit flag, then the file, then the thesis (:func:`control`).
"""

from __future__ import annotations

import argparse
from typing import Any

from jointlab.components.catalog import Catalog
from jointlab.constants import ActuatorKind
from jointlab.models.design_file import DesignSpec, find_part, load_design, with_parts
from jointlab.thesis.designs import (
    CUTOFF_HZ,
    DD_MOTOR,
    POSITION_ALPHA,
    QDD_GEARHEAD,
    QDD_MOTOR,
    SEA_GEARHEAD,
    SEA_MOTOR,
    SEA_SPRING,
    TORQUE_ALPHA,
)

THESIS_PARTS: dict[str, dict[str, dict[str, str]]] = {
    "dd": {"dd": {"motor": DD_MOTOR}},
    "qdd": {"qdd": {"motor": QDD_MOTOR, "gearhead": QDD_GEARHEAD}},
    "sea": {"sea": {"motor": SEA_MOTOR, "gearhead": SEA_GEARHEAD, "spring": SEA_SPRING}},
}
THESIS_PARTS["redundant"] = THESIS_PARTS["qdd"] | THESIS_PARTS["sea"]
"""The part ids of the thesis's designs (Table 5.1), per drive table."""

DRIVE_FLAGS = {
    "dd_motor": ("dd", "motor"),
    "qdd_motor": ("qdd", "motor"),
    "qdd_gearhead": ("qdd", "gearhead"),
    "sea_motor": ("sea", "motor"),
    "sea_gearhead": ("sea", "gearhead"),
    "sea_spring": ("sea", "spring"),
}


def control(args: argparse.Namespace, base: DesignSpec | None) -> dict[str, Any]:
    """Loop settings: an explicit flag, else the design file's, else the thesis's."""
    pairs = (
        ("position_alpha", "position_alpha", POSITION_ALPHA),
        ("torque_alpha", "torque_alpha", TORQUE_ALPHA),
        ("cutoff_hz", "cutoff", CUTOFF_HZ),
        ("torque_derivative", "torque_derivative", "measured"),
    )
    out: dict[str, Any] = {}
    for field, flag, default in pairs:
        given = getattr(args, flag, None)
        out[field] = given if given is not None else (getattr(base, field) if base else default)
    out["gains_motor"] = base.gains_motor if base else None
    return out


def check_flag_ids(args: argparse.Namespace, catalog: Catalog) -> None:
    """Every id given by a part flag exists (the error names the flag, closest ids)."""
    for flag in ("motor", "gearhead", "spring", *DRIVE_FLAGS):
        value = getattr(args, flag, None)
        if value is not None:
            kind = flag.split("_")[-1]
            find_part(catalog, kind, value, "--" + flag.replace("_", "-"))


def design_file(args: argparse.Namespace) -> DesignSpec | None:
    """The design of --design (None without it)."""
    return load_design(args.design) if getattr(args, "design", None) else None


def design_spec(
    args: argparse.Namespace, kind: ActuatorKind | None, file: DesignSpec | None = None
) -> DesignSpec:
    """The design of one actuator type: the thesis's parts, then --design's (for its
    tables), then the part flags; the loop settings by :func:`_control`.

    With `kind` None the design file's type is used (``simulate arm --design``).
    """
    if kind is None:
        if file is None:
            raise ValueError("give --actuator or --design FILE")
        kind = file.actuator
    parts = {t: dict(p) for t, p in THESIS_PARTS[kind].items()}
    source = f"--actuator {kind} (the thesis's ids)"
    if file is not None:
        shared = [t for t in file.parts if t in parts]
        for table in shared:
            parts[table] = dict(file.parts[table])
        if shared:
            source = str(file.source)
    spec = DesignSpec(kind, parts, **control(args, file), source=source)
    single = {p: getattr(args, p, None) for p in ("motor", "gearhead", "spring")}
    if any(single.values()) and (file is None or file.actuator == kind):
        if kind == "redundant":
            raise ValueError(
                "--motor/--gearhead/--spring name the parts of a single drive; a redundant "
                "joint has two: use --qdd-motor, --qdd-gearhead, --sea-motor, --sea-gearhead, "
                "--sea-spring"
            )
        table = next(iter(THESIS_PARTS[kind]))
        for part, value in single.items():
            if value is not None and part not in parts[table]:
                raise ValueError(f"--{part} {value}: a {kind} has no {part}")
        spec = with_parts(spec, table, **single)
    for flag, (table, part) in DRIVE_FLAGS.items():
        value = getattr(args, flag, None)
        if value is not None and table in spec.parts:
            spec = with_parts(spec, table, **{part: value})
    return spec


def check_design_flags(args: argparse.Namespace, kind: ActuatorKind) -> None:
    """A drive flag must name a drive of the actuator (``simulate arm``)."""
    for flag, (table, _) in DRIVE_FLAGS.items():
        if getattr(args, flag, None) is not None and table not in THESIS_PARTS[kind]:
            raise ValueError(
                f"--{flag.replace('_', '-')}: a {kind} joint has no {table.upper()} drive"
            )
