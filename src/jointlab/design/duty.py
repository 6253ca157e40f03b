"""Tasks from data in the thesis's studies: their simulation options and duty cycles.

A task (:class:`jointlab.models.task.Task`) runs over its own length, starting on its
first sample (``initial_angle="reference"``); a torque task (columns ``tau``) is a torque
demand (``demand="torque"``, the link free and starting at rest at q = 0).  A duty cycle
(:class:`jointlab.models.task.DutyCycle`) runs each task on its own; its result is the
weighted sum Σ wᵢ xᵢ of the tasks' results (:func:`combine_summaries`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

from jointlab.errors import ParameterError
from jointlab.models.task import DutyCycle, Task
from jointlab.sim.simulate import SimOptions

STEADY_FROM = 0.5
"""Start of the steady window of a task run, as the thesis's motion test [s] (SPEC-NOTES)."""


def task_options(
    task: Task,
    *,
    steady_from: float = STEADY_FROM,
    duration: float | None = None,
    base: SimOptions | None = None,
) -> SimOptions:
    """The simulation options of one task: its length, its first sample, its demand.

    Parameters
    ----------
    task : Task
        An angle task (position tracking) or a torque task (torque demand).
    steady_from : float
        Start of the steady window [s]; must lie before the end of the run.
    duration : float, optional
        Simulated time [s]; default the task's length (a periodic task repeats beyond
        it, another holds its last sample).
    base : SimOptions, optional
        Other settings (integrator, budget) to keep.

    Raises
    ------
    ParameterError
        When `steady_from` is not before the end of the run (names the task).
    """
    length = task.duration if duration is None else duration
    if not steady_from < length:
        raise ParameterError(
            "steady_from",
            steady_from,
            f"must be below the run's {length:g} s (task {task.source})",
        )
    torque = task.kind == "torque"
    fields: dict[str, Any] = {
        "duration": length,
        "steady_from": steady_from,
        "initial_angle": 0.0 if torque else "reference",
        "demand": "torque" if torque else "position",
    }
    if base is None:
        return SimOptions(**fields)
    from dataclasses import replace

    return replace(base, **fields)


def _weights(duty: DutyCycle | Sequence[float], n: int) -> tuple[float, ...]:
    """The normalised weights of a duty cycle, or of weights given as numbers."""
    if isinstance(duty, DutyCycle):
        weights = tuple(duty.weights or ())
    else:
        weights = tuple(float(w) for w in duty)
        if not all(0 < w < math.inf for w in weights):
            raise ValueError(f"weights must be positive and finite, got {weights}")
        total = math.fsum(weights)
        weights = tuple(w / total for w in weights)
    if len(weights) != n:
        raise ValueError(f"{n} results need {n} weights, got {len(weights)}")
    return weights


def combine_summaries(
    duty: DutyCycle | Sequence[float], summaries: Sequence[Mapping[str, Any]]
) -> dict[str, Any]:
    """The duty cycle's summary: the tasks' summaries (same keys) combined key by key.

    `duty` is the :class:`DutyCycle` the summaries ran, or its weights (normalised here).

    Numbers combine as the weighted sum Σ wᵢ xᵢ (energies, costs, errors: the expectation
    per task run), except peaks (keys starting ``peak``), which take the largest, and
    limits, masses and durations (keys ending ``_s``, not rates such as ``_rad_s``),
    which are the same for every task (the first is kept).  Flags
    are all-true; ``status`` is the first one that is not "ok"; other texts are kept
    when equal, else joined with "; ".  A None among numbers gives None.
    """
    return _combine(list(summaries), _weights(duty, len(summaries)), "")


_SAME = ("stall", "no_load", "mass", "limit", "continuous", "kp", "kd", "alpha", "ratio")


def _combine(values: list[Any], weights: Sequence[float], key: str) -> Any:
    first = values[0]
    if isinstance(first, Mapping):
        return {k: _combine([v[k] for v in values], weights, k) for k in first}
    if isinstance(first, list | tuple):
        if all(isinstance(v, list | tuple) and len(v) == len(first) for v in values) and all(
            isinstance(x, Mapping) for x in first
        ):
            return [_combine([v[i] for v in values], weights, key) for i in range(len(first))]
        return first if all(v == first for v in values) else [list(v) for v in values]
    if isinstance(first, bool):
        return all(bool(v) for v in values)
    if isinstance(first, str) or first is None and all(isinstance(v, str | None) for v in values):
        if key == "status":
            return next((v for v in values if v != "ok"), "ok")
        texts = [v for v in values if v]
        if all(v == first for v in values):
            return first
        return "; ".join(dict.fromkeys(texts))
    if any(v is None for v in values):
        return None
    numbers = [float(v) for v in values]
    if key.startswith(("peak", "max", "substeps")):
        return max(numbers)
    duration = key.endswith("_s") and not key.endswith(("_rad_s", "_m_s")) and "lag" not in key
    if any(part in key for part in _SAME) or duration:
        return numbers[0]
    return math.fsum(w * x for w, x in zip(weights, numbers, strict=True))


def combine_frames(
    duty: DutyCycle | Sequence[float], frames: Sequence[Any], columns: Sequence[str]
) -> Any:
    """The duty cycle's sweep table: `columns` as the weighted sums Σ wᵢ xᵢ of the tasks'
    tables (same rows, e.g. one per α), ``status`` the first that is not "ok"; other
    columns from the first table."""
    weights = _weights(duty, len(frames))
    out = frames[0].copy()
    for column in columns:
        out[column] = sum(
            w * f[column].astype(float) for w, f in zip(weights, frames, strict=True)
        )
    if "status" in out:
        out["status"] = [
            next((f["status"].iloc[i] for f in frames if f["status"].iloc[i] != "ok"), "ok")
            for i in range(len(out))
        ]
    return out
