"""Screen, then verify: rank every candidate cheaply, simulate only the best K.

Brute force simulates every candidate in the full closed loop (Sec. 4.1, 4.2).  Over a
real catalogue (60,143 compatible Maxon pairs; × 11 springs × 3 tests for the SEA, about
2 M simulations) that is too slow, so a selection may instead

1. **screen** every candidate in closed form:

   * the closed loop's *periodic steady state* along the task, by harmonic balance: the
     arm with its PD position loop (and the SEA's torque loop) is linear but for the
     gravity moment k cos q (Eq. 2.3), so each harmonic h ω₁ of the response is
     Q_h = a(hω₁) R_h + b(hω₁) G_h, with R the reference's and G the gravity moment's
     harmonics; G is found by fixed-point iteration on a grid of
     :data:`SCREEN_SAMPLES` points per period.  Every signal the costs need (motor
     torque, motor speed, torque error) is another such pair (a, b).  The losses follow
     as mean squares over the window × its length
     (:func:`~jointlab.design.screen_limits.window_mean_square`): heat ∫(τ_m / K_t)² R dt,
     friction ∫(B_m + B_g) ω_m² dt; E1 of the QDD, n²(J_m + J_g), is exact;
   * the **feasibility report's own checks** (:mod:`jointlab.design.screen_limits`, which
     runs :data:`jointlab.sim.feasibility.CHECKS` on the screened figures): peak torque
     (intermittent, else stall), continuous torque (RMS ≤ k_t I_nom), gearbox continuous
     and peak torque (RMS and peak n τ_m), no-load, intermittent and continuous (RMS)
     speed, winding; a limit not given or Inf is skipped as there.  *Estimated
     feasible*: every check passes on the screened peaks and RMS values;
   * **provable infeasibility bounds** (:func:`peak_bound`,
     :func:`~jointlab.design.screen_limits.rms_bound`): in a periodic steady state
     the fundamental harmonic of any signal y obeys |y₁| ≤ (4/π) max|y|, and the gravity
     moment's fundamental |G₁| ≤ (4/π) k since |k cos q| ≤ k.  So
     max|y| ≥ (π/4) max(0, |a_y| A − |b_y| (4/π) k) for a sinusoidal reference of
     amplitude A, whatever the motion; and the RMS over a period is at least that of
     its mean and fundamental.  Scaled to the steady window
     (:func:`~jointlab.design.screen_limits.window_factors`) and less
     :data:`~jointlab.design.screen_limits.BOUND_SLACK`, a bound that fails one of the
     report's checks proves the candidate infeasible; it is never verified;

2. **verify**: simulate the :data:`SCREEN_TOP` best candidates by screened total among
   those the screen estimates feasible on every check, the borderline ones (passing
   every check with the estimates less :data:`ESTIMATE_SLACK`) that beat the K-th of
   them, and the :data:`NORMALISERS` best by each cost alone (so that each cost's
   minimum, the normaliser of Sec. 4.1.1, is a closed-loop figure), in the full closed
   loop.  Every reported number comes from that simulation; the screen only decides
   which candidates are simulated.

The leg's per-joint selection (:mod:`jointlab.design.leg_selection`) is the same
mechanism with K = 1 per joint: :func:`rank_screen` ranks its screen table and
:func:`shortlist` picks what is simulated.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from jointlab.components.actuators import Drive
from jointlab.components.parts import Gearhead, Motor, Spring
from jointlab.constants import Normalisation, Window
from jointlab.design.screen_limits import (
    SIGNAL_KEYS,
    drive_table,
    period_bounds,
    window_factors,
    window_mean_square,
)
from jointlab.design.screen_limits import mean_square as mean_square  # re-exported
from jointlab.design.screen_limits import peak_bound as peak_bound  # re-exported (docs/api)
from jointlab.errors import ParameterError
from jointlab.models.arm import Arm
from jointlab.models.control import PositionPD, torque_gains
from jointlab.models.references import Sinusoid
from jointlab.sim.simulate import SimOptions

SCREEN_TOP = 64
"""Default K: candidates verified in the closed loop by screened total.  On the
thesis's catalogue and on random Maxon subsets the brute-force winner was within the
screen's top 64 (docs/screen.md gives the measured recall)."""
NORMALISERS = 2
"""Candidates verified per cost for its minimum (the normaliser of Sec. 4.1.1)."""
SCREEN_SAMPLES = 16
"""Fewest samples per period of the harmonic balance (8 harmonics): the gravity moment
k cos(A sin ωt) has harmonics k J_2m(A), below 1e-5 k beyond the 6th for the thesis's
A = π/2; larger amplitudes get more (:func:`period_samples`)."""
PEAK_OVERSAMPLING = 4
"""Peaks are read on a grid this many times finer (the harmonics interpolate exactly)."""
ESTIMATE_SLACK = 0.05
"""Relative margin within which the screened figures (peaks, RMS values) count as
borderline for the shortlist: every check passes on them divided by 1 + this (the proof
of infeasibility is the bounds', not this estimate's)."""
SCREEN_CHUNK = 4096
"""Candidates screened at once (memory ∝ chunk × samples)."""
_ITERATIONS = 60
_TOLERANCE = 1e-10


