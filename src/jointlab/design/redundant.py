"""The redundant joint's torque side (thesis Sec. 5.3): SEA bandwidth, cutoff choice and
the frequency × amplitude torque-tracking map."""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from jointlab.components.actuators import Redundant, SeriesElastic
from jointlab.constants import BANDWIDTH_PLOTS, BandwidthPlot
from jointlab.models.arm import Arm
from jointlab.models.case import Case, Joint
from jointlab.models.control import JointController, LowPassSplit, PositionPD, TorqueLoop
from jointlab.models.references import Chirp, Sinusoid
from jointlab.sim.periodic import simulate_periods
from jointlab.sim.results import BatchResult
from jointlab.sim.simulate import SimOptions, simulate
from jointlab.thesis.designs import TORQUE_ALPHA, thesis_actuator, thesis_position_pd

if TYPE_CHECKING:
    import pandas as pd
    from scipy import signal

MAP_CUTOFFS = (1.0, 2.0, 3.0, 5.0, 6.0, 8.0)
"""Six cutoffs from 1 to 8 Hz (Sec. 5.3.2)."""
MAP_LEVELS = (0.05, 0.11)
"""Contours of Fig. 5.12: 5 % and 11 % of the input amplitude."""


def sea_torque_loop_tf(sea: SeriesElastic, loop: TorqueLoop) -> signal.TransferFunction:
    """τ_e(s) / τ*(s) of the SEA torque loop with the link locked (Eq. 2.7, 3.7, 3.8).

    J θ̈ + B θ̇ + (k/n²) θ = τ_s,  τ_e = (k/n) θ,  and
    τ_s = τ*/n + Kp (τ* − τ_e) − Kd τ̇_e  (measured form), or + Kd (τ̇* − τ̇_e) (error).
    """
    from scipy import signal  # here: it costs a second of import time

    d = sea.elastic
    n, k, j, b = d.ratio, sea.spring.stiffness, d.inertia, d.damping
    g = k / n
    den = [j, b + loop.kd * g, g * (1.0 / n + loop.kp)]
    num = (
        [g * (1.0 / n + loop.kp)]
        if loop.derivative == "measured"
        else [g * loop.kd, g * (1.0 / n + loop.kp)]
    )
    return signal.TransferFunction(num, den)


def bandwidth_3db(tf: signal.TransferFunction, w_max: float = 1e7) -> float:
    """The lowest frequency where ``|H|`` falls to ``|H(0)| / √2`` for good. [Hz]"""
    from scipy import optimize, signal

    dc = abs(np.polyval(tf.num, 0) / np.polyval(tf.den, 0))
    target = dc / math.sqrt(2.0)
    w = np.logspace(-2, math.log10(w_max), 4000)
    _, h = signal.freqs(tf.num, tf.den, worN=w)
    above = np.abs(h) >= target
    if above.all():
        raise ValueError(f"|H| stays above -3 dB up to {w_max:g} rad/s")
    last = np.flatnonzero(above)[-1] if above.any() else 0

    def gap(wi):
        return abs(signal.freqs(tf.num, tf.den, worN=[wi])[1][0]) - target

    return optimize.brentq(gap, w[last], w[last + 1], xtol=1e-12, rtol=1e-14) / (2 * math.pi)


def _sea_case(sea: SeriesElastic, loop: TorqueLoop, reference, saturate=False) -> Case:
    return Case(
        Arm(),
        (Joint(sea, JointController(thesis_position_pd(), loop, saturate=saturate)),),
        reference,
    )


def frequency_response(
    sea: SeriesElastic | None = None,
    frequencies: Sequence[float] | None = None,
    *,
    alpha: float = TORQUE_ALPHA,
    steps_per_period: int = 400,
) -> pd.DataFrame:
    """Analytic and simulated frequency response of the SEA torque loop (link locked).

    The simulated one runs a unit sinusoidal torque demand at each frequency through the
    full nonlinear model (:func:`simulate_periods`) and fits the fundamental.
    """
    import pandas as pd
    from scipy import signal

    sea = sea or thesis_actuator("sea")
    loop = TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, alpha)
    f = np.asarray(frequencies if frequencies is not None else np.logspace(-2, 2, 41))
    tf = sea_torque_loop_tf(sea, loop)
    _, h = signal.freqs(tf.num, tf.den, worN=2 * np.pi * f)
    # 3 periods of settling: at 200 Hz that is 15 ms, over 20 loop time constants
    cases = [_sea_case(sea, loop, Sinusoid(1.0, fi)) for fi in f]
    sim = simulate_periods(cases, periods=4.0, settle=3.0, steps_per_period=steps_per_period)
    return pd.DataFrame(
        {
            "frequency_Hz": f,
            "analytic_gain": np.abs(h),
            "analytic_phase_rad": np.angle(h),
            "simulated_gain": sim.gain[:, 0],
            "simulated_phase_rad": sim.phase[:, 0],
            "rms_error_per_amplitude": sim.normalised_error,
        }
    )


