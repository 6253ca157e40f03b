"""The thesis's whole method on the user's joint: gains, DD baseline, QDD, SEA, QDD+SEA.

:func:`design_joint` runs the steps of thesis Ch. 3–5 on a task from data
(:class:`~jointlab.models.task.Task`) and an arm from a file
(:func:`~jointlab.models.robot_file.load_robot`), with the parts of a catalogue:

1. the position gains by pole placement (Eq. 3.5) on the arm with the DD baseline's
   rotor, α by the rule of Sec. 3.1 (:data:`LAG_BOUND`);
2. the DD baseline: a named motor, or the motor-only candidate with the lowest loss;
3. the QDD by the costs E1–E3 (Sec. 4.1, :func:`~jointlab.design.selection.select_qdd`);
4. the SEA by the three tests of Fig. 4.4 (:func:`~jointlab.design.selection.select_sea`),
   then its torque α re-tuned (Sec. 4.2.4, :data:`TORQUE_BOUND`);
   over a real catalogue only its compatible (motor, gearhead) pairs are candidates, and
   a selection of more than `max_cases` simulations is screened, then verified
   (:data:`SCREEN_TOP`, :func:`screen_rule`);
5. the redundant joint from the chosen QDD and SEA, its cutoff by :func:`cutoff_grid`;
6. every design simulated in closed loop on the task.

Every step reuses the library's own selection, tuning and simulation functions.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from jointlab.components.actuators import (
    Actuator,
    DirectDrive,
    QuasiDirectDrive,
    Redundant,
    SeriesElastic,
)
from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.constants import Window
from jointlab.design.duty import combine_summaries
from jointlab.design.joint_candidates import Candidates, screen_rule
from jointlab.design.joint_duty import (
    DUTY_RULES,
    as_duty,
    check_unscreened,
    dd_table,
    pick_cutoff,
    simulate_tasks,
    task_run,
    task_run_dict,
    weighted_loss,
    worst_report,
    worst_sweep,
)
from jointlab.design.redundant import bandwidth_3db, sea_torque_loop_tf
from jointlab.design.screen import SCREEN_TOP
from jointlab.design.selection import SelectionResult, select_qdd, select_sea
from jointlab.design.tuning import (
    POSITION_ALPHAS,
    TORQUE_ALPHAS,
    propose_alpha,
    sweep_position_alpha,
    sweep_torque_alpha,
)
from jointlab.errors import ParameterError
from jointlab.models.arm import Arm
from jointlab.models.case import Case, Joint
from jointlab.models.control import JointController, LowPassSplit, PositionPD, TorqueLoop
from jointlab.models.references import Sinusoid
from jointlab.models.task import DutyCycle, Task
from jointlab.sim.feasibility import FeasibilityReport
from jointlab.sim.results import SimulationResult
from jointlab.sim.simulate import simulate
from jointlab.tables import json_ready
from jointlab.thesis.designs import POSITION_ALPHA, SELECTION_TORQUE_ALPHA

LAG_BOUND = 0.020
"""Position α rule (Sec. 3.1): the smallest α of :data:`POSITION_ALPHAS` whose phase lag,
at the task's bandwidth, is at most 20 ms ("less than 20 ms, which is acceptable"). [s]"""
TORQUE_BOUND = 0.02
"""SEA α rule (Sec. 4.2.4): the smallest α of :data:`TORQUE_ALPHAS` whose RMS
torque-tracking error (link locked) is at most 2 % of the RMS demand. [-]"""
CUTOFF_POINTS = 9
"""How many cutoffs :func:`cutoff_grid` proposes."""
MAX_CASES = 20_000
"""Most closed-loop simulations a selection of :func:`design_joint` runs by brute force:
a selection over more is screened, then verified (:func:`screen_rule`); more DD
candidates than this are refused."""
KINDS = ("dd", "qdd", "sea", "redundant")

Progress = Callable[[float], None]


