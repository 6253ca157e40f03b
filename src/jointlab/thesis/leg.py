"""The thesis's 3-DOF squatting leg of Ch. 6: its chain, gains, cutoffs and squat speeds."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace
from typing import Any, Literal

from jointlab.models.case import Case, Joint
from jointlab.models.chain import PlanarChain, leg_position_gains
from jointlab.models.control import JointController
from jointlab.models.squat import SquatProfile
from jointlab.models.task import Task
from jointlab.thesis.designs import thesis_actuator, thesis_joint

JOINT_NAMES = ("ankle", "knee", "hip")


LEG_ALPHAS = {"dd": (7.1, 7.6, 5.6), "redundant": (7.1, 7.1, 7.1)}
"""α per joint chosen in Sec. 3.3.1 (DD) and 6.1 (redundant)."""


LEG_CUTOFFS = (1.0, 1.0, 3.0)
"""Low-pass cutoffs per joint of the redundant leg (Sec. 6.3). [Hz]"""


SPEEDS = {"low": 1.5, "medium": 1.0, "high": 0.5}
"""Duration of the descent and the rise in each speed's cycle. [s]"""


LegKind = Literal["dd", "redundant"]


def leg_case(
    kind: LegKind,
    *,
    profile: SquatProfile | Task | None = None,
    cutoffs: Sequence[float] = LEG_CUTOFFS,
    alphas: Sequence[float] | None = None,
    inertia_model: str = "appendix",
    energy_model: str = "consistent",
    saturate: bool = False,
) -> Case:
    """The leg of Ch. 6 with DD or redundant joints and the thesis's gains.

    The position gains come from :func:`leg_position_gains` at the thesis's α with the
    Appendix A inertia, which reproduces Table 6.1; the dynamics are the physically
    consistent chain (SPEC-NOTES).  Actuator masses sit at knee and hip.  `profile` is
    the squat (default) or any three-joint task (columns q1, q2, q3, e.g. from
    :func:`jointlab.models.task.load_task`).
    """
    if kind not in ("dd", "redundant"):
        raise ValueError(f"the leg takes actuator 'dd' or 'redundant', got {kind!r}")
    actuator = thesis_actuator(kind)
    leg = replace(thesis_leg((0.0, actuator.mass, actuator.mass)), energy_model=energy_model)
    rigid = actuator.rigid
    if rigid is None:
        raise ValueError("the leg's joints need a rigid drive for their position gains")
    gains = leg_position_gains(
        leg, [rigid] * 3, alphas or LEG_ALPHAS[kind], inertia_model=inertia_model
    )
    if kind == "dd":
        joints = tuple(Joint(actuator, JointController(g, saturate=saturate)) for g in gains)
    else:
        if len(cutoffs) != 3:
            raise ValueError(f"need 3 cutoffs (ankle, knee, hip), got {len(cutoffs)}")
        joints = tuple(
            thesis_joint("redundant", cutoff_hz=c, position=g, saturate=saturate)
            for g, c in zip(gains, cutoffs, strict=True)
        )
    return Case(leg, joints, profile or SquatProfile())


def squat_profile(speed: str = "all", **overrides: Any) -> SquatProfile:
    """The three-speed squat, or one speed's cycle ("low", "medium", "high")."""
    if speed == "all":
        moves = tuple(SPEEDS.values())
    elif speed in SPEEDS:
        moves = (SPEEDS[speed],)
    else:
        raise ValueError(f"speed must be all, {', '.join(SPEEDS)}; got {speed!r}")
    return replace(SquatProfile(), moves=moves, **overrides)


def thesis_leg(joint_masses: tuple[float, float, float] = (0.0, 0.988, 0.988)) -> PlanarChain:
    """The 3-DOF leg of Ch. 6 with the 1-DOF link for every segment (SPEC-NOTES).

    Ankle, knee, hip; each link 1 kg, 0.03 kg·m² about its joint, d = 0.15 m, L = 0.3 m.
    The default point masses are the DD motor's 0.988 kg at knee and hip; the ankle's
    actuator sits on the ground.
    """
    return PlanarChain((1.0,) * 3, (0.03,) * 3, (0.15,) * 3, (0.3,) * 3, joint_masses)