@dataclass(frozen=True, eq=False)
class ChirpResult:
    """A chirp torque-tracking run and its error against instantaneous frequency."""

    chirp: Chirp
    result: BatchResult
    table: pd.DataFrame  # frequency bins, RMS error / amplitude per case

    @property
    def rms_error(self) -> np.ndarray:
        """RMS torque error over the whole chirp, per case, over the amplitude. [-]"""
        return self.result.rms_torque_error("full")[:, 0] / abs(self.chirp.amplitude)


def chirp_tracking(
    cases: Sequence[Case],
    chirp: Chirp,
    *,
    bins: int = 40,
    output_step: float = 1e-3,
    progress: Callable[[float], None] | None = None,
) -> ChirpResult:
    """Torque tracking of a chirp with the link locked (Fig. 5.4, 5.5); error by frequency."""
    import pandas as pd

    cases = [replace(c, reference=chirp) for c in cases]
    # RK4 (a chirp is no exosystem) at 2 / |λ|max: stable (limit 2.785), and at 100 Hz
    # still over 20 steps per period
    opts = SimOptions(
        duration=chirp.sweep_time,
        steady_from=0.0,
        output_step=output_step,
        demand="torque",
        locked_link=True,
        stability_factor=2.0,
    )
    result = simulate(cases, opts, progress=progress)
    t = result.time
    f_inst = chirp.frequency(t)
    error = result.series["demand"][:, :, 0] - result.series["joint_torque"][:, :, 0]
    edges = np.geomspace(chirp.frequency(t[1]), chirp.f1, bins + 1)
    rows = []
    for lo, hi in itertools.pairwise(edges):
        inside = (f_inst >= lo) & (f_inst < hi)
        if inside.sum() < 4:
            continue
        rms = np.sqrt(np.mean(error[:, inside] ** 2, axis=1)) / abs(chirp.amplitude)
        rows.append(
            {"f_low_Hz": lo, "f_high_Hz": hi, **{f"case{i}": r for i, r in enumerate(rms)}}
        )
    return ChirpResult(chirp, result, pd.DataFrame(rows))


def redundant_joint(
    cutoff_hz: float,
    *,
    saturate: bool = False,
    actuator: Redundant | None = None,
    alpha: float = TORQUE_ALPHA,
    position: PositionPD | None = None,
) -> Joint:
    """The thesis's redundant joint with a given cutoff."""
    actuator = actuator or thesis_actuator("redundant")
    loop = TorqueLoop.from_alpha(actuator.elastic, actuator.spring.stiffness, alpha)
    ctrl = JointController(
        position or thesis_position_pd(), loop, LowPassSplit(cutoff_hz), saturate
    )
    return Joint(actuator, ctrl)


