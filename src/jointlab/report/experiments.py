"""The report's experiments, declared as data: each names the thesis figures and tables it
feeds and runs on the built-in thesis catalogue."""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from jointlab.components.catalog import thesis_catalog
from jointlab.constants import ACTUATOR_KINDS, BANDWIDTH_PLOTS, JOINT_NAMES, LEG_KINDS
from jointlab.design.leg import LEG_TUNING_ALPHAS, leg_summary, simulate_leg, tune_leg
from jointlab.design.redundant import bandwidth_study, torque_map
from jointlab.design.selection import select_qdd, select_sea
from jointlab.design.studies import compare_arm, physics_comparison, robustness
from jointlab.design.tuning import (
    POSITION_ALPHAS,
    TORQUE_ALPHAS,
    propose_alpha,
    sweep_position_alpha,
    sweep_torque_alpha,
    thesis_tuning_seas,
)
from jointlab.models.arm import Arm
from jointlab.models.references import Chirp
from jointlab.plotting import (
    plot_cost_maps,
    plot_feasibility,
    plot_position_sweep,
    plot_simulation,
    plot_torque_sweep,
    plot_total_by_motor,
)
from jointlab.thesis import numbers as thesis
from jointlab.thesis.designs import thesis_actuator
from jointlab.thesis.leg import leg_case, squat_profile


@dataclass
class Artifacts:
    """What an experiment produced: figure makers, tables and thesis comparisons."""

    figures: dict[str, Callable[[], Any]] = field(default_factory=dict)
    tables: dict[str, Any] = field(default_factory=dict)
    comparisons: list[dict[str, Any]] = field(default_factory=list)
    reading: str = ""  # the readings of the thesis its numbers rest on (READINGS keys)

    def compare(
        self,
        table: str,
        row: str,
        column: str,
        thesis: float,
        value: float,
        note: str = "",
        reading: str | None = None,
    ) -> None:
        self.comparisons.append(
            {
                "table": table,
                "row": row,
                "column": column,
                "thesis": float(thesis),
                "jointlab": float(value),
                "note": note,
                "reading": self.reading if reading is None else reading,
            }
        )


NOTES: dict[str, str] = {
    "E2": "11-21 % low for all 8 motors: the swing carried 19 % more n^2 RMS(J q'' + B q') "
    "in the thesis; window, filtering and alpha ruled out, not determinable "
    "(docs/thesis.md, Table 4.7's E2)",
    "dd friction": "the DD's alone: Appendix A's B = f_v + B_r with f_v = B_r gives 0.54 J; "
    "not adopted (docs/thesis.md, the factor 2 in friction)",
    "leg heat": "the squat profile is jointlab's (Fig. 3.5 is missing); the fitted squat "
    "matches the DD heat (docs/thesis.md)",
    "leg redundant heat": "profile, and the thesis's QDD carried more slow torque than its "
    "stated first-order split gives (docs/thesis.md, where the redundant heat goes)",
    "leg friction": "about 0.5 at ankle and knee in both legs, not DD-specific; part of it "
    "is the profile (docs/thesis.md, the factor 2 in friction)",
    "leg hip": "jointlab's upright trunk barely loads or turns the hip; a trunk lean "
    "following the squat (the fitted squat) gives the DD hip heat and 0.95-0.97 of the "
    "thesis's hip friction (docs/thesis.md)",
    "dd leg total": "profile differs; the fitted squat gives 8640 J (docs/thesis.md)",
    "redundant leg total": "profile and split; 0.72 of the thesis's with the fitted squat, "
    "a held-out miss (docs/thesis.md)",
}
"""The cause, as docs/thesis.md found it, of each kind of number beyond 5 % of the thesis."""


def _leg_note(kind: str, joint: str, key: str) -> str:
    """The note of one Table 6.2 number (:data:`NOTES`)."""
    if joint == "hip":
        return NOTES["leg hip"]
    if key == "friction_J":
        return NOTES["leg friction"]
    return NOTES["leg redundant heat" if kind == "redundant" else "leg heat"]


