"""The work and memory budgets of a simulation, checked before it starts (issue 13).

A run whose fixed RK4 step follows a very fast closed-loop pole (a torque loop of huge
gain, a Coulomb sign smoothed over 1e-12 rad/s, sensor noise of 1 GHz) would take days
without a word, and a long recorded run would die of out-of-memory.  :func:`check_work`
estimates both from the substeps that :func:`jointlab.sim.simulate.simulate_chunk` has
chosen and refuses, naming the parameter that makes the system that stiff, unless the
caller allows more work with ``SimOptions(max_steps=...)`` (``--max-steps N`` on the
command line, which sets :func:`work_budget` for the whole command).
"""

from __future__ import annotations

import contextlib
import contextvars
import math
from collections.abc import Iterator, Sequence
from dataclasses import replace

import numpy as np

from jointlab.errors import BudgetError
from jointlab.models.case import Case

WORK_BUDGET = 2e8
"""Candidate-steps (integrator substeps × candidates, per chunk) a simulation may take
by default: about a minute of RK4 on one core.  The thesis's studies need at most a few
million (``tune torque``: 3.4e6)."""

MEMORY_BUDGET = 4 * 2**30
"""Bytes the recorded time series of one chunk may take [B] (4 GiB)."""

_BUDGET: contextvars.ContextVar[float | None] = contextvars.ContextVar(
    "jointlab_work_budget", default=None
)


@contextlib.contextmanager
def work_budget(max_steps: float | None) -> Iterator[None]:
    """Allow `max_steps` candidate-steps per chunk to every simulation run inside (None: default).

    Used by the command line for ``--max-steps``; a ``SimOptions(max_steps=...)`` given
    to a simulation takes precedence.
    """
    check_max_steps(max_steps, "max_steps")
    token = _BUDGET.set(max_steps)
    try:
        yield
    finally:
        _BUDGET.reset(token)


def check_max_steps(value: object, name: str) -> None:
    """`value` must be None or a number > 0 (a count of candidate-steps)."""
    if value is None:
        return
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
        raise BudgetError(f"{name} must be a number > 0 (candidate-steps), got {value!r}")


def resolve_budget(max_steps: float | None) -> float:
    """The budget of one simulation: `max_steps`, else :func:`work_budget`'s, else the default."""
    check_max_steps(max_steps, "SimOptions.max_steps")
    if max_steps is not None:
        return float(max_steps)
    current = _BUDGET.get()
    return WORK_BUDGET if current is None else float(current)


def check_memory(batch: int, n_samples: int, signal_widths: int, duration: float) -> None:
    """Refuse a recorded run whose time series would exceed :data:`MEMORY_BUDGET`."""
    need = 8.0 * batch * n_samples * signal_widths
    if need > MEMORY_BUDGET:
        raise BudgetError(
            f"recording {n_samples:.3g} samples ({duration:g} s) of {signal_widths} signals "
            f"for {batch} candidate(s) needs {need / 2**30:.3g} GiB, over the "
            f"{MEMORY_BUDGET / 2**30:g} GiB budget: shorten the duration (--duration) or "
            "do not record the time series (SimOptions(record=False))"
        )


def check_work(
    cases: Sequence[Case],
    nsub: np.ndarray,
    poles: np.ndarray,
    noise_step: float | None,
    n_steps: int,
    output_step: float,
    budget: float,
    pole_without_coulomb,
) -> None:
    """Refuse a chunk whose candidate-steps Σ nsub × `n_steps` exceed `budget`.

    Parameters
    ----------
    cases : sequence of Case
        The chunk.
    nsub : ndarray
        Substeps per output step of each candidate.
    poles : ndarray
        Fastest closed-loop pole of each candidate [rad/s].
    noise_step : float or None
        The RK4 step that the noise bandwidth imposes, if any [s].
    n_steps : int
        Output steps of the run.
    output_step : float
        Output step [s].
    budget : float
        Allowed candidate-steps.
    pole_without_coulomb : callable
        Index of a case → its fastest pole with Coulomb friction off [rad/s].
    """
    work = float(np.sum(nsub.astype(float))) * n_steps
    if work <= budget:
        return
    worst = int(np.argmax(nsub))
    head = (
        f"this simulation would take {work:.3g} candidate-steps ({len(cases)} candidate(s) × "
        f"{n_steps} output steps × up to {int(nsub[worst]):.3g} substeps), over the budget "
        f"of {budget:.3g}"
    )
    if nsub[worst] <= 1:
        cause = f"the duration ({n_steps * output_step:g} s, --duration) is too long"
    else:
        cause = _coulomb(cases[worst], worst, poles[worst], pole_without_coulomb) or _stiffness(
            cases[worst], worst, poles[worst], noise_step, output_step
        )
    need = f"{_round_up(work):.3g}" if math.isfinite(work) else "more"
    raise BudgetError(
        f"{head}: {cause}. To run it anyway, allow the work with "
        f"SimOptions(max_steps={need}) (--max-steps {need} on the command line)"
    )


def _round_up(value: float) -> float:
    """`value` rounded up to 3 significant digits (a --max-steps that suffices)."""
    scale = 10.0 ** (math.floor(math.log10(value)) - 2)
    return math.ceil(value / scale) * scale


def _stiffness(
    case: Case, index: int, pole: float, noise_step: float | None, output_step: float
) -> str:
    pole_step = output_step if pole <= 0 else min(output_step, 1.0 / pole)
    if noise_step is not None and noise_step < pole_step:
        bandwidth = case.disturbances.bandwidth_hz if case.disturbances else float("nan")
        return (
            f"cases[{index}] has sensor noise or load disturbances of bandwidth "
            f"{bandwidth:.3g} Hz (--noise-bandwidth), which needs 20 RK4 steps per period"
        )
    loops = []
    for j, joint in enumerate(case.joints):
        c = joint.controller
        if c.torque is not None:
            loops.append(f"joint {j} torque loop Kp = {c.torque.kp:.3g} (--torque-alpha)")
        loops.append(f"joint {j} position loop Kp = {c.position.kp:.3g} (--position-alpha)")
        if c.split is not None:
            loops.append(f"joint {j} low-pass cutoff {c.split.cutoff_hz:.3g} Hz (--cutoff)")
    return (
        f"cases[{index}] is stiff: its fastest closed-loop pole is {pole:.3g} rad/s, "
        f"set by its gains and parts ({'; '.join(loops)})"
    )


def _coulomb(case: Case, index: int, pole: float, pole_without_coulomb) -> str:
    if not case.physics.coulomb:
        return ""
    without = float(pole_without_coulomb(index))
    if without < 0.1 * pole:
        return (
            f"cases[{index}] is stiff: the Coulomb smoothing speed ω_s = "
            f"{case.physics.coulomb_speed:.3g} rad/s (Physics.coulomb_speed, --coulomb-speed) "
            f"puts its fastest closed-loop pole at {pole:.3g} rad/s ({without:.3g} rad/s "
            "without Coulomb friction)"
        )
    return ""


def without_coulomb(case: Case) -> Case:
    """`case` with Coulomb friction off (to tell whether it is what makes the loop stiff)."""
    return replace(case, physics=replace(case.physics, coulomb=False))