@dataclass(frozen=True, eq=False)
class TorqueMap:
    """Normalised RMS torque error over frequency × amplitude × cutoff (Fig. 5.12).

    Attributes
    ----------
    frequencies : ndarray
        Input frequencies f. [Hz]
    amplitudes : ndarray
        Torque amplitudes A. [N·m]
    cutoffs : ndarray
        Low-pass cutoffs of the split. [Hz]
    error : ndarray
        RMS(τ* − τ) / A, indexed [cutoff, amplitude, frequency]. [-]
    saturate : bool
        Whether both motors saturated at their stall torques.
    """

    frequencies: np.ndarray
    amplitudes: np.ndarray
    cutoffs: np.ndarray
    error: np.ndarray  # (cutoff, amplitude, frequency)
    saturate: bool = True

    def to_dict(self, levels: Sequence[float] = MAP_LEVELS) -> dict[str, Any]:
        """The JSON object of ``jointlab map --json`` without its recommendation: the grid,
        the errors, and the share of the grid below each of `levels` per cutoff."""
        return {
            "frequencies_Hz": self.frequencies.tolist(),
            "amplitudes_Nm": self.amplitudes.tolist(),
            "cutoffs_Hz": self.cutoffs.tolist(),
            "saturate": self.saturate,
            "error": self.error.tolist(),
            "error_layout": "error[cutoff][amplitude][frequency] = RMS(τ* − τ) / A",
            "area_below": {f"{lv:g}": self.area_below(lv).tolist() for lv in levels},
        }

    def plot(self, levels: Sequence[float] = MAP_LEVELS, ax=None):
        """Error contours per cutoff (see :func:`jointlab.plotting.plot_torque_map`)."""
        from jointlab.plotting import plot_torque_map

        return plot_torque_map(self, levels, ax=ax)

    def to_pandas(self) -> pd.DataFrame:
        """Long table: cutoff_Hz, amplitude_Nm, frequency_Hz, normalised_error."""
        import pandas as pd

        c, a, f = np.meshgrid(self.cutoffs, self.amplitudes, self.frequencies, indexing="ij")
        return pd.DataFrame(
            {
                "cutoff_Hz": c.ravel(),
                "amplitude_Nm": a.ravel(),
                "frequency_Hz": f.ravel(),
                "normalised_error": self.error.ravel(),
            }
        )

    def area_below(self, level: float) -> np.ndarray:
        """Share of the (log-frequency × amplitude) grid below `level`, per cutoff."""
        return (self.error < level).mean(axis=(1, 2))

    def recommend(self, band: tuple[float, float], amplitude: float | tuple[float, float]):
        """The cutoff with the smallest mean error over a frequency band and amplitudes.

        Parameters
        ----------
        band : (float, float)
            Expected input frequencies, inclusive. [Hz]
        amplitude : float or (float, float)
            Expected amplitude, or a range. [N·m]

        Returns
        -------
        dict
            ``cutoff_Hz``, its ``mean_error`` and ``max_error`` over the region, and the
            mean error of every cutoff.
        """
        lo, hi = sorted(band)
        a_lo, a_hi = sorted(amplitude) if isinstance(amplitude, tuple) else (amplitude,) * 2
        fmask = (self.frequencies >= lo * (1 - 1e-9)) & (self.frequencies <= hi * (1 + 1e-9))
        if a_lo == a_hi:  # the nearest grid amplitude
            amask = np.zeros(self.amplitudes.size, dtype=bool)
            amask[np.argmin(np.abs(self.amplitudes - a_lo))] = True
        else:
            amask = (self.amplitudes >= a_lo * (1 - 1e-9)) & (self.amplitudes <= a_hi * (1 + 1e-9))
        if not fmask.any() or not amask.any():
            raise ValueError(
                f"the map has no grid point in band {band} Hz, amplitude "
                f"{amplitude} N·m (grid {self.frequencies.min():g}-"
                f"{self.frequencies.max():g} Hz, {self.amplitudes.min():g}-"
                f"{self.amplitudes.max():g} N·m)"
            )
        region = self.error[:, amask][:, :, fmask]
        means = region.mean(axis=(1, 2))
        best = int(np.nanargmin(means))
        return {
            "cutoff_Hz": float(self.cutoffs[best]),
            "mean_error": float(means[best]),
            "max_error": float(np.nanmax(region[best])),
            "mean_error_by_cutoff": {
                f"{c:g}": float(m) for c, m in zip(self.cutoffs, means, strict=True)
            },
        }


def _map_group(args) -> np.ndarray:
    """One frequency of the map: all amplitudes × cutoffs as one batch (RK4)."""
    f, amplitudes, cutoffs, saturate, actuator, alpha, settle, window = args
    cases = [
        Case(
            Arm(),
            (redundant_joint(c, saturate=saturate, actuator=actuator, alpha=alpha),),
            Sinusoid(a, f),
        )
        for c in cutoffs
        for a in amplitudes
    ]
    # a whole number of steps per window: at most 1 ms, at least 10 per period
    window_steps = max(math.ceil(window / (f * 1e-3)), math.ceil(10 * window))
    step = window / (f * window_steps)
    # settle over `settle` periods (at most 1 s), but at least 8 time constants of the
    # slowest low-pass filter: its state starts empty
    settle_s = max(min(settle / f, 1.0), 8.0 / (2 * math.pi * min(cutoffs)))
    settle_steps = round(settle_s / step)
    duration = step * (settle_steps + window_steps)
    opts = SimOptions(
        duration=duration,
        steady_from=step * settle_steps,
        output_step=step,
        demand="torque",
        locked_link=True,
        record=False,
        stability_factor=2.5,
        method="rk4",
    )
    batch = simulate(cases, opts)
    scale = np.tile(np.asarray(amplitudes, dtype=float), len(cutoffs))
    err = batch.rms_torque_error("steady")[:, 0] / scale
    within = bool((batch.peak_torque <= batch.stall_torque * (1 + 1e-9)).all())
    return np.concatenate([err, [1.0 if (within or not saturate) else 0.0]])