def cutoff_grid(task_bandwidth_hz: float, sea_bandwidth_hz: float) -> np.ndarray:
    """The cutoffs tried for the redundant joint's torque split. [Hz]

    The rule: the SEA takes the low-pass part of the torque demand (Fig. 5.3), so the
    cutoff must lie below the SEA torque loop's −3 dB bandwidth f_b (it cannot track
    above it) and span the task's spectrum, whose bandwidth is f_t (99.9 % of the rate's
    energy below it): :data:`CUTOFF_POINTS` log-spaced values from f_t / 4 (the QDD
    carries almost all of the task) to min(f_b, 4 f_t) (the SEA carries almost all of it).
    :func:`design_joint` simulates each on the task and keeps the feasible one (both
    motors within their limits) with the lowest steady-window loss.
    """
    if not (math.isfinite(task_bandwidth_hz) and task_bandwidth_hz > 0):
        raise ParameterError("task_bandwidth_hz", task_bandwidth_hz, "must be > 0 [Hz]")
    high = min(sea_bandwidth_hz, 4.0 * task_bandwidth_hz)
    low = min(task_bandwidth_hz / 4.0, high / 16.0)
    return np.geomspace(low, high, CUTOFF_POINTS)


@dataclass(frozen=True)
class Design:
    """One actuator type's design on the task (or duty cycle), simulated in closed loop.

    Attributes
    ----------
    actuator : {"dd", "qdd", "sea", "redundant"}
    case : Case or None
        None where nothing of this type was feasible in its selection (over a duty cycle,
        the case on the first task).
    result : SimulationResult or None
        The closed-loop run on the task (with series); over a duty cycle, the run on the
        first task.
    reason : str
        Why there is no design ("" when there is).
    runs : tuple of SimulationResult
        Over a duty cycle of several tasks, the run on each task (empty for one task).
    weights : tuple of float
        The duty cycle's normalised weights, one per run. [-]
    sources : tuple of str
        The tasks' sources, one per run.
    """

    actuator: str
    case: Case | None
    result: SimulationResult | None = field(default=None, repr=False)
    reason: str = ""
    runs: tuple[SimulationResult, ...] = field(default=(), repr=False)
    weights: tuple[float, ...] = ()
    sources: tuple[str, ...] = ()

    @property
    def feasible(self) -> bool:
        """Simulated, not diverged, and every limit check passed (on every task)."""
        if not self.runs:
            return self.result is not None and self.result.feasible
        return all(r.feasible for r in self.runs)

    def feasibility(self, mass_limit: float | None = None) -> FeasibilityReport | None:
        """The limit checks; over a duty cycle, each the tightest over the tasks
        (:func:`~jointlab.design.joint_duty.worst_report`); None without a design."""
        if self.result is None:
            return None
        if not self.runs:
            return self.result.feasibility(mass_limit)
        return worst_report([r.feasibility(mass_limit) for r in self.runs], self.sources)

    def energy(self, window: Window = "steady") -> dict[str, float] | None:
        """Heat, friction and total loss over all motors [J], over a duty cycle the
        weighted sum Σ wᵢ Eᵢ; None without a design."""
        if self.result is None:
            return None
        if not self.runs:
            return self.result.energy(window)
        return combine_summaries(self.weights, [r.energy(window) for r in self.runs])

    def rms_error(self, window: Window = "steady") -> float:
        """RMS position error [rad]; over a duty cycle √(Σ wᵢ eᵢ²)."""
        assert self.result is not None
        if not self.runs:
            return self.result.rms_error(window)
        errors = [r.rms_error(window) for r in self.runs]
        return math.sqrt(math.fsum(w * e**2 for w, e in zip(self.weights, errors, strict=True)))

    def motors(self) -> list[dict[str, Any]]:
        """Per motor: losses, peaks, limits (:meth:`SimulationResult.motors`); over a
        duty cycle combined by :func:`~jointlab.design.duty.combine_summaries`."""
        assert self.result is not None
        if not self.runs:
            return self.result.motors()
        runs = [{"motors": r.motors()} for r in self.runs]
        return combine_summaries(self.weights, runs)["motors"]

    def to_dict(self, mass_limit: float | None = None) -> dict[str, Any]:
        """The design's object in ``design.json``."""
        if self.case is None or self.result is None:
            return {"actuator": self.actuator, "feasible": False, "reason": self.reason}
        joint = self.case.joints[0]
        ctrl = joint.controller
        gains: dict[str, Any] = {"position": {"kp": ctrl.position.kp, "kd": ctrl.position.kd}}
        if ctrl.torque is not None:
            gains["torque"] = {
                "kp": ctrl.torque.kp,
                "kd": ctrl.torque.kd,
                "derivative": ctrl.torque.derivative,
            }
        if ctrl.split is not None:
            gains["cutoff_Hz"] = ctrl.split.cutoff_hz
        report = self.feasibility(mass_limit)
        assert report is not None
        margins = {
            f"{c.name}:{c.subject}": {"margin": c.margin, "unit": c.unit, "passed": c.passed}
            for c in report.checks
            if c.ran
        }
        out: dict[str, Any] = {
            "actuator": self.actuator,
            "parts": parts(joint.actuator),
            "mass_kg": joint.actuator.mass,
            "gains": gains,
            "energy": {"full": self.energy("full"), "steady": self.energy("steady")},
            "rms_error_rad": {"full": self.rms_error("full"), "steady": self.rms_error("steady")},
            "motors": self.motors(),
            "feasible": report.feasible,
            "violations": report.violations,
            "margins": margins,
            "checks": [c.to_dict() for c in report.checks],
        }
        if self.runs:
            out["tasks"] = [
                task_run_dict(source, weight, run, mass_limit)
                for source, weight, run in zip(self.sources, self.weights, self.runs, strict=True)
            ]
        return json_ready(out)


