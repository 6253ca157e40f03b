"""Feasibility: one definition of every limit check, read by every caller.

A design is feasible when its simulation did not diverge and every check that counts
passes.  The checks of today, per motor over the steady window (SPEC-NOTES):

* ``torque``: peak |τ_m| within the stall torque (Sec. 4.1.1);
* ``speed``: peak |ω_m| within the no-load speed (Sec. 4.1.1), replaced by
* ``envelope``: every sample inside the voltage-limited speed–torque envelope, with
  ``Physics(voltage_envelope=True)`` (:func:`jointlab.models.physics.envelope_margin`);
* ``thermal``: peak winding temperature within the catalogue's limit, with
  ``Physics(thermal=True)``;

and, per joint, ``mass``: the actuator's mass within a mass budget, where one is given.

Each check is computed once for a whole batch (:class:`CheckArrays`, vectorised) and read
per case as a :class:`FeasibilityReport` of :class:`Check` records: name, subject (a motor
or an actuator), whether it ran, whether it passed, its signed margin (positive = within
the limit) with its unit, and a message (the violation, or why it was skipped).  Every
limit is compared with the same relative slack, :data:`FEASIBILITY_TOLERANCE`.  A
selection over many candidates reads only the violations, for the whole batch at once
(:func:`batch_violations`: one pass per check, only the failed cells formatted, with the
messages a report gives).  The motor and gearbox data the checks read is a
:class:`~jointlab.sim.drive_table.DriveTable`.

Adding a check is one function ``(batch, limits) -> CheckArrays`` appended to
:data:`CHECKS`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from jointlab.models.physics import (
    REFERENCE_TEMPERATURE,
    rated_winding_temperature,
    steady_winding_temperature,
)
from jointlab.sim.drive_table import DriveTable as DriveTable

if TYPE_CHECKING:
    from jointlab.sim.results import BatchResult

FEASIBILITY_TOLERANCE = 1e-9
"""Relative slack of every limit check: a value passes if it is within
limit + FEASIBILITY_TOLERANCE × scale, the scale being the limit itself (stall torque,
no-load speed, mass budget), the no-load speed for the envelope's speed margin and the
allowed rise above ambient for the winding temperature.  It absorbs rounding only."""


def within(value, limit, scale=None) -> np.ndarray:
    """True where `value` ≤ `limit` + :data:`FEASIBILITY_TOLERANCE` × |`scale`|.

    Parameters
    ----------
    value, limit : float or ndarray
        The quantity and its limit, in one unit.
    scale : float or ndarray, optional
        Size the tolerance is relative to; the limit by default.

    NaN compares as outside (a diverged candidate has no peaks).
    """
    value = np.asarray(value, dtype=float)
    limit = np.asarray(limit, dtype=float)
    scale = limit if scale is None else np.asarray(scale, dtype=float)
    return np.asarray(value <= limit + FEASIBILITY_TOLERANCE * np.abs(scale))


@dataclass(frozen=True)
class Limits:
    """Limits a caller adds to those of the catalogue (e.g. a selection's mass budget).

    Parameters
    ----------
    mass_budget : float or None
        Largest actuator mass per joint; None for no mass check. [kg]
    """

    mass_budget: float | None = None


@dataclass(frozen=True)
class Check:
    """One limit check of one motor or actuator of one case.

    Attributes
    ----------
    name : str
        Which check: "torque", "speed", "envelope", "thermal" or "mass".
    subject : str
        The motor ("dd", "qdd", "sea"; "qdd2" on a multi-joint robot) or the actuator
        ("actuator"; "actuator2" ...) it is about.
    ran : bool
        False where it was skipped: the physics option is off, the catalogue lacks the
        data, no budget was given, another check replaces it, or the run diverged.
    passed : bool
        Whether it counts as within.  A skipped check passes, except for missing thermal
        data under ``Physics(missing="fail")`` and a diverged run.
    margin : float or None
        Limit minus value, positive = within [`unit`]; None where not measured.
    unit : str
        Unit of `margin`, `value` and `limit`.
    value, limit : float or None
        The measured quantity and its limit [`unit`]; None where not measured.
    message : str
        The violation when it failed, the reason when it was skipped, else a one-line
        statement of the comparison.
    """

    name: str
    subject: str
    ran: bool
    passed: bool
    margin: float | None
    unit: str
    value: float | None
    limit: float | None
    message: str

    @property
    def skipped_reason(self) -> str:
        """Why the check did not run ("" when it ran)."""
        return "" if self.ran else self.message

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of one check."""
        return {
            "name": self.name,
            "subject": self.subject,
            "ran": self.ran,
            "passed": self.passed,
            "margin": self.margin,
            "unit": self.unit,
            "value": self.value,
            "limit": self.limit,
            "message": self.message,
        }


Formatter = Callable[[str, float, float, float], str]
"""(subject, value, limit, margin) -> the violation message of a failed check."""


@dataclass(frozen=True, eq=False)
class CheckArrays:
    """One check over a batch: arrays of shape (batch, n_subjects).

    Attributes
    ----------
    name, unit : str
        As in :class:`Check`.
    subjects : tuple of str
        The motors or actuators, one per column.
    value, limit, margin : ndarray
        Measured quantity, its limit, and limit − value [`unit`]; NaN where unmeasured.
    within : ndarray of bool
        The comparison itself (:func:`within`), whether or not the check counts.
    ran : ndarray of bool
        Where the check counts.
    passed : ndarray of bool
        ``within`` where it ran, else what a skip means (see :class:`Check`).
    reason : ndarray of str
        Why it did not run, where it did not.
    violation : Formatter
        Message of a failed cell.
    """

    name: str
    unit: str
    subjects: tuple[str, ...]
    value: np.ndarray
    limit: np.ndarray
    margin: np.ndarray
    within: np.ndarray
    ran: np.ndarray
    passed: np.ndarray
    reason: np.ndarray
    violation: Formatter
    labels: np.ndarray | None = None

    def record(self, index: int, column: int) -> Check:
        """The :class:`Check` of case `index`, subject `column`."""
        subject = self.subjects[column]
        cell = (index, column)
        raw = float(self.value[cell]), float(self.limit[cell]), float(self.margin[cell])
        ran, passed = bool(self.ran[cell]), bool(self.passed[cell])
        label = None if self.labels is None else self.labels[cell]
        message = self._message(subject, ran, passed, *raw, label, self.reason[cell])
        value, limit, margin = (_num(x) for x in raw)
        return Check(self.name, subject, ran, passed, margin, self.unit, value, limit, message)

    def messages(self, index: np.ndarray, column: np.ndarray) -> list[str]:
        """The :attr:`Check.message` of each cell (`index`, `column`), the cells
        gathered from the arrays at once (:func:`batch_violations`); each one is the
        message :meth:`record` gives it."""
        cells = (np.asarray(index, dtype=np.intp), np.asarray(column, dtype=np.intp))
        arrays = (self.ran, self.passed, self.value, self.limit, self.margin)
        ran, passed, value, limit, margin = (a[cells].tolist() for a in arrays)
        labels = [None] * len(ran) if self.labels is None else self.labels[cells].tolist()
        reasons = self.reason[cells].tolist()
        return [
            self._message(self.subjects[m], *cell)
            for m, *cell in zip(
                cells[1].tolist(), ran, passed, value, limit, margin, labels, reasons, strict=True
            )
        ]

    def _message(
        self,
        subject: str,
        ran: bool,
        passed: bool,
        value: float,
        limit: float,
        margin: float,
        label: Any,
        reason: Any,
    ) -> str:
        """The one definition of a cell's message: the reason where the check did not
        run, the violation where it failed, else the comparison."""
        if not ran:
            return str(reason)
        if not passed:
            v, lim, mar = (0.0 if math.isnan(x) else x for x in (value, limit, margin))
            message = self.violation(subject, v, lim, mar)
            return message if label is None else message.replace("{limit}", str(label))
        return f"{subject} {self.name}: {_num(value):.6g} within {_num(limit):.6g} {self.unit}"


def _num(value: float) -> float | None:
    value = float(value)
    return value if np.isfinite(value) else None


def _arrays(
    batch: BatchResult,
    name: str,
    unit: str,
    subjects: Sequence[str],
    value,
    limit,
    *,
    margin=None,
    passes=None,
    ran=True,
    skip_passes=True,
    reason="",
    violation: Formatter,
    labels=None,
) -> CheckArrays:
    """Assemble a check: `passes` (default :func:`within` of value and limit) counts
    where `ran`; a diverged case runs nothing and passes nothing."""
    shape = (len(batch), len(subjects))
    value = np.broadcast_to(np.asarray(value, dtype=float), shape)
    limit = np.broadcast_to(np.asarray(limit, dtype=float), shape)
    with np.errstate(invalid="ignore"):  # inf − inf (a runaway against no limit): NaN
        margin = limit - value if margin is None else np.broadcast_to(margin, shape)
    inside = within(value, limit) if passes is None else np.broadcast_to(passes, shape)
    ok = batch.ok[:, None]
    ran_arr = np.broadcast_to(np.asarray(ran, dtype=bool), shape) & ok
    skip = np.broadcast_to(np.asarray(skip_passes, dtype=bool), shape)
    passed = np.where(ran_arr, inside, skip & ok)
    reasons = np.broadcast_to(np.asarray(reason, dtype=object), shape)
    diverged = "not run: the simulation diverged"
    reasons = np.where(ok, reasons, diverged)
    return CheckArrays(
        name=name,
        unit=unit,
        subjects=tuple(subjects),
        value=value,
        limit=limit,
        margin=margin,
        within=np.asarray(inside, dtype=bool),
        ran=ran_arr,
        passed=np.asarray(passed, dtype=bool),
        reason=reasons,
        violation=violation,
        labels=None if labels is None else np.broadcast_to(np.asarray(labels, object), shape),
    )


def torque_check(batch: BatchResult, limits: Limits) -> CheckArrays:
    """Peak motor torque over the steady window within the intermittent torque where
    the catalogue gives one (finite), else within the stall torque. [N·m]"""
    given = np.isfinite(batch.drives.intermittent_torque)
    return _arrays(
        batch,
        "torque",
        "N·m",
        batch.motor_names,
        batch.peak_torque,
        np.where(given, batch.drives.intermittent_torque, batch.stall_torque),
        violation=_torque_violation,
        labels=np.where(given, "intermittent", "stall"),
    )


def speed_check(batch: BatchResult, limits: Limits) -> CheckArrays:
    """Peak motor speed over the steady window within the no-load speed; replaced by
    the voltage envelope under ``Physics(voltage_envelope=True)``. [rad/s]"""
    replaced = batch.physics.voltage_envelope
    return _arrays(
        batch,
        "speed",
        "rad/s",
        batch.motor_names,
        batch.peak_speed,
        batch.no_load_speed,
        ran=not replaced,
        reason="replaced by the voltage envelope (Physics.voltage_envelope)" if replaced else "",
        violation=_speed_violation,
    )


def _missing(limit: np.ndarray, field: str, part: str = "motor") -> tuple[np.ndarray, np.ndarray]:
    """Where a limit counts (finite), and why it does not elsewhere: "not given"
    (NaN) or "no limit" (inf), the two readings MGDB keeps apart."""
    known = np.isfinite(limit)
    reason = np.where(
        np.isnan(limit),
        f"not given: {part} has no {field} in the catalogue",
        np.where(known, "", f"no limit: {part} {field} is Inf in the catalogue"),
    )
    return known, reason


def continuous_torque_check(batch: BatchResult, limits: Limits) -> CheckArrays:
    """RMS motor torque over the steady window within the continuous rating k_t I_nom
    (SPEC-NOTES). [N·m]"""
    limit = batch.drives.continuous_torque
    known, reason = _missing(limit, "nominal_current")
    return _arrays(
        batch,
        "continuous_torque",
        "N·m",
        batch.motor_names,
        batch.rms_torque("steady"),
        limit,
        ran=known,
        reason=reason,
        violation=_continuous_violation,
    )


def gearbox_continuous_check(batch: BatchResult, limits: Limits) -> CheckArrays:
    """RMS of the torque the motor puts through the gearbox, n |τ_m|, within its
    max_continuous_torque (n τ_m: before rotor inertia and friction, so an upper bound
    on the output torque of a driving gearbox). [N·m]"""
    t = batch.drives
    known, reason = _missing(t.gear_continuous_torque, "max_continuous_torque", "gearbox")
    reason = np.where(t.has_gearbox, reason, "no gearbox")
    return _arrays(
        batch,
        "gearbox_continuous_torque",
        "N·m",
        batch.motor_names,
        t.ratio * batch.rms_torque("steady"),
        t.gear_continuous_torque,
        ran=known & t.has_gearbox,
        reason=reason,
        violation=_gear_rms_violation,
    )


def gearbox_peak_check(batch: BatchResult, limits: Limits) -> CheckArrays:
    """Peak n |τ_m| over the steady window within the gearbox's max_intermittent_torque.
    [N·m]"""
    t = batch.drives
    known, reason = _missing(t.gear_intermittent_torque, "max_intermittent_torque", "gearbox")
    reason = np.where(t.has_gearbox, reason, "no gearbox")
    return _arrays(
        batch,
        "gearbox_peak_torque",
        "N·m",
        batch.motor_names,
        t.ratio * batch.peak_torque,
        t.gear_intermittent_torque,
        ran=known & t.has_gearbox,
        reason=reason,
        violation=_gear_peak_violation,
    )


def intermittent_speed_check(batch: BatchResult, limits: Limits) -> CheckArrays:
    """Peak |ω_m| over the steady window within the motor's max_intermittent_speed
    (a mechanical limit: it runs under the voltage envelope too). [rad/s]"""
    limit = batch.drives.intermittent_speed
    known, reason = _missing(limit, "max_intermittent_speed")
    return _arrays(
        batch,
        "intermittent_speed",
        "rad/s",
        batch.motor_names,
        batch.peak_speed,
        limit,
        ran=known,
        reason=reason,
        violation=_int_speed_violation,
    )


def continuous_speed_check(batch: BatchResult, limits: Limits) -> CheckArrays:
    """RMS ω_m over the steady window (:meth:`BatchResult.rms_speed`) within the
    motor's max_continuous_speed. [rad/s]"""
    limit = batch.drives.continuous_speed
    known, reason = _missing(limit, "max_continuous_speed")
    rms = batch.rms_speed("steady")
    measurable = ~np.isnan(rms) | ~batch.ok[:, None]
    reason = np.where(
        known & ~measurable, "not measured: zero viscous friction, so no RMS speed", reason
    )
    return _arrays(
        batch,
        "continuous_speed",
        "rad/s",
        batch.motor_names,
        rms,
        limit,
        ran=known & measurable,
        reason=reason,
        violation=_cont_speed_violation,
    )


def envelope_check(batch: BatchResult, limits: Limits) -> CheckArrays:
    """Every steady-window sample inside the voltage-limited speed–torque envelope
    (``Physics(voltage_envelope=True)``): the smallest speed margin ≥ 0. [rad/s]"""
    names = batch.motor_names
    if batch.envelope_margin is None:
        nan = np.full((len(batch), len(names)), np.nan)
        return _arrays(
            batch,
            "envelope",
            "rad/s",
            names,
            nan,
            nan,
            ran=False,
            reason="Physics.voltage_envelope is off",
            violation=_no_violation,
        )
    margin = batch.envelope_margin
    return _arrays(
        batch,
        "envelope",
        "rad/s",
        names,
        -margin,  # value: speed beyond the envelope, limit 0
        np.zeros_like(margin),
        margin=margin,
        passes=within(-margin, 0.0, batch.no_load_speed),
        violation=_envelope_violation,
    )


def thermal_check(batch: BatchResult, limits: Limits) -> CheckArrays:
    """Peak winding temperature within the catalogue's maximum
    (``Physics(thermal=True)``); a motor without thermal data is skipped under
    ``Physics(missing="skip")`` and fails under ``"fail"``. [°C]"""
    names = batch.motor_names
    ph = batch.physics
    rth = batch.thermal_resistance
    if batch.peak_temperature is None or batch.max_temperature is None or rth is None:
        nan = np.full((len(batch), len(names)), np.nan)
        return _arrays(
            batch,
            "thermal",
            "°C",
            names,
            nan,
            nan,
            ran=False,
            reason="Physics.thermal is off",
            violation=_no_violation,
        )
    peak, top = batch.peak_temperature, batch.max_temperature
    known = np.isfinite(top) & np.isfinite(rth)
    known = known & (np.isfinite(peak) | ~batch.ok[:, None])
    verdict = "design failed" if ph.missing == "fail" else "check skipped"
    reason = (
        f"thermal {verdict}: the catalogue gives no thermal_resistance_K_W, "
        "thermal_time_constant_s and max_winding_temperature_C"
    )
    return _arrays(
        batch,
        "thermal",
        "°C",
        names,
        peak,
        top,
        passes=within(peak, top, top - ph.ambient_temperature),
        ran=known,
        skip_passes=ph.missing == "skip",
        reason=np.where(known, "", reason),
        violation=_thermal_violation,
    )


def winding_check(batch: BatchResult, limits: Limits) -> CheckArrays:
    """Two-node steady winding temperature within the limit derived from I_nom
    (``Physics(thermal=True)``; motors with R_th1, R_th2 and I_nom). [°C]

    MGDB has no thermal time constants and no winding limit, so the check is the steady
    state of the mean heat power over the steady window, with R rising with temperature
    (:func:`~jointlab.models.physics.steady_winding_temperature`), against
    :func:`~jointlab.models.physics.rated_winding_temperature`: at 25 °C ambient it
    passes exactly when the RMS current is within I_nom.
    """
    names = batch.motor_names
    ph = batch.physics
    t = batch.drives
    nan = np.full((len(batch), len(names)), np.nan)
    if not ph.thermal:
        return _arrays(
            batch,
            "winding",
            "°C",
            names,
            nan,
            nan,
            ran=False,
            reason="Physics.thermal is off",
            violation=_no_violation,
        )
    rth = t.thermal_resistance
    i_nom = t.nominal_current
    known = np.isfinite(rth) & np.isfinite(i_nom)
    reason = np.where(
        np.isnan(rth),
        "not given: motor has no thermal_resistance_winding_housing (Rth1) in the catalogue",
        np.where(
            np.isnan(i_nom),
            "not given: motor has no nominal_current in the catalogue",
            np.where(known, "", "no limit: motor nominal_current is Inf in the catalogue"),
        ),
    )
    top = np.where(known, rated_winding_temperature(i_nom, t.resistance, rth), np.nan)
    power = batch.heat("steady") / batch._duration("steady")
    value = np.where(known, steady_winding_temperature(power, rth, ph.ambient_temperature), np.nan)
    return _arrays(
        batch,
        "winding",
        "°C",
        names,
        value,
        top,
        passes=within(value, top, top - REFERENCE_TEMPERATURE),
        ran=known,
        reason=reason,
        violation=_winding_violation,
    )


def mass_check(batch: BatchResult, limits: Limits) -> CheckArrays:
    """Each joint's actuator mass within ``limits.mass_budget``, where given. [kg]"""
    nj = len(batch.cases[0].joints)
    subjects = ("actuator",) if nj == 1 else tuple(f"actuator{j + 1}" for j in range(nj))
    mass = np.array([[j.actuator.mass for j in case.joints] for case in batch.cases], float)
    budget = limits.mass_budget
    return _arrays(
        batch,
        "mass",
        "kg",
        subjects,
        mass,
        np.nan if budget is None else budget,
        ran=budget is not None,
        reason="no mass budget given" if budget is None else "",
        violation=_mass_violation,
    )


# violation messages (module functions, so that check arrays pickle)
def _torque_violation(subject: str, value: float, limit: float, margin: float) -> str:
    return f"{subject} torque: peak {value:.3f} N·m > {{limit}} {limit:.3f} N·m"


def _continuous_violation(subject: str, value: float, limit: float, margin: float) -> str:
    return f"{subject} continuous torque: RMS {value:.3f} N·m > k_t I_nom {limit:.3f} N·m"


def _gear_rms_violation(subject: str, value: float, limit: float, margin: float) -> str:
    return (
        f"{subject} gearbox continuous torque: RMS n τ_m {value:.3f} N·m > "
        f"max_cont_torque {limit:.3f} N·m"
    )


def _gear_peak_violation(subject: str, value: float, limit: float, margin: float) -> str:
    return (
        f"{subject} gearbox peak torque: peak n τ_m {value:.3f} N·m > "
        f"max_int_torque {limit:.3f} N·m"
    )


def _int_speed_violation(subject: str, value: float, limit: float, margin: float) -> str:
    return f"{subject} intermittent speed: peak {value:.1f} rad/s > limit {limit:.1f} rad/s"


def _cont_speed_violation(subject: str, value: float, limit: float, margin: float) -> str:
    return f"{subject} continuous speed: RMS {value:.1f} rad/s > limit {limit:.1f} rad/s"


def _winding_violation(subject: str, value: float, limit: float, margin: float) -> str:
    if not np.isfinite(value):
        return f"{subject} winding: thermal runaway (α_Cu R_th P ≥ 1), limit {limit:.1f} °C"
    return f"{subject} winding: steady {value:.1f} °C > limit from I_nom {limit:.1f} °C"


def _speed_violation(subject: str, value: float, limit: float, margin: float) -> str:
    return f"{subject} speed: peak {value:.1f} rad/s > no-load {limit:.1f} rad/s"


def _envelope_violation(subject: str, value: float, limit: float, margin: float) -> str:
    return f"{subject} envelope: {-margin:.1f} rad/s beyond the voltage-limited speed"


def _thermal_violation(subject: str, value: float, limit: float, margin: float) -> str:
    return f"{subject} thermal: peak winding {value:.1f} °C > limit {limit:.1f} °C"


def _mass_violation(subject: str, value: float, limit: float, margin: float) -> str:
    prefix = "mass" if subject == "actuator" else f"{subject} mass"
    return f"{prefix}: {value:.4f} kg > limit {limit:.4f} kg"


def _no_violation(subject: str, value: float, limit: float, margin: float) -> str:
    return f"{subject}: not checked"


CHECKS: tuple[Callable[[BatchResult, Limits], CheckArrays], ...] = (
    torque_check,
    continuous_torque_check,
    gearbox_continuous_check,
    gearbox_peak_check,
    speed_check,
    intermittent_speed_check,
    continuous_speed_check,
    envelope_check,
    thermal_check,
    winding_check,
    mass_check,
)
"""Every check, in report order.  A new check is a function ``(batch, limits) ->
CheckArrays`` added here; the report, ``feasible`` and the selections pick it up."""


def batch_checks(batch: BatchResult, limits: Limits | None = None) -> tuple[CheckArrays, ...]:
    """Every check of :data:`CHECKS` over a batch."""
    limits = limits or Limits()
    return tuple(check(batch, limits) for check in CHECKS)


def batch_feasible(checks: Sequence[CheckArrays], ok: np.ndarray) -> np.ndarray:
    """Per case: not diverged and every check passed. Shape (batch,)."""
    out = np.asarray(ok, dtype=bool).copy()
    for c in checks:
        out &= c.passed.all(axis=1)
    return out


def diverged_violation(message: str) -> str:
    """The one violation of a diverged run (:attr:`FeasibilityReport.violations`)."""
    return f"diverged: {message}"


def batch_violations(
    checks: Sequence[CheckArrays], status: np.ndarray, message: np.ndarray
) -> list[list[str]]:
    """Per case, its :attr:`FeasibilityReport.violations`, without building the reports.

    One pass per check over the batch finds the failed cells; only those are formatted
    (:meth:`CheckArrays.message`, the report's own messages), in the report's order:
    :data:`CHECKS` order, then subject order.  A diverged case has the one divergence.

    Parameters
    ----------
    checks : sequence of CheckArrays
        The batch's checks (:meth:`BatchResult.checks`).
    status, message : ndarray
        Per case, "ok" or "diverged", and why it diverged.
    """
    ok = np.asarray(status) == "ok"
    out: list[list[str]] = [[] for _ in range(len(ok))]
    for c in checks:
        index, column = np.nonzero(~c.passed & ok[:, None])
        for i, text in zip(index.tolist(), c.messages(index, column), strict=True):
            out[i].append(text)
    for i in np.flatnonzero(~ok).tolist():
        out[i].append(diverged_violation(str(message[i])))
    return out


@dataclass(frozen=True)
class FeasibilityReport:
    """Every limit check of one simulated case (:meth:`BatchResult.feasibility`).

    Attributes
    ----------
    status : str
        "ok" or "diverged".
    status_message : str
        Why the run diverged ("" when it did not).
    checks : tuple of Check
        In :data:`CHECKS` order; per check, its subjects in motor (or joint) order.
    """

    status: str
    status_message: str
    checks: tuple[Check, ...]

    @classmethod
    def from_arrays(
        cls, checks: Sequence[CheckArrays], index: int, status: str, message: str
    ) -> FeasibilityReport:
        """The report of case `index` from the batch's check arrays."""
        records = tuple(c.record(index, m) for c in checks for m in range(len(c.subjects)))
        return cls(status, message if status != "ok" else "", records)

    @property
    def feasible(self) -> bool:
        """Not diverged, and every check passed."""
        return self.status == "ok" and all(c.passed for c in self.checks)

    @property
    def violations(self) -> list[str]:
        """One message per failed check; only the divergence where the run diverged."""
        if self.status != "ok":
            return [diverged_violation(self.status_message)]
        return [c.message for c in self.checks if not c.passed]

    @property
    def failed(self) -> tuple[Check, ...]:
        """The checks that did not pass."""
        return tuple(c for c in self.checks if not c.passed)

    @property
    def skipped(self) -> tuple[Check, ...]:
        """The checks that did not run, each with its reason in ``message``."""
        return tuple(c for c in self.checks if not c.ran)

    def check(self, name: str, subject: str) -> Check:
        """The check `name` of `subject`, or a KeyError listing those there are."""
        for c in self.checks:
            if c.name == name and c.subject == subject:
                return c
        have = sorted({(c.name, c.subject) for c in self.checks})
        raise KeyError(f"no check {name!r} of {subject!r}; the report has {have}")

    def subject_feasible(self, subject: str) -> bool:
        """Not diverged, and every check of this motor (or actuator) passed."""
        return self.status == "ok" and all(c.passed for c in self.checks if c.subject == subject)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of the report."""
        return {
            "feasible": self.feasible,
            "status": self.status,
            "violations": self.violations,
            "checks": [c.to_dict() for c in self.checks],
        }
