"""Tasks from data: a sampled joint-angle trajectory or torque profile as a reference.

A task is what an engineer brings: a recorded or planned trajectory q(t) (one column per
joint) or a torque profile τ(t), sampled at increasing but not necessarily uniform times.
It becomes a reference of the one simulation core (the :class:`ReferenceArrays` protocol
of :mod:`jointlab.models.case`), like the thesis's :class:`Sinusoid` (Eq. 3.6) or the squat.

The interpolant
---------------
Between samples the task is a *quintic* piecewise polynomial, so the core, which reads
the reference's value and rate at any time, sees a smooth input:

* samples of q only (or of τ): the quintic interpolating B-spline through them
  (``scipy.interpolate.make_interp_spline(t, q, k=5)``, not-a-knot ends; periodic ends
  for a periodic task).  It is C⁴, so the rate q̇* the core feeds forward is C³ and the
  acceleration C².  A cubic spline would be only C², its rate C¹ and its error O(h⁴)
  (rate O(h³)); the quintic's error is O(h⁶) in the value and O(h⁵) in the rate for a
  smooth task, and the exponential Adams integrator, which extrapolates its input
  over a step by a cubic, gains from a smooth input;
* samples of q and q̇ (and optionally q̈): the quintic Hermite interpolant that matches
  them at every sample (``scipy.interpolate.BPoly.from_derivatives``), C²; a missing
  q̈ is taken from the quintic spline through q̇.

Outside its samples
-------------------
Time is measured from the first sample (a task that starts at t = 12.3 s in its file
starts at t = 0 in the simulation).  A *periodic* task repeats: t ↦ t mod T with T the
time of the last sample, whose values repeat the first sample's, and periodic spline
ends make the repetition as smooth as the inside.  A task is periodic when declared
(``periodic=True``, or a ``# periodic`` comment in the CSV) or, undeclared, when its
first and last samples match in value (:data:`PERIOD_TOLERANCE`) and slope
(:data:`SLOPE_TOLERANCE`).  A
non-periodic task *holds* its last sample beyond its end (rate zero there).

The integrator
--------------
A task is an input of time (no generator states).  ``method="auto"`` of
:func:`jointlab.simulate` uses the exponential Adams integrator (ETDAB4) when the
task's :attr:`Task.bandwidth_hz` times the output step is at most
``jointlab.sim.simulate.SMOOTH_INPUT`` (0.01: 100 samples per period of its highest
frequency; no saturation, noise or Coulomb friction), RK4 otherwise.  The bandwidth is
the frequency below which :data:`BANDWIDTH_ENERGY` (99.9 %) of the energy of the task's
rate lies (its spectrum on a uniform grid over one task length; Hann-windowed unless
periodic).  For the thesis's 2-Hz sinusoid that is 2 Hz, so at 1-ms samples "auto"
picks ETDAB4, as for the built-in :class:`Sinusoid`.
"""

from __future__ import annotations

import csv
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any, Literal

import numpy as np

from jointlab.errors import TaskError

TaskKind = Literal["angle", "torque"]
"""What a task's values are: joint angles q [rad] or joint torques τ [N·m]."""

DEGREE = 5
"""Degree of the interpolant (quintic)."""

MIN_SAMPLES = DEGREE + 1
"""Fewest samples a task may have: a quintic spline needs six."""

PERIOD_TOLERANCE = 1e-4
"""Periodicity: the last sample's value matches the first's within this times the
column's peak-to-peak range (declared periodic tasks must pass this too)."""

SLOPE_TOLERANCE = 1e-2
"""Undeclared periodicity also needs the end slopes (of the non-periodic spline) to match
within this times the column's peak slope; looser, since a spline's end slope is an
estimate (about 1e-3 of the peak at 10 samples per period)."""

BANDWIDTH_ENERGY = 0.999
"""Share of the rate's spectral energy below :attr:`Task.bandwidth_hz`."""

MAX_SPECTRUM_POINTS = 2**20
"""Largest uniform grid the bandwidth estimate evaluates the task on."""


