"""Component catalogues: the thesis's candidate tables as package data, and users' CSVs.

A catalogue is three CSV files (motors, gearheads, springs), one row per component, SI
units.  Loading validates every cell first and builds objects only when the whole file is
clean, so a bad file is rejected whole with an error naming file, row and column.
"""

from __future__ import annotations

import csv
import functools
import io
import math
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from jointlab.components.parts import (
    Gearhead,
    Motor,
    Spring,
    motor_viscous_friction,
    torque_constant,
)
from jointlab.errors import CatalogError, ParameterError, UnknownComponentError

_Check = Callable[[float], str | None]


def _positive(value: float) -> str | None:
    return None if value > 0 else f"must be > 0, got {value:g}"


def _non_negative(value: float) -> str | None:
    return None if value >= 0 else f"must be >= 0, got {value:g}"


def _above_absolute_zero(value: float) -> str | None:
    return None if value > -273.15 else f"must be > -273.15 (°C), got {value:g}"


def _efficiency(value: float) -> str | None:
    return None if 0 < value <= 1 else f"must be in (0, 1], got {value:g}"


@dataclass(frozen=True)
class _Column:
    name: str
    required: bool = True
    number: bool = True
    check: _Check | None = None


_META = (
    _Column("id", number=False),
    _Column("name", required=False, number=False),
    _Column("table", required=False, number=False),
    _Column("row", required=False, number=False),
)
MOTOR_COLUMNS = _META + (
    _Column("power_W", required=False, check=_non_negative),
    _Column("nominal_voltage_V", check=_positive),
    _Column("mass_kg", check=_positive),
    _Column("rotor_inertia_kgm2", check=_positive),
    _Column("viscous_friction_Nms_rad", required=False, check=_non_negative),
    _Column("no_load_current_A", required=False, check=_non_negative),
    _Column("no_load_speed_rad_s", check=_positive),
    _Column("stall_torque_Nm", check=_positive),
    _Column("torque_constant_Nm_A", required=False, check=_positive),
    _Column("resistance_ohm", required=False, check=_positive),
    # optional physics beyond the thesis (jointlab.Physics); the thesis gives none
    _Column("coulomb_friction_Nm", required=False, check=_non_negative),
    _Column("thermal_resistance_K_W", required=False, check=_positive),
    _Column("thermal_time_constant_s", required=False, check=_positive),
    _Column("max_winding_temperature_C", required=False, check=_above_absolute_zero),
)
GEARHEAD_COLUMNS = _META + (
    _Column("mass_kg", check=_positive),
    _Column("inertia_kgm2", check=_positive),
    _Column("ratio", check=_positive),
    _Column("efficiency", check=_efficiency),
    _Column("coulomb_friction_Nm", required=False, check=_non_negative),  # at the input
)
SPRING_COLUMNS = _META + (
    _Column("stiffness_Nm_rad", check=_positive),
    _Column("mass_kg", required=False, check=_non_negative),
)


FIELD_LIMIT = 131_072
"""Longest cell the reader takes, in characters (the ``csv`` module's default limit)."""


class _Lines:
    """Physical lines of CSV text, split only at \\n, \\r\\n and \\r; remembers the last.

    ``str.splitlines`` would also split at U+2028, U+2029, U+0085, form feeds and the
    like, breaking a row whose name holds one; ``io.StringIO(newline="")`` does not.
    """

    def __init__(self, text: str) -> None:
        self._lines = io.StringIO(text, newline="")
        self.last = ""

    def __iter__(self):
        for line in self._lines:
            self.last = line
            yield line


def _long_cell(line: str, header: Sequence[str]) -> str | None:
    """The column of the first cell longer than FIELD_LIMIT in one physical line."""
    index, length, quoted = 0, 0, False
    for char in line:
        if char == '"':
            quoted = not quoted
        elif char == "," and not quoted:
            index, length = index + 1, 0
            continue
        length += 1
        if length > FIELD_LIMIT:
            return header[index] if index < len(header) else None
    return None