def window_length(options: SimOptions, window: Window) -> float:
    """Length of the cost window on the output grid. [s]"""
    if window == "full":
        return float(options.duration)
    start = options.steady_index * options.output_step
    return float(options.duration - start)


def period_samples(amplitude: float) -> int:
    """Samples per period for a reference of this amplitude [rad]: a power of two
    ≥ 2(|A| + 6), at least :data:`SCREEN_SAMPLES` (J_n(A) is negligible for n > |A| + 6)."""
    need = 2 * (abs(amplitude) + 6)
    return max(SCREEN_SAMPLES, 2 ** math.ceil(math.log2(need)))


def _check_reference(reference: Sinusoid) -> None:
    if not isinstance(reference, Sinusoid) or reference.frequency_hz <= 0:
        raise ParameterError(
            "screen_top", reference, "the screen needs a sinusoidal reference of frequency > 0"
        )


# ---------------------------------------------------------------------------------
# linear responses: a signal is a pair (a, b), Y_h = a R_h + b G_h, arrays (N, H)


def _grid(frequency_hz: float, samples: int) -> tuple[np.ndarray, np.ndarray]:
    """Times over one period and the angular frequency of each rfft harmonic."""
    period = 1.0 / frequency_hz
    t = np.arange(samples) * (period / samples)
    omega = 2 * math.pi * frequency_hz * np.arange(samples // 2 + 1)
    return t, omega


@dataclass(frozen=True)
class Periodic:
    """Periodic steady state of a batch along one period.

    Attributes
    ----------
    signals : dict of str to ndarray
        Each signal over one period, shape (candidates, samples).
    converged : ndarray of bool
        Whether the gravity fixed point converged for each candidate.
    """

    signals: dict[str, np.ndarray]
    converged: np.ndarray
    harmonics: dict[str, np.ndarray] = field(default_factory=dict, repr=False)

    def peak(self, name: str) -> np.ndarray:
        """max|y| over the period, read on a grid :data:`PEAK_OVERSAMPLING` times finer."""
        x = self.harmonics[name]
        n = self.signals[name].shape[1]
        fine = n * PEAK_OVERSAMPLING
        return np.abs(np.fft.irfft(x * (fine / n), n=fine, axis=1)).max(axis=1)


def _forced(a: np.ndarray, reference_h: np.ndarray, harmonics: int) -> np.ndarray:
    """a R over all harmonics, where `a` covers only the first columns (R is 0 beyond)."""
    out = np.zeros((len(a), harmonics), dtype=complex)
    out[:, : a.shape[1]] = a * reference_h[: a.shape[1]]
    return out


def harmonic_balance(
    responses: dict[str, tuple[np.ndarray, np.ndarray]],
    reference_h: np.ndarray,
    gravity_stiffness: float,
    samples: int,
) -> Periodic:
    """Solve Q = a_q R + b_q G(q), G = harmonics of k cos q, then every response.

    Parameters
    ----------
    responses : dict
        ``"q"`` and every output, as (a, b): a over the reference's nonzero harmonics
        (its first columns), b over all, shape (candidates, columns).
    reference_h : ndarray
        rfft of the reference over one period, shape (harmonics,).
    gravity_stiffness : float
        k of the gravity moment k cos q (Eq. 3.1). [N·m/rad]
    samples : int
        Samples per period.
    """
    h = samples // 2 + 1
    aq, bq = responses["q"]
    forced = _forced(aq, reference_h, h)
    big_q = forced
    done = np.zeros(len(aq), dtype=bool)
    for _ in range(_ITERATIONS):
        q = np.fft.irfft(big_q, n=samples, axis=1)
        grav = np.fft.rfft(gravity_stiffness * np.cos(q), axis=1)
        new = forced + bq * grav
        change = np.abs(new - big_q).max(axis=1)
        big_q = new
        done = change <= _TOLERANCE * (1.0 + np.abs(new).max(axis=1))
        if done.all():
            break
    q = np.fft.irfft(big_q, n=samples, axis=1)
    grav = np.fft.rfft(gravity_stiffness * np.cos(q), axis=1)
    signals = {"q": q}
    harmonics = {"q": big_q}
    for name, (a, b) in responses.items():
        if name != "q":
            harmonics[name] = _forced(a, reference_h, h) + b * grav
            signals[name] = np.fft.irfft(harmonics[name], n=samples, axis=1)
    return Periodic(signals, done, harmonics)


REFERENCE_HARMONICS = 2
"""Harmonics a sinusoidal reference has: 0 (its offset) and 1."""


def qdd_responses(drive: dict[str, np.ndarray], arm: Arm, position: PositionPD, omega):
    """(a, b) of q, motor torque and motor speed of a QDD on the arm (Eq. 2.4, Fig. 3.1).

    (I + n²J) q̈ + (f + n²B) q̇ + k cos q = τ*,  τ* = Kp (q* − q) − Kd q̇,  τ_m = τ* / n;
    per harmonic, with Z = (I + n²J) s² + (f + n²B + Kd) s + Kp at s = j h ω₁:
    Q = (Kp R − G) / Z.  The a's cover the first :data:`REFERENCE_HARMONICS` columns.
    """
    n, inertia, damping = (drive[k][:, None] for k in ("ratio", "inertia", "damping"))
    jw = 1j * omega[None, :]
    kp, kd = position.kp, position.kd
    z = (arm.inertia + n**2 * inertia) * jw**2 + jw * (arm.joint_friction + n**2 * damping + kd)
    z = z + kp
    m = REFERENCE_HARMONICS
    qa, qb = kp / z[:, :m], -1.0 / z
    gain = kp + kd * jw
    da, db = kp - gain[:, :m] * qa, -gain * qb
    return {
        "q": (qa, qb),
        "motor_torque": (da / n, db / n),
        "motor_speed": (n * jw[:, :m] * qa, n * jw * qb),
    }


def sea_responses(
    drive: dict[str, np.ndarray],
    arm: Arm,
    position: PositionPD,
    omega,
    test: str,
):
    """(a, b) of the SEA's signals in one of the three tests of Fig. 4.4 (Eq. 2.6–2.7, 3.8).

    Motor J θ̈ + B θ̇ + τ_e / n = u, spring τ_e = k (θ / n − q), torque loop
    u = τ*/n + Kp_t (τ* − τ_e) − Kd_t τ̇_e.  With P = n (J s² + B s), c = 1/n + Kp_t and
    D = P/k + c + Kd_t s:  τ_e D = c τ* − P q.

    ``"tracking"`` (link locked at 0, τ* = Kp q*): the torque error τ* − τ_e only, its a
    over all of `omega`.  ``"transparency"`` (τ* = 0, the link's motion given as the
    "reference"): the torque error −τ_e only, a over all of `omega`.  ``"motion"`` (the
    link free under its PD; I q̈ + f q̇ + k cos q = τ_e): q, motor torque and speed, the
    a's over the first :data:`REFERENCE_HARMONICS` columns.
    """
    n, inertia, damping, k, tkp, tkd = (
        drive[key][:, None] for key in ("ratio", "inertia", "damping", "stiffness", "kp", "kd")
    )
    jw = 1j * omega[None, :]
    p = n * (inertia * jw**2 + damping * jw)
    c = 1.0 / n + tkp
    den = p / k + c + tkd * jw
    if test == "tracking":
        return {"torque_error": (position.kp * (1.0 - c / den), None)}
    if test == "transparency":
        return {"torque_error": (p / den, None)}
    m = REFERENCE_HARMONICS
    gain = position.kp + position.kd * jw
    link = arm.inertia * jw**2 + arm.joint_friction * jw
    zq = link + (c * gain + p) / den
    qa, qb = c[:, :1] * position.kp / (den[:, :m] * zq[:, :m]), -1.0 / zq
    da, db = position.kp - gain[:, :m] * qa, -gain * qb
    sa, sb = (c[:, :1] * da - p[:, :m] * qa) / den[:, :m], (c * db - p * qb) / den
    loop = tkp + tkd * jw
    ua, ub = c[:, :1] * da - loop[:, :m] * sa, c * db - loop * sb
    speed = n * jw
    wa, wb = speed[:, :m] * (sa / k + qa), speed * (sb / k + qb)
    return {"q": (qa, qb), "motor_torque": (ua, ub), "motor_speed": (wa, wb)}


def hurwitz(coefficients: np.ndarray) -> np.ndarray:
    """Whether each polynomial (rows, highest power first, degree ≤ 4) has all its roots
    in the open left half-plane (Routh–Hurwitz conditions)."""
    c = np.asarray(coefficients, dtype=float)
    positive = np.asarray((c > 0).all(axis=1))
    if c.shape[1] <= 3:
        return positive
    if c.shape[1] == 4:
        a3, a2, a1, a0 = c.T
        return positive & (a2 * a1 > a3 * a0)
    a4, a3, a2, a1, a0 = c.T
    return positive & (a3 * a2 > a4 * a1) & (a3 * a2 * a1 > a4 * a1**2 + a3**2 * a0)


def qdd_stable(drive: dict[str, np.ndarray], arm: Arm, position: PositionPD) -> np.ndarray:
    """The QDD loop without gravity, (I + n²J) s² + (f + n²B + Kd) s + Kp, is stable."""
    n = drive["ratio"]
    mass = arm.inertia + n**2 * drive["inertia"]
    damping = arm.joint_friction + n**2 * drive["damping"] + position.kd
    return hurwitz(np.column_stack([mass, damping, np.full_like(n, position.kp)]))


def sea_stable(drive: dict[str, np.ndarray], arm: Arm, position: PositionPD) -> np.ndarray:
    """The SEA's loops without gravity are stable: the torque loop (the tracking and
    transparency tests) and the motion test's (I s² + f s) D(s) + c (Kp + Kd s) + P(s)."""
    n, j, b, k, tkp, tkd = (
        drive[key] for key in ("ratio", "inertia", "damping", "stiffness", "kp", "kd")
    )
    c = 1.0 / n + tkp
    a2, a1, a0 = n * j / k, n * b / k + tkd, c
    torque = hurwitz(np.column_stack([a2, a1, a0]))
    inertia, f = arm.inertia, arm.joint_friction
    quartic = np.column_stack(
        [
            inertia * a2,
            inertia * a1 + f * a2,
            inertia * a0 + f * a1 + n * j,
            f * a0 + c * position.kd + n * b,
            c * position.kp,
        ]
    )
    return torque & hurwitz(quartic)


# ---------------------------------------------------------------------------------
# screens


@dataclass(frozen=True)
class Screen:
    """Screened costs and bounds of every candidate (no simulation).

    Attributes
    ----------
    costs : ndarray
        (candidates, costs) in the selection's cost order.
    peak_torque, peak_speed : ndarray
        Screened peak motor torque [N·m] and speed [rad/s] of the motion test.
    torque_bound, speed_bound : ndarray
        Provable lower bounds on those peaks (:func:`peak_bound`). [N·m, rad/s]
    torque_limit, speed_limit, mass : ndarray
        The limits of the feasibility report's torque and speed checks (the intermittent
        torque where the catalogue gives one, else the stall torque; the no-load speed),
        and the actuator mass. [N·m, rad/s, kg]
    proven_infeasible : ndarray of bool
        A bound fails one of the feasibility report's checks
        (:mod:`jointlab.design.screen_limits`), or the mass exceeds `mass_limit`.
    estimated_feasible : ndarray of bool
        The screened peaks and RMS values pass every check of the report.
    borderline : ndarray of bool
        Not estimated feasible, but passing every check with the estimates less
        :data:`ESTIMATE_SLACK` (and not proven infeasible).
    converged : ndarray of bool
        The harmonic balance converged (else the candidate's estimate is kept, marked).
    stable : ndarray of bool
        The linear loop (gravity aside) is stable.  An unstable candidate has no periodic
        steady state: it is neither estimated feasible nor proven infeasible.
    """

    costs: np.ndarray
    peak_torque: np.ndarray
    peak_speed: np.ndarray
    torque_bound: np.ndarray
    speed_bound: np.ndarray
    torque_limit: np.ndarray
    speed_limit: np.ndarray
    mass: np.ndarray
    proven_infeasible: np.ndarray
    estimated_feasible: np.ndarray
    borderline: np.ndarray
    converged: np.ndarray
    stable: np.ndarray
    seconds: float = 0.0
    extra: dict[str, Any] = field(default_factory=dict, repr=False)
    rms_torque: np.ndarray | None = None
    """Screened RMS motor torque over a period of the motion test. [N·m]"""
    rms_speed: np.ndarray | None = None
    """Screened RMS motor speed over a period of the motion test. [rad/s]"""
    rms_torque_bound: np.ndarray | None = None
    """Provable lower bound on the RMS motor torque over a period
    (:func:`~jointlab.design.screen_limits.rms_bound`). [N·m]"""
    rms_speed_bound: np.ndarray | None = None
    """Provable lower bound on the RMS motor speed over a period. [rad/s]"""
    failing: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    """Per check of the report: where it fails on the screen's estimates, among the
    candidates no check proves infeasible (False for those)."""
    proving: dict[str, np.ndarray] = field(default_factory=dict, repr=False)
    """Per check of the report: where it fails on the screen's lower bounds."""

    def __len__(self) -> int:
        return len(self.costs)


def _drive_arrays(drives: Sequence[Drive]) -> dict[str, np.ndarray]:
    return {
        "ratio": np.array([d.ratio for d in drives]),
        "inertia": np.array([d.inertia for d in drives]),
        "damping": np.array([d.damping for d in drives]),
        "copper": np.array(
            [d.motor.winding_resistance / d.motor.torque_constant**2 for d in drives]
        ),
        "stall_torque": np.array([d.motor.stall_torque for d in drives]),
        "no_load_speed": np.array([d.motor.no_load_speed for d in drives]),
        "mass": np.array([d.mass for d in drives]),
    }


def _chunks(total: int):
    for start in range(0, total, SCREEN_CHUNK):
        yield slice(start, min(start + SCREEN_CHUNK, total))


SIGNALS = SIGNAL_KEYS
"""What the screen holds against the report's checks, per candidate."""


def window_span(options: SimOptions, window: Window) -> tuple[float, float]:
    """Start and end of the cost window on the output grid. [s]"""
    start = 0.0 if window == "full" else options.steady_index * options.output_step
    return start, start + window_length(options, window)


def _losses(periodic: Periodic, arrays, options: SimOptions, window: Window, frequency_hz):
    """Heat and friction over the cost window, and the motor's peaks and RMS values over
    the checks' (steady) window, from the periodic state's mean squares over each
    (:func:`~jointlab.design.screen_limits.window_mean_square`: the window need not hold
    whole periods)."""
    samples = periodic.signals["q"].shape[1]

    def square(name: str, which: Window) -> np.ndarray:
        span = window_span(options, which)
        return window_mean_square(periodic.harmonics[name], samples, frequency_hz, *span)

    torque, speed = square("motor_torque", "steady"), square("motor_speed", "steady")
    length = window_length(options, window)
    if window != "steady":
        torque_w, speed_w = square("motor_torque", window), square("motor_speed", window)
    else:
        torque_w, speed_w = torque, speed
    heat = arrays["copper"] * torque_w * length
    friction = arrays["damping"] * speed_w * length
    figures = (
        periodic.peak("motor_torque"),
        periodic.peak("motor_speed"),
        np.sqrt(torque),
        np.sqrt(speed),
    )
    return heat, friction, figures


def _finish(
    costs, figures, bounds, factors, arrays, table, converged, stable, mass_limit, seconds,
    extra=None,
) -> Screen:  # fmt: skip
    """Hold the figures and bounds against the report's checks (screen_limits.judge).

    `bounds` are over one period; over the window they are scaled by `factors`
    (:func:`~jointlab.design.screen_limits.window_factors`: peak, rms) and divided by
    1 + :data:`~jointlab.design.screen_limits.BOUND_SLACK` before they prove anything.
    """
    from jointlab.design.screen_limits import BOUND_SLACK, judge
    from jointlab.sim.feasibility import within

    estimate = dict(zip(SIGNALS, figures, strict=True))
    scale = [f / (1.0 + BOUND_SLACK) for f in (factors[0], factors[0], factors[1], factors[1])]
    bound = {k: b * f for k, b, f in zip(SIGNALS, bounds, scale, strict=True)}
    verdict = judge(
        table,
        arrays["stall_torque"],
        arrays["no_load_speed"],
        estimate,
        bound,
        stable=stable,
        converged=converged,
        slack=ESTIMATE_SLACK,
    )
    proven = verdict.proven_infeasible
    mass = arrays["mass"]
    if mass_limit is not None:
        proven = proven | ~within(mass, mass_limit)
    return Screen(
        costs=costs,
        peak_torque=figures[0],
        peak_speed=figures[1],
        torque_bound=bounds[0],
        speed_bound=bounds[1],
        torque_limit=verdict.torque_limit,
        speed_limit=arrays["no_load_speed"],
        mass=mass,
        proven_infeasible=np.asarray(proven),
        estimated_feasible=verdict.estimated_feasible & ~proven,
        borderline=verdict.borderline & ~proven,
        converged=converged,
        stable=stable,
        seconds=seconds,
        extra=extra or {},
        rms_torque=figures[2],
        rms_speed=figures[3],
        rms_torque_bound=bounds[2],
        rms_speed_bound=bounds[3],
        failing=verdict.failing,
        proving=verdict.proving,
    )


def screen_qdd(
    pairs: Sequence[tuple[Motor, Gearhead]],
    *,
    arm: Arm,
    reference: Sinusoid,
    position: PositionPD,
    options: SimOptions,
    window: Window = "steady",
    mass_limit: float | None = None,
) -> Screen:
    """Screen motor × gearhead pairs as QDDs on the arm: E1..E3 of Sec. 4.1.1.

    E1 n²(J_m + J_g) is exact; E2, E3 and the peaks come from the periodic steady state.
    """
    import time

    _check_reference(reference)
    start = time.perf_counter()
    drives = [Drive(m, g) for m, g in pairs]
    arrays = _drive_arrays(drives)
    samples = period_samples(reference.amplitude)
    t, omega = _grid(reference.frequency_hz, samples)
    ref_h = np.fft.rfft(reference.value(t))
    k_g = arm.gravity_stiffness
    count = len(drives)
    heat, friction = np.empty(count), np.empty(count)
    figures, bounds = np.empty((4, count)), np.empty((4, count))
    converged = np.empty(count, dtype=bool)
    for part in _chunks(count):
        sub = {key: v[part] for key, v in arrays.items()}
        resp = qdd_responses(sub, arm, position, omega)
        periodic = harmonic_balance(resp, ref_h, k_g, samples)
        losses = _losses(periodic, sub, options, window, reference.frequency_hz)
        heat[part], friction[part], figures[:, part] = losses
        bounds[:, part] = period_bounds(resp, ref_h, samples, reference.amplitude, k_g)
        converged[part] = periodic.converged
    costs = np.column_stack([arrays["ratio"] ** 2 * arrays["inertia"], friction, heat])
    return _finish(
        costs,
        tuple(figures),
        tuple(bounds),
        window_factors(window_length(options, "steady"), 1.0 / reference.frequency_hz),
        arrays,
        drive_table(drives),
        converged,
        qdd_stable(arrays, arm, position),
        mass_limit,
        time.perf_counter() - start,
    )


def free_link_motion(arm: Arm, initial_angle: float, samples: int) -> tuple[float, np.ndarray]:
    """Period [s] and one period (samples) of the bare link released at rest (Sec. 4.2.2).

    What the link does in the transparency test if the SEA were perfectly transparent:
    I q̈ + f q̇ + k cos q = 0 from q(0) = `initial_angle`.  With f = 0 it is periodic;
    with f > 0 the first swing stands for the rest.
    """
    from scipy.integrate import solve_ivp

    k, inertia, f = arm.gravity_stiffness, arm.inertia, arm.joint_friction

    def rhs(_t, x):
        return [x[1], -(k * math.cos(x[0]) + f * x[1]) / inertia]

    def turn(_t, x):  # the far turning point: half a period
        return x[1]

    turn.direction = 1.0  # type: ignore[attr-defined]
    turn.terminal = True  # type: ignore[attr-defined]
    t_max = 20 * 2 * math.pi * math.sqrt(inertia / k)
    sol = solve_ivp(
        rhs, (0, t_max), [initial_angle, 0.0], events=turn, rtol=1e-10, atol=1e-12,
        dense_output=True,
    )  # fmt: skip
    hits = sol.t_events[0]
    if not len(hits) or hits[0] <= 1e-9:  # starting at the bottom: it does not move
        return 1.0, np.full(samples, initial_angle)
    period = 2 * float(hits[0])
    grid = np.arange(samples) * (period / samples)
    half = grid <= hits[0]
    q = np.empty(samples)
    q[half] = sol.sol(grid[half])[0]
    q[~half] = sol.sol(period - grid[~half])[0]  # the return swing mirrors the first
    return period, q


def torque_gains_batch(ratio, stiffness, inertia, damping, alpha: float):
    """:func:`~jointlab.models.control.torque_gains` over arrays (Eq. 3.10), checked once.

    Kp = (α² − 1) / n, Kd = (2 α √(k J) − n B) / k; the scalar function validates the
    first candidate's arguments and α (tests hold the two equal on every candidate).
    """
    torque_gains(float(ratio[0]), float(stiffness[0]), float(inertia[0]), float(damping[0]), alpha)
    kp = (alpha**2 - 1.0) / ratio
    kd = (2.0 * alpha * np.sqrt(stiffness * inertia) - ratio * damping) / stiffness
    return kp, kd


def screen_sea(
    pairs: Sequence[tuple[Motor, Gearhead]],
    springs: Sequence[Spring],
    *,
    alpha: float,
    arm: Arm,
    reference: Sinusoid,
    position: PositionPD,
    options: SimOptions,
    window: Window = "steady",
    mass_limit: float | None = None,
) -> Screen:
    """Screen pair × spring as SEAs on the arm: E1..E4 of Sec. 4.2.2 in the order of
    :func:`jointlab.design.selection.select_sea` (pair-major, spring-minor).

    E1 (tracking, link locked) is linear and exact in the periodic steady state; E2
    (transparency) filters the bare link's free swing (:func:`free_link_motion`) through
    the SEA; E3, E4 and the peaks come from the motion test's periodic steady state.
    """
    import time

    _check_reference(reference)
    start = time.perf_counter()
    drives = [Drive(m, g) for m, g in pairs]
    base = _drive_arrays(drives)
    n_springs = len(springs)
    arrays = {key: np.repeat(v, n_springs) for key, v in base.items()}
    stiff = np.array([s.stiffness for s in springs])
    arrays["stiffness"] = np.tile(stiff, len(drives))
    arrays["mass"] = arrays["mass"] + np.tile([s.mass for s in springs], len(drives))
    arrays["kp"], arrays["kd"] = torque_gains_batch(
        arrays["ratio"], arrays["stiffness"], arrays["inertia"], arrays["damping"], alpha
    )
    samples = period_samples(reference.amplitude)
    t, omega = _grid(reference.frequency_hz, samples)
    ref_h = np.fft.rfft(reference.value(t))
    q0 = options.initial_angle
    angle = float(reference.value(0.0)) if isinstance(q0, str) else float(q0)
    swing_samples = 4 * samples  # the free swing is not a sinusoid: more harmonics
    period, swing = free_link_motion(arm, angle, swing_samples)
    _, omega_free = _grid(1.0 / period, swing_samples)
    free_h = np.fft.rfft(swing)
    k_g = arm.gravity_stiffness
    count = len(arrays["ratio"])
    out = {name: np.empty(count) for name in ("e1", "e2", "heat", "fric")}
    figures, bounds = np.empty((4, count)), np.empty((4, count))
    converged = np.empty(count, dtype=bool)
    for part in _chunks(count):
        sub = {key: v[part] for key, v in arrays.items()}
        # tracking: linear, the reference has harmonics 0 and 1 only
        a, _ = sea_responses(sub, arm, position, omega[:2], "tracking")["torque_error"]
        out["e1"][part] = np.sqrt(mean_square(a * ref_h[:2], samples))
        a, _ = sea_responses(sub, arm, position, omega_free, "transparency")["torque_error"]
        out["e2"][part] = np.sqrt(mean_square(a * free_h, swing_samples))
        motion = sea_responses(sub, arm, position, omega, "motion")
        periodic = harmonic_balance(motion, ref_h, k_g, samples)
        losses = _losses(periodic, sub, options, window, reference.frequency_hz)
        out["heat"][part], out["fric"][part], figures[:, part] = losses
        bounds[:, part] = period_bounds(motion, ref_h, samples, reference.amplitude, k_g)
        converged[part] = periodic.converged
    costs = np.column_stack([out["e1"], out["e2"], out["fric"], out["heat"]])
    return _finish(
        costs,
        tuple(figures),
        tuple(bounds),
        window_factors(window_length(options, "steady"), 1.0 / reference.frequency_hz),
        arrays,
        drive_table(drives, n_springs),
        converged,
        sea_stable(arrays, arm, position),
        mass_limit,
        time.perf_counter() - start,
    )


# ---------------------------------------------------------------------------------
# the one driver: rank a screen, pick what the closed loop verifies


def rank_screen(
    costs: np.ndarray, weights: Sequence[float] | np.ndarray, normalisation: Normalisation = "min"
) -> tuple[np.ndarray, np.ndarray]:
    """Scaled costs and weighted totals of a screen (Sec. 4.1.1, Eq. 4.1).

    Each cost is normalised over the finite candidates; a candidate with a non-finite
    cost gets total +inf.

    Returns
    -------
    scaled : ndarray
        (candidates, costs), NaN where not finite.
    total : ndarray
        Σ w_i scaled E_i per candidate.
    """
    from jointlab.design.selection import normalise, validate_weights

    costs = np.asarray(costs, dtype=float)
    w = validate_weights(list(weights), costs.shape[1])
    finite = np.isfinite(costs).all(axis=1)
    if finite.all():
        scaled = normalise(costs, normalisation)
        return scaled, scaled @ w
    scaled = np.full_like(costs, np.nan)
    total = np.full(len(costs), np.inf)
    if finite.any():
        scaled[finite] = normalise(costs[finite], normalisation)
        total[finite] = scaled[finite] @ w
    return scaled, total


def order_by_total(total: np.ndarray, first: np.ndarray | None = None) -> np.ndarray:
    """Candidate indices by total (ties in catalogue order), `first` ones ahead."""
    keys = [np.arange(len(total)), total]
    if first is not None:
        keys.append(~np.asarray(first, dtype=bool))
    return np.lexsort(tuple(keys))


def best_feasible(total: np.ndarray, feasible: np.ndarray, top: int) -> np.ndarray:
    """The `top` feasible candidates with the lowest totals, best first (ties in order).

    The pick of both stages: the leg's per-joint choice (top 1 of its screen) and the
    arm's shortlist (top K of the screen's estimate).
    """
    order = order_by_total(np.asarray(total, dtype=float))
    return order[np.asarray(feasible, dtype=bool)[order]][:top]


def shortlist(
    screen: Screen,
    weights: Sequence[float],
    top: int,
    *,
    normalisation: Normalisation = "min",
    normalisers: int = NORMALISERS,
) -> np.ndarray:
    """Indices (ascending) of the candidates the closed loop verifies.

    The `top` best screened totals among the candidates estimated feasible on every
    check of the feasibility report (:mod:`~jointlab.design.screen_limits`); the
    borderline ones (at most `top`) whose total is no worse than the last of those; and
    the `normalisers` best by each cost alone, over every candidate (each cost's
    minimum is the normaliser of Sec. 4.1.1, and brute force takes it over all).
    """
    if isinstance(top, bool) or not isinstance(top, int | np.integer) or top < 1:
        raise ParameterError("screen_top", top, "must be an integer >= 1")
    _, total = rank_screen(screen.costs, weights, normalisation)
    order = order_by_total(total)
    best = best_feasible(total, screen.estimated_feasible, top)
    limit = total[best[-1]] if len(best) == top else np.inf
    near = order[screen.borderline[order] & (total[order] <= limit)][:top]
    keep = set(best.tolist()) | set(near.tolist())
    for j in range(screen.costs.shape[1]):
        column = np.where(np.isfinite(screen.costs[:, j]), screen.costs[:, j], np.inf)
        keep.update(np.argsort(column, kind="stable")[:normalisers].tolist())
    return np.array(sorted(keep), dtype=int)


def screening_summary(screen: Screen, verified: np.ndarray, top: int) -> dict[str, Any]:
    """What the screen did, for a selection's JSON (counts and time; no screened cost).

    ``proven_by`` and ``estimated_failing``: per check of the feasibility report, how
    many candidates its bound proves infeasible, and how many of the others its estimate
    fails (only the checks that flag any; a candidate can fail several)."""
    from jointlab.design.screen_limits import counts

    return {
        "screen_top": int(top),
        "screened": len(screen),
        "proven_infeasible": int(screen.proven_infeasible.sum()),
        "estimated_feasible": int(screen.estimated_feasible.sum()),
        "borderline": int(screen.borderline.sum()),
        "verified": len(verified),
        "not_converged": int((~screen.converged).sum()),
        "unstable": int((~screen.stable).sum()),
        "screen_seconds": float(screen.seconds),
        "proven_by": counts(screen.proving),
        "estimated_failing": counts(screen.failing),
    }