READINGS: dict[str, str] = {
    "gains=pole-placement": "position gains by pole placement on the DD arm, I = I_l + J_r, "
    "d = B_r (Eq. 3.1-3.4)",
    "torque-gains=eq3.10": "SEA torque gains from Eq. 3.10, derivative on the measured "
    "torque (derivative='rate')",
    "kt-r=derived": "Kt = V/ω_nl and R = Kt V/τ_stall; QDD ω_nl = 586.43 rad/s (Tables 4.1, 4.2)",
    "sea=eq2.7": "SEA motor equation Eq. 2.7 (Eq. 2.5 drops θ_s)",
    "window=steady": "energies and RMS over [0.5, 5] s of a 5-s run",
    "energy=consistent": "losses as plain integrals, friction at the motor speed "
    "(energy_model='consistent')",
    "fv=0": "no joint friction (Sec. 2.1's f_v = 0)",
    "split=first-order": "first-order Butterworth low-pass split (Fig. 5.3)",
    "squat=upright": "jointlab's upright squat (Fig. 3.5 is missing)",
    "squat=fitted": "the squat fitted to the DD leg's Table 6.2 heat",
    "rule=jointlab": "a choice rule jointlab states (the thesis weighs it by eye)",
    "capacity=stall×ratio": "torque capacity = stall torque × gear ratio (Sec. 7.2)",
}
"""The readings of the thesis that ``comparison.csv``'s ``reading`` column names (a number
rests on the ``;``-joined keys); docs/thesis.md gives the evidence for each."""


def _reading(*keys: str) -> str:
    unknown = [k for k in keys if k not in READINGS]
    if unknown:
        raise KeyError(f"unknown readings {unknown}; known: {sorted(READINGS)}")
    return "; ".join(keys)


@dataclass(frozen=True)
class Experiment:
    """One experiment of the thesis: what it feeds, and how to run it."""

    key: str
    chapter: str
    title: str
    feeds: tuple[str, ...]
    run: Callable[[bool], Artifacts]
    quick: bool = True  # part of --quick runs (unless named with --only)
    show_tables: bool = False  # its tables also go into index.html (the appendices)
    named_only: bool = False  # runs only when --only names its key or chapter (long runs)


def _mujoco_appendix(quick: bool) -> Artifacts:
    # imported here: report.mujoco_appendix builds on this module's Artifacts
    from jointlab.report.mujoco_appendix import mujoco_appendix

    return mujoco_appendix(quick)


def _maxon_appendix(quick: bool) -> Artifacts:
    # imported here: report.maxon_appendix builds on this module's Artifacts
    from jointlab.report.maxon_appendix import maxon_appendix

    return maxon_appendix(quick)


def _ch3_position(quick: bool) -> Artifacts:

    sec = thesis.SEC_3_1
    alpha = sec["alpha"]
    alphas = POSITION_ALPHAS[::4] + (alpha,) if quick else POSITION_ALPHAS
    sweep = sweep_position_alpha(sorted(set(alphas)))
    chosen = propose_alpha(
        sweep["alpha"], sweep["phase_lag_s"], rule="below", bound=sec["phase_lag_bound_s"]
    )
    art = Artifacts(reading=_reading("gains=pole-placement", "kt-r=derived", "rule=jointlab"))
    art.tables["position_alpha_sweep"] = sweep
    art.figures["fig3_2_position_alpha_sweep"] = lambda: plot_position_sweep(sweep, alpha)
    row = sweep[sweep["alpha"] == alpha].iloc[0]
    art.compare("Sec. 3.1", f"alpha {alpha:g}", "Kp", sec["position_kp"], row["kp"])
    art.compare("Sec. 3.1", f"alpha {alpha:g}", "Kd", sec["position_kd"], row["kd"])
    art.compare(
        "Sec. 3.1",
        f"rule: lag <= {1e3 * sec['phase_lag_bound_s']:g} ms",
        "alpha",
        alpha,
        chosen,
        "the thesis also weighed the gains' size",
    )
    return art