def _records(path: Path | str, text: str) -> Iterator[tuple[int, list[str]]]:
    """(row number, cells) of every non-blank record; the header is row 0."""
    lines = _Lines(text)
    reader = csv.reader(lines)
    header: list[str] = []
    number = -1
    while True:
        try:
            cells = next(reader)
        except StopIteration:
            return
        except csv.Error as error:
            row = max(number + 1, 0)
            where = None if row == 0 else row
            if "field larger than field limit" in str(error):
                raise CatalogError(
                    str(path),
                    where,
                    _long_cell(lines.last, header) if header else None,
                    f"a cell is longer than {FIELD_LIMIT:,} characters",
                ) from None
            raise CatalogError(str(path), where, None, f"not valid CSV: {error}") from None
        if not cells:
            continue  # a blank line
        number += 1
        if number == 0:
            header = cells
        yield number, cells


def _read_rows(path: Path | str, text: str, columns: Sequence[_Column]) -> list[dict[str, Any]]:
    """Parse and validate CSV text; return one dict per row or raise CatalogError."""
    records = _records(path, text)
    first = next(records, None)
    header = first[1] if first else []
    if not header:
        raise CatalogError(str(path), None, None, "file is empty (no header row)")
    known = {c.name for c in columns}
    for position, name in enumerate(header):
        if name not in known:
            raise CatalogError(
                str(path), None, name, f"unknown column; valid columns: {', '.join(sorted(known))}"
            )
        if name in header[:position]:
            raise CatalogError(str(path), None, name, "column appears twice in the header")
    for column in columns:
        if column.required and column.name not in header:
            raise CatalogError(str(path), None, column.name, "required column is missing")
    rows: list[dict[str, Any]] = []
    seen: dict[str, int] = {}
    for index, cells in records:
        if len(cells) > len(header):
            raise CatalogError(str(path), index, None, "row has more cells than the header")
        raw = dict(zip(header, cells, strict=False))
        row: dict[str, Any] = {}
        for column in columns:
            cell = (raw.get(column.name) or "").strip()
            if cell == "":
                if column.required:
                    raise CatalogError(str(path), index, column.name, "value is missing")
                row[column.name] = None
                continue
            if not column.number:
                row[column.name] = cell
                continue
            try:
                value = float(cell)
            except ValueError:
                raise CatalogError(
                    str(path), index, column.name, f"not a number: {cell!r}"
                ) from None
            if not math.isfinite(value):
                raise CatalogError(str(path), index, column.name, f"not a finite number: {cell!r}")
            problem = column.check(value) if column.check else None
            if problem:
                raise CatalogError(str(path), index, column.name, problem)
            row[column.name] = value
        if row["id"] in seen:
            raise CatalogError(
                str(path),
                index,
                "id",
                f"duplicate id {row['id']!r} (first on row {seen[row['id']]})",
            )
        seen[row["id"]] = index
        rows.append(row)
    if not rows:
        raise CatalogError(str(path), None, None, "no rows below the header")
    return rows


def _source(row: dict[str, Any]) -> str:
    if row.get("table"):
        return f"Table {row['table']}, row {row.get('row') or '?'}"
    return ""


def _motor(path: Path | str, index: int, row: dict[str, Any]) -> Motor:
    friction = row["viscous_friction_Nms_rad"]
    kt = row["torque_constant_Nm_A"]
    if friction is None:
        if row["no_load_current_A"] is None:
            raise CatalogError(
                str(path),
                index,
                "viscous_friction_Nms_rad",
                "give viscous_friction_Nms_rad or no_load_current_A (Eq. 2.1)",
            )
        kt_used = kt or torque_constant(row["nominal_voltage_V"], row["no_load_speed_rad_s"])
        friction = motor_viscous_friction(
            kt_used, row["no_load_current_A"], row["no_load_speed_rad_s"]
        )
    return Motor(
        id=row["id"],
        name=row["name"] or row["id"],
        mass=row["mass_kg"],
        rotor_inertia=row["rotor_inertia_kgm2"],
        viscous_friction=friction,
        no_load_speed=row["no_load_speed_rad_s"],
        stall_torque=row["stall_torque_Nm"],
        nominal_voltage=row["nominal_voltage_V"],
        power=row["power_W"] if row["power_W"] is not None else float("nan"),
        kt=kt,
        resistance=row["resistance_ohm"],
        source=_source(row),
        coulomb_friction=row["coulomb_friction_Nm"],
        thermal_resistance=row["thermal_resistance_K_W"],
        thermal_time_constant=row["thermal_time_constant_s"],
        max_winding_temperature=row["max_winding_temperature_C"],
    )


