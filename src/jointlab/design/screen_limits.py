"""The screen's estimates and proofs against the real limits of the feasibility report.

The closed loop's :class:`~jointlab.sim.feasibility.FeasibilityReport` checks, per motor
over the steady window, the peak torque (intermittent, else stall), the continuous
torque (RMS τ_m ≤ k_t I_nom), the gearbox's continuous and peak output torque (RMS and
peak n τ_m), the no-load, intermittent and continuous (RMS) speeds and, with
``Physics(thermal=True)``, the winding temperature.  The screen holds its periodic
steady state against the *same* checks: it runs the functions of
:data:`jointlab.sim.feasibility.CHECKS` themselves on a :class:`ScreenedBatch`, a
stand-in for the closed loop's :class:`~jointlab.sim.results.BatchResult` that carries
the screen's peaks and RMS values instead of simulated ones.  So every limit, its
source (``DriveTable.continuous_torque`` = k_t I_nom, the gearhead's ratings, the speed
ratings) and its skipping (NaN: not given; Inf: no limit) is feasibility.py's, not a
copy.  The mass check is the screen's own (``mass_limit``); the voltage envelope and
the thermal transient are not estimated (they do not run under the selections' default
physics).

Three readings of one candidate:

* **estimate**: the harmonic balance's peaks (:meth:`Periodic.peak
  <jointlab.design.screen.Periodic.peak>`) and RMS values (the mean square over the
  checks' steady window, :func:`window_mean_square`).  *Estimated feasible*: every
  check passes (read only where nothing is proven);
* **borderline**: every check passes with the estimates divided by
  1 + :data:`~jointlab.design.screen.ESTIMATE_SLACK`;
* **bound** (proof): lower bounds on the peaks (:func:`peak_bound`)
  and on the RMS values (:func:`rms_bound`), each scaled by :func:`window_factors` and
  divided by 1 + :data:`BOUND_SLACK`.  *Proven infeasible*: a check that runs fails
  on them.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, fields
from types import SimpleNamespace
from typing import TYPE_CHECKING, cast

import numpy as np

from jointlab.components.actuators import Drive
from jointlab.models.physics import Physics
from jointlab.sim.feasibility import CHECKS, CheckArrays, DriveTable, Limits, mass_check

if TYPE_CHECKING:
    from jointlab.sim.results import BatchResult

BOUND_SLACK = 0.05
"""Relative slack of the proofs: a lower bound proves a check failed only once it
exceeds the limit by this much.  The bounds hold for the periodic steady state; the
closed loop's steady window also holds what is left of the start-up transient, and its
peaks are read on the output grid (1 ms) rather than over continuous time.  Both can put
the closed loop's figure slightly below the steady state's; this slack covers them
(``tests/test_screen.py`` checks on random Maxon pairs that nothing proven infeasible is
feasible in the closed loop)."""


def peak_bound(
    response: tuple[np.ndarray, np.ndarray], amplitude: float, gravity_stiffness: float
) -> np.ndarray:
    """Provable lower bound on max|y| of a periodic steady state (module docstring).

    Parameters
    ----------
    response : (a, b)
        The signal's response to the reference and to the gravity moment; column 1 is
        the fundamental.
    amplitude : float
        Amplitude A of the sinusoidal reference. [rad]
    gravity_stiffness : float
        k of the gravity moment. [N·m/rad]

    Returns
    -------
    ndarray
        ``(π/4) max(0, |a₁| A − |b₁| (4/π) k)`` per candidate, in the signal's unit.
    """
    a, b = response
    fundamental = np.abs(a[:, 1]) * abs(amplitude) - np.abs(b[:, 1]) * (4 / math.pi) * abs(
        gravity_stiffness
    )
    return (math.pi / 4) * np.maximum(fundamental, 0.0)


def period_bounds(motion, reference_h, samples: int, amplitude: float, k_g: float):
    """Lower bounds on the peak and RMS motor torque and speed over one period of the
    steady state (:func:`peak_bound`, :func:`rms_bound`), in the order of
    :data:`jointlab.design.screen.SIGNALS`."""
    torque, speed = motion["motor_torque"], motion["motor_speed"]
    return (
        peak_bound(torque, amplitude, k_g),
        peak_bound(speed, amplitude, k_g),
        rms_bound(torque, reference_h, samples, k_g),
        rms_bound(speed, reference_h, samples, k_g),
    )


def rms_bound(
    response: tuple[np.ndarray, np.ndarray],
    reference_h: np.ndarray,
    samples: int,
    gravity_stiffness: float,
) -> np.ndarray:
    """Provable lower bound on the RMS over one period of a periodic steady state.

    By Parseval the mean square over a period is y₀² + Σ_h c_h²/2 (c_h the amplitude of
    harmonic h), so it is at least y₀² + c₁²/2: a periodic signal's RMS is never below
    that of a subset of its harmonics.  Each of y₀ and c₁ is bounded from below as in
    :func:`peak_bound`: Y_h = a_h R_h + b_h G_h, and the gravity
    moment k cos q has ``|G₀| ≤ k`` (its mean) and fundamental amplitude ≤ (4/π) k (it
    is bounded by k), whatever the motion.  So::

        |y₀| ≥ max(0, |a₀ r₀| − |b₀| k),   c₁ ≥ max(0, |a₁| r₁ − |b₁| (4/π) k),

    r₀ and r₁ the reference's mean and fundamental amplitude.

    Parameters
    ----------
    response : (a, b)
        The signal's responses to the reference (columns 0, 1 at least) and to the
        gravity moment (all harmonics).
    reference_h : ndarray
        rfft of the reference over one period.
    samples : int
        Samples per period of `reference_h`.
    gravity_stiffness : float
        k of the gravity moment. [N·m/rad]

    Returns
    -------
    ndarray
        ``sqrt(y₀² + c₁²/2)`` per candidate, in the signal's unit.
    """
    a, b = response
    k = abs(gravity_stiffness)
    r0 = abs(reference_h[0]) / samples
    r1 = 2.0 * abs(reference_h[1]) / samples
    mean = np.maximum(np.abs(a[:, 0]) * r0 - np.abs(b[:, 0]) * k, 0.0)
    first = np.maximum(np.abs(a[:, 1]) * r1 - np.abs(b[:, 1]) * (4 / math.pi) * k, 0.0)
    return np.sqrt(mean**2 + first**2 / 2)


def mean_square(harmonics: np.ndarray, samples: int) -> np.ndarray:
    """Mean of x² over a period from its first rfft harmonics (Parseval), per row.

    Harmonics beyond those given are zero; the Nyquist one, if given, counts once.
    """
    power = np.abs(harmonics) ** 2
    weight = np.full(harmonics.shape[1], 2.0)
    weight[0] = 1.0
    if harmonics.shape[1] == samples // 2 + 1:
        weight[-1] = 1.0
    return power @ weight / samples**2


def window_mean_square(
    harmonics: np.ndarray, samples: int, frequency_hz: float, start: float, stop: float
) -> np.ndarray:
    """Mean of y² over [start, stop] of the periodic signal with these rfft harmonics.

    The window need not hold a whole number of periods (if it does, this is the
    period's mean square, Parseval's on the samples).  Otherwise y² has harmonics up to twice
    y's, so it is sampled on a grid 4× finer (exact), and its harmonics Z_h integrate in
    closed form: ∫ y² dt = Z₀ (t₁ − t₀) + 2 Re Σ_h Z_h (e^{jhωt₁} − e^{jhωt₀}) / (jhω).

    Parameters
    ----------
    harmonics : ndarray
        rfft of y over one period on `samples` points, shape (candidates, columns).
    samples : int
        Samples per period of `harmonics`.
    frequency_hz : float
        1 / period. [Hz]
    start, stop : float
        The window, in the time of the periodic state (t = 0 at the reference's). [s]

    Returns
    -------
    ndarray
        Mean square per candidate, in the signal's unit squared.
    """
    span = stop - start
    periods = span * frequency_hz
    if round(periods) >= 1 and abs(periods - round(periods)) <= 1e-9 * periods:
        return mean_square(harmonics, samples)  # whole periods: Parseval on one period
    fine = 4 * samples
    h = harmonics * (fine / samples)
    if harmonics.shape[1] == samples // 2 + 1:  # the Nyquist term: cos, one of ±
        h[:, -1] *= 0.5
    y = np.fft.irfft(h, n=fine, axis=1)
    z = np.fft.rfft(y**2, axis=1) / fine
    if span <= 0:
        return z[:, 0].real
    w = 2 * math.pi * frequency_hz * np.arange(1, z.shape[1])
    kernel = (np.exp(1j * w * stop) - np.exp(1j * w * start)) / (1j * w)
    weight = np.full(len(w), 2.0)
    weight[-1] = 1.0  # the Nyquist term of the fine grid counts once
    integral = z[:, 0].real * span + (z[:, 1:] * (weight * kernel)).real.sum(axis=1)
    return integral / span


def window_factors(window_s: float, period_s: float) -> tuple[float, float]:
    """What a periodic steady state's period bounds say about the steady window. [-]

    The window of length T_w holds m = ⌊T_w / P⌋ whole periods.  Its peak is at least
    the peak over one of them (factor 1 if m ≥ 1, else 0: nothing is proven), and its
    mean square at least m P / T_w times the period's (the rest of the window adds a
    non-negative integral), so its RMS at least √(m P / T_w) times the period's.

    Returns
    -------
    (peak, rms) : float
        Factors on the period's peak and RMS lower bounds.
    """
    whole = math.floor(window_s / period_s + 1e-9) if period_s > 0 else 0
    if whole < 1:
        return 0.0, 0.0
    return 1.0, math.sqrt(min(1.0, whole * period_s / window_s))


def drive_table(drives: Sequence[Drive], repeat: int = 1) -> DriveTable:
    """feasibility's :class:`~jointlab.sim.feasibility.DriveTable` of single-motor
    candidates, each drive repeated `repeat` times in a row (the SEA's springs)."""
    table = DriveTable.of([SimpleNamespace(motors=(("motor", d),)) for d in drives])
    if repeat == 1:
        return table
    return DriveTable(
        **{f.name: np.repeat(getattr(table, f.name), repeat, axis=0) for f in fields(DriveTable)}
    )


class ScreenedBatch:
    """The part of :class:`~jointlab.sim.results.BatchResult` the checks read, filled
    with the screen's figures: one motor per candidate, shapes (candidates, 1).

    Parameters
    ----------
    drives : DriveTable
        The candidates' motor and gearbox data.
    stall_torque, no_load_speed : ndarray
        Per candidate. [N·m], [rad/s]
    peak_torque, peak_speed, rms_torque, rms_speed : ndarray
        The figures held against the limits. [N·m], [rad/s]
    ok : ndarray of bool
        Where the figures exist (a closed loop that did not diverge).
    physics : Physics
        The physics of the selection's cases (which checks run).
    """

    envelope_margin = None
    peak_temperature = None
    max_temperature = None
    thermal_resistance = None

    def __init__(
        self, drives: DriveTable, stall_torque, no_load_speed, peak_torque, peak_speed,
        rms_torque, rms_speed, ok, physics: Physics,
    ):  # fmt: skip
        self.drives = drives
        self.motor_names = ("motor",)
        self.stall_torque = np.asarray(stall_torque, float)[:, None]
        self.no_load_speed = np.asarray(no_load_speed, float)[:, None]
        self.peak_torque = np.asarray(peak_torque, float)[:, None]
        self.peak_speed = np.asarray(peak_speed, float)[:, None]
        self._rms_torque = np.asarray(rms_torque, float)[:, None]
        # as BatchResult.rms_speed: measured from the viscous friction, NaN where B = 0
        with np.errstate(invalid="ignore"):
            speed = np.asarray(rms_speed, float)[:, None]
            self._rms_speed = np.where(drives.damping > 0, speed, np.nan)
        self.ok = np.asarray(ok, dtype=bool)
        self.physics = physics

    def __len__(self) -> int:
        return len(self.ok)

    def rms_torque(self, window: str = "steady") -> np.ndarray:
        """RMS motor torque. [N·m]"""
        return self._rms_torque

    def rms_speed(self, window: str = "steady") -> np.ndarray:
        """RMS motor speed. [rad/s]"""
        return self._rms_speed

    def heat(self, window: str = "steady") -> np.ndarray:
        """Mean Joule power R τ²_rms / k_t² (over a window of length 1). [W]"""
        return self.drives.resistance * self._rms_torque**2 / self.drives.kt**2

    def _duration(self, window: str = "steady") -> float:
        return 1.0


JUDGE_CHUNK = 65536
"""Candidates held against the checks at once (each check builds string arrays of its
messages: memory ∝ chunk)."""
SIGNAL_KEYS = ("peak_torque", "peak_speed", "rms_torque", "rms_speed")
"""The figures held against the checks (:class:`ScreenedBatch`'s, in its order)."""


def run_checks(batch: ScreenedBatch) -> dict[str, CheckArrays]:
    """Every check of :data:`~jointlab.sim.feasibility.CHECKS` but the mass check (the
    screen's own), by name, over the screened batch."""
    out = {}
    for check in CHECKS:
        if check is mass_check:
            continue
        arrays = check(cast("BatchResult", batch), Limits())
        out[arrays.name] = arrays
    return out


def _fails(checks: dict[str, CheckArrays]) -> dict[str, np.ndarray]:
    """Per check, where it runs and its comparison fails, shape (candidates,)."""
    return {k: c.ran[:, 0] & ~c.within[:, 0] for k, c in checks.items()}


@dataclass(frozen=True)
class LimitVerdict:
    """The screen's reading of every check.

    Attributes
    ----------
    estimated_feasible, borderline, proven_infeasible : ndarray of bool
        Every check passes on the estimates; on the estimates less
        :data:`~jointlab.design.screen.ESTIMATE_SLACK`; a check fails on the bounds.
    failing, proving : dict of str to ndarray of bool
        Per check: where it fails on the estimate (read only where no check proves the
        candidate infeasible: False elsewhere), and where it fails on the bound.
    torque_limit : ndarray
        The torque check's limit (intermittent torque where given, else stall). [N·m]
    """

    estimated_feasible: np.ndarray
    borderline: np.ndarray
    proven_infeasible: np.ndarray
    failing: dict[str, np.ndarray]
    proving: dict[str, np.ndarray]
    torque_limit: np.ndarray


def judge(
    drives: DriveTable,
    stall_torque: np.ndarray,
    no_load_speed: np.ndarray,
    estimate: dict[str, np.ndarray],
    bound: dict[str, np.ndarray],
    *,
    stable: np.ndarray,
    converged: np.ndarray,
    slack: float,
    physics: Physics | None = None,
) -> LimitVerdict:
    """Hold the screen's estimates and bounds against every check.

    Parameters
    ----------
    drives : DriveTable
        The candidates (:func:`drive_table`).
    stall_torque, no_load_speed : ndarray
        Per candidate. [N·m], [rad/s]
    estimate, bound : dict
        ``peak_torque``, ``peak_speed``, ``rms_torque``, ``rms_speed`` per candidate;
        `bound` already scaled by :func:`window_factors` and :data:`BOUND_SLACK`.
    stable, converged : ndarray of bool
        The linear loop is stable; the harmonic balance converged.  Only a stable
        candidate is proven infeasible; only a stable, converged one is estimated.
    slack : float
        The borderline's relative slack on the estimates.
    physics : Physics, optional
        The selection's physics; default ``Physics()``, the selections' own.
    """
    physics = physics or Physics()
    fits = stable & converged

    def fails(rows: np.ndarray, values, ok, scale: float = 1.0, limit=None):
        """_fails of the checks over `rows`, in chunks (their messages are string
        arrays: memory ∝ chunk)."""
        out: dict[str, np.ndarray] = {}
        for start in range(0, len(rows), JUDGE_CHUNK):
            part = rows[start : start + JUDGE_CHUNK]
            peak_t, peak_w, rms_t, rms_w = (values[key][part] / scale for key in SIGNAL_KEYS)
            batch = ScreenedBatch(
                _rows(drives, part), stall_torque[part], no_load_speed[part],
                peak_t, peak_w, rms_t, rms_w, ok[part], physics,
            )  # fmt: skip
            checks = run_checks(batch)
            if limit is not None:
                limit[part] = checks["torque"].limit[:, 0]
            for name, where in _fails(checks).items():
                out.setdefault(name, np.zeros(len(rows), dtype=bool))[
                    start : start + len(part)
                ] = where
        return out

    count = len(stable)
    torque_limit = np.full(count, np.nan)
    proving = fails(np.arange(count), bound, stable, limit=torque_limit)
    proven = stable & np.any(list(proving.values()), axis=0)
    # the estimate is read only where it can matter: not proven infeasible
    open_rows = np.flatnonzero(~proven)
    failing = {name: np.zeros(count, dtype=bool) for name in proving}
    for name, where in fails(open_rows, estimate, fits).items():
        failing[name][open_rows] = where
    feasible = fits & ~proven & ~np.any(list(failing.values()), axis=0)
    maybe = np.flatnonzero(fits & ~feasible & ~proven)  # only these can be borderline
    close = np.zeros(count, dtype=bool)
    if len(maybe):
        near = fails(maybe, estimate, fits, 1.0 + slack)
        close[maybe] = ~np.any(list(near.values()), axis=0)
    return LimitVerdict(
        estimated_feasible=feasible & ~proven,
        borderline=close,
        proven_infeasible=proven,
        failing=failing,
        proving=proving,
        torque_limit=torque_limit,
    )


def _rows(table: DriveTable, rows: np.ndarray) -> DriveTable:
    """The table's `rows`."""
    return DriveTable(**{f.name: getattr(table, f.name)[rows] for f in fields(DriveTable)})


def counts(per_check: dict[str, np.ndarray]) -> dict[str, int]:
    """How many candidates each check flags, for the checks that flag any."""
    return {k: int(v.sum()) for k, v in per_check.items() if v.any()}