def _ch3_torque(quick: bool) -> Artifacts:

    sec = thesis.SEC_4_2_4
    alphas = TORQUE_ALPHAS[::10] + (sec["alpha"],) if quick else TORQUE_ALPHAS
    alphas = tuple(sorted(set(alphas)))
    art = Artifacts(reading=_reading("torque-gains=eq3.10", "sea=eq2.7", "rule=jointlab"))
    sweep = sweep_torque_alpha(thesis_tuning_seas(), alphas)
    art.tables["torque_alpha_sweep"] = sweep
    art.figures["fig3_4_torque_alpha_sweep"] = lambda: plot_torque_sweep(sweep)
    retune = sweep_torque_alpha([thesis_actuator("sea")], alphas)  # Table 4.5's pair
    alpha = propose_alpha(retune["alpha"], retune["relative_error"], rule="below", bound=0.02)
    art.tables["torque_alpha_retune"] = retune
    art.figures["fig4_7_torque_alpha_retune"] = lambda: plot_torque_sweep(retune, alpha)
    row = retune[retune["alpha"] == sec["alpha"]].iloc[0]
    label = f"alpha {sec['alpha']:g}"
    art.compare("Sec. 4.2.4", label, "Kp", sec["torque_kp"], row["kp"])
    art.compare("Sec. 4.2.4", label, "Kd", sec["torque_kd"], row["kd"])
    art.compare(
        "Sec. 4.2.4",
        "rule: error <= 2 % of demand",
        "alpha",
        sec["alpha"],
        alpha,
        "the 2 % bound is jointlab's",
    )
    return art


def _ch4_qdd(quick: bool) -> Artifacts:

    t41 = thesis_catalog().from_table("4.1")
    result = select_qdd(t41.motors, t41.gearheads)
    art = Artifacts(reading=_reading("kt-r=derived", "window=steady", "energy=consistent", "fv=0"))
    art.tables["table4_1_qdd_ranking"] = result.table
    art.figures["fig4_1_qdd_cost_maps"] = lambda: plot_cost_maps(result)
    art.figures["fig4_2_feasibility_rank1"] = lambda: plot_feasibility(
        result.simulate_candidate(1), title="rank 1"
    )
    chosen = result.chosen or {}
    if chosen:
        rank = chosen["rank"]
        art.figures["fig4_3_feasibility_chosen"] = lambda: plot_feasibility(
            result.simulate_candidate(rank), title=f"chosen, rank {rank}"
        )
        t42 = thesis.TABLE_4_2
        for key, label in (
            ("gear_ratio", "gear ratio"),
            ("stall_torque_Nm", "stall torque [N·m]"),
            ("no_load_speed_rad_s", "no-load speed [rad/s]"),
        ):
            art.compare("Table 4.2", "chosen QDD", label, t42[key], chosen[key])
        mass = t42["motor_mass_kg"] + t42["gearhead_mass_kg"]
        art.compare("Table 4.2", "chosen QDD", "mass [kg]", mass, chosen["mass_kg"])
    return art


