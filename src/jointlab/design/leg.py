"""The 3-DOF squatting leg of Ch. 6: DD against redundant QDD+SEA joints."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from jointlab.constants import JOINT_NAMES, LegKind
from jointlab.errors import ParameterError
from jointlab.models.case import Case
from jointlab.models.chain import PlanarChain, leg_position_gains
from jointlab.models.squat import SquatProfile
from jointlab.models.task import Task
from jointlab.sim.results import BatchResult
from jointlab.sim.simulate import SimOptions, simulate
from jointlab.thesis.leg import LEG_ALPHAS, LEG_CUTOFFS, leg_case

if TYPE_CHECKING:
    import pandas as pd


def _profile_duration(profile: SquatProfile | Task, who: str) -> float:
    """The length of a leg reference: a squat, or an angle task (q1..qn). [s]"""
    if isinstance(profile, Task):
        if profile.kind != "angle":
            raise ValueError(
                f"{who}: the leg tracks joint angles; {profile.source} is a torque task"
            )
        return profile.duration
    if not isinstance(profile, SquatProfile):
        raise ValueError(f"{who} needs a case with a SquatProfile or Task reference")
    return profile.duration


def simulate_leg(case: Case, *, record: bool = True, duration: float | None = None) -> BatchResult:
    """Simulate a leg case over its whole profile (a squat or an angle task q1..qn),
    starting at the profile's posture; `duration` [s] overrides the profile's length."""
    length = _profile_duration(case.reference, "simulate_leg")  # type: ignore[arg-type]
    opts = SimOptions(
        duration=duration or length, steady_from=0.0, initial_angle="reference", record=record
    )
    return simulate(case, opts)


@dataclass(frozen=True, eq=False)
class LegSummary:
    """One simulated leg over its whole run (:func:`leg_summary`).

    Attributes
    ----------
    status, message : str
        The simulation's status and its message.
    joints : tuple of dict
        Per joint (ankle, knee, hip): ``joint``, ``heat_J``, ``friction_J``, ``supply_J``
        and ``supply_no_regen_J`` (∫V·I dt with and without regeneration) [J],
        ``rms_error_rad`` [rad], ``feasible`` and ``motors`` (per motor: name, losses and
        supply energies [J],
        peak and stall torque [N·m], peak and no-load speed [rad/s]).
    energy : dict
        The leg's ``heat_J``, ``friction_J``, ``total_J``, ``supply_J`` and
        ``supply_no_regen_J``. [J]
    feasible : bool
    duration_s : float
        [s]
    result : BatchResult
        The simulation (for :meth:`plot`).
    index : int
        The case of `result` summarised.
    """

    status: str
    message: str
    joints: tuple[dict[str, Any], ...]
    energy: dict[str, float]
    feasible: bool
    duration_s: float
    result: BatchResult = field(repr=False)
    index: int = 0

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``jointlab simulate leg --json`` (without its settings)."""
        return {
            "status": self.status,
            "message": self.message,
            "joints": [dict(j) for j in self.joints],
            "energy": dict(self.energy),
            "feasible": self.feasible,
            "duration_s": self.duration_s,
        }

    def to_pandas(self) -> pd.DataFrame:
        """One row per joint: losses [J], RMS error [rad], feasibility (no motor detail)."""
        import pandas as pd

        return pd.DataFrame([{k: v for k, v in j.items() if k != "motors"} for j in self.joints])

    def plot(self, ax=None):
        """Angles, torques and losses per joint (see :func:`jointlab.plotting.plot_leg`)."""
        from jointlab.plotting import plot_leg

        return plot_leg(self.result[self.index], ax=ax)


