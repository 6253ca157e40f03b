"""The thesis's 3-DOF squatting leg of Ch. 6: its chain, gains, cutoffs and squat speeds."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import replace
from typing import Any, Literal

import numpy as np

from jointlab.constants import LEG_KINDS, EnergyModel, InertiaModel, LegKind
from jointlab.models.case import Case, Joint
from jointlab.models.chain import PlanarChain, leg_position_gains
from jointlab.models.control import JointController
from jointlab.models.squat import SquatProfile
from jointlab.models.task import Task
from jointlab.thesis.designs import thesis_actuator, thesis_joint

LEG_ALPHAS = {"dd": (7.1, 7.6, 5.6), "redundant": (7.1, 7.1, 7.1)}
"""α per joint chosen in Sec. 3.3.1 (DD) and 6.1 (redundant)."""


LEG_CUTOFFS = (1.0, 1.0, 3.0)
"""Low-pass cutoffs per joint of the redundant leg (Sec. 6.3). [Hz]"""


SPEEDS = {"low": 1.5, "medium": 1.0, "high": 0.5}
"""Duration of the descent and the rise in each speed's cycle. [s]"""


FITTED_SQUAT = {"low": 0.332, "shift_low": 0.005, "lean_low": 0.564}
"""The squat fitted to the DD leg's Table 6.2 heat (ankle, knee, hip) by
:func:`fit_squat_profile` with the trunk lean following the squat: the hip goes down to
0.332 m, 5 mm ahead of the ankle, while the trunk leans from upright to 0.564 rad (32.3°).
The standing posture and the phase durations stay jointlab's (docs/thesis.md)."""


SQUAT_SHAPES = {"upright": {}, "fitted": FITTED_SQUAT}
"""Named squat shapes: jointlab's own (hip over the ankle, trunk upright; the default)
and the one fitted to Table 6.2's DD heat."""


FIT_BOUNDS = {"low": (0.2, 0.5), "shift_low": (-0.15, 0.15), "lean_low": (0.0, 0.8)}
"""Bounds of the squat fit: a plausible squat (hip 0.2–0.5 m above the ankle at the
bottom, at most 15 cm ahead of or behind it, the trunk leaning 0–46°). [m, m, rad]"""


def leg_case(
    kind: LegKind,
    *,
    profile: SquatProfile | Task | None = None,
    cutoffs: Sequence[float] = LEG_CUTOFFS,
    alphas: Sequence[float] | None = None,
    inertia_model: InertiaModel = "appendix",
    energy_model: EnergyModel = "consistent",
    saturate: bool = False,
) -> Case:
    """The leg of Ch. 6 with DD or redundant joints and the thesis's gains.

    The position gains come from :func:`leg_position_gains` at the thesis's α with the
    Appendix A inertia, which reproduces Table 6.1; the dynamics are the physically
    consistent chain (SPEC-NOTES).  Actuator masses sit at knee and hip.  `profile` is
    the squat (default) or any three-joint task (columns q1, q2, q3, e.g. from
    :func:`jointlab.models.task.load_task`).
    """
    if kind not in LEG_KINDS:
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


def squat_profile(speed: str = "all", *, shape: str = "upright", **overrides: Any) -> SquatProfile:
    """The three-speed squat, or one speed's cycle ("low", "medium", "high").

    `shape` names the posture (:data:`SQUAT_SHAPES`): "upright", jointlab's own squat, or
    "fitted", the one fitted to the DD leg's Table 6.2 heat.  Keyword overrides go to
    :class:`SquatProfile`.
    """
    if speed == "all":
        moves = tuple(SPEEDS.values())
    elif speed in SPEEDS:
        moves = (SPEEDS[speed],)
    else:
        raise ValueError(f"speed must be all, {', '.join(SPEEDS)}; got {speed!r}")
    if shape not in SQUAT_SHAPES:
        raise ValueError(f"shape must be one of {', '.join(SQUAT_SHAPES)}; got {shape!r}")
    return replace(SquatProfile(), moves=moves, **{**SQUAT_SHAPES[shape], **overrides})