def parts(actuator: Actuator) -> dict[str, str]:
    """The catalogue ids of an actuator's parts, by role."""
    out: dict[str, str] = {}
    for role, drive in (("qdd", actuator.rigid), ("sea", actuator.elastic)):
        if drive is None:
            continue
        name = "dd" if role == "qdd" and drive.gearhead is None else role
        out[f"{name}_motor"] = drive.motor.id
        if drive.gearhead is not None:
            out[f"{name}_gearhead"] = drive.gearhead.id
    if actuator.spring is not None:
        out["sea_spring"] = actuator.spring.id
    return out


@dataclass(frozen=True)
class DesignResult:
    """Everything :func:`design_joint` decided and measured.

    Attributes
    ----------
    task : Task
        The task; over a duty cycle, its first task (all of them in `duty`).
    robot : Arm
    designs : tuple of Design
        DD, QDD, SEA, redundant, in that order.
    recommended : str or None
        The feasible type with the lowest total steady-window loss; None if none is.
    why : str
        The reason, and why each other type lost.
    position_alpha, torque_alpha : float
        α of the position loop and of the re-tuned SEA torque loop. [-]
    sweeps : dict of DataFrame
        ``position_alpha``, ``torque_alpha``, ``cutoff``, ``dd``: the tables behind
        each choice.
    qdd_selection, sea_selection : SelectionResult
    settings : dict
        The rules and options used.
    duty : DutyCycle or None
        The tasks and their normalised weights (a one-task cycle for one task).
    """

    task: Task
    robot: Arm
    designs: tuple[Design, ...]
    recommended: str | None
    why: str
    position_alpha: float
    torque_alpha: float | None
    cutoff_hz: float | None
    sweeps: dict[str, Any] = field(repr=False)
    qdd_selection: SelectionResult = field(repr=False)
    sea_selection: SelectionResult = field(repr=False)
    settings: dict[str, Any] = field(default_factory=dict)
    duty: DutyCycle | None = field(default=None, repr=False)

    def design(self, actuator: str) -> Design:
        """The design of one actuator type."""
        for d in self.designs:
            if d.actuator == actuator:
                return d
        raise KeyError(f"no design {actuator!r}; have {', '.join(KINDS)}")

    def to_dict(self) -> dict[str, Any]:
        """The object of ``design.json`` (schema in the README, "Design your own joint")."""
        robot = self.robot
        duty = self.duty or DutyCycle((self.task,))
        mass_limit = self.settings.get("mass_limit_kg")
        return json_ready(
            {
                "task": _task_dict(self.task),
                "tasks": [
                    {**_task_dict(t), "weight": w}
                    for t, w in zip(duty.tasks, duty.weights or (), strict=True)
                ],
                "robot": {
                    "link_mass_kg": robot.link_mass,
                    "link_inertia_kg_m2": robot.link_inertia,
                    "com_distance_m": robot.com_distance,
                    "length_m": robot.length,
                    "load_mass_kg": robot.load_mass,
                    "joint_friction_Nms_rad": robot.joint_friction,
                    "gravity_m_s2": robot.gravity,
                },
                "designs": [d.to_dict(mass_limit) for d in self.designs],
                "recommended": {"actuator": self.recommended, "why": self.why},
                "tuning": {
                    "position_alpha": self.position_alpha,
                    "torque_alpha": self.torque_alpha,
                    "cutoff_Hz": self.cutoff_hz,
                },
                "selection": {
                    "qdd": _selection_summary(self.qdd_selection),
                    "sea": _selection_summary(self.sea_selection),
                },
                "settings": self.settings,
            }
        )


