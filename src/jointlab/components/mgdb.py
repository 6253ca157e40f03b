"""Reader for the Motor-Gearbox Database (MGDB) format: real Maxon, Faulhaber, T-motor parts.

MGDB (repository ``ekrimsk/MGDB``) keeps one catalogue per folder: ``*_motors.csv``,
``*_gearboxes.csv`` and ``*_compatibility.csv`` (no header; each row is a motor key
followed by the keys of the gearboxes that fit it; a key ending in ``*`` is a partial key,
e.g. ``FH_32A_R*`` is every gearbox whose key starts with ``FH_32A_R``).  Its README
(shipped as ``jointlab/data/mgdb/README.md``) defines the columns.  Conventions:

- every number is SI already (V, N·m/A, Ω, H, kg, kg·m², rad/s, A, N·m, W, K/W), so the
  boundary conversion is the identity; gearbox inertia is at the input (motor) side;
- an empty cell or ``NaN`` means *not given* and becomes None; ``Inf`` means *no limit*
  and stays ``math.inf`` (allowed only in limit columns).

What a datasheet lacks is derived the thesis's way, and each part lists what was derived
in ``derived`` (``"field: formula"``):

- k_t = V / ω_nl, ω_nl = V / k_e (k_e = k_t when not given) (SPEC-NOTES, "Components");
- stall torque τ_stall = k_t V / R, the thesis's R = Kt V / τ_stall read backwards (MGDB
  has no stall-torque column; a row with no R cannot be used);
- motor viscous friction B = k_t I_nl / ω_nl (Eq. 2.1); with neither B nor I_nl given it
  is taken as 0 and marked so;
- gearbox friction B_g = (1 − η) τ_stall / ω_nl of the driving motor (Eq. 2.2), computed
  per pair by `Gearhead.viscous_friction`.

A bad row is rejected (a `Rejection` naming file, row and column) and the load goes on;
`LoadSummary` counts what was rejected and why.  Only an unreadable file (no header, a
missing required column, an unknown column) or an empty result raises `CatalogError`.
Rows are numbered as in `jointlab.components.catalog`: data rows from 1, the header not
counted (compatibility files have no header, so there row 1 is the first line).
"""

from __future__ import annotations

import bisect
import csv
import math
import re
from collections import Counter
from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from typing import Any, NamedTuple

from jointlab.components.catalog import Catalog, load_springs, thesis_catalog
from jointlab.components.parts import Gearhead, Motor, motor_viscous_friction
from jointlab.errors import CatalogError

BUILTIN = ("maxon", "faulhaber", "tmotor")
"""The MGDB catalogues shipped with jointlab (``jointlab/data/mgdb/<name>/``)."""

SOURCE = "MGDB ekrimsk/MGDB@215caccec6e05a58fdcdce14956d658853bf5128"

_Check = Callable[[float], str | None]


def _limit(value: float) -> str | None:
    return None if value > 0 else "must be > 0 (Inf: no limit)"


def _positive(value: float) -> str | None:
    if math.isinf(value):
        return "must be finite (Inf is only for limits)"
    return None if value > 0 else "must be > 0"


def _non_negative(value: float) -> str | None:
    if math.isinf(value):
        return "must be finite (Inf is only for limits)"
    return None if value >= 0 else "must be >= 0"


def _efficiency(value: float) -> str | None:
    return None if 0 < value <= 1 else "must be in (0, 1]"


def _stages(value: float) -> str | None:
    whole = math.isfinite(value) and value >= 1 and value == int(value)
    return None if whole else "must be a whole number >= 1"


def _direction(value: float) -> str | None:
    return None if value in (1.0, -1.0) else "must be 1 or -1"


@dataclass(frozen=True)
class _Column:
    check: _Check | None = None  # None: a text column
    needed: bool = False  # the cell must be given (not NaN)
    header: bool = False  # the column must be in the header