def rigid_leg_losses(
    kind: LegKind = "dd",
    profile: SquatProfile | None = None,
    step: float = 0.01,
    energy_model: EnergyModel = "consistent",
) -> tuple[np.ndarray, np.ndarray]:
    """Heat and friction per joint of the DD leg following `profile` exactly. [J]

    Inverse dynamics of :func:`thesis_leg` with the DD masses: τ_L = M(q*) q̈* + h + G,
    the motor torque τ_L + J_r q̈* + B_r q̇* (Eq. 2.3, n = 1), heat ∫(τ/Kt)² R dt and
    friction ∫B_r q̇*² dt.  It neglects the tracking lag, so it is within about 2 % of
    the simulated heat at ankle and knee (7 % high in friction); it serves the fit.
    """
    if kind != "dd":
        raise ValueError(f"rigid_leg_losses takes the 'dd' leg only, got {kind!r}")
    profile = profile or SquatProfile()
    drive = thesis_actuator("dd").rigid
    if drive is None:  # a DirectDrive always has one
        raise ValueError("the DD actuator has no rigid drive")
    count = max(4, int(round(profile.duration / step)))
    t = np.linspace(0.0, profile.duration, count + 1)
    h = 1e-4
    q, v = profile.value(t), profile.derivative(t)
    a = (profile.derivative(t + h) - profile.derivative(t - h)) / (2 * h)
    mass = thesis_actuator("dd").mass
    leg = replace(thesis_leg((0.0, mass, mass)), energy_model=energy_model)
    arrays = PlanarChain.pack([leg] * len(t))
    tau = np.einsum("bij,bj->bi", arrays.mass_matrix(q), a) + arrays.bias(q, v)
    tau = tau + drive.inertia * a + drive.damping * v
    m = drive.motor
    heat = np.trapezoid((tau / m.torque_constant) ** 2 * m.winding_resistance, t, axis=0)
    friction = np.trapezoid(drive.damping * v**2, t, axis=0)
    return np.asarray(heat), np.asarray(friction)


def fit_squat_profile(
    heat: Sequence[float],
    *,
    lean: Literal["follow", "fixed"] = "follow",
    step: float = 0.01,
    energy_model: EnergyModel = "consistent",
) -> tuple[SquatProfile, dict[str, Any]]:
    """Fit depth, hip shift and trunk lean to the DD leg's heat per joint (Table 6.2).

    Three bounded parameters (:data:`FIT_BOUNDS`): the bottom hip height `low`, the hip's
    horizontal offset there `shift_low`, and the trunk's lean there `lean_low`; with
    ``lean="follow"`` the trunk is upright when standing and leans in step with the squat,
    with ``"fixed"`` it keeps `lean_low` throughout.  Standing height (0.55 m) and phase
    durations stay jointlab's.  Least squares on log(heat / target) by
    :func:`rigid_leg_losses`, from three starts.

    Parameters
    ----------
    heat : sequence of 3 float
        Target DD heat at ankle, knee, hip. [J]
    energy_model : {"consistent", "appendix"}
        The leg's dynamics (:class:`PlanarChain`), as in :func:`leg_case`.

    Returns
    -------
    profile : SquatProfile
    info : dict
        ``x`` (parameter values), ``residual`` (log ratios), ``evaluations``.
    """
    from scipy.optimize import least_squares

    target = np.asarray(heat, dtype=float)
    if target.shape != (3,) or not np.all(np.isfinite(target) & (target > 0)):
        raise ValueError(f"heat needs 3 finite values > 0 (ankle, knee, hip) [J], got {heat!r}")
    if lean not in ("follow", "fixed"):
        raise ValueError(f"lean must be follow or fixed, got {lean!r}")
    names = tuple(FIT_BOUNDS)

    def profile_of(x):
        values = dict(zip(names, (float(v) for v in x), strict=True))
        if lean == "fixed":
            values["lean_high"] = values["lean_low"]
        return SquatProfile(**values)

    def residual(x):
        try:
            losses = rigid_leg_losses("dd", profile_of(x), step, energy_model)
            return np.log(losses[0] / target)
        except ValueError:  # out of the leg's reach
            return np.full(3, 10.0)

    lower, upper = zip(*FIT_BOUNDS.values(), strict=True)
    best, evaluations = None, 0
    for start in ((0.35, 0.0, 0.3), (0.3, -0.05, 0.4), (0.4, 0.05, 0.2)):
        fit = least_squares(residual, start, bounds=(lower, upper), max_nfev=60, diff_step=1e-3)
        evaluations += fit.nfev
        if best is None or fit.cost < best.cost:
            best = fit
    assert best is not None
    x = dict(zip(names, (float(v) for v in best.x), strict=True))
    info = {"x": x, "lean_deg": math.degrees(x["lean_low"]), "residual": best.fun.tolist()}
    return profile_of(best.x), {**info, "evaluations": evaluations}


def thesis_leg(joint_masses: tuple[float, float, float] = (0.0, 0.988, 0.988)) -> PlanarChain:
    """The 3-DOF leg of Ch. 6 with the 1-DOF link for every segment (SPEC-NOTES).

    Ankle, knee, hip; each link 1 kg, 0.03 kg·m² about its joint, d = 0.15 m, L = 0.3 m.
    The default point masses are the DD motor's 0.988 kg at knee and hip; the ankle's
    actuator sits on the ground.
    """
    return PlanarChain((1.0,) * 3, (0.03,) * 3, (0.15,) * 3, (0.3,) * 3, joint_masses)