def _task_dict(task: Task) -> dict[str, Any]:
    return {
        "source": task.source,
        "kind": task.kind,
        "duration_s": task.duration,
        "samples": int(np.asarray(task.time).size),
        "periodic": task.periodic,
        "bandwidth_Hz": task.bandwidth_hz,
    }


def _selection_summary(result: SelectionResult) -> dict[str, Any]:
    d = result.to_dict()
    return {
        "candidates": len(result.table),
        "outcome": d["outcome"],
        "reason": d["reason"],
        "chosen": d["chosen"],
        "passed_over": d["passed_over"],
        "screening": d.get("screening"),
    }


def _part(progress: Progress | None, start: float, share: float) -> Progress | None:
    if progress is None:
        return None
    return lambda f: progress(start + share * min(max(f, 0.0), 1.0))


def _position_gains(arm: Arm, dd: DirectDrive, alpha: float) -> PositionPD:
    """Pole placement on the DD arm (Sec. 3.1, Eq. 3.5), as :func:`thesis_position_pd`."""
    rotor = dd.rigid
    return PositionPD.from_alpha(
        arm.link_inertia + rotor.inertia,
        arm.link_mass * arm.com_distance * arm.gravity,
        arm.joint_friction + rotor.damping,
        alpha,
    )


def _check_inputs(task: Task, robot: Any) -> None:
    if task.kind != "angle":
        raise ParameterError("task", task.source, "must be a joint-angle task (t, q), not torque")
    if task.n_joints != 1:
        raise ParameterError("task", task.source, f"has {task.n_joints} joints; design needs 1")
    if not isinstance(robot, Arm):
        raise ParameterError(
            "robot",
            type(robot).__name__,
            "must be a 1-DOF Arm (an [arm] table); chains are "
            "designed joint by joint with select leg",
        )


