"""Periodic sweeps: every candidate runs a whole number of its own reference periods.

Frequency sweeps (the torque-tracking map of Fig. 5.12, the simulated frequency response
of the SEA loop) cover 0.01–100 Hz: a period of 100 s against a torque loop with a
sub-millisecond time constant.  No shared time grid fits both.  Here each candidate takes
the same number of steps per period of *its own* sinusoid, h_b = 1 / (N f_b), with the
L-stable linearly implicit Rosenbrock method ROS2 (Verwer et al. 1999,
:class:`~jointlab.sim.integrate.Rosenbrock2`), which stays stable at any h; the
reference runs as the closed loop's linear exosystem, so the model is autonomous and
each candidate can keep its own clock.  The model is the same :class:`ClosedLoop` as
everywhere else, divergence is flagged as in :func:`~jointlab.sim.simulate.simulate`,
and this module only schedules the periods and measures over the last ones.

For linear loops (the SEA torque loop with the link locked, no saturation) the Jacobian
is constant, so W = I − γhJ is formed and inverted once.  Saturating cases are refused:
a saturated SEA rotor rings on its spring (306 rad/s, ζ ≈ 0.03) and when the loop
re-engages depends on that ringing; implicit steps longer than the ringing gave erratic
results (tried with the Jacobian re-formed every step, too).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from jointlab.constants import Demand
from jointlab.models.case import Case
from jointlab.models.references import Sinusoid
from jointlab.sim.integrate import Rosenbrock2, divergence_message, escaped
from jointlab.sim.system import ClosedLoop, pack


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
        One structure, each with a :class:`Sinusoid` reference of frequency > 0, no
        saturating motor and no disturbances.
    demand, locked_link
        The test scenario (default: a torque demand with the link locked).
    periods, settle : float
        Simulated and discarded length, in periods of each case's own reference.
    steps_per_period : int
        ROS2 steps per period (h = 1 / (N f)).
    progress : callable, optional
        Called with the fraction of steps done, in [0, 1].

    Returns
    -------
    PeriodicResult
        A candidate whose state leaves the common bound
        (:data:`~jointlab.sim.integrate.DIVERGENCE_LIMIT`) is marked "diverged", with
        NaN metrics; the others are unaffected.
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
        d = case.disturbances
        if d is not None and (d.torque_noise is not None or d.load is not None):
            raise ValueError(
                f"cases[{i}] has disturbances: they are inputs of time, and the candidates "
                "of a periodic run have no common clock; use simulate()"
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
    x = system.initial_state()
    stepper = Rosenbrock2(system, x, h)
    nb, nj = x.shape[0], system.params.n_joints
    f, sig = system.evaluate(0.0, x, signals=True)
    acc_start = np.zeros((nb, system.n_state - n))
    c_sin = np.zeros((nb, nj))
    c_cos = np.zeros((nb, nj))
    d_sin = np.zeros((nb, nj))
    d_cos = np.zeros((nb, nj))
    peak = np.zeros((nb, system.n_motors))
    dead = np.zeros(nb, dtype=bool)
    message = np.array([""] * nb, dtype=object)
    w_h = (2 * np.pi * frequency * h)[:, None]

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
            # the loop is autonomous (the reference is its generator): no common clock
            x, f, got = stepper.step(0.0, x, f, signals=True)
            sig = got if got is not None else sig
            new = escaped(x, n) & ~dead
            for b in np.flatnonzero(new):
                message[b] = divergence_message((k + 1) * h[b])
            dead |= new
            if dead.any():  # as simulate(): a diverged candidate rests at 0 from now on
                x[dead] = 0.0
                f, sig = system.evaluate(0.0, x, signals=True)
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
    torque_rms = np.sqrt(np.where(ok, integral("torque_err2") / span, np.nan))
    sea_rms = None
    if system.params.elastic is not None:
        sea_rms = np.sqrt(np.where(ok, integral("sea_err2") / span, np.nan))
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
