"""Per-joint actuator selection for the squatting leg (thesis Sec. 7.3, future work 1).

Ch. 6 puts the one QDD+SEA design chosen on the 1-DOF arm on every leg joint.  Here each
joint gets its own QDD (motor × gearhead), SEA (motor × gearhead × spring) and low-pass
cutoff, chosen from the catalogue with that joint's own torque and motion:

1. **Load.**  Inverse dynamics of the leg along the squat profile q*(t) give the torque
   each joint must deliver to its link, τ_L = M(q) q̈ + h(q, q̇) + G(q).  The point masses
   at the knee and hip (the actuators) enter G and M, so joints are chosen from the hip
   down: the hip's load does not depend on any actuator mass, the knee's on the hip's, the
   ankle's on both (a mass sitting at a joint exerts no torque about that joint).
2. **Screen.**  Every QDD × SEA × cutoff at a joint is evaluated in closed form, assuming
   the leg follows q* and the SEA tracks its share exactly:

   * demand  τ* = τ_L + n_q²(J_q q̈ + B_q q̇)  (the QDD's reflected rotor and friction,
     Eq. 2.4, which the position loop must also drive);
   * split   ż = ω_c (τ* − z), z(0) = 0  (Fig. 5.3, the filter starts empty as in the
     simulation);
   * QDD     τ_q = (τ* − z) / n_q,  ω_q = n_q q̇;
   * SEA     τ_e = z, θ = n_s (q + z / k), τ_s = J_s θ̈ + B_s θ̇ + z / n_s  (Eq. 2.7);
   * losses  heat ∫(τ_m / K_t)² R dt, friction ∫B ω_m² dt per motor (SPEC-NOTES);
   * feasible: peak |τ_m| ≤ stall and |ω_m| ≤ no-load for both motors, and actuator
     mass ≤ `mass_limit` (with the one tolerance of :func:`jointlab.sim.feasibility.within`).

   Costs per candidate: E1 the QDD's reflected inertia n_q²(J_m + J_g) [kg·m²], E2
   friction [J], E3 heat [J] (Sec. 4.1.1's three costs, summed over the joint's two
   motors) and E4 actuator mass [kg]; each divided by its minimum over the joint's
   candidates, weighted and summed (Eq. 4.1); the best feasible candidate is chosen.
3. **Verify.**  The leg with the chosen actuators (their masses at knee and hip, gains
   by the same pole placement and α as the one-design leg) and the one-design leg of
   Ch. 6 are simulated together in the full closed loop; every reported loss and
   feasibility flag of a design comes from that simulation, not from the screen.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from jointlab.components.actuators import QuasiDirectDrive, Redundant, SeriesElastic
from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.constants import JOINT_NAMES, EnergyModel, InertiaModel, Normalisation
from jointlab.design.leg import leg_summary
from jointlab.design.leg_screen import (
    LEG_SELECTION_CUTOFFS,
    SCREEN_STEP,
    _cutoff_set,
    joint_loads,
    leg_bandwidths,
    screen_joint,
)
from jointlab.design.screen import best_feasible, order_by_total, rank_screen
from jointlab.design.selection import validate_weights
from jointlab.models.case import Case, Joint
from jointlab.models.chain import leg_position_gains
from jointlab.models.control import JointController, LowPassSplit, TorqueLoop
from jointlab.models.squat import SquatProfile
from jointlab.sim.simulate import SimOptions, simulate
from jointlab.tables import json_ready
from jointlab.thesis.designs import TORQUE_ALPHA, thesis_actuator
from jointlab.thesis.leg import LEG_ALPHAS, LEG_CUTOFFS, leg_case, thesis_leg

if TYPE_CHECKING:
    import pandas as pd

    from jointlab.sim.results import BatchResult

LEG_SELECTION_WEIGHTS = (0.3, 0.2, 0.5, 0.0)
"""w1..w4 for E1 reflected inertia, E2 friction, E3 heat (Sec. 4.1.1's QDD weights) and
E4 actuator mass (0: mass is a limit, not a cost, as in the thesis)."""
LEG_SELECTION_COSTS = (
    ("E1", "QDD reflected inertia n²(J_m + J_g)", "kg·m²"),
    ("E2", "friction loss ∫(B_m + B_g) ω_m² dt, QDD + SEA", "J"),
    ("E3", "heat loss ∫(τ_m / K_t)² R dt, QDD + SEA", "J"),
    ("E4", "actuator mass, QDD + SEA", "kg"),
)
LEG_MASS_LIMIT = 0.988
"""Default actuator mass limit: the DD motor's 0.988 kg (Table 3.1), the thesis's weight
target for a QDD+SEA pair (Sec. 7.2). [kg]"""
_TOP = 10  # rows of each joint's ranking in to_dict()


def _joint_cutoffs(cutoffs) -> tuple[tuple[float, ...], ...]:
    """One candidate set for every joint, or three sets (ankle, knee, hip)."""
    items = list(cutoffs)
    if items and all(isinstance(c, Sequence) and not isinstance(c, str) for c in items):
        if len(items) != 3:
            raise ValueError(
                f"cutoffs needs one set for all joints or 3 sets (ankle, knee, hip), got "
                f"{len(items)} sets"
            )
        return tuple(_cutoff_set(c, f"cutoffs[{j}]") for j, c in enumerate(items))
    shared = _cutoff_set(items, "cutoffs")
    return (shared,) * 3


@dataclass(frozen=True)
class JointDesign:
    """One redundant joint: its QDD, its SEA and the cutoff of its torque split.

    Parameters
    ----------
    qdd : QuasiDirectDrive
    sea : SeriesElastic
    cutoff_hz : float
        Low-pass cutoff f_c of the split (Fig. 5.3). [Hz]
    """

    qdd: QuasiDirectDrive
    sea: SeriesElastic
    cutoff_hz: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.cutoff_hz) and self.cutoff_hz > 0):
            raise ValueError(f"JointDesign.cutoff_hz must be > 0 [Hz], got {self.cutoff_hz!r}")

    @property
    def actuator(self) -> Redundant:
        return Redundant(self.qdd, self.sea)

    @property
    def mass(self) -> float:
        """QDD + SEA mass. [kg]"""
        return self.actuator.mass

    def to_dict(self) -> dict[str, Any]:
        q, s = self.qdd, self.sea
        return {
            "qdd_motor_id": q.motor.id,
            "qdd_motor_name": q.motor.name,
            "qdd_gearhead_id": q.gearhead.id,
            "qdd_gearhead_name": q.gearhead.name,
            "qdd_ratio": q.gearhead.ratio,
            "sea_motor_id": s.motor.id,
            "sea_motor_name": s.motor.name,
            "sea_gearhead_id": s.gearhead.id,
            "sea_gearhead_name": s.gearhead.name,
            "sea_ratio": s.gearhead.ratio,
            "spring_id": s.series_spring.id,
            "stiffness_Nm_rad": s.series_spring.stiffness,
            "cutoff_Hz": self.cutoff_hz,
            "mass_kg": self.mass,
        }


def thesis_joint_design(cutoff_hz: float, catalog: Catalog | None = None) -> JointDesign:
    """The arm's redundant design of Table 5.1 at one cutoff (what Ch. 6 puts everywhere)."""
    return JointDesign(thesis_actuator("qdd", catalog), thesis_actuator("sea", catalog), cutoff_hz)


def per_joint_leg_case(
    designs: Sequence[JointDesign],
    *,
    profile: SquatProfile | None = None,
    alphas: Sequence[float] = LEG_ALPHAS["redundant"],
    torque_alpha: float = TORQUE_ALPHA,
    inertia_model: InertiaModel = "appendix",
    energy_model: EnergyModel = "consistent",
    saturate: bool = False,
) -> Case:
    """The leg of Ch. 6 with its own redundant actuator on each joint.

    Like :func:`leg_case`: the actuator masses sit at knee and hip (the ankle's is on the
    ground), position gains by :func:`leg_position_gains` at `alphas` on each joint's own
    QDD and the leg's own masses (Appendix A inertia, as for Table 6.1), SEA torque loops
    by pole placement at `torque_alpha` (Eq. 3.10) on each joint's SEA.

    Parameters
    ----------
    designs : sequence of 3 JointDesign
        Ankle, knee, hip.
    profile : SquatProfile, optional
    alphas : sequence of 3 float
        Position-loop α per joint (default Sec. 6.1's 7.1).
    torque_alpha : float
        SEA torque-loop α (Sec. 4.2.4).
    inertia_model, energy_model : str
        As for :func:`leg_case`.
    saturate : bool
        Clip motor torques at stall.
    """
    designs = tuple(designs)
    if len(designs) != 3 or not all(isinstance(d, JointDesign) for d in designs):
        raise ValueError(f"designs needs 3 JointDesigns (ankle, knee, hip), got {len(designs)}")
    if len(alphas) != 3:
        raise ValueError(f"alphas needs 3 values (ankle, knee, hip), got {len(alphas)}")
    masses = (0.0, designs[1].mass, designs[2].mass)
    leg = replace(thesis_leg(masses), energy_model=energy_model)
    gains = leg_position_gains(
        leg, [d.qdd.rigid for d in designs], alphas, inertia_model=inertia_model
    )
    joints = []
    for design, gain in zip(designs, gains, strict=True):
        sea = design.sea
        loop = TorqueLoop.from_alpha(sea.elastic, sea.series_spring.stiffness, torque_alpha)
        controller = JointController(gain, loop, LowPassSplit(design.cutoff_hz), saturate)
        joints.append(Joint(design.actuator, controller))
    return Case(leg, tuple(joints), profile or SquatProfile())


def _rank(screen: pd.DataFrame, weights: np.ndarray, normalisation: Normalisation):
    costs = screen[["reflected_inertia_kgm2", "friction_J", "heat_J", "mass_kg"]].to_numpy(
        dtype=float
    )
    scaled, total = rank_screen(costs, weights, normalisation)  # the arm's screen driver
    frame = screen.copy()
    for j, (name, _, _) in enumerate(LEG_SELECTION_COSTS):
        frame[name] = costs[:, j]
        frame[f"W{name[1:]}{name}"] = scaled[:, j] * weights[j]
    frame["total"] = total
    frame = frame.iloc[order_by_total(total)].reset_index(drop=True)
    frame.insert(0, "rank", np.arange(1, len(frame) + 1))
    return frame


def _loads(profile, masses, poles, step, energy_model, tracking=True):
    return joint_loads(
        profile,
        masses,
        bandwidths=poles if tracking else None,
        step=step,
        energy_model=energy_model,
    )


@dataclass(frozen=True, eq=False)
class LegSelection:
    """Per-joint selection of the leg and its check in the full closed-loop simulation.

    Attributes
    ----------
    weights : tuple of float
        w1..w4 of :data:`LEG_SELECTION_COSTS`.
    cutoffs : tuple of tuple of float
        Candidate cutoffs per joint. [Hz]
    mass_limit : float or None
        [kg]
    profile : SquatProfile
    rankings : dict of str to pandas.DataFrame
        Per joint, every candidate of the screen, best total first (``rank``, component
        ids, screen losses, peaks, flags, raw and weighted costs, ``total``).
    designs : tuple of JointDesign or None
        The chosen design per joint (ankle, knee, hip); None where nothing is feasible.
    reason : str
        Why no leg was built ("" when one was).
    one_design : JointDesign
        The Ch. 6 design at the ankle (cutoffs per joint in ``one_design_cutoffs``).
    one_design_cutoffs : tuple of float
        [Hz]
    screen_one_design : dict
        Per joint, the screen's figures for the one-design leg (the honesty check).
    batch : BatchResult or None
        The simulation: case 0 the one-design leg, case 1 the per-joint leg.
    timing_s : dict
        Wall time of the screen and of the simulation. [s]
    """

    weights: tuple[float, ...]
    cutoffs: tuple[tuple[float, ...], ...]
    mass_limit: float | None
    profile: SquatProfile
    rankings: dict[str, Any] = field(repr=False)
    designs: tuple[JointDesign, ...] | None
    reason: str
    one_design: JointDesign
    one_design_cutoffs: tuple[float, ...]
    screen_one_design: dict[str, dict[str, float]] = field(repr=False)
    batch: BatchResult | None = field(repr=False)
    timing_s: dict[str, float] = field(repr=False)

    @property
    def is_thesis_profile(self) -> bool:
        """Whether the profile is the 13.5-s squat of Table 6.2."""
        return self.profile == SquatProfile()

    def summaries(self) -> dict[str, dict[str, Any]]:
        """:func:`leg_summary` of the simulated legs: ``one_design`` and ``per_joint``."""
        if self.batch is None:
            return {}
        out = {"one_design": leg_summary(self.batch, 0).to_dict()}
        if len(self.batch) > 1:
            out["per_joint"] = leg_summary(self.batch, 1).to_dict()
        return out

    def to_pandas(self, reference: Mapping[str, Any] | None = None) -> pd.DataFrame:
        """Per joint and in total: heat, friction, loss and feasibility of each design.

        Rows ``design`` = "table_6_2" (`reference`, full squat only), "one_design" and
        "per_joint" (both simulated), with the screen's prediction beside the simulated
        figures of the jointlab designs.

        Parameters
        ----------
        reference : mapping, optional
            The redundant leg's energies as Table 6.2 prints them: ``heat_J`` and
            ``friction_J`` per joint (ankle, knee, hip) [J]; the caller passes
            ``jointlab.thesis.numbers.THESIS_TABLE_6_2["redundant"]``.  Shown only for
            the 13.5-s squat of Table 6.2.
        """
        import pandas as pd

        rows = []
        thesis = reference
        summaries = self.summaries()
        for j, joint in enumerate((*JOINT_NAMES, "total")):
            if thesis is not None and self.is_thesis_profile:
                if joint == "total":
                    heat = float(sum(thesis["heat_J"]))
                    friction = float(sum(thesis["friction_J"]))
                else:
                    heat, friction = thesis["heat_J"][j], thesis["friction_J"][j]
                rows.append(
                    {
                        "joint": joint,
                        "design": "table_6_2",
                        "heat_J": heat,
                        "friction_J": friction,
                        "loss_J": heat + friction,
                        "feasible": None,
                        "screen_heat_J": None,
                        "screen_friction_J": None,
                    }
                )
            for design, s in summaries.items():
                if joint == "total":
                    e = s["energy"]
                    heat, friction, ok = e["heat_J"], e["friction_J"], s["feasible"]
                    screen = self._screen_total(design)
                else:
                    row = s["joints"][j]
                    heat, friction, ok = row["heat_J"], row["friction_J"], row["feasible"]
                    screen = self._screen(design, joint)
                rows.append(
                    {
                        "joint": joint,
                        "design": design,
                        "heat_J": heat,
                        "friction_J": friction,
                        "loss_J": heat + friction,
                        "feasible": ok,
                        "screen_heat_J": screen[0],
                        "screen_friction_J": screen[1],
                    }
                )
        return pd.DataFrame(rows)

    def _screen(self, design: str, joint: str) -> tuple[float, float]:
        if design == "one_design":
            s = self.screen_one_design[joint]
            return s["heat_J"], s["friction_J"]
        row = self.chosen_row(joint)
        return float(row["heat_J"]), float(row["friction_J"])

    def _screen_total(self, design: str) -> tuple[float, float]:
        parts = [self._screen(design, j) for j in JOINT_NAMES]
        return sum(p[0] for p in parts), sum(p[1] for p in parts)

    def chosen_row(self, joint: str) -> dict[str, Any]:
        """The chosen candidate's ranking row at this joint (the best feasible)."""
        table = self.rankings[joint]
        ok = table[table["feasible"]]
        if not len(ok):
            raise ValueError(f"no feasible candidate at the {joint}")
        return ok.iloc[0].to_dict()

    def to_dict(self, reference: Mapping[str, Any] | None = None) -> dict[str, Any]:
        """The JSON object of ``jointlab select leg --json``.

        `reference` is Table 6.2's redundant leg (see :meth:`to_pandas`): its
        ``heat_J``, ``friction_J`` per joint and ``total_J`` [J] go in as ``table_6_2``
        and ``thesis_total_J`` for the 13.5-s squat (``thesis_total_J`` is null
        otherwise).
        """
        import pandas as pd

        summaries = self.summaries()
        joints = []
        for j, joint in enumerate(JOINT_NAMES):
            table = self.rankings.get(joint)  # None: not screened (a joint above failed)
            if table is None:
                table = pd.DataFrame({"feasible": pd.Series([], dtype=bool)})
            ok = table[table["feasible"]]
            chosen = None
            if self.designs is not None:
                row = ok.iloc[0].to_dict()
                chosen = self.designs[j].to_dict() | {
                    "rank": int(row["rank"]),
                    "passed_over": int(row["rank"]) - 1,
                    **{n: json_ready(row[n]) for n, _, _ in LEG_SELECTION_COSTS},
                    "total": json_ready(row["total"]),
                }
            entry: dict[str, Any] = {
                "joint": joint,
                "candidates": len(table),
                "feasible_candidates": int(table["feasible"].sum()),
                "chosen": chosen,
                "screen": None if chosen is None else self._screen_dict("per_joint", joint),
                "one_design_screen": self._screen_dict("one_design", joint),
                "top": [json_ready(r) for r in table.head(_TOP).to_dict("records")],
            }
            for design, s in summaries.items():
                entry[design] = s["joints"][j]
            if reference is not None and self.is_thesis_profile:
                t = reference
                entry["table_6_2"] = {"heat_J": t["heat_J"][j], "friction_J": t["friction_J"][j]}
            joints.append(entry)
        out: dict[str, Any] = {
            "costs": [{"name": n, "meaning": m, "unit": u} for n, m, u in LEG_SELECTION_COSTS],
            "weights": list(self.weights),
            "cutoff_candidates_Hz": [list(c) for c in self.cutoffs],
            "mass_limit_kg": self.mass_limit,
            "duration_s": self.profile.duration,
            "outcome": "chosen" if self.designs is not None else "none_feasible",
            "reason": self.reason,
            "one_design": self.one_design.to_dict()
            | {"cutoffs_Hz": list(self.one_design_cutoffs)},
            "joints": joints,
            "energy": {d: s["energy"] for d, s in summaries.items()},
            "feasible": {d: s["feasible"] for d, s in summaries.items()},
            "status": {d: s["status"] for d, s in summaries.items()},
            "thesis_total_J": (
                reference["total_J"] if reference is not None and self.is_thesis_profile else None
            ),
            "timing_s": dict(self.timing_s),
        }
        return out

    def _screen_dict(self, design: str, joint: str) -> dict[str, float]:
        heat, friction = self._screen(design, joint)
        return {"heat_J": heat, "friction_J": friction}

    def plot(self, ax=None, reference: Mapping[str, Any] | None = None):
        """Per-joint loss bars, with `reference` (see :meth:`to_pandas`) beside them
        (see :func:`jointlab.plotting.plot_leg_selection`)."""
        from jointlab.plotting import plot_leg_selection

        return plot_leg_selection(self, ax=ax, reference=reference)


def _label(frame: pd.DataFrame, qdds, seas) -> pd.DataFrame:
    """Add component ids (after the indices) to a screen table."""
    import pandas as pd

    qi, si = frame["qdd"].to_numpy(), frame["sea"].to_numpy()
    columns = {
        "qdd_motor_id": [q.motor.id for q in qdds],
        "qdd_gearhead_id": [q.gearhead.id for q in qdds],
        "qdd_ratio": [q.gearhead.ratio for q in qdds],
        "sea_motor_id": [s.motor.id for s in seas],
        "sea_gearhead_id": [s.gearhead.id for s in seas],
        "sea_ratio": [s.gearhead.ratio for s in seas],
        "spring_id": [s.series_spring.id for s in seas],
        "stiffness_Nm_rad": [s.series_spring.stiffness for s in seas],
    }
    at = 3
    for name, values in columns.items():
        index = qi if name.startswith("qdd") else si
        if isinstance(values[0], str):  # ids as categoricals: 1e5-row tables stay light
            categories, codes = np.unique(np.asarray(values), return_inverse=True)
            column: Any = pd.Categorical.from_codes(codes[index], pd.Index(categories))
        else:
            column = np.asarray(values)[index]
        frame.insert(at, name, column)
        at += 1
    return frame


def thesis_leg_candidates(
    catalog: Catalog | None = None,
) -> tuple[tuple[QuasiDirectDrive, ...], tuple[SeriesElastic, ...]]:
    """The thesis's candidate pools: QDD = Table 4.1's motors × gearheads; SEA = Table
    4.6's motors × Table 4.4's gearheads × springs."""
    c = catalog or thesis_catalog()
    t41, t44, t46 = c.from_table("4.1"), c.from_table("4.4"), c.from_table("4.6")
    qdds = tuple(QuasiDirectDrive(m, g) for m, g in itertools.product(t41.motors, t41.gearheads))
    seas = tuple(
        SeriesElastic(m, g, s)
        for m, g, s in itertools.product(t46.motors, t44.gearheads, t44.springs)
    )
    return qdds, seas


def select_leg(
    qdds: Sequence[QuasiDirectDrive] | None = None,
    seas: Sequence[SeriesElastic] | None = None,
    *,
    profile: SquatProfile | None = None,
    cutoffs: Sequence[float] | Sequence[Sequence[float]] = LEG_SELECTION_CUTOFFS,
    weights: Sequence[float] = LEG_SELECTION_WEIGHTS,
    mass_limit: float | None = LEG_MASS_LIMIT,
    normalisation: Normalisation = "min",
    screen_step: float = SCREEN_STEP,
    one_design_cutoffs: Sequence[float] = LEG_CUTOFFS,
    alphas: Sequence[float] = LEG_ALPHAS["redundant"],
    tracking: bool = True,
    simulate_legs: bool = True,
    energy_model: EnergyModel = "consistent",
) -> LegSelection:
    """Choose a QDD, an SEA and a cutoff for each leg joint, then simulate the leg.

    Thesis Sec. 7.3 (future work 1).  Joints are screened from the hip down, each with
    the masses of the actuators already chosen beyond it (module docstring); per joint
    the costs E1..E4 are normalised by their minimum over that joint's candidates
    (Sec. 4.1.1), weighted and summed; the best feasible candidate is chosen.  The
    per-joint leg and the one-design leg of Ch. 6 are then simulated together over the
    same profile (:func:`simulate_leg`'s options).

    Parameters
    ----------
    qdds, seas : sequence, optional
        Candidates (default :func:`thesis_leg_candidates`: 64 QDDs, 968 SEAs).
    profile : SquatProfile, optional
        Default the 13.5-s three-speed squat of Table 6.2.
    cutoffs : sequence of float, or 3 sequences of float
        Candidate cutoffs for every joint, or per joint (ankle, knee, hip). [Hz]
    weights : sequence of 4 float
        w1..w4 (:data:`LEG_SELECTION_WEIGHTS`).
    mass_limit : float or None
        Heavier actuators are infeasible; default the DD's 0.988 kg (Sec. 7.2); None
        for no limit. [kg]
    normalisation : {"min", "max", "none"}
    screen_step : float
        Sampling step of the screen. [s]
    one_design_cutoffs : sequence of 3 float
        Cutoffs of the one-design leg (Sec. 6.3: 1, 1, 3). [Hz]
    alphas : sequence of 3 float
        Position-loop α per joint, in the screen's motion and the simulated legs.
    tracking : bool
        Screen along q* passed through each joint's position-loop pole (True, the
        default: the lag the closed loop has) or along q* itself (False).
    simulate_legs : bool
        Simulate the legs (False: screen only, ``batch`` None).
    energy_model : {"consistent", "appendix"}
        The leg's dynamics, in the screen and the simulation.
    """
    profile = profile or SquatProfile()
    if (qdds is None) != (seas is None):
        raise ValueError("give both qdds and seas, or neither (the thesis's pools)")
    if qdds is None or seas is None:
        qdds, seas = thesis_leg_candidates()
    qdds, seas = tuple(qdds), tuple(seas)
    if not qdds or not seas:
        raise ValueError("select_leg needs at least one QDD and one SEA")
    per_joint = _joint_cutoffs(cutoffs)
    w = validate_weights(weights, len(LEG_SELECTION_COSTS))
    if mass_limit is not None and not (math.isfinite(mass_limit) and mass_limit > 0):
        raise ValueError(f"mass_limit must be a finite number > 0 [kg], got {mass_limit!r}")
    alphas = tuple(float(a) for a in alphas)
    if len(alphas) != 3 or not all(math.isfinite(a) and a > 1 for a in alphas):
        raise ValueError(f"alphas needs 3 values > 1 (ankle, knee, hip), got {list(alphas)}")
    one_cut = tuple(float(c) for c in one_design_cutoffs)
    if len(one_cut) != 3:
        raise ValueError(
            f"one_design_cutoffs needs 3 values (ankle, knee, hip), got {len(one_cut)}"
        )
    start = time.perf_counter()
    one = thesis_joint_design(one_cut[0])
    rankings: dict[str, Any] = {}
    designs: list[JointDesign | None] = [None, None, None]
    reason = ""
    # joints not chosen yet are taken as the one design (this matters only for the
    # poles, i.e. the motion, of joints nearer the ground)
    masses = [0.0, one.mass, one.mass]
    drives = [one.qdd.rigid] * 3
    for j in (2, 1, 0):  # hip, knee, ankle: each load needs the masses beyond it
        joint = JOINT_NAMES[j]
        loads = []
        for qdd in qdds:  # the joint's own QDD moves its position-loop pole
            trial = [*drives[:j], qdd.rigid, *drives[j + 1 :]]
            poles = leg_bandwidths(masses, trial, alphas)
            loads.append(_loads(profile, masses, poles, screen_step, energy_model, tracking)[j])
        screen = screen_joint(loads, qdds, seas, per_joint[j], mass_limit=mass_limit)
        table = _rank(_label(screen, qdds, seas), w, normalisation)
        rankings[joint] = table
        picked = best_feasible(table["total"].to_numpy(), table["feasible"].to_numpy(), 1)
        if not len(picked):
            reason = f"no feasible candidate at the {joint} ({_broken(table)})"
            break
        best = table.iloc[int(picked[0])]
        design = JointDesign(
            qdds[int(best["qdd"])], seas[int(best["sea"])], float(best["cutoff_Hz"])
        )
        designs[j] = design
        masses[j] = design.mass if j > 0 else 0.0
        drives[j] = design.qdd.rigid
    one_masses = (0.0, one.mass, one.mass)
    poles = leg_bandwidths(one_masses, [one.qdd.rigid] * 3, alphas)
    loads = list(_loads(profile, one_masses, poles, screen_step, energy_model, tracking))
    screen_one = {}
    for j, joint in enumerate(JOINT_NAMES):
        s = screen_joint(loads[j], [one.qdd], [one.sea], [one_cut[j]]).iloc[0]
        screen_one[joint] = {
            "heat_J": float(s["heat_J"]),
            "friction_J": float(s["friction_J"]),
        }
    screened = time.perf_counter()
    chosen = None if any(d is None for d in designs) else tuple(d for d in designs if d)
    batch = None
    if simulate_legs:
        cases = [
            leg_case(
                "redundant",
                profile=profile,
                cutoffs=one_cut,
                alphas=alphas,
                energy_model=energy_model,
            )
        ]
        if chosen is not None:
            cases.append(
                per_joint_leg_case(
                    chosen, profile=profile, alphas=alphas, energy_model=energy_model
                )
            )
        opts = SimOptions(
            duration=profile.duration, steady_from=0.0, initial_angle="reference", record=False
        )
        batch = simulate(cases, opts)
    return LegSelection(
        weights=tuple(float(x) for x in w),
        cutoffs=per_joint,
        mass_limit=mass_limit,
        profile=profile,
        rankings=rankings,
        designs=chosen,
        reason=reason,
        one_design=one,
        one_design_cutoffs=one_cut,
        screen_one_design=screen_one,
        batch=batch,
        timing_s={
            "screen": screened - start,
            "simulate": time.perf_counter() - screened,
        },
    )


def _broken(table: pd.DataFrame) -> str:
    names = {
        "qdd_torque_ok": "QDD torque",
        "qdd_speed_ok": "QDD speed",
        "sea_torque_ok": "SEA torque",
        "sea_speed_ok": "SEA speed",
        "mass_ok": "mass",
    }
    parts = [f"{label} {int((~table[c]).sum())} of {len(table)}" for c, label in names.items()]
    return "limits broken: " + ", ".join(parts)
