"""Periodic sweeps: every candidate runs a whole number of its own reference periods.

Frequency sweeps (the torque-tracking map of Fig. 5.12, the simulated frequency response
of the SEA loop) cover 0.01–100 Hz: a period of 100 s against a torque loop with a
sub-millisecond time constant.  No shared time grid fits both.  Here each candidate takes
the same number of steps per period of *its own* sinusoid, h_b = 1 / (N f_b), with the
L-stable linearly implicit Rosenbrock method ROS2 (Verwer et al. 1999), which stays
stable at any h and follows saturation; the reference runs as the closed loop's linear
exosystem, so the model is autonomous and each candidate can keep its own clock.
The model is the same :class:`ClosedLoop` as everywhere else.

For linear loops (the SEA torque loop with the link locked, no saturation) the Jacobian
is constant, so W = I − γhJ is formed and inverted once.  Saturating cases are refused:
a saturated SEA rotor rings on its spring (306 rad/s, ζ ≈ 0.03) and when the loop
re-engages depends on that ringing; implicit steps longer than the ringing gave erratic
results (tried with the Jacobian re-formed every step, too).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from jointlab.models.case import Case, Demand
from jointlab.models.references import Sinusoid
from jointlab.sim.system import ClosedLoop, pack

GAMMA = 1.0 + 1.0 / math.sqrt(2.0)
"""γ of ROS2: L-stable, second order."""


@dataclass(frozen=True, eq=False)
class PeriodicResult:
    """Metrics over the last `periods − settle` periods of each candidate.

    Attributes
    ----------
    frequency : ndarray
        Each candidate's reference frequency. [Hz]
    amplitude : ndarray
        Each candidate's reference amplitude.
    rms_torque_error : ndarray
        RMS of demand minus delivered joint torque, per joint. [N·m]
    rms_sea_error : ndarray or None
        RMS of the SEA's demand minus its spring torque, per joint. [N·m]
    gain, phase : ndarray
        Fundamental of the delivered joint torque relative to the demand: ``|H|`` [-] and
        ∠H [rad], per joint (a simulated frequency response).
    peak_torque : ndarray
        Peak ``|τ_m|`` per motor over the window. [N·m]
    status, message : ndarray
        "ok" or "diverged", and why.
    """

    cases: tuple
    frequency: np.ndarray
    amplitude: np.ndarray
    rms_torque_error: np.ndarray
    rms_sea_error: np.ndarray | None
    gain: np.ndarray
    phase: np.ndarray
    peak_torque: np.ndarray
    stall_torque: np.ndarray
    status: np.ndarray
    message: np.ndarray

    @property
    def normalised_error(self) -> np.ndarray:
        """RMS torque error over the amplitude (Fig. 5.12), first joint. [-]"""
        return self.rms_torque_error[:, 0] / np.abs(self.amplitude)


def _jacobian(system: ClosedLoop, x: np.ndarray, f0: np.ndarray) -> np.ndarray:
    n = system.n_dynamic
    out = np.empty((x.shape[0], n, n))
    for j in range(n):
        eps = 1e-7 * np.maximum(1.0, np.abs(x[:, j]))
        xp = x.copy()
        xp[:, j] += eps
        out[:, :, j] = (system.evaluate(0.0, xp, dynamics_only=True) - f0) / eps[:, None]
    return out


def simulate_periods(
    cases: Sequence[Case],
    *,
    demand: Demand = "torque",
    locked_link: bool = True,
    periods: float = 1.25,
    settle: float = 0.25,
    steps_per_period: int = 400,
    progress: Callable[[float], None] | None = None,
) -> PeriodicResult:
    """Run each case for `periods` periods of its own sinusoid, measure after `settle`.

    Parameters
    ----------
    cases : sequence of Case
        One structure, each with a :class:`Sinusoid` reference of frequency > 0.
    demand, locked_link
        The test scenario (default: a torque demand with the link locked).
    periods, settle : float
        Simulated and discarded length, in periods of each case's own reference.
    steps_per_period : int
        ROS2 steps per period (h = 1 / (N f)).
    """
    cases = list(cases)
    sines: list[Sinusoid] = []
    for i, case in enumerate(cases):
        ref = case.reference
        if not isinstance(ref, Sinusoid) or not ref.frequency_hz > 0:
            raise ValueError(f"cases[{i}].reference must be a Sinusoid with frequency > 0")
        if any(j.controller.saturate for j in case.joints):
            raise ValueError(
                f"cases[{i}] saturates its motors: a saturated SEA rings on its spring and "
                "large implicit steps cannot follow it; use simulate()"
            )
        sines.append(ref)
    if not (0 <= settle < periods):
        raise ValueError(f"need 0 <= settle < periods, got settle={settle}, periods={periods}")
    if steps_per_period < 8:
        raise ValueError(f"steps_per_period must be >= 8, got {steps_per_period}")
    system = ClosedLoop(pack(cases), demand, locked_link)
    frequency = np.array([r.frequency_hz for r in sines])
    amplitude = np.array([r.amplitude for r in sines])
    h = 1.0 / (frequency * steps_per_period)
    steps = int(round(periods * steps_per_period))
    first = int(round(settle * steps_per_period))
    n = system.n_dynamic
    eye = np.eye(n)
    x = system.initial_state()
    nb, nj = x.shape[0], system.params.n_joints
    f_full, sig = system.evaluate(0.0, x, signals=True)
    acc_start = np.zeros((nb, system.n_state - n))
    c_sin = np.zeros((nb, nj))
    c_cos = np.zeros((nb, nj))
    d_sin = np.zeros((nb, nj))
    d_cos = np.zeros((nb, nj))
    peak = np.zeros((nb, system.n_motors))
    dead = np.zeros(nb, dtype=bool)
    message = np.array([""] * nb, dtype=object)
    w_h = (2 * np.pi * frequency * h)[:, None]
    hb = h[:, None]

    def fourier(k, sig, weight):
        phase = w_h * k
        s, c = np.sin(phase), np.cos(phase)
        c_sin[:] += weight * sig["joint_torque"] * s
        c_cos[:] += weight * sig["joint_torque"] * c
        d_sin[:] += weight * sig["demand"] * s
        d_cos[:] += weight * sig["demand"] * c

    with np.errstate(all="ignore"):
        for k in range(steps):
            if k == first:
                acc_start = x[:, n:].copy()
            if k >= first:
                fourier(k, sig, 0.5 if k == first else 1.0)
                peak = np.maximum(peak, np.abs(sig["motor_torque"]))
            f0 = f_full[:, :n]
            if k == 0:  # W = I − γhJ once: exact while the loop is linear (see above)
                jac = _jacobian(system, x, f0)
                w = eye - (GAMMA * h)[:, None, None] * jac
                lu = np.linalg.inv(w)
            k1 = np.einsum("bij,bj->bi", lu, f0)
            x1 = x.copy()
            x1[:, :n] += hb * k1
            f1 = system.evaluate(0.0, x1, dynamics_only=True)
            k2 = np.einsum("bij,bj->bi", lu, f1 - 2.0 * k1)
            new = x.copy()
            new[:, :n] += hb * (1.5 * k1 + 0.5 * k2)
            f_new, sig = system.evaluate(0.0, new, signals=True)
            new[:, n:] += 0.5 * hb * (f_full[:, n:] + f_new[:, n:])  # trapezoidal integrals
            bad = ~np.isfinite(new).all(axis=1) & ~dead
            if bad.any():
                message[bad] = f"diverged in step {k + 1} of {steps}"
                dead |= bad
            new[dead] = 0.0
            f_new[dead] = 0.0
            x, f_full = new, f_new
            if progress is not None and k % max(1, steps // 100) == 0:
                progress(k / steps)
    fourier(steps, sig, 0.5)
    peak = np.maximum(peak, np.abs(sig["motor_torque"]))
    if progress is not None:
        progress(1.0)
    span = (periods - settle) / frequency[:, None]
    acc = x[:, n:] - acc_start
    s = system.slices

    def integral(name):
        sl = s[name]
        return acc[:, sl.start - n : sl.stop - n]

    ok = ~dead[:, None]
    torque_rms = np.where(ok, np.sqrt(integral("torque_err2") / span), np.nan)
    sea_rms = None
    if system.params.elastic is not None:
        sea_rms = np.where(ok, np.sqrt(integral("sea_err2") / span), np.nan)
    delivered = c_sin + 1j * c_cos
    demanded = d_sin + 1j * d_cos
    with np.errstate(all="ignore"):
        ratio = np.where(ok, delivered / demanded, np.nan)  # G e^{iφ} of y = G sin(ωt + φ)
    motors = [case.motors for case in cases]
    return PeriodicResult(
        cases=tuple(cases),
        frequency=frequency,
        amplitude=amplitude,
        rms_torque_error=torque_rms,
        rms_sea_error=sea_rms,
        gain=np.abs(ratio),
        phase=np.angle(ratio),
        peak_torque=np.where(ok, peak, np.nan),
        stall_torque=np.array([[d.motor.stall_torque for _, d in m] for m in motors]),
        status=np.where(dead, "diverged", "ok").astype(object),
        message=message,
    )