def _ch4_sea(quick: bool) -> Artifacts:

    cat = thesis_catalog()
    t44 = cat.from_table("4.4")
    motors = (cat.motor("M4.3-1"),) if quick else cat.from_table("4.6").motors
    result = select_sea(motors, t44.gearheads, t44.springs)
    art = Artifacts(
        reading=_reading("kt-r=derived", "sea=eq2.7", "window=steady", "energy=consistent", "fv=0")
    )
    art.tables["table4_7_sea_ranking"] = result.table
    art.tables["table4_7_best_per_motor"] = result.per_motor()
    art.figures["fig4_5_sea_cost_maps"] = lambda: plot_cost_maps(
        result, motor_id=motors[0].id if quick else "M4.6-6"
    )
    if not quick:
        art.figures["fig4_8_total_by_motor"] = lambda: plot_total_by_motor(result)
    if result.chosen is not None:
        rank = result.chosen["rank"]
        art.figures["fig4_6_feasibility_chosen"] = lambda: plot_feasibility(
            result.simulate_candidate(rank), title=f"chosen SEA, rank {rank}"
        )
    single = result.table[result.table["motor_id"] == motors[0].id]
    best = single.iloc[0]
    ratio, stiffness = thesis.TABLE_4_5["gear_ratio"], thesis.TABLE_4_5["stiffness_Nm_rad"]
    art.compare("Table 4.5", "chosen SEA", "gear ratio", ratio, best["gear_ratio"])
    art.compare(
        "Table 4.5",
        "chosen SEA",
        "stiffness [N·m/rad]",
        stiffness,
        best["stiffness_Nm_rad"],
        "E1 falls with k; see docs/thesis.md",
    )
    t = result.table
    for motor in motors:
        number = 6 if motor.id == "M4.3-1" else int(motor.id.split("-")[1])
        row = t[
            (t["motor_id"] == motor.id)
            & (t["gear_ratio"] == ratio)
            & (t["stiffness_Nm_rad"] == stiffness)
        ].iloc[0]
        for j, name in enumerate(("E1", "E2", "E3", "E4")):
            art.compare(
                "Table 4.7",
                f"motor {number} at ({ratio:g}, {stiffness:g})",
                name,
                thesis.TABLE_4_7[number][j],
                row[name],
                NOTES.get(name, ""),
            )
    return art


@functools.lru_cache(maxsize=1)
def _thesis_arm_comparison():
    """The 1-DOF comparison at the thesis's settings, shared by the experiments."""

    return compare_arm(reference_energies=thesis.THESIS_ENERGY_4_5_S)


def _ch5_arm(quick: bool) -> Artifacts:

    comparison = _thesis_arm_comparison()
    art = Artifacts(
        reading=_reading(
            "kt-r=derived",
            "sea=eq2.7",
            "split=first-order",
            "window=steady",
            "energy=consistent",
            "fv=0",
        )
    )
    art.tables["table5_3_arm_comparison"] = comparison.table
    for kind, res in comparison.results.items():
        art.figures[f"fig5_1_5_2_{kind}"] = functools.partial(plot_simulation, res)
        e = res.energy()
        for key, label in (
            ("heat_J", "heat loss [J]"),
            ("friction_J", "friction loss [J]"),
            ("total_J", "total loss [J]"),
        ):
            note = NOTES["dd friction"] if (kind, key) == ("dd", "friction_J") else ""
            printed = thesis.THESIS_ENERGY_4_5_S[kind][key]
            art.compare("Table 5.3", kind, label, printed, e[key], note)
    return art


def _ch5_load(quick: bool) -> Artifacts:

    comparison = compare_arm(arm=Arm(load_mass=3.5), kinds=("qdd", "redundant"))
    art = Artifacts()
    art.tables["fig5_8_load_comparison"] = comparison.table
    art.figures["fig5_10_5_11_load"] = comparison.plot
    art.figures["fig5_9_redundant_load"] = lambda: plot_simulation(comparison.results["redundant"])
    return art


def _ch5_bandwidth(quick: bool) -> Artifacts:

    study = bandwidth_study(chirp=Chirp(1.0, 0.01, 20.0, 10.0) if quick else Chirp())
    cutoffs, errors = list(study.cutoffs), study.sweep.rms_error
    art = Artifacts(reading=_reading("sea=eq2.7", "split=first-order"))
    art.tables["fig5_4_frequency_response"] = study.response
    art.tables["fig5_4_sea_chirp_error"] = study.single.table
    art.tables["fig5_5_cutoff_sweep"] = study.to_pandas()
    names = (
        "fig5_4_frequency_response",
        "fig5_4_sea_chirp",
        "fig5_5_cutoff_sweep",
        "fig5_6_distribution",
    )
    for name, what in zip(names, BANDWIDTH_PLOTS, strict=True):
        art.figures[name] = functools.partial(study.plot, what)
    if not quick:
        sec = thesis.SEC_5_3_1
        art.compare(
            "Sec. 5.3.1",
            f"cutoff {sec['cutoff_Hz']:g} Hz",
            "RMS error [% of amplitude]",
            sec["rms_error_pct"],
            100 * errors[cutoffs.index(sec["cutoff_Hz"])],
            "the thesis's chirp and error measure are unstated",
        )
    return art