@dataclass(frozen=True, eq=False)
class Task:
    """A sampled joint-angle trajectory or torque profile, as a reference of the core.

    Parameters
    ----------
    time : array of shape (n,)
        Sample times, strictly increasing, not necessarily uniform; measured from the
        first one. [s]
    values : array of shape (n,) or (n, joints)
        q [rad] (``kind="angle"``) or τ [N·m] (``kind="torque"``) per joint.
    rates : array like `values`, optional
        q̇ at the samples [rad/s] (angle tasks only); else from the spline.
    accelerations : array like `values`, optional
        q̈ at the samples [rad/s²]; needs `rates`.
    kind : {"angle", "torque"}
        A trajectory for ``demand="position"`` or a torque demand for ``demand="torque"``
        (see :data:`jointlab.models.case.Demand`).
    periodic : bool or None
        Repeat the task beyond its end (True), hold its last value (False), or decide
        from the samples (None; see :data:`PERIOD_TOLERANCE`, :data:`SLOPE_TOLERANCE`).
        Resolved to a bool.
    source : str
        Where the samples came from, named in error messages (a file path).
    rows : tuple of int, optional
        The samples' row numbers in `source` for error messages (else 1, 2, …).

    Raises
    ------
    TaskError
        Naming source, row and column: too few samples, a value that is not finite,
        time not strictly increasing, a declared periodic task whose ends differ.
    """

    time: np.ndarray
    values: np.ndarray
    rates: np.ndarray | None = None
    accelerations: np.ndarray | None = None
    kind: TaskKind = "angle"
    periodic: bool | None = None
    source: str = "<arrays>"
    rows: tuple[int, ...] | None = field(default=None, repr=False)
    _pieces: _Pieces = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.kind not in ("angle", "torque"):
            raise TaskError(self.source, None, None, f"kind must be angle|torque: {self.kind!r}")
        time = np.array(self.time, dtype=float)
        if time.ndim != 1:
            raise TaskError(self.source, None, "t", f"time must be 1-D, got shape {time.shape}")
        n = len(time)
        rows = self.rows if self.rows is not None else tuple(range(1, n + 1))
        if len(rows) != n:
            raise TaskError(self.source, None, None, f"rows has {len(rows)} entries for {n}")
        object.__setattr__(self, "rows", tuple(rows))
        if n < MIN_SAMPLES:
            raise TaskError(
                self.source,
                None,
                None,
                f"a task needs at least {MIN_SAMPLES} samples (quintic spline), got {n}",
            )
        values = self._matrix(self.values, n, "values")
        nj = values.shape[1]
        object.__setattr__(self, "values", values)
        names = self.columns
        self._check_finite(time, "t")
        steps = np.diff(time)
        bad = np.flatnonzero(~(steps > 0))
        if len(bad):
            k = int(bad[0]) + 1
            raise TaskError(
                self.source,
                rows[k],
                "t",
                f"time must be strictly increasing: t = {time[k]!r} follows {time[k - 1]!r}",
            )
        object.__setattr__(self, "time", _frozen(time - time[0]))
        for j in range(nj):
            self._check_finite(values[:, j], names[j])
        rates = accelerations = None
        if self.kind == "torque" and (self.rates is not None or self.accelerations is not None):
            raise TaskError(self.source, None, None, "a torque task takes no rates")
        if self.accelerations is not None and self.rates is None:
            raise TaskError(self.source, None, "dd" + names[0], "ddq needs dq")
        if self.rates is not None:
            rates = self._matrix(self.rates, n, "rates", nj)
            for j in range(nj):
                self._check_finite(rates[:, j], "d" + names[j])
        if self.accelerations is not None:
            accelerations = self._matrix(self.accelerations, n, "accelerations", nj)
            for j in range(nj):
                self._check_finite(accelerations[:, j], "dd" + names[j])
        object.__setattr__(self, "rates", rates)
        object.__setattr__(self, "accelerations", accelerations)
        object.__setattr__(self, "periodic", self._resolve_periodic())
        object.__setattr__(self, "_pieces", self._build())

    # -- construction -------------------------------------------------------------------

    def _matrix(self, data: Any, n: int, name: str, nj: int | None = None) -> np.ndarray:
        array = np.array(data, dtype=float)
        if array.ndim == 1:
            array = array[:, None]
        if array.ndim != 2 or array.shape[0] != n or array.shape[1] < 1:
            raise TaskError(
                self.source, None, None, f"{name} must have {n} rows, got shape {array.shape}"
            )
        if nj is not None and array.shape[1] != nj:
            raise TaskError(
                self.source, None, None, f"{name} needs {nj} column(s), got {array.shape[1]}"
            )
        return _frozen(array)

    def _check_finite(self, column: np.ndarray, name: str) -> None:
        bad = np.flatnonzero(~np.isfinite(column))
        if len(bad):
            k = int(bad[0])
            raise TaskError(
                self.source, self.rows[k] if self.rows else None, name, "value is not finite"
            )

    def _resolve_periodic(self) -> bool:
        """Check a declared period, or detect one (value and slope)."""
        v = self.values
        names = list(self.columns)
        if self.rates is not None:  # given rates must repeat too
            v = np.concatenate([v, self.rates], axis=1)
            names += ["d" + name for name in self.columns]
        span = v.max(axis=0) - v.min(axis=0)
        value_match = np.abs(v[-1] - v[0]) <= PERIOD_TOLERANCE * span
        if self.periodic:
            if not value_match.all():
                j = int(np.flatnonzero(~value_match)[0])
                raise TaskError(
                    self.source,
                    self.rows[-1] if self.rows else None,
                    names[j],
                    f"declared periodic, but the last value {v[-1, j]!r} differs from the "
                    f"first {v[0, j]!r} by more than {PERIOD_TOLERANCE:g} of its range",
                )
            return True
        if self.periodic is not None or not value_match.all():
            return False
        slope = _derivatives(self._splines(periodic=False), self.time, 1)
        ends = np.abs(slope[-1] - slope[0])
        return bool((ends <= SLOPE_TOLERANCE * np.abs(slope).max(axis=0)).all())

    def _splines(self, periodic: bool) -> list[Any]:
        """One scipy piecewise polynomial per joint (see the module docstring)."""
        from scipy.interpolate import BPoly, make_interp_spline

        t = self.time
        bc = "periodic" if periodic else None
        out = []
        for j in range(self.n_joints):
            q = self.values[:, j].copy()
            if periodic:
                q[-1] = q[0]
            if self.rates is None:
                out.append(make_interp_spline(t, q, k=DEGREE, bc_type=bc))
                continue
            dq = self.rates[:, j].copy()
            if periodic:
                dq[-1] = dq[0]
            if self.accelerations is not None:
                ddq = self.accelerations[:, j].copy()
            else:
                ddq = make_interp_spline(t, dq, k=DEGREE, bc_type=bc).derivative()(t)
            if periodic:
                ddq[-1] = ddq[0]
            out.append(BPoly.from_derivatives(t, np.stack([q, dq, ddq], axis=1)))
        return out

    def _build(self) -> _Pieces:
        """Taylor coefficients of every piece about its midpoint, (6, n − 1, joints)."""
        t = self.time
        mid = 0.5 * (t[:-1] + t[1:])
        splines = self._splines(self.periodic is True)
        c = np.stack(
            [_derivatives(splines, mid, k) / math.factorial(k) for k in range(DEGREE + 1)]
        )
        return _Pieces(_frozen(t.copy()), mid, c, float(t[-1]), self.periodic is True)

    # -- properties ---------------------------------------------------------------------

    @property
    def n_joints(self) -> int:
        """Joints the task drives (columns of `values`)."""
        return int(self.values.shape[1])

    @property
    def duration(self) -> float:
        """Time of the last sample, from the first (the period of a periodic task). [s]"""
        return float(self.time[-1])

    @property
    def columns(self) -> tuple[str, ...]:
        """CSV column names of the values: q, or q1…qn (tau, tau1…taun for torque)."""
        base = "q" if self.kind == "angle" else "tau"
        if self.n_joints == 1:
            return (base,)
        return tuple(f"{base}{j + 1}" for j in range(self.n_joints))

    @cached_property
    def bandwidth_hz(self) -> float:
        """Frequency below which 99.9 % of the rate's spectral energy lies. [Hz]

        The rate is evaluated on a uniform grid over one task length, spaced at the
        median sample interval (at most :data:`MAX_SPECTRUM_POINTS` points); a
        non-periodic task is Hann-windowed first (its rate need not match across the
        ends).  A rate at rounding level (a constant task) has none: 0 Hz.  Read by
        ``method="auto"`` (module docstring).
        """
        big_t = self.duration
        dt = float(np.median(np.diff(self.time)))
        n = int(min(max(math.ceil(big_t / dt), 2 * MIN_SAMPLES), MAX_SPECTRUM_POINTS))
        if self.periodic:
            grid = np.arange(n) * (big_t / n)
            rate = self.derivative(grid)
            span = big_t
        else:
            grid = np.linspace(0.0, big_t, n + 1)
            rate = self.derivative(grid) * np.hanning(n + 1)[:, None]
            span = big_t * (n + 1) / n
        rounding = 1e-12 * np.abs(self.values).max() / dt  # a constant's spline rate
        if not np.abs(rate).max() > rounding:
            return 0.0
        power = (np.abs(np.fft.rfft(rate, axis=0)) ** 2).sum(axis=1)
        total = power.sum()
        share = np.cumsum(power) / total
        k = int(np.searchsorted(share, BANDWIDTH_ENERGY))
        return float(min(k, len(power) - 1) / span)

    # -- evaluation ---------------------------------------------------------------------

    def _local(self, t: Any) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(piece index, offset from its midpoint, held) for times t (any shape)."""
        t = np.asarray(t, dtype=float)
        big_t = self.duration
        if self.periodic:
            tl = np.mod(t, big_t)
            held = np.zeros(t.shape, dtype=bool)
        else:
            tl = np.clip(t, 0.0, big_t)
            held = (t < 0.0) | (t > big_t)
        pieces = self._pieces
        index = np.clip(np.searchsorted(self.time, tl, side="right") - 1, 0, len(pieces.mid) - 1)
        return index, tl - pieces.mid[index], held

    def value(self, t: Any) -> np.ndarray:
        """q*(t) [rad] or τ*(t) [N·m], shape t.shape + (joints,)."""
        index, dx, _ = self._local(t)
        c = self._pieces.coefficients[:, index]
        out = c[DEGREE]
        for k in range(DEGREE - 1, -1, -1):
            out = out * dx[..., None] + c[k]
        return out

    def derivative(self, t: Any) -> np.ndarray:
        """dq*/dt [rad/s] or dτ*/dt [N·m/s]; zero where a non-periodic task holds."""
        return self._rate(t, 1)

    def acceleration(self, t: Any) -> np.ndarray:
        """d²q*/dt² [rad/s²] (or d²τ*/dt²); zero where a non-periodic task holds."""
        return self._rate(t, 2)

    def _rate(self, t: Any, order: int) -> np.ndarray:
        index, dx, held = self._local(t)
        c = self._pieces.coefficients[:, index]
        out = np.zeros(c.shape[1:])
        for k in range(DEGREE, order - 1, -1):
            out = out * dx[..., None] + math.perm(k, order) * c[k]
        return np.where(held[..., None], 0.0, out)

    def evaluate(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(value, rate) at one time, shape (joints,) each (the core calls this every
        step): :func:`piece_value_rate` on each joint's pieces."""
        p = self._pieces
        pairs = [
            piece_value_rate(t, p.breaks, p.mid, p.coefficients[:, :, j], p.duration, p.periodic)
            for j in range(self.n_joints)
        ]
        return np.array([v for v, _ in pairs]), np.array([r for _, r in pairs])

    @staticmethod
    def pack(tasks: Sequence[Task], n_joints: int) -> _TaskArrays:
        """Batch tasks for the core; each must drive `n_joints` joints."""
        for i, task in enumerate(tasks):
            if task.n_joints != n_joints:
                raise ValueError(
                    f"task {i} ({task.source}) has {task.n_joints} column(s) "
                    f"{', '.join(task.columns)}; the robot has {n_joints} joint(s)"
                )
        return _TaskArrays(tuple(tasks))