_TEXT = _Column()
_MOTOR_COLUMNS: dict[str, _Column] = {
    "key": _Column(needed=True, header=True),
    "manufacturer": _TEXT,
    "ID": _TEXT,
    "type": _TEXT,
    "V": _Column(_positive, needed=True, header=True),
    "k_t": _Column(_positive, header=True),
    "k_e": _Column(_positive),
    "R": _Column(_positive, needed=True, header=True),
    "L": _Column(_non_negative),
    "mass": _Column(_positive, needed=True, header=True),
    "inertia": _Column(_positive, needed=True, header=True),
    "diameter": _Column(_non_negative),
    "length": _Column(_non_negative),
    "omega_nl": _Column(_positive, header=True),
    "I_nl": _Column(_non_negative),
    "I_nom": _Column(_limit),
    "max_int_torque": _Column(_limit),
    "max_int_speed": _Column(_limit),
    "max_cont_speed": _Column(_limit),
    "max_cont_power": _Column(_limit),
    "coulomb_friction": _Column(_non_negative),
    "viscous_friction": _Column(_non_negative),
    "Rth1": _Column(_positive),
    "Rth2": _Column(_positive),
}
_GEARBOX_COLUMNS: dict[str, _Column] = {
    "key": _Column(needed=True, header=True),
    "manufacturer": _TEXT,
    "ID": _TEXT,
    "type": _TEXT,
    "stages": _Column(_stages),
    "ratio": _Column(_positive, needed=True, header=True),
    "mass": _Column(_non_negative, needed=True, header=True),
    "inertia": _Column(_non_negative, needed=True, header=True),
    "diameter": _Column(_non_negative),
    "length": _Column(_non_negative),
    "efficiency": _Column(_efficiency, needed=True, header=True),
    "direction": _Column(_direction),
    "max_int_torque": _Column(_limit),
    "max_cont_torque": _Column(_limit),
}

# derivations, as recorded in Motor.derived / Gearhead.derived
KT_FROM_SPEED = "k_t: k_t = V / ω_nl (SPEC-NOTES, Components)"
SPEED_FROM_KE = "no_load_speed: ω_nl = V / k_e, k_e = k_t when not given"
STALL_FROM_R = "stall_torque: τ_stall = k_t V / R (SPEC-NOTES, Components)"
B_FROM_NO_LOAD = "viscous_friction: B = k_t I_nl / ω_nl (Eq. 2.1)"
B_ASSUMED_ZERO = "viscous_friction: 0 (neither B nor I_nl given)"
GEAR_FRICTION = "viscous_friction: B_g = (1 − η) τ_stall / ω_nl of the driving motor (Eq. 2.2)"


@dataclass(frozen=True)
class Rejection:
    """One rejected row (or compatibility entry) of an MGDB file.

    Parameters
    ----------
    path : str
        The file.
    row : int
        Data row, from 1 (the header is not counted).
    column : str
        The column at fault (in compatibility files: ``motor`` or ``gearbox <k>``).
    reason : str
        The kind of fault, the key of `LoadSummary.by_reason` (e.g. ``"R: value is
        missing (NaN: not given)"``).
    detail : str
        The fault with the offending value.
    """

    path: str
    row: int
    column: str
    reason: str
    detail: str

    def error(self) -> CatalogError:
        """The same fault as a `CatalogError` (message: file, row, column, problem)."""
        return CatalogError(self.path, self.row, self.column, self.detail)

    def __str__(self) -> str:
        return str(self.error())