def torque_map(
    frequencies: ArrayLike | None = None,
    amplitudes: ArrayLike | None = None,
    cutoffs: ArrayLike = MAP_CUTOFFS,
    *,
    actuator: Redundant | None = None,
    alpha: float = TORQUE_ALPHA,
    saturate: bool = True,
    settle: float = 0.25,
    window: float = 0.5,
    executor=None,
    progress: Callable[[float], None] | None = None,
) -> TorqueMap:
    """The torque-tracking map of Sec. 5.3.2: one batch per input frequency.

    τ*(t) = A sin 2πft with the link locked; both motors saturate at their stall torques
    (default); error = RMS(τ* − τ_delivered) / A over `window` periods after settling
    for `settle` periods (at most 1 s) and at least 8 time constants of the slowest
    low-pass filter (1.3 s at 1 Hz; e^-8 of its start-up transient is left).

    With the link locked the loop is odd (no gravity, symmetric limits), so its periodic
    response to a sinusoid is half-wave symmetric: half a period (the default) gives the
    RMS of a whole one at half the cost (tested).  Integration is RK4 at 1 ms (or 10
    steps per period): a saturated SEA rotor rings on its spring at 306 rad/s, ζ ≈ 0.03,
    and when the loop re-engages depends on that ringing, so the steps must resolve it;
    large implicit steps (tried, ROS2) gave erratic results there.  The frequency groups
    run on `executor` (any ``concurrent.futures`` executor; default: a process pool over
    the CPU cores); results come back in grid order.
    """
    import os
    from concurrent.futures import ProcessPoolExecutor

    from jointlab.sim.parallel import map_chunks

    f = np.asarray(frequencies if frequencies is not None else np.logspace(-2, 2, 17))
    a = np.asarray(amplitudes if amplitudes is not None else np.linspace(1, 35, 18))
    c = np.asarray(cutoffs, dtype=float)
    for name, values in (("frequencies", f), ("amplitudes", a), ("cutoffs", c)):
        if values.size == 0 or not np.all(np.isfinite(values) & (values > 0)):
            raise ValueError(f"{name} must be finite and > 0")
    if not 0 < window:
        raise ValueError(f"window must be > 0 periods, got {window}")
    jobs = [
        (float(fi), a.tolist(), c.tolist(), saturate, actuator, alpha, settle, window) for fi in f
    ]
    own = executor is None
    pool = (
        ProcessPoolExecutor(max_workers=min(len(jobs), os.cpu_count() or 1)) if own else (executor)
    )
    # the slowest (lowest) frequencies first, so the workers stay busy to the end
    order = [int(i) for i in np.argsort(f)]
    try:
        done = map_chunks(_map_group, [jobs[i] for i in order], executor=pool, progress=progress)
    finally:
        if own:
            pool.shutdown()
    results = dict(zip(order, done, strict=True))
    stacked = np.stack([results[i] for i in range(len(f))])
    if not stacked[:, -1].all():
        raise RuntimeError("a motor exceeded its stall torque with saturation on")
    err = stacked[:, :-1].reshape(f.size, c.size, a.size).transpose(1, 2, 0)
    return TorqueMap(f, a, c, err, saturate)


def cutoff_sweep(
    cutoffs: Sequence[float],
    chirp: Chirp | None = None,
    *,
    actuator: Redundant | None = None,
    alpha: float = TORQUE_ALPHA,
    progress: Callable[[float], None] | None = None,
) -> ChirpResult:
    """RMS torque error of the redundant joint for a chirp, for each cutoff (Fig. 5.5)."""
    chirp = chirp or Chirp()
    cases = [
        Case(Arm(), (redundant_joint(ci, actuator=actuator, alpha=alpha),), chirp)
        for ci in cutoffs
    ]
    return chirp_tracking(cases, chirp, progress=progress)


