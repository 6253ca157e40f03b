"""Gain tuning by α sweeps (thesis Sec. 3.1, 3.2, 4.2.4) and a rule that proposes α."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import replace
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from jointlab.components.actuators import DirectDrive, QuasiDirectDrive, SeriesElastic
from jointlab.components.catalog import thesis_catalog
from jointlab.constants import Rule
from jointlab.models.arm import Arm
from jointlab.models.case import Case, Joint, Reference
from jointlab.models.control import JointController, PositionPD, TorqueLoop
from jointlab.models.references import Sinusoid
from jointlab.sim.metrics import phase_lag
from jointlab.sim.simulate import SimOptions, simulate
from jointlab.thesis.designs import DD_MOTOR, thesis_position_pd, thesis_reference

if TYPE_CHECKING:
    import pandas as pd

POSITION_ALPHAS = tuple(np.round(np.arange(1.1, 49.15, 1.0), 1))
"""α grid of Fig. 3.2: 1.1 to 49.1."""
TORQUE_ALPHAS = tuple(np.round(np.arange(1.1, 150.2, 2.0), 1))
"""α grid of the SEA torque sweeps (Fig. 3.4, 4.7): 1.1 to 149.1 in steps of 2 (holds 5.1)."""


def propose_alpha(
    alphas: ArrayLike,
    values: ArrayLike,
    *,
    rule: Rule = "within_best",
    tolerance: float = 0.05,
    bound: float | None = None,
) -> float:
    """The smallest α that meets a stated rule, so that nobody needs to read the plot.

    Parameters
    ----------
    alphas : sequence of float
        Swept α, any order.
    values : sequence of float
        The figure of merit at each α (an error or a lag); smaller is better.
    rule : {"within_best", "below"}
        ``"within_best"``: value ≤ (1 + tolerance) × the sweep's best.
        ``"below"``: value ≤ `bound`.
        ``"marginal"``: diminishing returns — the next α of the sweep improves the value
        by less than `tolerance` (relative).
    tolerance : float
        Relative slack for ``"within_best"``. [-]
    bound : float
        Threshold for ``"below"``, in the values' unit.
    """
    a = np.asarray(alphas, dtype=float)
    v = np.asarray(values, dtype=float)
    if a.shape != v.shape or a.ndim != 1 or a.size == 0:
        raise ValueError("alphas and values must be 1-D sequences of the same, non-zero length")
    ok = np.isfinite(v)
    if not ok.any():
        raise ValueError("no finite value in the sweep")
    if rule == "within_best":
        if tolerance < 0:
            raise ValueError(f"tolerance must be >= 0, got {tolerance}")
        limit = (1 + tolerance) * v[ok].min()
    elif rule == "marginal":
        order = np.argsort(a)
        a, v = a[order], v[order]
        with np.errstate(all="ignore"):
            gain = (v[:-1] - v[1:]) / v[:-1]
        small = np.flatnonzero(np.isfinite(gain) & (gain < tolerance))
        if small.size == 0:
            raise ValueError(f"every step of the sweep still improves by >= {tolerance:.0%}")
        return float(a[small[0]])
    elif rule == "below":
        if bound is None:
            raise ValueError("rule 'below' needs a bound")
        limit = bound
    else:
        raise ValueError(f"rule must be 'within_best', 'below' or 'marginal', got {rule!r}")
    meets = ok & (v <= limit)
    if not meets.any():
        raise ValueError(f"no α in the sweep has a value <= {limit:g} (best {v[ok].min():g})")
    return float(a[meets].min())


def _progress(progress, k, total):
    if progress is None:
        return None
    return lambda f: progress((k + f) / total)


def _lag(batch, index: int, reference) -> float:
    """Phase lag of case `index`: at a sinusoid's own frequency (Sec. 3.1), or, for any
    other reference (a task), at its bandwidth ``reference.bandwidth_hz``. [s]"""
    if isinstance(reference, Sinusoid) or not batch.series:
        return batch[index].phase_lag
    start = batch.options.steady_index
    return phase_lag(
        batch.time[start:],
        batch.series["reference"][index, start:, 0],
        batch.series["q"][index, start:, 0],
        reference.bandwidth_hz,
    )


def sweep_position_alpha(
    alphas: Sequence[float] = POSITION_ALPHAS,
    *,
    actuator: DirectDrive | QuasiDirectDrive | None = None,
    arm: Arm | None = None,
    reference: Reference | None = None,
    options: SimOptions | None = None,
    progress: Callable[[float], None] | None = None,
) -> pd.DataFrame:
    """RMS error and phase lag against α of the position loop (Sec. 3.1, Fig. 3.2).

    The phase lag is taken at the reference's frequency (a :class:`Sinusoid`) or, for a
    task from data, at its bandwidth (:attr:`jointlab.models.task.Task.bandwidth_hz`).

    Gains by pole placement on the joint's own linearisation: I = I_l + n²(J_m + J_g),
    d = f_v + n²(B_m + B_g), k = the arm's gravity stiffness.  Default: the DD arm.
    """
    import pandas as pd

    arm = arm or Arm()
    actuator = actuator or DirectDrive(thesis_catalog().motor(DD_MOTOR))
    reference = reference or thesis_reference()
    options = replace(options or SimOptions(), record=True)
    drive = actuator.rigid
    inertia = arm.inertia + drive.reflected_inertia
    damping = arm.joint_friction + drive.reflected_damping
    gains = [PositionPD.from_alpha(inertia, arm.gravity_stiffness, damping, a) for a in alphas]
    cases = [Case(arm, (Joint(actuator, JointController(g)),), reference) for g in gains]
    batch = simulate(cases, options, progress=progress)
    return pd.DataFrame(
        {
            "alpha": np.asarray(alphas, dtype=float),
            "kp": [g.kp for g in gains],
            "kd": [g.kd for g in gains],
            "rms_error_rad": batch.rms_error("full")[:, 0],
            "rms_error_steady_rad": batch.rms_error("steady")[:, 0],
            "phase_lag_s": [_lag(batch, i, reference) for i in range(len(batch))],
            "status": batch.status,
        }
    )


def sweep_torque_alpha(
    seas: Sequence[SeriesElastic],
    alphas: Sequence[float] = TORQUE_ALPHAS,
    *,
    arm: Arm | None = None,
    reference: Reference | None = None,
    position: PositionPD | None = None,
    options: SimOptions | None = None,
    progress: Callable[[float], None] | None = None,
) -> pd.DataFrame:
    """RMS torque-tracking error against α for each SEA (Sec. 3.2, Fig. 3.4, 4.7).

    The test of cost E1: link locked at q = 0, demand from the position PD (τ* = Kp q*).
    """
    import pandas as pd

    arm = arm or Arm()
    reference = reference or thesis_reference()
    position = position or thesis_position_pd()
    options = replace(options or SimOptions(), record=False, demand="position", locked_link=True)
    rows, cases = [], []
    for sea in seas:
        for a in alphas:
            loop = TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, a)
            cases.append(Case(arm, (Joint(sea, JointController(position, loop)),), reference))
            rows.append(
                {
                    "motor_id": sea.motor.id,
                    "gearhead_id": sea.gearhead.id,
                    "spring_id": sea.spring.id,
                    "gear_ratio": sea.gearhead.ratio,
                    "stiffness_Nm_rad": sea.spring.stiffness,
                    "alpha": float(a),
                    "kp": loop.kp,
                    "kd": loop.kd,
                }
            )
    batch = simulate(cases, options, progress=progress)
    frame = pd.DataFrame(rows)
    # with the link locked the demand is Kp q*(t): its RMS over the run, on the output grid
    t = batch.time
    demand_rms = position.kp * np.sqrt(np.mean(np.asarray(reference.value(t)) ** 2))
    frame["rms_demand_Nm"] = demand_rms
    frame["rms_torque_error_Nm"] = batch.rms_torque_error("full")[:, 0]
    frame["relative_error"] = frame["rms_torque_error_Nm"] / demand_rms
    frame["rms_torque_error_steady_Nm"] = batch.rms_torque_error("steady")[:, 0]
    frame["status"] = batch.status
    return frame


def thesis_tuning_seas() -> list[SeriesElastic]:
    """Minimum, median and maximum gearhead × spring of Table 4.4 (Fig. 3.4)."""
    cat = thesis_catalog()
    t44 = cat.from_table("4.4")
    gears = sorted(t44.gearheads, key=lambda g: g.ratio)
    springs = sorted(t44.springs, key=lambda s: s.stiffness)
    motor = cat.motor("M4.3-1")
    picks = lambda items: (items[0], items[len(items) // 2], items[-1])  # noqa: E731
    return [SeriesElastic(motor, g, s) for g in picks(gears) for s in picks(springs)]