def piece_value_rate(t, breaks, mid, coefficients, duration, periodic):
    """(value, rate) at one time t [s] of one joint's piecewise quintic.

    The pieces are Taylor polynomials about each interval's midpoint: ``breaks`` (n,)
    the sample times [s], ``mid`` (n − 1,) the midpoints, ``coefficients``
    (DEGREE + 1, n − 1) with c[k] = f⁽ᵏ⁾(mid) / k!.  A periodic task reads t mod
    `duration`; a non-periodic one holds its end values outside [0, duration] (rate 0).
    Bisection (``searchsorted``), then Horner's rule on the value and the rate.  Pure,
    scalar and allocation-free: shared by :meth:`Task.evaluate` (the numpy path, one
    call per joint) and the compiled kernel (:mod:`jointlab.sim.kernel`).
    """
    held = False
    if periodic:
        t = t % duration
    elif t > duration or t < 0.0:
        t, held = min(max(t, 0.0), duration), True
    i = min(max(np.searchsorted(breaks, t, side="right") - 1, 0), mid.shape[0] - 1)
    dx = t - mid[i]
    value = coefficients[DEGREE, i]
    rate = DEGREE * coefficients[DEGREE, i]
    for k in range(DEGREE - 1, 0, -1):
        value = value * dx + coefficients[k, i]
        rate = rate * dx + k * coefficients[k, i]
    value = value * dx + coefficients[0, i]
    if held:
        rate = 0.0 * rate
    return value, rate