@dataclass(frozen=True)
class LoadSummary:
    """What an MGDB load kept and rejected, and why.

    Parameters
    ----------
    source : str
        The catalogue (built-in name or folder).
    files : tuple of str
        The files read.
    motors, gearheads : int
        Parts kept.
    listed_pairs : int
        (motor, gearhead) pairs the compatibility files list, wildcards expanded, counting
        parts that were then rejected.
    compatible_pairs : int
        Listed pairs whose motor and gearhead were both kept: the candidates.
    motors_without_pairs : int
        Kept motors that no compatibility row pairs with a kept gearhead.
    rejections : tuple of Rejection
        Every rejected row or entry, in file order.
    """

    source: str
    files: tuple[str, ...]
    motors: int
    gearheads: int
    listed_pairs: int | None
    compatible_pairs: int
    motors_without_pairs: int
    rejections: tuple[Rejection, ...] = field(default=())

    def by_reason(self) -> dict[str, int]:
        """Rejection counts keyed by ``"<file name> <reason>"``, most frequent first."""
        counts = Counter(f"{Path(r.path).name} {r.reason}" for r in self.rejections)
        return dict(counts.most_common())

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready summary (no NaN; the rejections as file/row/column/problem)."""
        return {
            "source": self.source,
            "files": list(self.files),
            "motors": self.motors,
            "gearheads": self.gearheads,
            "listed_pairs": self.listed_pairs,
            "compatible_pairs": self.compatible_pairs,
            "motors_without_pairs": self.motors_without_pairs,
            "rejected": len(self.rejections),
            "rejected_by_reason": self.by_reason(),
            "rejections": [
                {"file": r.path, "row": r.row, "column": r.column, "problem": r.detail}
                for r in self.rejections
            ],
        }

    def __str__(self) -> str:
        lines = [
            f"{self.source}: {self.motors} motors, {self.gearheads} gearheads, "
            f"{self.compatible_pairs} compatible pairs "
            f"({self.listed_pairs if self.listed_pairs is not None else 'all'} listed); "
            f"{len(self.rejections)} rejected"
        ]
        lines += [f"  {n:5d}  {reason}" for reason, n in self.by_reason().items()]
        return "\n".join(lines)


class MGDBLoad(NamedTuple):
    """The result of `load_mgdb`: the catalogue and what was rejected."""

    catalog: Catalog
    summary: LoadSummary


# ---------------------------------------------------------------------------- parsing


class _RowError(Exception):
    def __init__(self, column: str, reason: str, detail: str) -> None:
        super().__init__(detail)
        self.column, self.reason, self.detail = column, reason, detail


def _table(
    path: str, text: str, columns: dict[str, _Column]
) -> Iterable[tuple[int, list[str] | None, str]]:
    """Check the header; yield (row number, cells in `columns` order or None, problem)."""
    lines = csv.reader(text.splitlines())
    header = [h.strip() for h in next(lines, [])]
    if not any(header):
        raise CatalogError(path, None, None, "file is empty (no header row)")
    for name in header:
        if name not in columns:
            raise CatalogError(
                path, None, name, f"unknown column; MGDB columns: {', '.join(columns)}"
            )
    for name, column in columns.items():
        if column.header and name not in header:
            raise CatalogError(path, None, name, "required column is missing")
    if len(set(header)) != len(header):
        twice = next(h for h in header if header.count(h) > 1)
        raise CatalogError(path, None, twice, "column appears twice")
    where = [header.index(name) if name in header else None for name in columns]
    for number, cells in enumerate(lines, start=1):
        if not any(c.strip() for c in cells):
            continue  # a blank line
        if len(cells) != len(header):
            yield number, None, f"{len(cells)} cells, the header has {len(header)}"
            continue
        yield number, [cells[i].strip() if i is not None else "" for i in where], ""


def _parse(cells: list[str], columns: dict[str, _Column]) -> dict[str, Any]:
    """One row's values: text, or float (NaN: not given); raise _RowError at a bad cell."""
    row: dict[str, Any] = {}
    for (name, column), cell in zip(columns.items(), cells, strict=True):
        if column.check is None:
            row[name] = cell
            if column.needed and not cell:
                raise _RowError(name, f"{name}: value is missing", "value is missing")
            continue
        try:
            value = float(cell) if cell else math.nan
        except ValueError:
            raise _RowError(name, f"{name}: not a number", f"not a number: {cell!r}") from None
        if math.isnan(value):
            if column.needed:
                raise _RowError(
                    name,
                    f"{name}: value is missing (NaN: not given)",
                    f"value is missing (NaN: not given), got {cell!r}",
                )
        else:
            problem = column.check(value)
            if problem:
                raise _RowError(name, f"{name}: {problem}", f"{problem}, got {cell!r}")
        row[name] = value
    key = row["key"]
    if any(c in key for c in "\\/*"):
        raise _RowError(
            "key", "key: contains \\, / or *", f"key may not contain \\, / or *: {key!r}"
        )
    return row


def _given(value: float) -> float | None:
    """MGDB cell → jointlab value: NaN (not given) → None; Inf (no limit) stays inf."""
    return None if math.isnan(value) else value


