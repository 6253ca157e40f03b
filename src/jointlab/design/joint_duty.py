""":func:`jointlab.design.joint.design_joint` over a duty cycle: how the tasks combine.

A duty cycle (:class:`~jointlab.models.task.DutyCycle`, e.g. ``--task walk.csv --task
stairs.csv --task-weights 0.7,0.3``) runs every step of the method on each task on its
own, each over its own length; the results combine by the rules of :data:`DUTY_RULES`:
losses and costs as the weighted sum Σ wᵢ xᵢ (:func:`jointlab.design.duty.combine_summaries`),
feasible only where feasible on every task, margins the worst over the tasks.  One task
(a :class:`~jointlab.models.task.Task`, or a duty cycle of one) reduces to the method on
that task, with the same numbers.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import Any

import numpy as np

from jointlab.constants import Window
from jointlab.design.duty import combine_frames
from jointlab.errors import ParameterError
from jointlab.models.task import DutyCycle, Task
from jointlab.sim.feasibility import Check, FeasibilityReport
from jointlab.sim.simulate import SimOptions, simulate

DUTY_RULES = {
    "dd": "lowest weighted loss among the motors feasible on every task",
    "position_alpha": "smallest α whose phase lag meets the bound on every task (each task's "
    "lag at its own bandwidth; the sweep's phase_lag_s is the worst over the tasks)",
    "selection": "select_qdd / select_sea with duty=: the costs are the weighted sums, a "
    "candidate is feasible on every task",
    "torque_alpha": "smallest α whose relative RMS torque error meets the bound on every "
    "task (the sweep's relative_error is the worst over the tasks)",
    "cutoff": "grid from the largest task bandwidth; the cutoff feasible on every task with "
    "the lowest weighted loss",
    "designs": "each design simulated on each task: energies and RMS torques the weighted "
    "sum, the RMS error the root of the weighted mean square, peaks the largest, feasible "
    "only if feasible on every task, each margin the worst over the tasks",
}
"""The rule of each step of :func:`~jointlab.design.joint.design_joint` over several tasks."""


def as_duty(task: Task | DutyCycle) -> DutyCycle:
    """`task` as a duty cycle: a Task is a cycle of one task of weight 1."""
    if isinstance(task, DutyCycle):
        for i, each in enumerate(task.tasks):
            if not isinstance(each, Task):
                raise ParameterError(f"task.tasks[{i}]", type(each).__name__, "must be a Task")
        return task
    if not isinstance(task, Task):
        raise ParameterError(
            "task", type(task).__name__, "must be a Task (load_task) or a DutyCycle of Tasks"
        )
    return DutyCycle((task,))


def task_run(task: Task) -> SimOptions:
    """The options of a design run on one task: its length, from its first sample."""
    return SimOptions(duration=task.duration, initial_angle="reference")


def check_unscreened(
    duty: DutyCycle, simulations: int, max_cases: int, top: int | None, kind: str = ""
) -> None:
    """Refuse a duty cycle over a selection that would be screened (:func:`screen_rule`).

    The screen ranks the candidates on one sinusoid (``select_qdd`` refuses
    ``screen_top`` with a duty cycle), so a selection of more than `max_cases` brute-force
    simulations, or any with `screen_top`, cannot take several tasks.
    """
    if len(duty.tasks) == 1 or (top is None and simulations <= max_cases):
        return
    role = f"{kind.upper()} " if kind else ""
    why = (
        f"the catalogue's {role}selection needs {simulations:,} closed-loop simulations, "
        f"over the limit of {max_cases:,}, so it would be screened"
        if top is None
        else f"a screen was asked for (screen_top={top})"
    )
    raise ParameterError(
        "task",
        ", ".join(t.source for t in duty.tasks),
        f"is a duty cycle of {len(duty.tasks)} tasks (--task given {len(duty.tasks)} "
        f"times) and {why}; the screen ranks the candidates on one sinusoidal task, so a "
        "duty cycle cannot be screened: give one --task, or a smaller catalogue folder",
    )


def simulate_tasks(
    duty: DutyCycle,
    make_cases: Callable[[Task], list],
    progress: Callable[[float], None] | None,
) -> list:
    """One batch per task of `duty`: ``simulate(make_cases(task), task_run(task))``."""
    n = len(duty.tasks)
    batches = []
    for k, task in enumerate(duty.tasks):
        report = None
        if progress is not None:

            def report(f: float, k: int = k) -> None:
                progress((k + f) / n)

        batches.append(simulate(make_cases(task), replace(task_run(task), record=False), report))
    return batches


def weighted_loss(
    duty: DutyCycle, batches: Sequence[Any], window: Window, mass_limit: float | None
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Per case: the weighted loss Σ wᵢ Lᵢ [J], feasible on every task, the violations."""
    weights = duty.weights or ()
    loss = sum(w * b.total_loss(window) for w, b in zip(weights, batches, strict=True))
    ok = np.isfinite(loss)
    for b in batches:
        ok = ok & b.feasible_with(mass_limit)
    labels = _labels(duty)
    violated = [
        "; ".join(
            dict.fromkeys(
                f"{v}{label}"
                for b, label in zip(batches, labels, strict=True)
                for v in b.feasibility(i, mass_limit).violations
            )
        )
        for i in range(len(batches[0]))
    ]
    return np.asarray(loss, dtype=float), np.asarray(ok, dtype=bool), violated