@dataclass(frozen=True)
class _Pieces:
    """The interpolant as Taylor coefficients about each interval's midpoint."""

    breaks: np.ndarray  # (n,) sample times [s]
    mid: np.ndarray  # (n − 1,)
    coefficients: np.ndarray  # (DEGREE + 1, n − 1, joints), c[k] = f⁽ᵏ⁾(mid) / k!
    duration: float  # time of the last sample [s]
    periodic: bool


@dataclass(frozen=True)
class _TaskArrays:
    """Batched tasks, evaluated from time (no generator states)."""

    tasks: tuple[Task, ...]
    _last: dict = field(default_factory=dict, repr=False, compare=False)

    n_states = 0

    def _at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(value, rate), shape (batch, joints); the last time's result is reused."""
        if self._last.get("t") == t:
            return self._last["out"]
        first = self.tasks[0]
        if all(task is first for task in self.tasks):
            value, rate = first.evaluate(t)
            shape = (len(self.tasks), first.n_joints)
            out = (np.broadcast_to(value, shape).copy(), np.broadcast_to(rate, shape).copy())
        else:
            pairs = [task.evaluate(t) for task in self.tasks]
            out = (np.stack([p[0] for p in pairs]), np.stack([p[1] for p in pairs]))
        self._last.update(t=t, out=out)
        return out

    def initial_states(self) -> np.ndarray:
        return np.zeros((len(self.tasks), 0))

    def state_derivative(self, z: np.ndarray) -> np.ndarray:
        return z

    def signal(self, t: float, z: np.ndarray) -> np.ndarray:
        return self._at(t)[0].copy()

    def rate(self, t: float, z: np.ndarray) -> np.ndarray:
        return self._at(t)[1].copy()

    @property
    def bandwidth_hz(self) -> float:
        """The highest :attr:`Task.bandwidth_hz` of the batch. [Hz]"""
        return max(task.bandwidth_hz for task in self.tasks)


