"""simulate(): run a batch of cases through the one core and collect metrics."""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Iterable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import Literal, get_args

import numpy as np

from jointlab import checks
from jointlab.constants import Backend, Demand, Method
from jointlab.errors import ParameterError
from jointlab.models.case import Case
from jointlab.models.physics import envelope_margin, thermal_step
from jointlab.sim import kernel
from jointlab.sim.budget import check_memory, check_work, resolve_budget, without_coulomb
from jointlab.sim.integrate import (
    DIVERGENCE_LIMIT,  # noqa: F401  (re-exported: its home was here)
    ClassicalRK4,
    ExponentialAdams,
    ExponentialRK4,
    divergence_message,
    escaped,
    fastest_pole,
    linearise,
    substeps,
)
from jointlab.sim.packing import Surveyed
from jointlab.sim.parallel import map_chunks
from jointlab.sim.results import BatchResult, ChunkMetrics
from jointlab.sim.system import ClosedLoop, pack

EXPONENTIAL = ("etdrk4", "etdab4")

SMOOTH_INPUT = 0.01
"""A time-based reference whose bandwidth × output step is at most this (100 samples per
period or more) counts as smooth: "auto" may then use ETDAB4 (e.g. the squat, not a
100-Hz chirp)."""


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
        RK4 step ``h = factor / |λ|max`` of the linearised closed loop (stability limit 2.785).
    max_step : float or None
        Upper bound on the integrator step (ETDRK4 otherwise steps once per sample). [s]
    max_steps : float or None
        Candidate-steps (substeps × candidates) a chunk may take; None: the budget of
        :func:`jointlab.sim.budget.work_budget`, else :data:`~jointlab.sim.budget.WORK_BUDGET`.
        A run estimated beyond it is refused before it starts.
    method : {"auto", "rk4", "etdrk4", "etdab4"}
        Integrator (see :data:`Method`); the exponential ones refuse saturating motors.
    record : bool
        Keep the time series (else only streamed metrics: memory independent of duration).
    backend : {"auto", "numpy", "numba"}
        Where the closed loop runs (see :data:`jointlab.constants.Backend`): "numba" is
        the compiled kernel (:mod:`jointlab.sim.kernel`, ``pip install jointlab[fast]``),
        "auto" the compiled one where installed.  A group the kernel does not cover
        (:func:`jointlab.sim.kernel.coverage`: the leg, disturbances, ETDRK4, …) runs
        on numpy; both give the same numbers, recorded series included, to rounding.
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
    max_steps: float | None = None
    record: bool = True
    method: Method = "auto"
    backend: Backend = "auto"

    def __post_init__(self) -> None:
        name = "SimOptions."
        checks.positive(name + "duration", self.duration)
        checks.positive(name + "output_step", self.output_step)
        if self.output_step > self.duration:
            raise ParameterError(name + "output_step", self.output_step, "must be <= duration")
        if not math.isfinite(self.duration / self.output_step):
            raise ParameterError(
                name + "output_step", self.output_step, "gives too many samples for duration"
            )
        checks.non_negative(name + "steady_from", self.steady_from)
        empty = self.steady_from >= self.duration  # (checked first: no overflow below)
        if empty or self.steady_index >= self.n_samples - 1:  # energies need one step at least
            raise ParameterError(
                name + "steady_from",
                self.steady_from,
                "must be <= duration - output_step (the steady window would be empty), "
                f"with duration {self.duration!r} and output_step {self.output_step!r}",
            )
        checks.in_interval(name + "stability_factor", self.stability_factor, 0, 2.7, "(0, 2.7]")
        checks.optional(checks.positive, name + "max_step", self.max_step)
        checks.choice(name + "demand", self.demand, get_args(Demand))
        checks.choice(name + "method", self.method, get_args(Method))
        checks.choice(name + "backend", self.backend, get_args(Backend))
        if self.backend == kernel.COMPILED and not kernel.available():
            raise ParameterError(
                name + "backend",
                self.backend,
                "needs numba: pip install 'jointlab[fast]', or use 'auto' or 'numpy'",
            )
        checks.flag(name + "locked_link", self.locked_link)
        checks.flag(name + "record", self.record)
        if self.locked_joints is not None:
            if not isinstance(self.locked_joints, tuple):
                raise ParameterError(
                    name + "locked_joints", self.locked_joints, "must be None or a tuple of bool"
                )
            for i, locked in enumerate(self.locked_joints):
                checks.flag(f"{name}locked_joints[{i}]", locked)
        angle = self.initial_angle
        if not (isinstance(angle, str) and angle == "reference"):
            if not (checks.is_number(angle) and math.isfinite(angle)):
                raise ParameterError(
                    name + "initial_angle", angle, "must be a finite number or 'reference'"
                )

    @property
    def n_samples(self) -> int:
        """Output samples including t = 0."""
        return int(round(self.duration / self.output_step)) + 1

    @property
    def steady_index(self) -> int:
        """Output sample where the steady window starts."""
        return int(round(self.steady_from / self.output_step))