def _motor(row: dict[str, Any], source: str) -> Motor:
    """Map one parsed MGDB motor row onto `Motor`, deriving what the datasheet lacks."""
    derived: list[str] = []
    volts, resistance = row["V"], row["R"]
    kt, speed = _given(row["k_t"]), _given(row["omega_nl"])
    ke = _given(row["k_e"]) or kt
    if speed is None:
        if ke is None:
            raise _RowError(
                "omega_nl",
                "omega_nl: missing with k_t (cannot derive)",
                "omega_nl and k_t are both missing (NaN), so neither can be derived",
            )
        speed = volts / ke
        derived.append(SPEED_FROM_KE)
    if kt is None:
        kt = volts / speed
        derived.append(KT_FROM_SPEED)
    stall = kt * volts / resistance
    derived.append(STALL_FROM_R)
    friction = _given(row["viscous_friction"])
    no_load_current = _given(row["I_nl"])
    if friction is None:
        if no_load_current is not None:
            friction = motor_viscous_friction(kt, no_load_current, speed)
            derived.append(B_FROM_NO_LOAD)
        else:
            friction = 0.0
            derived.append(B_ASSUMED_ZERO)
    name = " ".join(p for p in (row["manufacturer"], row["ID"]) if p) or row["key"]
    return Motor(
        id=row["key"],
        name=name,
        mass=row["mass"],
        rotor_inertia=row["inertia"],
        viscous_friction=friction,
        no_load_speed=speed,
        stall_torque=stall,
        nominal_voltage=volts,
        kt=kt,
        resistance=resistance,
        source=source,
        coulomb_friction=_given(row["coulomb_friction"]),
        nominal_current=_given(row["I_nom"]),
        no_load_current=no_load_current,
        max_intermittent_torque=_given(row["max_int_torque"]),
        max_intermittent_speed=_given(row["max_int_speed"]),
        max_continuous_speed=_given(row["max_cont_speed"]),
        max_continuous_power=_given(row["max_cont_power"]),
        inductance=_given(row["L"]),
        thermal_resistance_winding_housing=_given(row["Rth1"]),
        thermal_resistance_housing_ambient=_given(row["Rth2"]),
        derived=tuple(derived),
    )


def _gearhead(row: dict[str, Any], source: str) -> Gearhead:
    """Map one parsed MGDB gearbox row onto `Gearhead` (inertia at the input side)."""
    name = " ".join(p for p in (row["manufacturer"], row["ID"]) if p) or row["key"]
    return Gearhead(
        id=row["key"],
        name=name,
        mass=row["mass"],
        inertia=row["inertia"],
        ratio=row["ratio"],
        efficiency=row["efficiency"],
        source=source,
        max_continuous_torque=_given(row["max_cont_torque"]),
        max_intermittent_torque=_given(row["max_int_torque"]),
        derived=(GEAR_FRICTION,),
    )


def _parts(
    files: Sequence[tuple[str, str]],
    columns: dict[str, _Column],
    build: Callable[[dict[str, Any], str], Any],
    rejections: list[Rejection],
) -> tuple[list[Any], set[str]]:
    """Parse every row of `files`; return the parts built and the keys of rejected rows."""
    parts: list[Any] = []
    first: dict[str, tuple[str, int]] = {}
    rejected: set[str] = set()
    for path, text in files:
        file_name = Path(path).name
        for number, cells, problem in _table(path, text, columns):
            key = cells[0] if cells else ""
            try:
                if cells is None:
                    raise _RowError("*", "wrong number of cells", problem)
                row = _parse(cells, columns)
                if key in first:
                    where = f"{Path(first[key][0]).name} row {first[key][1]}"
                    raise _RowError(
                        "key", "key: duplicate", f"duplicate key {key!r} (first: {where})"
                    )
                part = build(row, f"{SOURCE} {file_name} row {number}")
            except _RowError as bad:
                rejections.append(Rejection(path, number, bad.column, bad.reason, bad.detail))
                if key and key not in first:
                    rejected.add(key)
                continue
            first[key] = (path, number)
            parts.append(part)
    return parts, rejected - set(first)