def _frozen(array: np.ndarray) -> np.ndarray:
    array.setflags(write=False)
    return array


def _derivatives(splines: Sequence[Any], t: np.ndarray, order: int) -> np.ndarray:
    """The `order`-th derivative of every joint's spline at t, shape (len(t), joints)."""
    return np.stack([s.derivative(order)(t) if order else s(t) for s in splines], axis=1)


# -- CSV ------------------------------------------------------------------------------

_COLUMN = re.compile(r"^(t|q|dq|ddq|tau)([1-9][0-9]*)?$")
_PERIODIC_COMMENT = re.compile(r"^periodic(?:\s*[:=]\s*(true|false|yes|no))?$", re.IGNORECASE)
VALID_COLUMNS = "t; q or q1..qn with optional dq/dq1.., ddq/ddq1..; or tau / tau1..taun"


def load_task(path: Path | str, *, periodic: bool | None = None) -> Task:
    """Read a task from CSV.

    The first non-comment line is the header; its columns are ``t`` [s] and either
    ``q`` [rad] (``q1``…``qn`` for a chain), with optional ``dq`` [rad/s] and ``ddq``
    [rad/s²] (``dq1``…, ``ddq1``…), or ``tau`` [N·m] (``tau1``…``taun``) for a torque
    task.  Lines starting with ``#`` are comments; ``# periodic`` (or
    ``# periodic: true|false``) declares the task periodic or not.  UTF-8, with or
    without a byte-order mark.  Error rows count the file's lines from 1, as a
    spreadsheet numbers them.

    Parameters
    ----------
    path : path-like
        The CSV file.
    periodic : bool or None
        Overrides the file's ``# periodic`` comment; None: the comment, else detection.

    Returns
    -------
    Task

    Raises
    ------
    TaskError
        Naming the file, row and column: unreadable or non-UTF-8 file, unknown or
        duplicated column, missing ``t`` or values, mixed trajectory and torque columns,
        a cell that is missing or not a finite number, time not strictly increasing,
        fewer than :data:`MIN_SAMPLES` rows.
    """
    name = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as error:
        raise TaskError(name, None, None, f"cannot read file: {error.strerror}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        raise TaskError(
            name, None, None, f"not UTF-8 text (byte {error.start}); save the file as UTF-8"
        ) from None
    declared: bool | None = None
    header: list[str] | None = None
    header_row = 0
    cells: list[tuple[int, list[str]]] = []
    for line_number, line in enumerate(text.splitlines(), start=1):
        stripped = line.strip()
        if not stripped:
            continue
        if stripped.startswith("#"):
            match = _PERIODIC_COMMENT.match(stripped[1:].strip())
            if match:
                declared = (match.group(1) or "true").lower() in ("true", "yes")
            continue
        row = next(csv.reader([line]))
        if header is None:
            header, header_row = [c.strip() for c in row], line_number
        else:
            cells.append((line_number, row))
    if header is None:
        raise TaskError(name, None, None, "file is empty (no header row)")
    columns = _columns(name, header_row, header)
    data = np.empty((len(cells), len(header)))
    for r, (line_number, row) in enumerate(cells):
        if len(row) > len(header):
            raise TaskError(name, line_number, None, "row has more cells than the header")
        for c, column in enumerate(header):
            cell = row[c].strip() if c < len(row) else ""
            if cell == "":
                raise TaskError(name, line_number, column, "value is missing")
            try:
                value = float(cell)
            except ValueError:
                raise TaskError(name, line_number, column, f"not a number: {cell!r}") from None
            if not math.isfinite(value):
                raise TaskError(name, line_number, column, f"not a finite number: {cell!r}")
            data[r, c] = value

    def table(family: str) -> np.ndarray | None:
        index = columns.get(family)
        return None if index is None else data[:, index]

    kind: TaskKind = "torque" if "tau" in columns else "angle"
    values = data[:, columns["tau" if kind == "torque" else "q"]]
    return Task(
        data[:, columns["t"][0]],
        values,
        rates=table("dq"),
        accelerations=table("ddq"),
        kind=kind,
        periodic=declared if periodic is None else periodic,
        source=name,
        rows=tuple(line_number for line_number, _ in cells),
    )