def _labels(duty: DutyCycle) -> list[str]:
    if len(duty.tasks) == 1:
        return [""]
    return [f" (task {t.source})" for t in duty.tasks]


def worst_sweep(
    duty: DutyCycle, frames: Sequence[Any], decide: str, weighted: Sequence[str]
) -> Any:
    """The sweep table of a duty cycle: `weighted` columns Σ wᵢ xᵢ, `decide` the worst
    (largest; NaN if unmeasured on any task) over the tasks, with one ``<decide>_task<i>``
    column per task; the table itself for one task."""
    if len(frames) == 1:
        return frames[0]
    out = combine_frames(duty, frames, weighted)
    values = np.column_stack([np.asarray(f[decide], dtype=float) for f in frames])
    out[decide] = values.max(axis=1)
    for i in range(values.shape[1]):
        out[f"{decide}_task{i + 1}"] = values[:, i]
    return out


def worst_report(
    reports: Sequence[FeasibilityReport], sources: Sequence[str]
) -> FeasibilityReport:
    """The feasibility over every task: per check, the task where it is tightest.

    The status is the first task's that diverged ("ok" when none did); each check (name,
    subject) is taken from the task where it failed, else where its margin is the
    smallest, its message naming that task.
    """
    if len(reports) == 1:
        return reports[0]
    status, message = "ok", ""
    for r, source in zip(reports, sources, strict=True):
        if r.status != "ok":
            status, message = r.status, f"{r.status_message} (task {source})"
            break
    checks: list[Check] = []
    for k, first in enumerate(reports[0].checks):
        options = [(r.checks[k], s) for r, s in zip(reports, sources, strict=True)]
        if any(c.name != first.name or c.subject != first.subject for c, _ in options):
            raise ValueError("the tasks' feasibility reports do not share their checks")
        check, source = min(
            options,
            key=lambda cs: (
                cs[0].passed,
                not cs[0].ran,
                math.inf if cs[0].margin is None else cs[0].margin,
            ),
        )
        checks.append(replace(check, message=f"{check.message} (task {source})"))
    return FeasibilityReport(status, message, tuple(checks))


def task_run_dict(source: str, weight: float, run: Any, mass_limit: float | None) -> dict:
    """One task's run of a design over a duty cycle, in ``designs[i]["tasks"]``."""
    report = run.feasibility(mass_limit)
    return {
        "source": source,
        "weight": weight,
        "energy": {"full": run.energy("full"), "steady": run.energy("steady")},
        "rms_error_rad": {"full": run.rms_error("full"), "steady": run.rms_error("steady")},
        "feasible": report.feasible,
        "violations": report.violations,
    }


def dd_table(dds, loss, ok, violated, window) -> Any:
    """The DD candidates' table: id, name, mass, loss [J], feasible, violations."""
    import pandas as pd

    return pd.DataFrame(
        {
            "motor_id": [d.motor.id for d in dds],
            "motor_name": [d.motor.name for d in dds],
            "mass_kg": [d.mass for d in dds],
            f"loss_{window}_J": loss,
            "feasible": ok,
            "violated": violated,
        }
    )


def pick_cutoff(grid, duty, batches, mass_limit, window) -> tuple[float | None, Any]:
    """The feasible cutoff (on every task) with the lowest weighted loss, and the table."""
    import pandas as pd

    loss, ok, violated = weighted_loss(duty, batches, window, mass_limit)
    if len(batches) == 1:
        rms = batches[0].rms_error(window)[:, 0]
    else:  # the root of the weighted mean square, as Design.rms_error
        pairs = zip(duty.weights, batches, strict=True)
        rms = np.sqrt(sum(w * b.rms_error(window)[:, 0] ** 2 for w, b in pairs))
    table = pd.DataFrame(
        {
            "cutoff_Hz": grid,
            f"loss_{window}_J": loss,
            "rms_error_rad": rms,
            "feasible": ok,
            "violated": violated,
        }
    )
    if not ok.any():
        return None, table
    return float(grid[int(np.argmin(np.where(ok, loss, np.inf)))]), table