def _gearhead(path: Path | str, index: int, row: dict[str, Any]) -> Gearhead:
    return Gearhead(
        id=row["id"],
        name=row["name"] or row["id"],
        mass=row["mass_kg"],
        inertia=row["inertia_kgm2"],
        ratio=row["ratio"],
        efficiency=row["efficiency"],
        source=_source(row),
        coulomb_friction=row["coulomb_friction_Nm"],
    )


def _spring(path: Path | str, index: int, row: dict[str, Any]) -> Spring:
    return Spring(
        id=row["id"],
        name=row["name"] or row["id"],
        stiffness=row["stiffness_Nm_rad"],
        mass=row["mass_kg"] or 0.0,
        source=_source(row),
    )


_FIELD_COLUMNS = {
    "mass": "mass_kg",
    "rotor_inertia": "rotor_inertia_kgm2",
    "viscous_friction": "viscous_friction_Nms_rad",
    "no_load_speed": "no_load_speed_rad_s",
    "stall_torque": "stall_torque_Nm",
    "nominal_voltage": "nominal_voltage_V",
    "power": "power_W",
    "kt": "torque_constant_Nm_A",
    "resistance": "resistance_ohm",
    "coulomb_friction": "coulomb_friction_Nm",
    "thermal_resistance": "thermal_resistance_K_W",
    "thermal_time_constant": "thermal_time_constant_s",
    "max_winding_temperature": "max_winding_temperature_C",
    "inertia": "inertia_kgm2",
    "stiffness": "stiffness_Nm_rad",
}
"""Constructor field -> catalogue column, to name the column when a row's values are
refused by Motor/Gearhead/Spring (e.g. ratio < 1, or R = Kt V / τ_stall overflowing)."""


def _load(path: Path | str, text: str, columns, build) -> tuple:
    rows = _read_rows(path, text, columns)
    parts = []
    for index, row in enumerate(rows, start=1):
        try:
            parts.append(build(path, index, row))
        except ParameterError as error:
            field = error.field.rpartition(".")[2]
            column = _FIELD_COLUMNS.get(field, field)
            raise CatalogError(
                str(path), index, column, f"{error.problem}, got {error.value!r}"
            ) from None
    return tuple(parts)


def _read_text(path: Path | str) -> str:
    try:
        data = Path(path).read_bytes()
    except OSError as error:
        raise CatalogError(str(path), None, None, f"cannot read file: {error.strerror}") from None
    return _decode(str(path), data)


def _decode(path: str, data: bytes) -> str:
    """UTF-8 text (a leading BOM dropped), or a CatalogError naming the file and line."""
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = data[: error.start].count(b"\n") + 1
        raise CatalogError(
            path,
            None,
            None,
            f"not UTF-8 text: byte 0x{data[error.start]:02x} on line {line} "
            "(save the file as UTF-8)",
        ) from None


def load_motors(path: Path | str) -> tuple[Motor, ...]:
    """Load a motor catalogue CSV (columns: see ``MOTOR_COLUMNS`` and the README)."""
    return _load(path, _read_text(path), MOTOR_COLUMNS, _motor)


def load_gearheads(path: Path | str) -> tuple[Gearhead, ...]:
    """Load a gearhead catalogue CSV."""
    return _load(path, _read_text(path), GEARHEAD_COLUMNS, _gearhead)


def load_springs(path: Path | str) -> tuple[Spring, ...]:
    """Load a spring catalogue CSV."""
    return _load(path, _read_text(path), SPRING_COLUMNS, _spring)


def _find(items: Iterable, component_id: str, kind: str):
    for item in items:
        if item.id == component_id:
            return item
    valid = ", ".join(item.id for item in items)
    raise UnknownComponentError(f"no {kind} with id {component_id!r}; valid ids: {valid}")