def design_joint(
    task: Task | DutyCycle,
    robot: Arm,
    catalog: Catalog | None = None,
    *,
    mass_limit: float | None = None,
    dd_motor: str | None = None,
    candidates: Candidates | None = None,
    position_alpha: float | None = None,
    lag_bound: float = LAG_BOUND,
    torque_bound: float = TORQUE_BOUND,
    window: Window = "steady",
    max_cases: int = MAX_CASES,
    screen_top: int | None = None,
    progress: Progress | None = None,
    executor: Executor | None = None,
) -> DesignResult:
    """Design DD, QDD, SEA and QDD+SEA for a task on an arm, and recommend one.

    Parameters
    ----------
    task : Task or DutyCycle
        The joint-angle trajectory (one joint), e.g. from :func:`load_task`; or a duty
        cycle of such tasks with weights, every step then run on each task and the
        results combined by the rules below (:data:`~jointlab.design.joint_duty.DUTY_RULES`).
    robot : Arm
        The 1-DOF arm, e.g. from :func:`load_robot`.
    catalog : Catalog, optional
        Parts; default the thesis's, with its candidate tables (:meth:`Candidates.thesis`);
        any other catalogue offers every part for every role, its compatible
        (motor, gearhead) pairs only (``Catalog.compatible``, :meth:`Candidates.from_catalog`).
    mass_limit : float, optional
        Mass budget of each actuator (QDD + SEA for the redundant joint). [kg]
    dd_motor : str, optional
        Id of the DD baseline's motor; default the feasible motor-only candidate with
        the lowest steady-window loss (each with its own pole placement at α = 17.1).
    candidates : Candidates, optional
        Overrides the parts each type is chosen from.
    position_alpha : float, optional
        Pins the position α; default the rule of :data:`LAG_BOUND`.
    lag_bound : float
        Phase-lag bound of the position α rule. [s]
    torque_bound : float
        Relative RMS torque-error bound of the SEA α rule. [-]
    window : {"steady", "full"}
        Window of the selections' costs and of the energies that decide.
    max_cases : int
        Brute force up to this many simulations per selection; a larger QDD or SEA
        selection is screened, then verified (:func:`screen_rule`); more DD motors are
        refused.
    screen_top : int, optional
        K of the screen; default :data:`SCREEN_TOP` (64), and only for a selection over
        `max_cases`. Given, every selection larger than K is screened.
    progress : callable, optional
        Called with the fraction done in [0, 1].
    executor : Executor, optional
        Runs the selections' chunks (see :func:`select_qdd`).

    Returns
    -------
    DesignResult

    Notes
    -----
    Steps (thesis Ch. 3–5): (1) DD baseline, then the position α by the rule of Sec. 3.1
    on its arm (Fig. 3.2) and the gains by pole placement (Eq. 3.5) on the arm with the
    DD rotor; the same gains drive every design (Table 5.1). (2) QDD by E1–E3 (Eq. 4.1).
    (3) SEA by the three tests of Fig. 4.4 at α = 100 (Sec. 3.2), then α re-tuned on the
    chosen SEA (Sec. 4.2.4). (4) The redundant joint from the chosen QDD and SEA, cutoff
    by :func:`cutoff_grid`. (5) Each design simulated on the task; the recommendation is
    the feasible one with the lowest total loss over `window`.

    A screened selection (:func:`screen_rule`) screens every compatible candidate in
    closed form and simulates only the shortlist, on the task's sinusoid
    (:func:`~jointlab.design.joint_candidates.task_sinusoid`); the chosen design is
    then simulated on the task itself.

    A duty cycle of several tasks (weights wᵢ, normalised to sum 1) runs each step on
    every task, each over its own length, and combines: (1) the DD baseline is the motor
    with the lowest weighted loss Σ wᵢ Lᵢ among those feasible on every task; the
    position α is the smallest meeting the lag bound on every task (each task's lag at
    its own bandwidth). (2, 3) The selections take the cycle (``select_qdd(duty=…)``,
    ``select_sea(duty=…)``): weighted costs, feasible on every task. The SEA torque α is
    the smallest meeting the bound on every task. (4) The cutoff grid starts from the
    largest task bandwidth; the pick is feasible on every task with the lowest weighted
    loss. (5) Each final design runs on each task: its energies are the weighted sums,
    it is feasible only if feasible on every task, each margin is the worst over the
    tasks. A selection that would be screened cannot take a duty cycle (the screen ranks
    on one sinusoid): refused before any simulation. One task, or a cycle of one, gives
    the same numbers as that task alone.
    """
    duty = as_duty(task)
    for each in duty.tasks:
        _check_inputs(each, robot)
    task, weights = duty.tasks[0], duty.weights or ()
    single = len(duty.tasks) == 1
    catalog = catalog or thesis_catalog()
    if candidates is None:
        thesis = catalog == thesis_catalog()
        candidates = (
            Candidates.thesis(catalog) if thesis else Candidates.from_catalog(catalog, "catalog")
        )
    if dd_motor is not None:
        candidates = replace(candidates, dd_motors=(catalog.motor(dd_motor),))
    candidates.check(max_cases)
    sims = candidates.simulations
    for kind in ("qdd", "sea"):
        check_unscreened(duty, sims[kind], max_cases, screen_top, kind)
    screens = {k: screen_rule(sims[k], max_cases, screen_top, task) for k in ("qdd", "sea")}
    if mass_limit is not None and not (math.isfinite(mass_limit) and mass_limit > 0):
        raise ParameterError("mass_limit", mass_limit, "must be a finite number > 0 [kg]")
    options = task_run(task)
    run = replace(options, record=False)
    shares = {"dd": 0.03, "alpha": 0.07, "qdd": 0.1, "sea": 0.55, "retune": 0.1, "cut": 0.1}
    start = 0.0

    def step(name: str) -> Progress | None:
        nonlocal start
        part = _part(progress, start, shares[name])
        start += shares[name]
        return part

    # (1) the DD baseline, compared at the thesis's α, each with its own pole placement
    dds = [DirectDrive(m) for m in candidates.dd_motors]
    dd_gains = [_position_gains(robot, d, POSITION_ALPHA) for d in dds]
    dd_batches = simulate_tasks(
        duty, lambda t: [_case(robot, d, g, t) for d, g in zip(dds, dd_gains, strict=True)],
        step("dd"),
    )  # fmt: skip
    loss, ok, dd_violated = weighted_loss(duty, dd_batches, window, mass_limit)
    pick = int(np.argmin(np.where(ok, loss, np.inf))) if ok.any() else int(np.nanargmin(loss))
    dd = dds[pick]
    dds_table = dd_table(dds, loss, ok, dd_violated, window)
    # ... the position α by the rule on the DD arm (on every task), the gains every design uses
    part = _each(step("alpha"), len(duty.tasks))
    sweep = worst_sweep(
        duty,
        [
            sweep_position_alpha(
                POSITION_ALPHAS,
                actuator=dd,
                arm=robot,
                reference=t,
                options=task_run(t),
                progress=part(k),
            )
            for k, t in enumerate(duty.tasks)
        ],
        "phase_lag_s",
        ["rms_error_rad", "rms_error_steady_rad"],
    )
    if position_alpha is None:
        position_alpha = propose_alpha(
            sweep["alpha"], sweep["phase_lag_s"], rule="below", bound=lag_bound
        )
    position = _position_gains(robot, dd, position_alpha)
    common: dict[str, Any] = dict(
        arm=robot, reference=task, position=position, options=run, window=window
    )
    if not single:
        common["duty"] = duty
    # (2) QDD, E1–E3
    qdd_sel = select_qdd(
        candidates.qdd_motors,
        candidates.qdd_gearheads,
        mass_limit=mass_limit,
        progress=step("qdd"),
        executor=executor,
        compatible=candidates.compatible,
        **_screened(common, *screens["qdd"]),
    )
    # (3) SEA, Fig. 4.4's three tests at the selection α, then the α re-tune
    sea_sel = select_sea(
        candidates.sea_motors,
        candidates.sea_gearheads,
        candidates.sea_springs,
        mass_limit=mass_limit,
        progress=step("sea"),
        executor=executor,
        pairs=None if candidates.compatible is None else candidates.sea_pairs(),
        **_screened(common, *screens["sea"]),
    )
    qdd = _chosen_qdd(qdd_sel, candidates)
    sea = _chosen_sea(sea_sel, candidates)
    torque_alpha, torque_sweep, torque_note = None, None, ""
    retune = _each(step("retune"), len(duty.tasks))
    if sea is not None:
        torque_sweep = worst_sweep(
            duty,
            [
                sweep_torque_alpha(
                    [sea],
                    TORQUE_ALPHAS,
                    arm=robot,
                    reference=t,
                    position=position,
                    options=task_run(t),
                    progress=retune(k),
                )
                for k, t in enumerate(duty.tasks)
            ],
            "relative_error",
            ["rms_demand_Nm", "rms_torque_error_Nm", "rms_torque_error_steady_Nm"],
        )
        try:
            torque_alpha = propose_alpha(
                torque_sweep["alpha"],
                torque_sweep["relative_error"],
                rule="below",
                bound=torque_bound,
            )
        except ValueError as error:
            torque_alpha = SELECTION_TORQUE_ALPHA
            torque_note = f"no α meets the bound ({error}); kept the selection α"
    # (4) the redundant joint and its cutoff
    cutoff, cutoff_table, sea_bw = None, None, None
    cut = step("cut")
    bandwidth = max(t.bandwidth_hz for t in duty.tasks)
    if qdd is not None and sea is not None and torque_alpha is not None:
        loop = TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, torque_alpha)
        sea_bw = bandwidth_3db(sea_torque_loop_tf(sea, loop))
        grid = cutoff_grid(bandwidth, sea_bw)
        red = Redundant(qdd, sea)
        red_batches = simulate_tasks(
            duty, lambda t: [_case(robot, red, position, t, loop, c) for c in grid], cut
        )
        cutoff, cutoff_table = pick_cutoff(grid, duty, red_batches, mass_limit, window)
    # (5) every design in closed loop on the task (each task), with series
    designs = _final_designs(
        robot,
        duty,
        position,
        dd,
        qdd,
        sea,
        torque_alpha,
        cutoff,
        {"qdd": qdd_sel.reason, "sea": sea_sel.reason},
    )
    if progress is not None:
        progress(1.0)
    recommended, why = _recommend(designs, window, mass_limit)
    bandwidths = ", ".join(f"{t.bandwidth_hz:g}" for t in duty.tasks)
    settings: dict[str, Any] = {
        "candidates": candidates.source,
        "candidate_counts": {
            "dd": sims["dd"],
            "qdd": sims["qdd"],
            "sea": sims["sea"] // 3,
        },
        "compatibility": "all motor × gearhead"
        if candidates.compatible is None
        else "the catalogue's compatible pairs",
        "screen_top": {k: v[0] for k, v in screens.items()},
        "screen_rule": f"a selection over {max_cases:,} brute-force simulations is screened, "
        f"then its best {SCREEN_TOP if screen_top is None else screen_top} verified, on the "
        "task's sinusoid" + ("" if single else "; a duty cycle cannot be screened"),
        "dd_motor": dd.motor.id,
        "dd_rule": "named"
        if dd_motor
        else "feasible motor-only candidate with the lowest loss"
        + ("" if single else f" ({DUTY_RULES['dd']})"),
        "mass_limit_kg": mass_limit,
        "window": window,
        "duration_s": options.duration,
        "initial_angle": options.initial_angle,
        "position_alpha_rule": f"smallest α with phase lag <= {1e3 * lag_bound:g} ms at the "
        f"task's bandwidth ({task.bandwidth_hz:g} Hz), Sec. 3.1"
        if single
        else f"smallest α with phase lag <= {1e3 * lag_bound:g} ms on every task, each at "
        f"its own bandwidth ({bandwidths} Hz), Sec. 3.1",
        "torque_alpha_rule": f"smallest α with RMS torque error <= {torque_bound:.1%} of the "
        "RMS demand, link locked, Sec. 4.2.4"
        + ("" if single else ", on every task")
        + (f"; {torque_note}" if torque_note else ""),
        "selection_torque_alpha": SELECTION_TORQUE_ALPHA,
        "cutoff_rule": "feasible cutoff with the lowest loss among "
        f"{CUTOFF_POINTS} log-spaced from task bandwidth / 4 to min(SEA bandwidth, "
        "4 × task bandwidth)"
        if single
        else "cutoff feasible on every task with the lowest weighted loss among "
        f"{CUTOFF_POINTS} log-spaced from the largest task bandwidth ({bandwidth:g} Hz) / 4 "
        "to min(SEA bandwidth, 4 × the largest task bandwidth)",
        "sea_bandwidth_Hz": sea_bw,
        "recommend_rule": f"feasible design with the lowest total loss over the {window} window"
        + ("" if single else " (the weighted sum over the tasks; feasible on every task)"),
        "tasks": [t.source for t in duty.tasks],
        "task_weights": list(weights),
    }
    if not single:
        settings["duty_cycle_rules"] = dict(DUTY_RULES)
    return DesignResult(
        task=task,
        robot=robot,
        designs=designs,
        recommended=recommended,
        why=why,
        position_alpha=float(position_alpha),
        torque_alpha=torque_alpha,
        cutoff_hz=cutoff,
        sweeps={
            "position_alpha": sweep,
            "torque_alpha": torque_sweep,
            "cutoff": cutoff_table,
            "dd": dds_table,
        },
        qdd_selection=qdd_sel,
        sea_selection=sea_sel,
        settings=settings,
        duty=duty,
    )