def _ch5_map(quick: bool) -> Artifacts:

    f = np.logspace(-1, 2, 6) if quick else np.logspace(-2, 2, 17)
    a = np.linspace(1, 35, 6 if quick else 18)
    result = torque_map(f, a)
    art = Artifacts()
    art.tables["fig5_12_torque_map"] = result.to_pandas()
    art.figures["fig5_12_torque_map"] = result.plot
    return art


def _ch6_leg(quick: bool) -> Artifacts:
    import pandas as pd

    art = Artifacts(
        reading=_reading(
            "gains=pole-placement",
            "sea=eq2.7",
            "split=first-order",
            "energy=consistent",
            "squat=upright",
        )
    )
    table61 = thesis.TABLE_6_1
    rows: list[dict[str, Any]] = []
    for kind in LEG_KINDS:
        profile = squat_profile("high", cycle=1.5) if quick else squat_profile("all")
        case = leg_case(kind, profile=profile)
        for joint, pd_, (kp, kd) in zip(
            JOINT_NAMES,
            [j.controller.position for j in case.joints],
            table61[kind],
            strict=True,
        ):
            art.compare("Table 6.1", f"{kind} {joint}", "Kp", kp, pd_.kp)
            art.compare("Table 6.1", f"{kind} {joint}", "Kd", kd, pd_.kd)
            rows.append(
                {
                    "leg": kind,
                    "joint": joint,
                    "alpha": thesis.LEG_ALPHAS_SEC_3_3_1_6_1[kind][len(rows) % 3],
                    "kp": pd_.kp,
                    "kd": pd_.kd,
                }
            )
        summary = leg_summary(simulate_leg(case))
        art.figures[f"fig6_2_6_4_{kind}_leg"] = summary.plot
        art.tables[f"table6_2_{kind}_leg"] = summary.to_pandas()
        if not quick:
            for j, row in enumerate(summary.joints):
                for key, label in (
                    ("heat_J", "heat loss [J]"),
                    ("friction_J", "friction loss [J]"),
                ):
                    art.compare(
                        "Table 6.2",
                        f"{kind} {row['joint']}",
                        label,
                        thesis.THESIS_TABLE_6_2[kind][key][j],
                        row[key],
                        _leg_note(kind, row["joint"], key),
                    )
            art.compare(
                "Table 6.2",
                kind,
                "total loss [J]",
                thesis.THESIS_TABLE_6_2[kind]["total_J"],
                summary.energy["total_J"],
                NOTES[f"{kind} leg total"],
            )
    art.tables["table6_1_leg_gains"] = pd.DataFrame(rows)
    return art


def _catalogue(quick: bool) -> Artifacts:
    import pandas as pd

    cat = thesis_catalog()
    art = Artifacts()
    for table in ("3.1", "4.1", "4.3", "4.4", "4.6"):
        part = cat.from_table(table)
        name = f"table{table.replace('.', '_')}"
        if part.motors and table != "4.4":
            art.tables[f"{name}_motors"] = pd.DataFrame(
                [
                    vars(m)
                    | {
                        "torque_constant": m.torque_constant,
                        "winding_resistance": m.winding_resistance,
                    }
                    for m in part.motors
                ]
            )
        if part.gearheads and table in ("4.1", "4.4"):
            art.tables[f"{name}_gearheads"] = pd.DataFrame([vars(g) for g in part.gearheads])
        if part.springs and table == "4.4":
            art.tables[f"{name}_springs"] = pd.DataFrame([vars(k) for k in part.springs])
    return art