def _columns(name: str, row: int, header: Sequence[str]) -> dict[str, list[int]]:
    """Column positions by family (t, q, dq, ddq, tau), joints in order; or TaskError."""
    seen: dict[str, int] = {}
    found: dict[str, dict[int, int]] = {}
    for position, column in enumerate(header):
        if column == "":
            raise TaskError(name, row, None, f"header cell {position + 1} is empty")
        if column in seen:
            raise TaskError(
                name, row, column, f"duplicated column (cells {seen[column] + 1}, {position + 1})"
            )
        seen[column] = position
        match = _COLUMN.match(column)
        if not match:
            raise TaskError(name, row, column, f"unknown column; valid: {VALID_COLUMNS}")
        family, number = match.group(1), match.group(2)
        if family == "t" and number:
            raise TaskError(name, row, column, f"unknown column; valid: {VALID_COLUMNS}")
        found.setdefault(family, {})[int(number) if number else 0] = position
    if "t" not in found:
        raise TaskError(name, row, "t", "the time column t is missing")
    if "tau" in found and any(f in found for f in ("q", "dq", "ddq")):
        other = next(f for f in ("q", "dq", "ddq") if f in found)
        raise TaskError(
            name, row, other, "a task is a trajectory (q) or a torque profile (tau), not both"
        )
    values = "tau" if "tau" in found else "q"
    if values not in found:
        raise TaskError(name, row, "q", "no values: give q (or q1..qn), or tau")
    joints = sorted(found[values])
    if 0 in joints and len(joints) > 1:
        raise TaskError(name, row, values, f"give {values} or {values}1..{values}n, not both")
    if joints != [0]:
        for expected in range(1, len(joints) + 1):
            if expected not in found[values]:
                raise TaskError(name, row, f"{values}{expected}", "column is missing")
    for family in ("dq", "ddq"):
        if family in found and set(found[family]) != set(joints):
            odd = sorted(set(found[family]) ^ set(joints))[0]  # missing or extra
            label = family + (str(odd) if odd else "")
            raise TaskError(name, row, label, f"{family} columns must match the q columns")
    if "ddq" in found and "dq" not in found:
        raise TaskError(name, row, "ddq", "ddq needs dq")
    return {f: [found[f][j] for j in joints] for f in found if f != "t"} | {"t": [found["t"][0]]}