@dataclass(frozen=True)
class Catalog:
    """Motors, gearheads and springs to choose from.

    Parameters
    ----------
    motors, gearheads, springs : tuple
        The components, in file order.
    compatible : frozenset of (str, str) or None
        The (motor id, gearhead id) pairs that fit together, e.g. from an MGDB
        compatibility file; None (the thesis's catalogue): every motor fits every gearhead.
    """

    motors: tuple[Motor, ...] = ()
    gearheads: tuple[Gearhead, ...] = ()
    springs: tuple[Spring, ...] = ()
    compatible: frozenset[tuple[str, str]] | None = None

    def pairs(self) -> Iterator[tuple[Motor, Gearhead]]:
        """The candidate (motor, gearhead) pairs, in motor then gearhead file order.

        Only compatible pairs when `compatible` is given, else every motor × gearhead.
        """
        if self.compatible is None:
            for motor in self.motors:
                for gearhead in self.gearheads:
                    yield motor, gearhead
            return
        order = {g.id: index for index, g in enumerate(self.gearheads)}
        fits: dict[str, list[int]] = {}
        for motor_id, gearhead_id in self.compatible:
            if gearhead_id in order:
                fits.setdefault(motor_id, []).append(order[gearhead_id])
        for motor in self.motors:
            for index in sorted(fits.get(motor.id, ())):
                yield motor, self.gearheads[index]

    def counts(self) -> dict[str, int]:
        """How many motors, gearheads, springs and compatible (motor, gearhead) pairs."""
        return {
            "motors": len(self.motors),
            "gearheads": len(self.gearheads),
            "springs": len(self.springs),
            "compatible_pairs": sum(1 for _ in self.pairs()),
        }

    def motor(self, component_id: str) -> Motor:
        """The motor with this id (the error lists the valid ids)."""
        return _find(self.motors, component_id, "motor")

    def gearhead(self, component_id: str) -> Gearhead:
        """The gearhead with this id."""
        return _find(self.gearheads, component_id, "gearhead")

    def spring(self, component_id: str) -> Spring:
        """The spring with this id."""
        return _find(self.springs, component_id, "spring")

    def from_table(self, table: str) -> Catalog:
        """The components the thesis lists in one table, e.g. ``"4.1"``.

        Table 4.6 repeats Table 4.4's gearheads and springs, so those come from 4.4.
        """
        shared = {"4.6": "4.4"}.get(table, table)

        def pick(items, wanted):
            return tuple(i for i in items if i.source.startswith(f"Table {wanted},"))

        return Catalog(
            pick(self.motors, table),
            pick(self.gearheads, shared),
            pick(self.springs, shared),
            self.compatible,
        )


def load_catalog(
    motors: Path | str | None = None,
    gearheads: Path | str | None = None,
    springs: Path | str | None = None,
) -> Catalog:
    """Load a catalogue from up to three CSV files; a missing file gives an empty part."""
    return Catalog(
        load_motors(motors) if motors else (),
        load_gearheads(gearheads) if gearheads else (),
        load_springs(springs) if springs else (),
    )


def thesis_catalog() -> Catalog:
    """Every candidate of Tables 3.1, 4.1, 4.3, 4.4 and 4.6, as shipped with jointlab.

    Read and checked once per process: the package's data files do not change while it
    runs, and a :class:`Catalog` and its parts are frozen, so every caller can share the
    one object (the torque map alone asked for it 216 times per frequency, 7 ms each).
    """
    return _shipped_catalog()


@functools.cache
def _shipped_catalog() -> Catalog:
    data = resources.files("jointlab") / "data"
    parts = []
    for name, columns, build in (
        ("motors.csv", MOTOR_COLUMNS, _motor),
        ("gearheads.csv", GEARHEAD_COLUMNS, _gearhead),
        ("springs.csv", SPRING_COLUMNS, _spring),
    ):
        resource = data / name
        parts.append(_load(f"jointlab/data/{name}", resource.read_text("utf-8"), columns, build))
    motors, gearheads, springs = parts
    return Catalog(motors, gearheads, springs)