CHUNK_SIZE = 4096
"""Candidates integrated together at most: the working memory of a sweep is bounded by
this, whatever the number of candidates (only their metrics are kept)."""


def simulate(
    cases: Case | Sequence[Case],
    options: SimOptions | None = None,
    progress: Callable[[float], None] | None = None,
    *,
    chunk_size: int = CHUNK_SIZE,
    executor: Executor | None = None,
) -> BatchResult:
    """Simulate a batch of cases of one structure at once.

    The cases are cut into chunks of at most `chunk_size`, run one after the other, or
    on `executor` (any ``concurrent.futures.Executor``: a process pool, or a Dask
    cluster's ``client.get_executor()``).  Within a chunk, candidates are grouped by
    stiffness (the RK4 step follows each one's fastest closed-loop pole) and integrated
    together.  Results come back in the order given and do not depend on where a chunk
    ran.  A candidate whose state stops being finite is marked ``status="diverged"``
    with a message; the others are unaffected.

    Parameters
    ----------
    cases : Case or sequence of Case
        Same actuator kind, robot type and torque-loop form throughout.
    options : SimOptions, optional
        Timing and scenario; the thesis's 1-DOF settings by default.
    progress : callable, optional
        Called with the fraction of work done, in [0, 1].
    chunk_size : int
        Candidates per chunk (bounds the working memory).
    executor : concurrent.futures.Executor, optional
        Where chunks run; in this process, one after the other, by default.

    Returns
    -------
    BatchResult
        Metrics for every case, time series if ``options.record``.
    """
    if isinstance(cases, Case):
        cases = [cases]
    if isinstance(cases, str | bytes) or not isinstance(cases, Sequence | Iterable):
        raise ParameterError("cases", cases, "must be a Case or a sequence of Case")
    cases = list(cases)
    for i, case in enumerate(cases):
        if not isinstance(case, Case):
            raise ParameterError(f"cases[{i}]", case, "must be a Case")
    if options is not None and not isinstance(options, SimOptions):
        raise ParameterError("options", options, "must be a SimOptions or None")
    options = options or SimOptions()
    if isinstance(chunk_size, bool) or not isinstance(chunk_size, int) or chunk_size < 1:
        raise ValueError(f"chunk_size must be a positive integer, got {chunk_size!r}")
    surveyed = Surveyed(cases)  # check_structure; pack() below reads these parts
    if options.method in EXPONENTIAL:
        for i, case in enumerate(cases):
            if any(j.controller.saturate for j in case.joints):
                raise ValueError(
                    f"cases[{i}] saturates its motors; {options.method.upper()} cannot "
                    "follow a saturated stiff loop: use method='rk4' or 'auto'"
                )
    chunks = [cases[i : i + chunk_size] for i in range(0, len(cases), chunk_size)]
    # resolved here: a work_budget() set by the caller does not reach other processes
    run_chunk = functools.partial(simulate_chunk, budget=resolve_budget(options.max_steps))
    with surveyed:
        if len(chunks) == 1 and executor is None:
            part = run_chunk(chunks[0], options, progress)
        else:
            part = ChunkMetrics.concatenate(
                map_chunks(run_chunk, chunks, options, executor=executor, progress=progress)
            )
    if progress is not None:
        progress(1.0)
    return part.result(cases)


