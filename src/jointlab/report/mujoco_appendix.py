"""Report appendix: jointlab's closed loop cross-checked on MuJoCo (docs/mujoco.md).

Each thesis design is exported as MJCF, its controllers run on MuJoCo's RK4
(:func:`jointlab.interop.cross_check`), and the steady-window heat and friction and the
link trajectory are compared with jointlab's own :func:`jointlab.simulate`.  The
comparison is jointlab against an independent engine, not against the thesis, so it
fills a table, not ``Artifacts.comparisons`` (whose reference column is the thesis).
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass

from jointlab.constants import ACTUATOR_KINDS
from jointlab.report.experiments import Artifacts

TARGETS = {"heat_rel_diff": 0.01, "friction_rel_diff": 0.01, "rms_q_diff_rad": 1e-3}
"""Agreement asked for (issue 18): heat and friction within 1 %, RMS angle below 1e-3 rad."""


@dataclass(frozen=True)
class _Plan:
    arm_duration: float
    leg_cycle: float | None  # None: the leg's high-speed 4.5-s cycle
    stability_factor: float


def cross_check_table(quick: bool = True, native: bool | None = None):
    """The cross-check table: DD, QDD, SEA and redundant arms and the DD leg.

    Parameters
    ----------
    quick : bool
        Short runs (arm 1 s, steady from 0.5 s; the leg's 1.5-s high-speed cycle) at
        MuJoCo steps h ≤ 1/|λ|max; otherwise the thesis's 5-s arm test and the 4.5-s
        high-speed squat at the runner's default step.
    native : bool, optional
        MuJoCo's controller callback (:func:`jointlab.interop.closed_loop.
        simulate_mujoco`): native by default where it can be had, False for the Python
        callback.

    Returns
    -------
    pandas.DataFrame
        One row per design, with ``within_targets``.
    """
    import pandas as pd

    from jointlab.interop.closed_loop import STABILITY_FACTOR, cross_check
    from jointlab.sim.simulate import SimOptions
    from jointlab.thesis.designs import thesis_case
    from jointlab.thesis.leg import leg_case, squat_profile

    plan = _Plan(1.0, 1.5, 1.0) if quick else _Plan(5.0, None, STABILITY_FACTOR)
    arm = SimOptions(duration=plan.arm_duration, steady_from=0.5)
    rows = [
        cross_check(
            thesis_case(kind),
            arm,
            label=f"arm {kind}",
            stability_factor=plan.stability_factor,
            native=native,
        )
        for kind in ACTUATOR_KINDS
    ]
    if plan.leg_cycle is None:
        profile = squat_profile("high")
    else:
        profile = squat_profile("high", cycle=plan.leg_cycle)
    leg = SimOptions(duration=profile.duration, steady_from=0.0, initial_angle="reference")
    rows.append(
        cross_check(
            leg_case("dd", profile=profile),
            leg,
            label="leg dd",
            stability_factor=plan.stability_factor,
            native=native,
        )
    )
    table = pd.DataFrame(rows)
    table["within_targets"] = (
        (table["heat_rel_diff"] < TARGETS["heat_rel_diff"])
        & (table["friction_rel_diff"] < TARGETS["friction_rel_diff"])
        & (table["rms_q_diff_rad"] < TARGETS["rms_q_diff_rad"])
    )
    return table


def mujoco_appendix(quick: bool) -> Artifacts:
    """The appendix's artifacts: the cross-check table (or a note if MuJoCo is missing).

    Parameters
    ----------
    quick : bool
        See :func:`cross_check_table`.
    """
    import pandas as pd

    art = Artifacts()
    if importlib.util.find_spec("mujoco") is None:
        art.tables["appendix_mujoco_cross_check"] = pd.DataFrame(
            [{"status": "skipped: mujoco is not installed (pip install 'jointlab[mujoco]')"}]
        )
        return art
    art.tables["appendix_mujoco_cross_check"] = cross_check_table(quick)
    return art