# -- duty cycles -----------------------------------------------------------------------


@dataclass(frozen=True)
class DutyCycle:
    """Several tasks with weights: a duty cycle (e.g. 70 % walking, 30 % stairs).

    Parameters
    ----------
    tasks : sequence of Task
        One or more tasks; each is simulated on its own.
    weights : sequence of float, optional
        One positive, finite weight per task; equal by default.  They are *relative*:
        normalised to sum to 1, so ``(0.7, 0.3)`` and ``(7, 3)`` mean the same.

    A result of the cycle (a cost, an energy) is Σ wᵢ xᵢ over the tasks' own results
    (:meth:`combine`), e.g. the expected loss per task run when task i is run a share
    wᵢ of the time.
    """

    tasks: tuple[Task, ...]
    weights: tuple[float, ...] | None = None

    def __post_init__(self) -> None:
        tasks = tuple(self.tasks)
        if not tasks:
            raise ValueError("DutyCycle.tasks is empty")
        weights = (1.0,) * len(tasks) if self.weights is None else tuple(self.weights)
        if len(weights) != len(tasks):
            raise ValueError(f"DutyCycle needs {len(tasks)} weights, got {len(weights)}")
        for i, w in enumerate(weights):
            if isinstance(w, bool) or not (isinstance(w, int | float) and 0 < w < math.inf):
                raise ValueError(f"DutyCycle.weights[{i}] must be positive and finite, got {w!r}")
        total = math.fsum(weights)
        object.__setattr__(self, "tasks", tasks)
        object.__setattr__(self, "weights", tuple(float(w) / total for w in weights))

    def combine(self, results: Sequence[Any]) -> Any:
        """Σ wᵢ xᵢ of per-task results, in the order of `tasks`.

        A result is a number, None (unknown: the sum is None too) or a mapping of such
        (e.g. an energy dict ``{"heat_J": …, "total_J": …}``; nested mappings combine
        key by key and must share their keys).
        """
        if len(results) != len(self.tasks):
            raise ValueError(f"combine needs {len(self.tasks)} results, got {len(results)}")
        return _weighted(results, self.weights or ())


def _weighted(results: Sequence[Any], weights: Sequence[float]) -> Any:
    first = results[0]
    if isinstance(first, Mapping):
        keys = list(first)
        for r in results:
            if not isinstance(r, Mapping) or list(r) != keys:
                raise ValueError(f"results must share their keys {keys}, got {r!r}")
        return {k: _weighted([r[k] for r in results], weights) for k in keys}
    if any(r is None for r in results):
        return None
    if any(isinstance(r, bool) or not isinstance(r, int | float) for r in results):
        raise ValueError(f"results must be numbers, None or mappings, got {results!r}")
    return math.fsum(w * float(r) for w, r in zip(weights, results, strict=True))