class _Keys:
    """Gearbox keys, sorted, for exact and partial-key (``*``) look-up."""

    def __init__(self, keys: Iterable[str]) -> None:
        self.sorted = sorted(set(keys))
        self.exact = set(self.sorted)

    def expand(self, entry: str) -> list[str]:
        """Keys matching `entry`: itself, or for ``*`` any string (a trailing ``*``: prefix)."""
        if "*" not in entry:
            return [entry] if entry in self.exact else []
        head, star, tail = entry.partition("*")
        if star and not tail.strip("*") and "*" not in head:
            start = bisect.bisect_left(self.sorted, head)
            stop = start
            while stop < len(self.sorted) and self.sorted[stop].startswith(head):
                stop += 1
            return self.sorted[start:stop]
        pattern = re.compile(".*".join(re.escape(part) for part in entry.split("*")), re.S)
        return [k for k in self.sorted if pattern.fullmatch(k)]


def _compatibility(
    files: Sequence[tuple[str, str]],
    motor_keys: set[str],
    gearbox_keys: _Keys,
    rejections: list[Rejection],
) -> set[tuple[str, str]]:
    """Every (motor key, gearbox key) pair the files list, wildcards expanded.

    The keys given are those of every row read, kept or rejected; an entry that names no
    such key is rejected.
    """
    pairs: set[tuple[str, str]] = set()
    for path, text in files:
        for number, cells in enumerate(csv.reader(text.splitlines()), start=1):
            cells = [c.strip() for c in cells]
            if not any(cells):
                continue
            motor = cells[0]
            if motor not in motor_keys:
                rejections.append(
                    Rejection(
                        path,
                        number,
                        "motor",
                        "motor: no such motor key",
                        f"no motor with key {motor!r}",
                    )
                )
                continue
            for position, entry in enumerate(cells[1:], start=1):
                if entry in gearbox_keys.exact:
                    pairs.add((motor, entry))
                    continue
                if not entry:
                    continue
                matches = gearbox_keys.expand(entry)
                if not matches:
                    rejections.append(
                        Rejection(
                            path,
                            number,
                            f"gearbox {position}",
                            "gearbox: no such gearbox key",
                            f"no gearbox key matches {entry!r}",
                        )
                    )
                pairs.update((motor, g) for g in matches)
    return pairs


# ---------------------------------------------------------------------------- loading


def _folder_files(name_or_dir: str | Path) -> tuple[str, list[tuple[str, str, str]]]:
    """(label, [(kind, path, text)]) of a built-in catalogue or a folder."""
    files: list[tuple[str, str, str]] = []
    name = str(name_or_dir)
    if name.lower() in BUILTIN and not Path(name).is_dir():
        label = name.lower()
        folder = resources.files("jointlab") / "data" / "mgdb" / label
        entries = [(entry.name, entry) for entry in folder.iterdir()]
        for file_name, entry in sorted(entries, key=lambda e: e[0]):
            kind = _kind(file_name)
            if kind:
                text = entry.read_text(encoding="utf-8-sig")
                files.append((kind, f"jointlab/data/mgdb/{label}/{file_name}", text))
        return label, files
    path = Path(name_or_dir).expanduser()
    if not path.is_dir():
        raise CatalogError(
            name,
            None,
            None,
            f"not a built-in MGDB catalogue ({', '.join(BUILTIN)}) nor a folder",
        )
    for file in sorted(path.iterdir()):
        kind = _kind(file.name)
        if kind and file.is_file():
            try:
                text = file.read_text(encoding="utf-8-sig")
            except (OSError, UnicodeDecodeError) as error:
                raise CatalogError(str(file), None, None, f"cannot read file: {error}") from None
            files.append((kind, str(file), text))
    return str(path), files


def is_mgdb(name_or_dir: str | Path) -> bool:
    """Whether `load_mgdb` reads this: a built-in name, or a folder with ``*_motors.csv``.

    A jointlab catalogue folder (``motors.csv``, ``gearheads.csv``, ``springs.csv``) is not.
    """
    if str(name_or_dir).lower() in BUILTIN and not Path(name_or_dir).is_dir():
        return True
    path = Path(name_or_dir).expanduser()
    return path.is_dir() and any(_kind(f.name) == "motors" for f in path.iterdir())


def _kind(file_name: str) -> str | None:
    for kind in ("motors", "gearboxes", "compatibility"):
        if file_name.endswith(f"_{kind}.csv"):
            return kind
    return None