def _design_targets(quick: bool) -> Artifacts:
    """Sec. 2.1, 7.2, Table 5.1: mass against the DD's, torque capacity, energy saved."""
    import pandas as pd

    table = _thesis_arm_comparison().table
    losses = dict(zip(table["actuator"], table["total_J"], strict=True))
    dd = thesis_actuator("dd")
    rows = []
    for kind in ACTUATOR_KINDS:
        a = thesis_actuator(kind)
        rows.append(
            {
                "actuator": kind,
                "mass_kg": a.mass,
                "mass_vs_dd": a.mass / dd.mass,
                "torque_capacity_Nm": a.peak_joint_torque,
                "capacity_vs_dd": a.peak_joint_torque / dd.peak_joint_torque,
                "loss_1dof_J": losses[kind],
                "energy_saved_vs_dd": 1 - losses[kind] / losses["dd"],
            }
        )
    art = Artifacts(reading=_reading("kt-r=derived", "capacity=stall×ratio"))
    art.tables["design_targets"] = pd.DataFrame(rows)
    red = thesis_actuator("redundant")
    limit = thesis.SEC_7_2["dd_torque_limit_Nm"]
    art.compare("Sec. 7.2", "DD", "torque limit [N·m]", limit, dd.peak_joint_torque)
    capacity = thesis.SEC_5_3_2["torque_capacity_Nm"]
    art.compare(
        "Sec. 5.3.2",
        "QDD+SEA",
        f"torque capacity ≈ {capacity:g} N·m",
        capacity,
        red.peak_joint_torque,
        "the thesis says the map's 35 N·m is 'nearly' it",
    )
    art.compare(
        "Table 5.1",
        "QDD+SEA",
        "mass [kg] (≤ DD 0.988)",
        sum(thesis.TABLE_5_1.values()),
        red.mass,
        "Table 5.1 rounds the masses",
    )
    return art


def _physics_appendix(quick: bool) -> Artifacts:
    """Sec. 7.3: Table 5.3 with each physics extension (illustrative parameters)."""

    baseline = _thesis_arm_comparison().table
    table = physics_comparison(baseline=baseline)
    art = Artifacts()
    for name in table["extension"].unique():
        part = table[table["extension"] == name].dropna(axis=1, how="all")
        art.tables[f"appendix_physics_{name.replace('-', '_')}"] = part.drop(columns="extension")
    return art


def _robustness_appendix(quick: bool) -> Artifacts:
    """Sec. 7.3: QDD, SEA and QDD+SEA under torque-sensor noise and load disturbance."""

    result = robustness(2 if quick else 5)
    art = Artifacts()
    art.tables["appendix_robustness_summary"] = result.summary
    art.tables["appendix_robustness_runs"] = result.runs
    return art


def _leg_tuning(quick: bool) -> Artifacts:

    art = Artifacts(reading=_reading("gains=pole-placement", "squat=upright", "rule=jointlab"))
    for kind in LEG_KINDS:
        profile = squat_profile("high", cycle=1.5) if quick else squat_profile("high")
        alphas = (6.1, 7.1, 8.1) if quick else LEG_TUNING_ALPHAS
        out = tune_leg(kind, alphas, profile=profile)
        art.tables[f"fig3_6_6_1_{kind}_leg_tuning"] = out.to_pandas()
        for j, joint in enumerate(JOINT_NAMES):
            art.compare(
                "Sec. 3.3.1/6.1",
                f"{kind} {joint}",
                "alpha",
                thesis.LEG_ALPHAS_SEC_3_3_1_6_1[kind][j],
                out.alphas[j],
                "rule: next α improves < 15 % (jointlab's)",
            )
        art.figures[f"fig3_6_6_1_{kind}_leg_tuning"] = out.plot
    return art