def _screened(common: dict[str, Any], top: int | None, sine: Sinusoid | None) -> dict:
    """The selection's keywords: `common`, or screened on the task's sinusoid."""
    if top is None:
        return common
    return {**common, "reference": sine, "screen_top": top}


def _case(robot, actuator, position, task, torque=None, cutoff=None) -> Case:
    split = LowPassSplit(float(cutoff)) if cutoff is not None else None
    return Case(robot, (Joint(actuator, JointController(position, torque, split)),), task)


def _each(progress: Progress | None, n: int) -> Callable[[int], Progress | None]:
    """The progress of the k-th of `n` equal parts of a step."""
    return lambda k: _part(progress, k / n, 1 / n) if progress is not None else None


def _chosen_qdd(sel: SelectionResult, c: Candidates) -> QuasiDirectDrive | None:
    if sel.chosen is None:
        return None
    m = Catalog(c.qdd_motors, c.qdd_gearheads)
    return QuasiDirectDrive(m.motor(sel.chosen["motor_id"]), m.gearhead(sel.chosen["gearhead_id"]))


def _chosen_sea(sel: SelectionResult, c: Candidates) -> SeriesElastic | None:
    if sel.chosen is None:
        return None
    s = Catalog(c.sea_motors, c.sea_gearheads, c.sea_springs)
    row = sel.chosen
    return SeriesElastic(
        s.motor(row["motor_id"]), s.gearhead(row["gearhead_id"]), s.spring(row["spring_id"])
    )