def leg_summary(result: BatchResult, index: int = 0) -> LegSummary:
    """Per joint: losses, peaks, feasibility and RMS error; the leg's totals (full run)."""
    heat = result.heat("full")[index]
    friction = result.friction("full")[index]
    supply = result.supply("full")[index]
    no_regen = result.supply_no_regen("full")[index]
    rms = result.rms_error("full")[index]
    names = result.motor_names
    report = result.feasibility(index)
    joints = []
    for j, joint in enumerate(JOINT_NAMES):
        motors = [m for m, name in enumerate(names) if name.endswith(str(j + 1))]
        joints.append(
            {
                "joint": joint,
                "heat_J": float(heat[motors].sum()),
                "friction_J": float(friction[motors].sum()),
                "supply_J": float(supply[motors].sum()),
                "supply_no_regen_J": float(no_regen[motors].sum()),
                "rms_error_rad": float(rms[j]),
                "feasible": all(report.subject_feasible(names[m]) for m in motors),
                "motors": [
                    {
                        "name": names[m],
                        "heat_J": float(heat[m]),
                        "friction_J": float(friction[m]),
                        "supply_J": float(supply[m]),
                        "supply_no_regen_J": float(no_regen[m]),
                        "peak_torque_Nm": float(result.peak_torque[index, m]),
                        "stall_torque_Nm": float(result.stall_torque[index, m]),
                        "peak_speed_rad_s": float(result.peak_speed[index, m]),
                        "no_load_speed_rad_s": float(result.no_load_speed[index, m]),
                    }
                    for m in motors
                ],
            }
        )
    total_heat, total_friction = float(heat.sum()), float(friction.sum())
    return LegSummary(
        status=str(result.status[index]),
        message=str(result.message[index]),
        joints=tuple(joints),
        energy={
            "heat_J": total_heat,
            "friction_J": total_friction,
            "total_J": total_heat + total_friction,
            "supply_J": float(supply.sum()),
            "supply_no_regen_J": float(no_regen.sum()),
        },
        feasible=report.feasible,
        duration_s=result.options.duration,
        result=result,
        index=index,
    )


def leg_trajectory(result: BatchResult, index: int = 0):
    """Time series: t, q1..q3, dq1..dq3, ddq1..ddq3, tau1..tau3 (torque the actuators
    apply to the links), and every motor's torque and speed."""
    import pandas as pd

    s = result.series
    if not s:
        raise ValueError("no time series: simulate with record=True")
    columns: dict[str, np.ndarray] = {"t": result.time}
    for key, out in (("q", "q"), ("dq", "dq"), ("ddq", "ddq"), ("joint_torque", "tau")):
        for j in range(3):
            columns[f"{out}{j + 1}"] = s[key][index, :, j]
    for m, name in enumerate(result.motor_names):
        columns[f"{name}_torque"] = s["motor_torque"][index, :, m]
        columns[f"{name}_speed"] = s["motor_speed"][index, :, m]
    return pd.DataFrame(columns)


LEG_TUNING_ALPHAS = tuple(np.round(np.arange(1.1, 10.15, 1.0), 1))
"""α grid of Fig. 3.6 and 6.1: 1.1 to 10.1."""