def load_mgdb(name_or_dir: str | Path, springs: str | Path | None = None) -> MGDBLoad:
    """Load an MGDB catalogue: motors, gearheads, their compatibility, and springs.

    Parameters
    ----------
    name_or_dir : str or Path
        A built-in catalogue (``"maxon"``, ``"faulhaber"``, ``"tmotor"``, see `BUILTIN`)
        or a folder of MGDB files (``*_motors.csv``, ``*_gearboxes.csv``,
        ``*_compatibility.csv``).
    springs : str or Path, optional
        A spring CSV in jointlab's format (`jointlab.components.catalog.load_springs`);
        MGDB has no springs, so by default the thesis's springs are used.

    Returns
    -------
    MGDBLoad
        ``(catalog, summary)``.  ``catalog.compatible`` holds the compatible pairs of kept
        parts (None when the folder has no compatibility file: every pair fits);
        ``summary`` lists the rejected rows.

    Raises
    ------
    CatalogError
        When the name is neither built-in nor a folder, a file is unreadable (bad header),
        or nothing usable is left (no motors; gearbox files but no gearboxes; a
        compatibility file but no compatible pair).
    """
    label, files = _folder_files(name_or_dir)
    by_kind = {
        k: [(p, t) for kind, p, t in files if kind == k]
        for k in ("motors", "gearboxes", "compatibility")
    }
    if not by_kind["motors"]:
        raise CatalogError(label, None, None, "no *_motors.csv file")
    rejections: list[Rejection] = []
    motors, rejected_motors = _parts(by_kind["motors"], _MOTOR_COLUMNS, _motor, rejections)
    gearheads, rejected_gears = _parts(
        by_kind["gearboxes"], _GEARBOX_COLUMNS, _gearhead, rejections
    )
    motor_ids = {m.id for m in motors}
    gear_ids = {g.id for g in gearheads}
    compatible: frozenset[tuple[str, str]] | None = None
    listed: int | None = None
    if by_kind["compatibility"]:
        pairs = _compatibility(
            by_kind["compatibility"],
            motor_ids | rejected_motors,
            _Keys(gear_ids | rejected_gears),
            rejections,
        )
        listed = len(pairs)
        compatible = frozenset((m, g) for m, g in pairs if m in motor_ids and g in gear_ids)
    if not motors:
        raise CatalogError(label, None, None, f"no motor left ({len(rejections)} rows rejected)")
    if by_kind["gearboxes"] and not gearheads:
        raise CatalogError(label, None, None, "no gearbox left (every row rejected)")
    if compatible is not None and gearheads and not compatible:
        raise CatalogError(label, None, None, "no compatible (motor, gearbox) pair left")
    base = thesis_catalog().springs if springs is None else load_springs(springs)
    catalog = Catalog(tuple(motors), tuple(gearheads), base, compatible)
    paired = (
        {m for m, _ in compatible}
        if compatible is not None
        else (motor_ids if gearheads else set())
    )
    summary = LoadSummary(
        source=label,
        files=tuple(p for _, p, _ in files),
        motors=len(motors),
        gearheads=len(gearheads),
        listed_pairs=listed,
        compatible_pairs=len(compatible)
        if compatible is not None
        else len(motors) * len(gearheads),
        motors_without_pairs=len(motor_ids - paired),
        rejections=tuple(rejections),
    )
    return MGDBLoad(catalog, summary)


def catalog_counts(catalog: Catalog) -> dict[str, int]:
    """``{motors, gearheads, springs, compatible_pairs}`` of a catalogue (`Catalog.counts`)."""
    return catalog.counts()


# ---------------------------------------------------------------------------- writing


def _cell(value: float | None) -> str:
    """jointlab value → MGDB cell: None → NaN, inf → Inf, else the exact repr."""
    if value is None:
        return "NaN"
    if math.isinf(value):
        return "Inf" if value > 0 else "-Inf"
    return repr(float(value))


def _derived_fields(part: Motor | Gearhead) -> set[str]:
    return {entry.split(":", 1)[0] for entry in part.derived}


def _name_parts(part: Motor | Gearhead) -> tuple[str, str]:
    manufacturer, _, ident = part.name.partition(" ")
    return (manufacturer, ident) if ident else ("", part.name)


