"""Robots from TOML files: the 1-DOF arm or a planar chain of links.

The arm (:class:`jointlab.models.arm.Arm`; every key is the field of the same name)::

    [arm]
    link_mass = 1.0        # m_l [kg]
    link_inertia = 0.03    # I_l about the joint [kg·m²]
    com_distance = 0.15    # d_l, joint to centre of mass [m]
    length = 0.3           # L, joint to tip (where a load sits) [m]
    load_mass = 0.0        # tip load [kg], optional (0)
    joint_friction = 0.0   # f_v [N·m·s/rad], optional (0)
    gravity = 9.81         # [m/s²], optional (9.81)
    load_model = "gravity" # "gravity" | "point_mass", optional ("gravity")

A planar chain (:class:`jointlab.models.chain.PlanarChain`), one ``[[link]]`` per link
from the ground up; the keys map onto the chain's tuples, entry k from link k::

    [chain]                  # optional
    gravity = 9.81           # [m/s²]
    energy_model = "consistent"  # "consistent" | "appendix"

    [[link]]
    mass = 1.0               # -> link_masses [kg]
    inertia = 0.03           # about the link's proximal joint -> link_inertias [kg·m²]
    length = 0.3             # joint to joint -> lengths [m]
    com = 0.15               # proximal joint to centre of mass -> com_distances [m]
    actuator_mass = 0.0      # point mass at the proximal joint -> joint_masses [kg] (0)
    joint_friction = 0.0     # at the proximal joint -> joint_friction [N·m·s/rad] (0)

Keys marked optional may be left out; all others are required.  Physical checks, each
naming the key: masses and lengths > 0 (load and actuator masses, friction >= 0), the
centre of mass within the link (0 <= com <= length: a larger value is almost always a
unit slip), and the inertia about the joint at least m d² (it includes the
parallel-axis term).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from jointlab.errors import ConfigError
from jointlab.files import read_toml
from jointlab.models.arm import GRAVITY, Arm
from jointlab.models.chain import PlanarChain

_ARM_REQUIRED = ("link_mass", "link_inertia", "com_distance", "length")
_ARM_OPTIONAL = {"load_mass": 0.0, "joint_friction": 0.0, "gravity": GRAVITY}
_ARM_CHOICES = {"load_model": ("gravity", "point_mass")}

_LINK_REQUIRED = ("mass", "inertia", "length", "com")
_LINK_OPTIONAL: dict[str, float | None] = {"actuator_mass": None, "joint_friction": None}
"""Left out of every link: none (PlanarChain's default); left out of some: 0."""
_CHAIN_OPTIONAL = {"gravity": GRAVITY}
_CHAIN_CHOICES = {"energy_model": ("consistent", "appendix")}

_POSITIVE = {"link_mass", "link_inertia", "length", "gravity", "mass", "inertia"}
"""Keys that must be > 0; every other number must be >= 0."""


def load_robot(path: Path | str) -> Arm | PlanarChain:
    """Read an arm (``[arm]``) or a planar chain (``[[link]]`` tables) from TOML.

    Parameters
    ----------
    path : path-like
        The TOML file (UTF-8, with or without a byte-order mark); format in the module
        docstring and docs/tasks.md.

    Returns
    -------
    Arm or PlanarChain

    Raises
    ------
    ConfigError
        Naming the file and the key (``arm.length``, ``link[2].com``): unreadable or
        non-UTF-8 file, invalid TOML, unknown or missing key, wrong type, non-physical
        value, neither or both of ``[arm]`` and ``[[link]]``.
    """
    name = str(path)
    data = read_toml(path)
    unknown = sorted(set(data) - {"arm", "link", "chain"})
    if unknown:
        raise ConfigError(name, unknown[0], "unknown key; valid: [arm], or [[link]] and [chain]")
    if ("arm" in data) == ("link" in data):
        raise ConfigError(name, None, "give either an [arm] table or [[link]] tables")
    if "arm" in data:
        if "chain" in data:
            raise ConfigError(name, "chain", "[chain] belongs to a [[link]] chain, not an [arm]")
        arm = _table(name, "arm", data["arm"], _ARM_REQUIRED, _ARM_OPTIONAL, _ARM_CHOICES)
        _check_link(name, "arm", arm, "link_mass", "link_inertia", "com_distance", "length")
        return Arm(**arm)
    links = data["link"]
    if not isinstance(links, list) or not links:
        raise ConfigError(name, "link", "must be one or more [[link]] tables")
    chain = _table(name, "chain", data.get("chain", {}), (), _CHAIN_OPTIONAL, _CHAIN_CHOICES)
    rows = []
    for k, link in enumerate(links, start=1):
        where = f"link[{k}]"
        row = _table(name, where, link, _LINK_REQUIRED, _LINK_OPTIONAL, {})
        _check_link(name, where, row, "mass", "inertia", "com", "length")
        rows.append(row)

    def column(key: str) -> tuple[float, ...]:
        return tuple(row[key] for row in rows)

    def optional(key: str) -> tuple[float, ...] | None:  # None where no link gives it
        given = any(key in row for row in rows)
        return tuple(row.get(key, 0.0) for row in rows) if given else None

    return PlanarChain(
        link_masses=column("mass"),
        link_inertias=column("inertia"),
        com_distances=column("com"),
        lengths=column("length"),
        joint_masses=optional("actuator_mass"),
        joint_friction=optional("joint_friction"),
        **chain,
    )


def _table(
    name: str,
    where: str,
    table: Any,
    required: tuple[str, ...],
    optional: Mapping[str, float | None],
    choices: Mapping[str, tuple[str, ...]],
) -> dict[str, Any]:
    """Checked values of one table: numbers as floats, choices as strings, defaults filled."""
    if not isinstance(table, dict):
        raise ConfigError(name, where, "must be a table")
    valid = (*required, *optional, *choices)
    out: dict[str, Any] = {}
    for key, value in table.items():
        label = f"{where}.{key}"
        if key not in valid:
            raise ConfigError(name, label, f"unknown key; valid: {', '.join(valid)}")
        if key in choices:
            if not isinstance(value, str) or value not in choices[key]:
                raise ConfigError(
                    name, label, f"must be one of {', '.join(choices[key])}, got {value!r}"
                )
            out[key] = value
            continue
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(
                name, label, f"must be a number, got {type(value).__name__} {value!r}"
            )
        number = float(value)
        if not math.isfinite(number):
            raise ConfigError(name, label, f"must be finite, got {value!r}")
        if key in _POSITIVE and not number > 0:
            raise ConfigError(name, label, f"must be > 0, got {value!r}")
        if number < 0:
            raise ConfigError(name, label, f"must be >= 0, got {value!r}")
        out[key] = number
    for key in required:
        if key not in out:
            raise ConfigError(name, f"{where}.{key}", "required key is missing")
    for key, default in optional.items():
        if default is not None:
            out.setdefault(key, default)
    return out


def _check_link(
    name: str, where: str, row: dict[str, Any], mass: str, inertia: str, com: str, length: str
) -> None:
    """The centre of mass within the link, the inertia about the joint at least m d²."""
    if row[com] > row[length]:
        raise ConfigError(
            name,
            f"{where}.{com}",
            f"{row[com]:g} m lies beyond the link's length {row[length]:g} m (a unit slip?)",
        )
    least = row[mass] * row[com] ** 2
    if row[inertia] < least * (1 - 1e-12):
        raise ConfigError(
            name,
            f"{where}.{inertia}",
            f"{row[inertia]:g} kg·m² about the joint is below m d² = {least:g} kg·m²; it must "
            "include the parallel-axis term",
        )