def simulate_chunk(
    cases: Sequence[Case],
    options: SimOptions,
    progress: Callable[[float], None] | None = None,
    *,
    budget: float | None = None,
) -> ChunkMetrics:
    """Integrate one chunk of cases of one structure; its metrics, for :func:`simulate`.

    Parameters
    ----------
    cases : sequence of Case
        The chunk (see :func:`simulate`).
    options : SimOptions
        Timing and scenario.
    progress : callable, optional
        Called with the fraction of the chunk done, in [0, 1].
    budget : float, optional
        Candidate-steps allowed (:mod:`jointlab.sim.budget`); resolved from the options
        when not given.  A chunk estimated beyond it, or whose recorded series would
        exceed the memory budget, raises ``BudgetError`` before integrating.

    Returns
    -------
    ChunkMetrics
        Picklable; ``ChunkMetrics.concatenate`` joins chunks, ``.result(cases)`` makes
        the :class:`BatchResult`.
    """
    cases = list(cases)
    params = pack(cases)
    system = ClosedLoop(params, options.demand, options.locked_link, options.locked_joints)
    x0 = system.initial_state(options.initial_angle)
    linear = linearise(system, x0)
    saturating = np.asarray(params.saturate).any(axis=1)  # any motor of the case
    # The exponential integrators treat N = f − L x as a smooth remainder.  Inputs inside
    # L (a reference generator) are exact; a time-based reference slow against the
    # samples is fine too (its extrapolation over a step is accurate to (2π f h)⁴ / 24).
    # Noise and load disturbances are fast inputs of time, and the smoothed Coulomb sign
    # is steep at rest: those cases go to RK4 (an explicit ETD request is refused for the
    # inputs).
    generated = params.reference.n_states > 0
    smooth = generated or params.reference.bandwidth_hz * options.output_step <= SMOOTH_INPUT
    bandwidth = max((c.disturbances.bandwidth_hz for c in cases if c.disturbances), default=0.0)
    if bandwidth > 0 and options.method in EXPONENTIAL:
        raise ValueError(
            f"method={options.method!r} cannot follow torque-sensor noise or load "
            "disturbances (fast inputs of time outside its linear part): use 'rk4' or 'auto'"
        )
    if options.method in EXPONENTIAL:
        chosen = np.full(len(cases), options.method)
    elif options.method == "auto" and smooth and not params.physics.coulomb:
        chosen = np.where(saturating | (bandwidth > 0), "rk4", "etdab4")
    else:
        chosen = np.full(len(cases), "rk4")
    rk4_limit = options.max_step
    if bandwidth > 0:  # ≥ 20 RK4 steps per period of the fastest noise component
        step = 1.0 / (20.0 * bandwidth)
        rk4_limit = step if rk4_limit is None else min(step, rk4_limit)
    # the fastest pole sets the RK4 steps only (an eigenvalue problem per candidate):
    # the exponential steppers' candidates need it just to explain a refusal, below
    rk4 = chosen == "rk4"
    poles = np.zeros(len(cases))
    if rk4.any():
        poles[rk4] = fastest_pole(linear[rk4])
    rk4_substeps = substeps(poles, options.output_step, options.stability_factor, rk4_limit)
    etd_substeps = 1
    if options.max_step is not None:
        etd_substeps = int(substeps(np.zeros(1), options.output_step, 1.0, options.max_step)[0])
    nsub = np.where(chosen == "rk4", rk4_substeps, etd_substeps)

    def pole_without_coulomb(i: int) -> float:
        one = ClosedLoop(
            pack([without_coulomb(cases[i])]),
            options.demand,
            options.locked_link,
            options.locked_joints,
        )
        return float(fastest_pole(linearise(one, one.initial_state(options.initial_angle)))[0])

    budget = resolve_budget(options.max_steps) if budget is None else budget
    if not rk4.all() and float(np.sum(nsub.astype(float))) * (options.n_samples - 1) > budget:
        poles = fastest_pole(linear)  # check_work refuses, naming the worst one's pole
    check_work(
        cases,
        nsub,
        poles,
        step if bandwidth > 0 else None,
        options.n_samples - 1,
        options.output_step,
        budget,
        pole_without_coulomb,
    )
    if options.record:
        _, probe = system.evaluate(0.0, x0, signals=True)
        widths = sum(v.shape[1] for v in probe.values())
        check_memory(len(cases), options.n_samples, widths, options.duration)
    collector = _Collector(system, options, len(cases))
    groups = [
        (str(method), int(n), np.flatnonzero((nsub == n) & (chosen == method)))
        for method in np.unique(chosen)
        for n in np.unique(nsub[chosen == method])
    ]
    cost = {"rk4": 4, "etdrk4": 4, "etdab4": 1}  # field evaluations per substep
    work = np.array([len(i) * (cost[m] * n + 1) for m, n, i in groups], dtype=float)
    done = np.concatenate([[0.0], np.cumsum(work)]) / work.sum()
    for g, (method, n, index) in enumerate(groups):
        report = None
        if progress is not None:

            def report(f, g=g):
                progress(done[g] + f * (done[g + 1] - done[g]))

        group = ClosedLoop(
            params.subset(cases, index),  # = pack([cases[i] for i in index])
            options.demand,
            options.locked_link,
            options.locked_joints,
        )
        _run(group, x0[index], linear[index], n, method, options, collector, index, report)
    return collector.metrics(nsub, chosen)