EXPERIMENTS: tuple[Experiment, ...] = (
    Experiment(
        "catalogue",
        "3",
        "Component candidates (the thesis's tables)",
        ("Table 3.1", "Table 4.1", "Table 4.3", "Table 4.4", "Table 4.6"),
        _catalogue,
    ),
    Experiment(
        "position-tuning", "3", "Position-loop α sweep", ("Fig. 3.2", "Sec. 3.1"), _ch3_position
    ),
    Experiment(
        "torque-tuning",
        "3",
        "SEA torque-loop α sweeps",
        ("Fig. 3.4", "Fig. 4.7", "Sec. 4.2.4"),
        _ch3_torque,
    ),
    Experiment(
        "qdd-selection",
        "4",
        "QDD selection",
        ("Table 4.1", "Table 4.2", "Fig. 4.1", "Fig. 4.2", "Fig. 4.3"),
        _ch4_qdd,
    ),
    Experiment(
        "sea-selection",
        "4",
        "SEA selection",
        ("Table 4.5", "Table 4.7", "Fig. 4.5", "Fig. 4.8"),
        _ch4_sea,
    ),
    Experiment(
        "arm-comparison",
        "5",
        "1-DOF comparison of DD, QDD, SEA and QDD+SEA",
        ("Table 5.2", "Table 5.3", "Fig. 5.1", "Fig. 5.2", "Fig. 5.13", "Fig. 5.14"),
        _ch5_arm,
    ),
    Experiment(
        "extra-load",
        "5",
        "3.5-kg load: QDD against QDD+SEA",
        ("Fig. 5.8", "Fig. 5.10", "Fig. 5.11"),
        _ch5_load,
    ),
    Experiment(
        "bandwidth",
        "5",
        "SEA bandwidth and the cutoff",
        ("Fig. 5.4", "Fig. 5.5", "Fig. 5.6"),
        _ch5_bandwidth,
    ),
    Experiment("torque-map", "5", "Torque-tracking map", ("Fig. 5.12",), _ch5_map),
    Experiment(
        "leg",
        "6",
        "3-DOF leg: DD against QDD+SEA",
        ("Table 6.1", "Table 6.2", "Fig. 3.7", "Fig. 6.2", "Fig. 6.3", "Fig. 6.4"),
        _ch6_leg,
    ),
    Experiment(
        "leg-tuning",
        "6",
        "Three-step α tuning of the leg (high-speed cycle)",
        ("Fig. 3.6", "Fig. 6.1"),
        _leg_tuning,
        quick=False,
    ),
    Experiment(
        "design-targets",
        "7",
        "Design targets: mass, torque capacity, energy",
        ("Table 5.1", "Sec. 2.1", "Sec. 7.2"),
        _design_targets,
    ),
    Experiment(
        "physics",
        "7",
        "Appendix (Sec. 7.3): Table 5.3 with Coulomb friction, the voltage envelope and "
        "winding temperature (illustrative parameters)",
        ("Table 5.3", "Sec. 7.3"),
        _physics_appendix,
        show_tables=True,
    ),
    Experiment(
        "robustness",
        "7",
        "Appendix (Sec. 7.3): torque-sensor noise and load disturbance, over seeds",
        ("Sec. 7.3",),
        _robustness_appendix,
        show_tables=True,
    ),
    Experiment(
        "mujoco",
        "7",
        "Appendix: jointlab's closed loop cross-checked on MuJoCo's RK4",
        ("Sec. 5.2", "Sec. 6.3"),
        _mujoco_appendix,
        quick=False,
        show_tables=True,
    ),
    Experiment(
        "maxon",
        "7",
        "Appendix: The thesis's joint from the real Maxon catalogue",
        ("Table 4.1", "Table 4.2", "Sec. 4.1", "Sec. 4.2"),
        _maxon_appendix,
        quick=False,
        show_tables=True,
        named_only=True,  # about 7 minutes of brute force: `reproduce --only maxon`
    ),
)