@dataclass(frozen=True, eq=False)
class LegTuning:
    """The three-step tuning of the leg (:func:`tune_leg`).

    Attributes
    ----------
    kind : {"dd", "redundant"}
    alphas : tuple of float
        α chosen per joint (ankle, knee, hip).
    gains : tuple of dict
        Per joint: ``joint``, ``kp`` and ``kd`` at the chosen α. [-]
    sweeps : tuple of DataFrame
        One per step: alpha, kp, kd, rms_error_rad [rad], status.
    tolerance : float
        The diminishing-returns rule's relative improvement. [-]
    """

    kind: str
    alphas: tuple[float, ...]
    gains: tuple[dict[str, Any], ...]
    sweeps: tuple[pd.DataFrame, ...] = field(repr=False)
    tolerance: float = 0.15

    def to_pandas(self) -> pd.DataFrame:
        """All sweeps in one table, with their ``step`` (1 ankle, 2 knee, 3 hip)."""
        import pandas as pd

        return pd.concat([sw.assign(step=step + 1) for step, sw in enumerate(self.sweeps)])

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``alphas``, ``gains`` and ``sweeps`` (one record list per step)."""
        return {
            "alphas": list(self.alphas),
            "gains": [dict(g) for g in self.gains],
            "sweeps": [s.to_dict(orient="records") for s in self.sweeps],
        }

    def plot(self, ax=None):
        """RMS error over α per step (see :func:`jointlab.plotting.plot_leg_tuning`)."""
        from jointlab.plotting import plot_leg_tuning

        return plot_leg_tuning(self.sweeps, self.alphas, ax=ax)


def _on_chain(case: Case, robot: PlanarChain | None, alphas: Sequence[float]) -> Case:
    """`case` on the chain `robot` (None: as it is), each joint's position gains placed on
    that chain at `alphas` with the thesis's Appendix A inertia, as :func:`leg_case` does
    on the thesis's leg (Eq. 3.12, 3.13; the same gains for the thesis's own chain)."""
    if robot is None:
        return case
    if not isinstance(robot, PlanarChain) or robot.n_joints != 3:
        raise ParameterError(
            "robot",
            type(robot).__name__ if not isinstance(robot, PlanarChain) else robot.n_joints,
            "must be a planar chain of 3 links (ankle, knee, hip)",
        )
    drives = [j.actuator.rigid for j in case.joints]
    gains = leg_position_gains(robot, drives, alphas, inertia_model="appendix")
    joints = tuple(
        replace(j, controller=replace(j.controller, position=g))
        for j, g in zip(case.joints, gains, strict=True)
    )
    return replace(case, robot=robot, joints=joints)


def tune_leg(
    kind: LegKind,
    alphas: Sequence[float] = LEG_TUNING_ALPHAS,
    *,
    profile: SquatProfile | Task | None = None,
    tolerance: float = 0.15,
    cutoffs: Sequence[float] = LEG_CUTOFFS,
    progress=None,
    robot: PlanarChain | None = None,
) -> LegTuning:
    """The three-step gain tuning of Sec. 3.3.1 (Fig. 3.6) and 6.1 (Fig. 6.1).

    Step 1 sweeps the ankle's α with knee and hip held at their initial angles; step 2
    the knee's with the hip held and the ankle at its chosen α; step 3 the hip's with
    everything free.  `robot`: a three-link chain (e.g. from
    :func:`~jointlab.models.robot_file.load_robot`) instead of the thesis's leg; the
    tuning then runs on it, the gains at each α placed on it (:func:`_on_chain`).
    Each step is one batch.  `profile` is the squat or any angle task
    with columns q1, q2, q3.  The errors fall monotonically over the
    grid, so the rule is diminishing returns: the smallest α after which the next step
    of the grid improves that joint's RMS error by less than `tolerance` (15 %, a stated
    choice; the thesis chose by eye; :func:`propose_alpha` rule "marginal").

    Returns
    -------
    LegTuning
        ``alphas`` chosen per joint, ``gains`` (Kp, Kd per joint), and ``sweeps``: one
        DataFrame per step (alpha, kp, kd, rms_error_rad, status).
    """
    import pandas as pd

    from jointlab.design.tuning import propose_alpha

    profile = profile or SquatProfile()
    chosen = list(LEG_ALPHAS[kind])
    locks = ((False, True, True), (False, False, True), (False, False, False))
    opts = SimOptions(
        duration=_profile_duration(profile, "tune_leg"),
        steady_from=0.0,
        initial_angle="reference",
        record=False,
    )
    sweeps = []
    for step, lock in enumerate(locks):
        cases = []
        for a in alphas:
            trial = list(chosen)
            trial[step] = float(a)
            cases.append(
                _on_chain(
                    leg_case(kind, profile=profile, alphas=trial, cutoffs=cutoffs), robot, trial
                )
            )
        report = None
        if progress is not None:

            def report(f, step=step):
                progress((step + f) / len(locks))

        batch = simulate(cases, replace(opts, locked_joints=lock), progress=report)
        sweep = pd.DataFrame(
            {
                "alpha": np.asarray(alphas, dtype=float),
                "kp": [c.joints[step].controller.position.kp for c in cases],
                "kd": [c.joints[step].controller.position.kd for c in cases],
                "rms_error_rad": batch.rms_error("full")[:, step],
                "status": batch.status,
            }
        )
        chosen[step] = propose_alpha(
            sweep["alpha"], sweep["rms_error_rad"], rule="marginal", tolerance=tolerance
        )
        sweeps.append(sweep)
    final = _on_chain(
        leg_case(kind, profile=profile, alphas=chosen, cutoffs=cutoffs), robot, chosen
    )
    return LegTuning(
        kind=kind,
        alphas=tuple(chosen),
        gains=tuple(
            {"joint": name, "kp": j.controller.position.kp, "kd": j.controller.position.kd}
            for name, j in zip(JOINT_NAMES, final.joints, strict=True)
        ),
        sweeps=tuple(sweeps),
        tolerance=tolerance,
    )