def _run(system, x, linear, nsub, method, options, collector, index, report=None):
    dt = options.output_step
    h = dt / nsub
    dead = np.zeros(x.shape[0], dtype=bool)
    every = max(1, options.n_samples // 100)
    stepper: ClassicalRK4 | ExponentialAdams | ExponentialRK4
    if method == "etdrk4":
        stepper = ExponentialRK4(system, x, h, linear)
    elif method == "etdab4":
        stepper = ExponentialAdams(system, x, h, linear)
    else:
        stepper = ClassicalRK4(system, h)
    compiled = kernel.resolve(options.backend) == kernel.COMPILED
    if compiled and kernel.coverage(system, method, options.record) is None:
        record = None
        if options.record:  # the kernel writes into the collector's series block
            if collector.block is None:
                with np.errstate(all="ignore"):
                    collector.allocate(system.evaluate(0.0, x, signals=True)[1])
            record = (collector.block, collector.columns, index)
        out = kernel.run_group(system, x, nsub, stepper, options, record)
        collector.steady[index] = out["steady"]
        collector.final[index] = out["final"]
        collector.final_state[index] = out["final_state"]
        collector.peak_torque[index] = out["peak_torque"]
        collector.peak_speed[index] = out["peak_speed"]
        if collector.envelope_margin is not None:
            collector.envelope_margin[index] = out["envelope_margin"]
        if collector.thermal_rise is not None:
            collector.thermal_rise[index] = out["thermal_rise"]
            collector.heat_power[index] = out["heat_power"]
        if collector.peak_rise is not None:
            collector.peak_rise[index] = out["peak_rise"]
        died = out["died"]
        for t in np.unique(died[died >= 0]):
            collector.diverged(index[died == t], float(t))
        if report is not None:
            report(1.0)
        return
    with np.errstate(all="ignore"):
        f, sig = system.evaluate(0.0, x, signals=True)
        for i in range(options.n_samples):
            t = i * dt
            if i > 0:
                for j in range(nsub):
                    x, f, got = stepper.step(t - dt + j * h, x, f, signals=j == nsub - 1)
                sig = got if got is not None else sig
                new = escaped(x, system.n_dynamic) & ~dead
                if new.any():
                    collector.diverged(index[new], t)
                    dead |= new
                if dead.any():
                    x[dead] = 0.0
                    f, sig = system.evaluate(t, x, signals=True)
            collector.sample(index, i, t, x, sig)
            if report is not None and i % every == 0:
                report(i / options.n_samples)


class _Collector:
    """Gathers samples, steady-window peaks and accumulator snapshots from all groups
    (private working state; :meth:`metrics` hands the public :class:`ChunkMetrics` on).

    With ``Physics(voltage_envelope=True)`` it also keeps, per motor, the smallest margin
    to the voltage envelope over the steady window's samples; with ``thermal=True`` the
    winding temperature rise, stepped exactly per output sample from the sampled heat
    power (:func:`thermal_step`), and its peak over the run.  The winding temperature
    does not act back on the dynamics (R is constant) and its time constant (tens of
    seconds) is far slower than the 1-ms samples, so it needs no state in the core.
    """

    def __init__(self, system: ClosedLoop, options: SimOptions, batch: int) -> None:
        self.options = options
        self.accumulators = system.accumulators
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
        # the recorded series: views of one block (batch, samples, Σ widths), which the
        # compiled path (jointlab.sim.kernel) fills in place too
        self.block: np.ndarray | None = None
        self.columns: dict[str, tuple[int, int]] = {}
        # physics extensions (None when off: no per-sample work)
        p = system.params
        self.physics = p.physics
        drives = [d for d in (p.rigid, p.elastic) if d is not None]

        def motors(name):
            return np.concatenate([getattr(d, name) for d in drives], axis=1)

        self.stall_torque, self.no_load_speed = motors("stall"), motors("no_load")
        self.envelope_margin: np.ndarray | None = None
        self.thermal_rise: np.ndarray | None = None
        self.peak_rise: np.ndarray | None = None
        if p.physics.voltage_envelope or p.physics.thermal:
            self.motor_kt, self.motor_resistance = motors("kt"), motors("resistance")
        if p.physics.voltage_envelope:
            self.motor_voltage = motors("voltage")
            self.envelope_margin = np.full((batch, system.n_motors), np.inf)
        if p.physics.thermal:
            self.motor_rth = motors("thermal_resistance")
            self.motor_tau = motors("thermal_time_constant")
            self.thermal_rise = np.zeros((batch, system.n_motors))
            self.peak_rise = np.zeros((batch, system.n_motors))
            self.heat_power = np.zeros((batch, system.n_motors))

    def diverged(self, index: np.ndarray, t: float) -> None:
        for i in index:
            self.status[i] = "diverged"
            self.message[i] = divergence_message(t)

    def sample(self, index: np.ndarray, i: int, t: float, x, sig: dict) -> None:
        """Take sample i (at time t) of the group `index`: state x, its signals `sig`."""
        opts = self.options
        acc = x[:, self.n_dynamic :]
        if i == opts.steady_index:
            self.steady[index] = acc
        if i == opts.n_samples - 1:
            self.final[index] = acc
            self.final_state[index] = x
        if self.thermal_rise is not None:
            power = (sig["motor_torque"] / self.motor_kt[index]) ** 2 * self.motor_resistance[
                index
            ]
            if i > 0:
                rise = thermal_step(
                    self.thermal_rise[index],
                    self.heat_power[index],
                    power,
                    opts.output_step,
                    self.motor_rth[index],
                    self.motor_tau[index],
                )
                self.thermal_rise[index] = rise
                if self.peak_rise is not None:  # allocated with thermal_rise
                    self.peak_rise[index] = np.maximum(self.peak_rise[index], rise)
            self.heat_power[index] = power
        if not (opts.record or i >= opts.steady_index):
            return
        if i >= opts.steady_index:
            self.peak_torque[index] = np.maximum(
                self.peak_torque[index], np.abs(sig["motor_torque"])
            )
            self.peak_speed[index] = np.maximum(self.peak_speed[index], np.abs(sig["motor_speed"]))
            if self.envelope_margin is not None:
                margin = envelope_margin(
                    sig["motor_torque"],
                    sig["motor_speed"],
                    self.motor_kt[index],
                    self.motor_resistance[index],
                    self.motor_voltage[index],
                    self.physics.envelope,
                )
                self.envelope_margin[index] = np.minimum(self.envelope_margin[index], margin)
        if opts.record:
            if self.block is None:
                self.allocate(sig)
            for name, value in sig.items():
                self.series[name][index, i] = value

    def allocate(self, sig: dict) -> None:
        """The recorded series of the chunk, zero, as views of one block: one series per
        signal of `sig` (arrays (group, width)), in its order (:attr:`columns`)."""
        widths = {name: value.shape[1] for name, value in sig.items()}
        self.block = np.zeros((len(self.status), self.options.n_samples, sum(widths.values())))
        start = 0
        for name, width in widths.items():
            self.columns[name] = (start, width)
            self.series[name] = self.block[:, :, start : start + width]
            start += width

    def metrics(self, substeps: np.ndarray, methods: np.ndarray) -> ChunkMetrics:
        """The chunk's metrics once every group has run: a public, picklable record."""
        return ChunkMetrics(
            options=self.options,
            accumulators={str(name): sl for name, sl in self.accumulators.items()},
            status=self.status,
            message=self.message,
            substeps=np.asarray(substeps),
            methods=np.asarray(methods),
            steady=self.steady,
            final=self.final,
            final_state=self.final_state,
            peak_torque=self.peak_torque,
            peak_speed=self.peak_speed,
            envelope_margin=self.envelope_margin,
            peak_rise=self.peak_rise,
            series=self.series,
            stall_torque=self.stall_torque,
            no_load_speed=self.no_load_speed,
        )