@dataclass(frozen=True, eq=False)
class BandwidthStudy:
    """Sec. 5.3.1 in one piece: the loop's bandwidth, its frequency response, the SEA
    alone on a chirp, and the redundant joint on the same chirp for several cutoffs.

    Attributes
    ----------
    alpha : float
        α of the SEA torque loop.
    bandwidth_hz : float
        Its -3 dB bandwidth (analytic, link locked). [Hz]
    response : DataFrame
        Analytic and simulated gain and phase over frequency (Fig. 5.4).
    chirp : Chirp
    single : ChirpResult
        The SEA alone on the chirp.
    cutoffs : tuple of float
        [Hz]
    sweep : ChirpResult
        The redundant joint on the chirp, one case per cutoff (Fig. 5.5, 5.6).
    """

    alpha: float
    bandwidth_hz: float
    response: pd.DataFrame
    chirp: Chirp
    single: ChirpResult
    cutoffs: tuple[float, ...]
    sweep: ChirpResult

    def to_pandas(self) -> pd.DataFrame:
        """The cutoff sweep: ``cutoff_Hz`` and ``rms_error_per_amplitude`` (Fig. 5.5)."""
        import pandas as pd

        return pd.DataFrame(
            {"cutoff_Hz": list(self.cutoffs), "rms_error_per_amplitude": self.sweep.rms_error}
        )

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``jointlab bandwidth --json``."""
        c = self.chirp
        by_frequency = self.single.table.rename(columns={"case0": "rms_error_per_amplitude"})
        return {
            "torque_alpha": self.alpha,
            "bandwidth_3dB_Hz": self.bandwidth_hz,
            "frequency_response": self.response.to_dict(orient="records"),
            "chirp": {
                "f0_Hz": c.f0,
                "f1_Hz": c.f1,
                "sweep_time_s": c.sweep_time,
                "method": c.method,
            },
            "sea_chirp_rms_error": float(self.single.rms_error[0]),
            "sea_chirp_error_by_frequency": by_frequency.to_dict(orient="records"),
            "cutoff_sweep": [
                {"cutoff_Hz": c, "rms_error_per_amplitude": float(e)}
                for c, e in zip(self.cutoffs, self.sweep.rms_error, strict=True)
            ],
        }

    def plot(self, what: BandwidthPlot = "response", ax=None):
        """One figure of the study (see :mod:`jointlab.plotting`).

        Parameters
        ----------
        what : {"response", "sea_chirp", "cutoff_sweep", "distribution"}
            The frequency response with the bandwidth (Fig. 5.4), the SEA alone on the
            chirp (Fig. 5.4), the error over the cutoff (Fig. 5.5), or the redundant
            joint's chirp at the cutoff nearest 5 Hz (Fig. 5.6).
        ax : matplotlib Axes, optional
        """
        from jointlab import plotting

        if what == "response":
            return plotting.plot_frequency_response(self.response, self.bandwidth_hz, ax=ax)
        if what == "sea_chirp":
            return plotting.plot_chirp_tracking(self.single, labels=["SEA"], ax=ax)
        if what == "cutoff_sweep":
            return plotting.plot_cutoff_sweep(self.cutoffs, self.sweep.rms_error, ax=ax)
        if what == "distribution":
            pick = int(np.argmin(np.abs(np.asarray(self.cutoffs) - 5.0)))
            labels = [f"{c:g} Hz" for c in self.cutoffs]
            return plotting.plot_chirp_tracking(self.sweep, index=pick, labels=labels, ax=ax)
        raise ValueError(f"what must be one of {', '.join(BANDWIDTH_PLOTS)}, got {what!r}")


def bandwidth_study(
    alpha: float = TORQUE_ALPHA,
    chirp: Chirp | None = None,
    cutoffs: Sequence[float] = (0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0),
    *,
    progress: Callable[[float], None] | None = None,
) -> BandwidthStudy:
    """Run the whole bandwidth and cutoff study of Sec. 5.3.1 (Fig. 5.4–5.6)."""
    from jointlab.thesis.designs import thesis_case

    sea = thesis_actuator("sea")
    loop = TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, alpha)
    chirp = chirp or Chirp()

    def part(k):
        return None if progress is None else (lambda f: progress((k + f) / 2))

    single = chirp_tracking([thesis_case("sea", torque_alpha=alpha)], chirp, progress=part(0))
    return BandwidthStudy(
        alpha=alpha,
        bandwidth_hz=bandwidth_3db(sea_torque_loop_tf(sea, loop)),
        response=frequency_response(sea, alpha=alpha),
        chirp=chirp,
        single=single,
        cutoffs=tuple(float(c) for c in cutoffs),
        sweep=cutoff_sweep(cutoffs, chirp, alpha=alpha, progress=part(1)),
    )
