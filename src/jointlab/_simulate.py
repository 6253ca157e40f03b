"""simulate(): run a batch of cases through the one core and collect metrics."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from ._integrate import ExponentialRK4, fastest_pole, linearise, rk4_step, substeps
from ._results import BatchResult
from ._system import Case, ClosedLoop, Demand, pack

Method = Literal["auto", "rk4", "etdrk4"]
"""Integrator: classical RK4 with a step from the fastest pole, the exponential ETDRK4
(stiff linear part exact), or "auto": ETDRK4 where RK4 would need 4 or more substeps per
output sample, no motor saturates and the reference is a generator (a sinusoid), RK4
elsewhere."""

ETD_THRESHOLD = 4
"""RK4 substeps per output sample from which "auto" switches to ETDRK4."""

DIVERGENCE_LIMIT = 1e8
"""A dynamic state beyond this magnitude (rad, rad/s, N·m) counts as diverged."""


@dataclass(frozen=True)
class SimOptions:
    """Timing, test scenario and integrator settings shared by a batch.

    Parameters
    ----------
    duration : float
        Simulated time, from t = 0. [s]
    steady_from : float
        Start of the steady window for energies, peaks and feasibility (SPEC-NOTES);
        snapped to the output grid. [s]
    output_step : float
        Sampling interval of recorded signals and peak detection. [s]
    demand : {"position", "torque", "zero"}
        Source of the joint-torque demand (see :data:`jointlab.Demand`).
    locked_link : bool
        Hold the link at q = 0 (torque-tracking test).
    locked_joints : tuple of bool, optional
        Hold these joints at their initial angle (three-step leg tuning, Sec. 3.3.1).
    initial_angle : float or "reference"
        Initial link angle, at rest [rad], or the reference's value at t = 0.
    stability_factor : float
        RK4 step h = factor / |λ|max of the linearised closed loop (stability limit 2.785).
    max_step : float or None
        Upper bound on the integrator step (ETDRK4 otherwise steps once per sample). [s]
    method : {"auto", "rk4", "etdrk4"}
        Integrator (see :data:`Method`); ETDRK4 refuses saturating motors.
    record : bool
        Keep the time series (else only streamed metrics: memory independent of duration).
    """

    duration: float = 5.0
    steady_from: float = 0.5
    output_step: float = 1e-3
    demand: Demand = "position"
    locked_link: bool = False
    locked_joints: tuple[bool, ...] | None = None
    initial_angle: float | Literal["reference"] = 0.0
    stability_factor: float = 1.0
    max_step: float | None = None
    record: bool = True
    method: Method = "auto"

    def __post_init__(self) -> None:
        checks = [
            ("duration", self.duration > 0, "must be > 0"),
            ("output_step", 0 < self.output_step <= self.duration, "must be in (0, duration]"),
            ("steady_from", 0 <= self.steady_from < self.duration, "must be in [0, duration)"),
            ("stability_factor", 0 < self.stability_factor <= 2.7, "must be in (0, 2.7]"),
            ("max_step", self.max_step is None or self.max_step > 0, "must be > 0"),
            (
                "demand",
                self.demand in ("position", "torque", "zero"),
                "must be position|torque|zero",
            ),
        ]
        for name, ok, what in checks:
            if not ok:
                raise ValueError(f"SimOptions.{name} {what}, got {getattr(self, name)!r}")

    @property
    def n_samples(self) -> int:
        """Output samples including t = 0."""
        return int(round(self.duration / self.output_step)) + 1

    @property
    def steady_index(self) -> int:
        """Output sample where the steady window starts."""
        return int(round(self.steady_from / self.output_step))


def simulate(
    cases: Case | Sequence[Case],
    options: SimOptions | None = None,
    progress: Callable[[float], None] | None = None,
) -> BatchResult:
    """Simulate a batch of cases of one structure at once.

    Candidates are grouped by stiffness (the RK4 step follows each one's fastest
    closed-loop pole), integrated together, and returned in the order given.  A candidate
    whose state stops being finite is marked ``status="diverged"`` with a message; the
    others are unaffected.

    Parameters
    ----------
    cases : Case or sequence of Case
        Same actuator kind, robot type and torque-loop form throughout.
    options : SimOptions, optional
        Timing and scenario; the thesis's 1-DOF settings by default.
    progress : callable, optional
        Called with the fraction of work done, in [0, 1], about a hundred times.

    Returns
    -------
    BatchResult
        Metrics for every case, time series if ``options.record``.
    """
    if isinstance(cases, Case):
        cases = [cases]
    cases = list(cases)
    options = options or SimOptions()
    params = pack(cases)
    system = ClosedLoop(params, options.demand, options.locked_link, options.locked_joints)
    x0 = system.initial_state(options.initial_angle)
    linear = linearise(system, x0)
    rk4_substeps = substeps(
        fastest_pole(linear), options.output_step, options.stability_factor, options.max_step
    )
    saturating = np.array([any(j.controller.saturate for j in c.joints) for c in cases])
    if options.method == "etdrk4" and saturating.any():
        first = int(np.flatnonzero(saturating)[0])
        raise ValueError(
            f"cases[{first}] saturates its motors; ETDRK4 cannot follow a saturated stiff "
            "loop: use method='rk4' or 'auto'"
        )
    # ETDRK4 wants every input inside its exact linear part: a reference generator
    generated = params.reference.n_states > 0
    exponential = ~saturating & (
        (options.method == "etdrk4")
        | ((options.method == "auto") & generated & (rk4_substeps >= ETD_THRESHOLD))
    )
    etd_substeps = 1
    if options.max_step is not None:
        etd_substeps = int(substeps(np.zeros(1), options.output_step, 1.0, options.max_step)[0])
    nsub = np.where(exponential, etd_substeps, rk4_substeps)
    collector = _Collector(system, options, len(cases))
    groups = [
        (etd, int(n), np.flatnonzero((nsub == n) & (exponential == etd)))
        for etd in (False, True)
        for n in np.unique(nsub[exponential == etd])
    ]
    work = np.array([len(index) * (4 * n + 1) for _, n, index in groups], dtype=float)
    done = np.concatenate([[0.0], np.cumsum(work)]) / work.sum()
    for g, (etd, n, index) in enumerate(groups):
        report = None
        if progress is not None:

            def report(f, g=g):
                progress(done[g] + f * (done[g + 1] - done[g]))

        group = ClosedLoop(
            pack([cases[i] for i in index]),
            options.demand,
            options.locked_link,
            options.locked_joints,
        )
        _run(group, x0[index], linear[index], n, etd, options, collector, index, report)
    if progress is not None:
        progress(1.0)
    methods = np.where(exponential, "etdrk4", "rk4")
    return collector.result(cases, nsub, methods)


def _run(system, x, linear, nsub, exponential, options, collector, index, report=None):
    dt = options.output_step
    h = dt / nsub
    dead = np.zeros(x.shape[0], dtype=bool)
    every = max(1, options.n_samples // 100)
    if exponential:
        etd = ExponentialRK4(system, x, h, linear)

        def step(t, x):
            return etd.step(t, x)
    else:

        def step(t, x):
            return rk4_step(system, t, x, h)

    with np.errstate(all="ignore"):
        for i in range(options.n_samples):
            t = i * dt
            if i > 0:
                for j in range(nsub):
                    x = step(t - dt + j * h, x)
                bad = ~np.isfinite(x).all(axis=1)
                bad |= (np.abs(x[:, : system.n_dynamic]) > DIVERGENCE_LIMIT).any(axis=1)
                new = bad & ~dead
                if new.any():
                    collector.diverged(index[new], t)
                    dead |= new
                x[dead] = 0.0
            collector.sample(system, index, i, t, x)
            if report is not None and i % every == 0:
                report(i / options.n_samples)


class _Collector:
    """Gathers samples, steady-window peaks and accumulator snapshots from all groups."""

    def __init__(self, system: ClosedLoop, options: SimOptions, batch: int) -> None:
        self.options = options
        self.slices = system.slices
        self.n_dynamic = system.n_dynamic
        n_acc = system.n_state - system.n_dynamic
        self.steady = np.zeros((batch, n_acc))
        self.final = np.zeros((batch, n_acc))
        self.final_state = np.zeros((batch, system.n_state))
        self.peak_torque = np.zeros((batch, system.n_motors))
        self.peak_speed = np.zeros((batch, system.n_motors))
        self.status = np.array(["ok"] * batch, dtype=object)
        self.message = np.array([""] * batch, dtype=object)
        self.series: dict[str, np.ndarray] = {}

    def diverged(self, index: np.ndarray, t: float) -> None:
        for i in index:
            self.status[i] = "diverged"
            self.message[i] = (
                f"diverged at t = {t:.4g} s: state not finite or beyond {DIVERGENCE_LIMIT:g}"
            )

    def sample(self, system: ClosedLoop, index: np.ndarray, i: int, t: float, x) -> None:
        opts = self.options
        acc = x[:, self.n_dynamic :]
        if i == opts.steady_index:
            self.steady[index] = acc
        if i == opts.n_samples - 1:
            self.final[index] = acc
            self.final_state[index] = x
        if not (opts.record or i >= opts.steady_index):
            return
        _, sig = system.evaluate(t, x, signals=True)
        if i >= opts.steady_index:
            self.peak_torque[index] = np.maximum(
                self.peak_torque[index], np.abs(sig["motor_torque"])
            )
            self.peak_speed[index] = np.maximum(self.peak_speed[index], np.abs(sig["motor_speed"]))
        if opts.record:
            for name, value in sig.items():
                if name not in self.series:
                    shape = (len(self.status), opts.n_samples, value.shape[1])
                    self.series[name] = np.zeros(shape)
                self.series[name][index, i] = value

    def result(self, cases, nsub, methods) -> BatchResult:
        return BatchResult.collect(self, cases, nsub, methods)