def _final_designs(robot, duty, position, dd, qdd, sea, alpha, cutoff, reasons):
    """Each design on each task of `duty`, with series (one run per task)."""
    makers: dict[str, Callable[[Task], Case] | None] = {
        "dd": lambda t: _case(robot, dd, position, t),
        "qdd": None if qdd is None else lambda t: _case(robot, qdd, position, t),
        "sea": None,
        "redundant": None,
    }
    if sea is not None and alpha is not None:
        loop = TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, alpha)
        makers["sea"] = lambda t: _case(robot, sea, position, t, loop)
        if qdd is not None and cutoff is not None:
            red = Redundant(qdd, sea)
            makers["redundant"] = lambda t: _case(robot, red, position, t, loop, cutoff)
    reasons = dict(reasons)
    reasons["redundant"] = (
        "no feasible QDD or SEA to assemble"
        if qdd is None or sea is None
        else "no cutoff of the grid is feasible"
    )
    out = []
    for kind in KINDS:  # one call per design: simulate takes one actuator kind per call
        make = makers[kind]
        if make is None:
            out.append(Design(kind, None, None, reasons.get(kind, "not selected")))
            continue
        cases = [make(t) for t in duty.tasks]
        runs = tuple(
            simulate(c, replace(task_run(t), record=True))[0]
            for c, t in zip(cases, duty.tasks, strict=True)
        )
        if len(runs) == 1:
            out.append(Design(kind, cases[0], runs[0]))
        else:
            sources = tuple(t.source for t in duty.tasks)
            out.append(Design(kind, cases[0], runs[0], "", runs, duty.weights, sources))
    return tuple(out)