MOTOR_HEADER = tuple(k for k in _MOTOR_COLUMNS if k not in ("k_e", "diameter", "length"))
GEARBOX_HEADER = tuple(k for k in _GEARBOX_COLUMNS if k not in ("diameter", "length"))


def mgdb_motor_row(motor: Motor) -> dict[str, str]:
    """One motor as an MGDB row; derived values are written as NaN (not given).

    Reading the row back derives them again, so `load_mgdb` ∘ `write_mgdb` is the
    identity on everything but ``source``.
    """
    derived = _derived_fields(motor)
    manufacturer, ident = _name_parts(motor)

    def given(name: str, value: float | None) -> str:
        return "NaN" if name in derived else _cell(value)

    return {
        "key": motor.id,
        "manufacturer": manufacturer,
        "ID": ident,
        "type": "",
        "V": _cell(motor.nominal_voltage),
        "k_t": given("k_t", motor.kt),
        "R": _cell(motor.resistance),
        "L": _cell(motor.inductance),
        "mass": _cell(motor.mass),
        "inertia": _cell(motor.rotor_inertia),
        "omega_nl": given("no_load_speed", motor.no_load_speed),
        "I_nl": _cell(motor.no_load_current),
        "I_nom": _cell(motor.nominal_current),
        "max_int_torque": _cell(motor.max_intermittent_torque),
        "max_int_speed": _cell(motor.max_intermittent_speed),
        "max_cont_speed": _cell(motor.max_continuous_speed),
        "max_cont_power": _cell(motor.max_continuous_power),
        "coulomb_friction": _cell(motor.coulomb_friction),
        "viscous_friction": given("viscous_friction", motor.viscous_friction),
        "Rth1": _cell(motor.thermal_resistance_winding_housing),
        "Rth2": _cell(motor.thermal_resistance_housing_ambient),
    }


def mgdb_gearbox_row(gearhead: Gearhead) -> dict[str, str]:
    """One gearhead as an MGDB row (stages and direction are not kept: NaN and 1)."""
    manufacturer, ident = _name_parts(gearhead)
    return {
        "key": gearhead.id,
        "manufacturer": manufacturer,
        "ID": ident,
        "type": "",
        "stages": "NaN",
        "ratio": _cell(gearhead.ratio),
        "mass": _cell(gearhead.mass),
        "inertia": _cell(gearhead.inertia),
        "efficiency": _cell(gearhead.efficiency),
        "direction": "1",
        "max_int_torque": _cell(gearhead.max_intermittent_torque),
        "max_cont_torque": _cell(gearhead.max_continuous_torque),
    }


def write_mgdb(catalog: Catalog, folder: str | Path, prefix: str = "jointlab") -> list[Path]:
    """Write a catalogue's motors, gearheads and compatibility as MGDB files.

    Parameters
    ----------
    catalog : Catalog
        The parts (springs are not written: MGDB has none).
    folder : str or Path
        An existing folder.
    prefix : str
        File names are ``<prefix>_motors.csv`` etc.

    Returns
    -------
    list of Path
        The files written (no compatibility file when ``catalog.compatible`` is None).
    """
    folder = Path(folder)
    written = []
    for kind, header, rows in (
        ("motors", MOTOR_HEADER, [mgdb_motor_row(m) for m in catalog.motors]),
        ("gearboxes", GEARBOX_HEADER, [mgdb_gearbox_row(g) for g in catalog.gearheads]),
    ):
        path = folder / f"{prefix}_{kind}.csv"
        with path.open("w", newline="", encoding="utf-8") as handle:
            writer = csv.DictWriter(handle, fieldnames=header, lineterminator="\n")
            writer.writeheader()
            writer.writerows(rows)
        written.append(path)
    if catalog.compatible is not None:
        fits: dict[str, list[str]] = {}
        for motor, gearhead in catalog.pairs():
            fits.setdefault(motor.id, []).append(gearhead.id)
        path = folder / f"{prefix}_compatibility.csv"
        with path.open("w", newline="", encoding="utf-8") as handle:
            csv.writer(handle, lineterminator="\n").writerows(
                [motor, *gears] for motor, gears in fits.items()
            )
        written.append(path)
    return written