def _recommend(designs: Sequence[Design], window: Window, mass_limit) -> tuple[str | None, str]:
    """The feasible design with the lowest total loss, and one sentence per other type."""
    totals = {
        d.actuator: d.energy(window)["total_J"]  # type: ignore[index]
        for d in designs
        if d.result is not None and d.feasibility(mass_limit).feasible  # type: ignore[union-attr]
    }
    dd = designs[0].energy(window)
    lost = []
    if not totals:
        for d in designs:
            lost.append(f"{d.actuator.upper()}: {_failure(d, mass_limit)}")
        return None, "no design is feasible. " + "; ".join(lost) + "."
    best = min(totals, key=lambda k: totals[k])
    head = (
        f"{best.upper()} has the lowest {window}-window loss of the feasible designs, "
        f"{totals[best]:.4g} J"
    )
    if dd is not None and best != "dd":
        head += (
            f" ({100 * (totals[best] / dd['total_J'] - 1):+.1f} % against DD's "
            f"{dd['total_J']:.4g} J)"
        )
    for d in designs:
        if d.actuator == best:
            continue
        if d.actuator in totals:
            lost.append(
                f"{d.actuator.upper()} loses {totals[d.actuator]:.4g} J "
                f"({totals[d.actuator] / totals[best]:.2f}×)"
            )
        else:
            lost.append(f"{d.actuator.upper()} is out: {_failure(d, mass_limit)}")
    return best, head + ". " + "; ".join(lost) + "."


def _failure(design: Design, mass_limit) -> str:
    if design.result is None:
        return design.reason
    violations = design.feasibility(mass_limit).violations  # type: ignore[union-attr]
    return "; ".join(violations) or "feasible"
