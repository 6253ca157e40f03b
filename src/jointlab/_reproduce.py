"""`jointlab reproduce`: the thesis's experiments, declared as data, written as a report.

Each :class:`Experiment` names the thesis figures and tables it feeds and runs on the
library alone; the report is a thin layer that collects their figures, tables and
thesis comparisons.  It is built in a temporary folder and moved into place at the end.
"""

from __future__ import annotations

import base64
import functools
import html
import math
import os
import shutil
import tempfile
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

MARKER = ".jointlab-report"

CAPTIONS = {
    # the thesis's captions, by the prefix of jointlab's figure files
    "fig3_2": "Figure 3.2: Test Results of Gain Tuning Simulations",
    "fig3_4": "Figure 3.4: Gain Tuning Simulations, with Different Gearboxes and Springs",
    "fig4_7": "Figure 4.7: Test Results of Gain Tuning Simulations",
    "fig4_1": "Figure 4.1: Colormaps of Scaled Costs of QDD Optimization",
    "fig4_2": "Figure 4.2: Feasibility Check of the Minimal Choice",
    "fig4_3": "Figure 4.3: Feasibility Check of the Alternative Choice",
    "fig4_5": "Figure 4.5: Colormaps of Scaled Costs of SEA Optimization",
    "fig4_6": "Figure 4.6: Feasibility Check of the Minimal Choice",
    "fig5_9": "Figure 5.8 / 5.9: Position Tracking and Joint Torque, with an Additional Load;"
    " Torque Tracking Check of Redundant Actuator",
    "fig4_8": "Figure 4.8: Colormaps of Total Costs of SEA Optimization, with Motors",
    "fig5_1_5_2": "Figure 5.1: Position Tracking and Joint Torque; Figure 5.2: Power Loss of "
    "Actuators (for QDD+SEA: Figures 5.7, 5.13 and 5.14)",
    "fig5_10_5_11": "Figure 5.10: QDD Motor Torques, of Single and Redundant Actuators; "
    "Figure 5.11: Power Loss of Actuators, with an Additional Load",
    "fig5_4": "Figure 5.4: Torque Tracking of Single SEA, with a Chirp Signal",
    "fig5_5": "Figure 5.5: Torque Distribution, with 5Hz of Cutoff Frequency",
    "fig5_6": "Figure 5.6: Distributed and Actual Joint Torques of SEA, with ωc = 5Hz",
    "fig5_12": "Figure 5.12: Torque Tracking Performance Check for Redundant Actuator",
    "fig6_2_6_4": "Figure 3.7 / 6.2: Position Tracking and Joint Torques; Figure 6.3: Torque "
    "Distribution, SEA Torque Tracking and Motor Torques; Figure 6.4: Power Loss",
    "fig3_6_6_1": "Figure 3.6 / 6.1: Test Results of Gain Tuning Simulations",
}


@dataclass
class Artifacts:
    """What an experiment produced: figure makers, tables and thesis comparisons."""

    figures: dict[str, Callable[[], Any]] = field(default_factory=dict)
    tables: dict[str, Any] = field(default_factory=dict)
    comparisons: list[dict[str, Any]] = field(default_factory=list)

    def compare(
        self, table: str, row: str, column: str, thesis: float, value: float, note: str = ""
    ) -> None:
        self.comparisons.append(
            {
                "table": table,
                "row": row,
                "column": column,
                "thesis": float(thesis),
                "jointlab": float(value),
                "note": note,
            }
        )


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


def _ch3_position(quick: bool) -> Artifacts:
    from ._thesis import THESIS_GAINS
    from ._tuning import POSITION_ALPHAS, propose_alpha, sweep_position_alpha
    from .plotting import plot_position_sweep

    alphas = POSITION_ALPHAS[::4] + (17.1,) if quick else POSITION_ALPHAS
    sweep = sweep_position_alpha(sorted(set(alphas)))
    chosen = propose_alpha(sweep["alpha"], sweep["phase_lag_s"], rule="below", bound=0.020)
    art = Artifacts()
    art.tables["position_alpha_sweep"] = sweep
    art.figures["fig3_2_position_alpha_sweep"] = lambda: plot_position_sweep(sweep, 17.1)
    row = sweep[sweep["alpha"] == 17.1].iloc[0]
    art.compare("Sec. 3.1", "alpha 17.1", "Kp", THESIS_GAINS["position_kp"], row["kp"])
    art.compare("Sec. 3.1", "alpha 17.1", "Kd", THESIS_GAINS["position_kd"], row["kd"])
    art.compare(
        "Sec. 3.1",
        "rule: lag <= 20 ms",
        "alpha",
        17.1,
        chosen,
        "the thesis also weighed the gains' size",
    )
    return art


def _ch3_torque(quick: bool) -> Artifacts:
    from ._thesis import THESIS_GAINS, thesis_actuator
    from ._tuning import TORQUE_ALPHAS, propose_alpha, sweep_torque_alpha, thesis_tuning_seas
    from .plotting import plot_torque_sweep

    alphas = TORQUE_ALPHAS[::10] + (5.1,) if quick else TORQUE_ALPHAS
    alphas = tuple(sorted(set(alphas)))
    art = Artifacts()
    sweep = sweep_torque_alpha(thesis_tuning_seas(), alphas)
    art.tables["torque_alpha_sweep"] = sweep
    art.figures["fig3_4_torque_alpha_sweep"] = lambda: plot_torque_sweep(sweep)
    retune = sweep_torque_alpha([thesis_actuator("sea")], alphas)  # Table 4.5's pair
    alpha = propose_alpha(retune["alpha"], retune["relative_error"], rule="below", bound=0.02)
    art.tables["torque_alpha_retune"] = retune
    art.figures["fig4_7_torque_alpha_retune"] = lambda: plot_torque_sweep(retune, alpha)
    row = retune[retune["alpha"] == 5.1].iloc[0]
    art.compare("Sec. 4.2.4", "alpha 5.1", "Kp", THESIS_GAINS["torque_kp"], row["kp"])
    art.compare("Sec. 4.2.4", "alpha 5.1", "Kd", THESIS_GAINS["torque_kd"], row["kd"])
    art.compare(
        "Sec. 4.2.4",
        "rule: error <= 2 % of demand",
        "alpha",
        5.1,
        alpha,
        "the 2 % bound is jointlab's",
    )
    return art


def _ch4_qdd(quick: bool) -> Artifacts:
    from ._catalog import thesis_catalog
    from ._selection import select_qdd
    from .plotting import plot_cost_maps, plot_feasibility

    t41 = thesis_catalog().from_table("4.1")
    result = select_qdd(t41.motors, t41.gearheads)
    art = Artifacts()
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
        art.compare("Table 4.2", "chosen QDD", "gear ratio", 6.0, chosen["gear_ratio"])
        art.compare(
            "Table 4.2", "chosen QDD", "stall torque [N·m]", 1.69, chosen["stall_torque_Nm"]
        )
        art.compare(
            "Table 4.2",
            "chosen QDD",
            "no-load speed [rad/s]",
            586.43,
            chosen["no_load_speed_rad_s"],
        )
        art.compare("Table 4.2", "chosen QDD", "mass [kg]", 0.1491 + 0.26, chosen["mass_kg"])
    return art


def _ch4_sea(quick: bool) -> Artifacts:
    from ._catalog import thesis_catalog
    from ._selection import select_sea
    from .plotting import plot_cost_maps, plot_feasibility, plot_total_by_motor

    cat = thesis_catalog()
    t44 = cat.from_table("4.4")
    motors = (cat.motor("M4.3-1"),) if quick else cat.from_table("4.6").motors
    result = select_sea(motors, t44.gearheads, t44.springs)
    art = Artifacts()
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
    art.compare("Table 4.5", "chosen SEA", "gear ratio", 26, best["gear_ratio"])
    art.compare(
        "Table 4.5",
        "chosen SEA",
        "stiffness [N·m/rad]",
        910,
        best["stiffness_Nm_rad"],
        "E1 falls with k; see docs/thesis.md",
    )
    table47 = {
        1: (0.39121, 0.00021, 214.701, 202.439),
        2: (0.39121, 0.00016, 154.018, 257.133),
        3: (0.39122, 0.00016, 154.930, 255.797),
        4: (0.39121, 0.00019, 188.576, 218.702),
        5: (0.39121, 0.00021, 214.701, 202.439),
        6: (0.39121, 0.00016, 154.126, 257.192),
        7: (0.39121, 0.00017, 155.047, 255.363),
        8: (0.39121, 0.00018, 188.619, 219.349),
    }
    t = result.table
    for motor in motors:
        number = 6 if motor.id == "M4.3-1" else int(motor.id.split("-")[1])
        row = t[
            (t["motor_id"] == motor.id) & (t["gear_ratio"] == 26) & (t["stiffness_Nm_rad"] == 910)
        ].iloc[0]
        for j, name in enumerate(("E1", "E2", "E3", "E4")):
            art.compare(
                "Table 4.7", f"motor {number} at (26, 910)", name, table47[number][j], row[name]
            )
    return art


@functools.lru_cache(maxsize=1)
def _thesis_arm_comparison():
    """The 1-DOF comparison at the thesis's settings, shared by the experiments."""
    from ._experiments import compare_arm

    return compare_arm()


def _ch5_arm(quick: bool) -> Artifacts:
    from ._thesis import THESIS_ENERGY_4_5_S
    from .plotting import plot_simulation

    table, results = _thesis_arm_comparison()
    art = Artifacts()
    art.tables["table5_3_arm_comparison"] = table
    for kind, res in results.items():
        art.figures[f"fig5_1_5_2_{kind}"] = functools.partial(plot_simulation, res)
        e = res.energy()
        for key, label in (
            ("heat_J", "heat loss [J]"),
            ("friction_J", "friction loss [J]"),
            ("total_J", "total loss [J]"),
        ):
            note = (
                "unexplained factor 2 (SPEC-NOTES)" if (kind, key) == ("dd", "friction_J") else ""
            )
            art.compare("Table 5.3", kind, label, THESIS_ENERGY_4_5_S[kind][key], e[key], note)
    return art


def _ch5_load(quick: bool) -> Artifacts:
    from ._experiments import compare_arm
    from ._robots import Arm
    from .plotting import plot_load_comparison, plot_simulation

    table, results = compare_arm(arm=Arm(load_mass=3.5), kinds=("qdd", "redundant"))
    art = Artifacts()
    art.tables["fig5_8_load_comparison"] = table
    art.figures["fig5_10_5_11_load"] = lambda: plot_load_comparison(results)
    art.figures["fig5_9_redundant_load"] = lambda: plot_simulation(results["redundant"])
    return art


def _ch5_bandwidth(quick: bool) -> Artifacts:
    import pandas as pd

    from ._redundant import bandwidth_study
    from ._references import Chirp
    from .plotting import plot_chirp_tracking, plot_cutoff_sweep, plot_frequency_response

    study = bandwidth_study(chirp=Chirp(1.0, 0.01, 20.0, 10.0) if quick else Chirp())
    cutoffs, errors = list(study.cutoffs), study.sweep.rms_error
    art = Artifacts()
    art.tables["fig5_4_frequency_response"] = study.response
    art.tables["fig5_4_sea_chirp_error"] = study.single.table
    art.tables["fig5_5_cutoff_sweep"] = pd.DataFrame(
        {"cutoff_Hz": cutoffs, "rms_error_per_amplitude": errors}
    )
    art.figures["fig5_4_frequency_response"] = lambda: plot_frequency_response(
        study.response, study.bandwidth_hz
    )
    art.figures["fig5_4_sea_chirp"] = lambda: plot_chirp_tracking(study.single, labels=["SEA"])
    art.figures["fig5_5_cutoff_sweep"] = lambda: plot_cutoff_sweep(cutoffs, errors)
    art.figures["fig5_6_distribution"] = lambda: plot_chirp_tracking(
        study.sweep, index=cutoffs.index(5.0), labels=[f"{c:g} Hz" for c in cutoffs]
    )
    if not quick:
        art.compare(
            "Sec. 5.3.1",
            "cutoff 5 Hz",
            "RMS error [% of amplitude]",
            3.5,
            100 * errors[cutoffs.index(5.0)],
            "the thesis's chirp and error measure are unstated",
        )
    return art


def _ch5_map(quick: bool) -> Artifacts:
    from ._redundant import MAP_LEVELS, torque_map
    from .plotting import plot_torque_map

    f = np.logspace(-1, 2, 6) if quick else np.logspace(-2, 2, 17)
    a = np.linspace(1, 35, 6 if quick else 18)
    result = torque_map(f, a)
    art = Artifacts()
    art.tables["fig5_12_torque_map"] = result.to_pandas()
    art.figures["fig5_12_torque_map"] = lambda: plot_torque_map(result, MAP_LEVELS)
    return art


def _ch6_leg(quick: bool) -> Artifacts:
    import pandas as pd

    from ._leg import (
        LEG_ALPHAS,
        THESIS_TABLE_6_2,
        leg_case,
        leg_summary,
        simulate_leg,
        squat_profile,
    )
    from .plotting import plot_leg

    art = Artifacts()
    table61 = {
        "dd": ((1085.40, 61.59), (499.13, 24.11), (44.67, 3.13)),
        "redundant": ((1040.00, 60.28), (419.37, 22.115), (72.71, 3.96)),
    }
    rows: list[dict[str, Any]] = []
    for kind in ("dd", "redundant"):
        profile = squat_profile("high", cycle=1.5) if quick else squat_profile("all")
        case = leg_case(kind, profile=profile)
        for joint, pd_, (kp, kd) in zip(
            ("ankle", "knee", "hip"),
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
                    "alpha": LEG_ALPHAS[kind][len(rows) % 3],
                    "kp": pd_.kp,
                    "kd": pd_.kd,
                }
            )
        result = simulate_leg(case)
        summary = leg_summary(result)
        art.figures[f"fig6_2_6_4_{kind}_leg"] = functools.partial(plot_leg, result[0])
        art.tables[f"table6_2_{kind}_leg"] = pd.DataFrame(
            [{k: v for k, v in j.items() if k != "motors"} for j in summary["joints"]]
        )
        if not quick:
            for j, joint in enumerate(summary["joints"]):
                for key, label in (
                    ("heat_J", "heat loss [J]"),
                    ("friction_J", "friction loss [J]"),
                ):
                    art.compare(
                        "Table 6.2",
                        f"{kind} {joint['joint']}",
                        label,
                        THESIS_TABLE_6_2[kind][key][j],
                        joint[key],
                        "the squat profile is jointlab's (Fig. 3.5 is missing)",
                    )
            art.compare(
                "Table 6.2",
                kind,
                "total loss [J]",
                THESIS_TABLE_6_2[kind]["total_J"],
                summary["energy"]["total_J"],
                "profile differs; see docs/thesis.md",
            )
    art.tables["table6_1_leg_gains"] = pd.DataFrame(rows)
    return art


def _catalogue(quick: bool) -> Artifacts:
    import pandas as pd

    from ._catalog import thesis_catalog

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

    from ._thesis import thesis_actuator

    table, _ = _thesis_arm_comparison()
    losses = dict(zip(table["actuator"], table["total_J"], strict=True))
    dd = thesis_actuator("dd")
    rows = []
    for kind in ("dd", "qdd", "sea", "redundant"):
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
    art = Artifacts()
    art.tables["design_targets"] = pd.DataFrame(rows)
    red = thesis_actuator("redundant")
    art.compare("Sec. 7.2", "DD", "torque limit [N·m]", 13.3, dd.peak_joint_torque)
    art.compare(
        "Sec. 5.3.2",
        "QDD+SEA",
        "torque capacity ≈ 35 N·m",
        35.0,
        red.peak_joint_torque,
        "the thesis says the map's 35 N·m is 'nearly' it",
    )
    art.compare(
        "Table 5.1",
        "QDD+SEA",
        "mass [kg] (≤ DD 0.988)",
        0.15 + 0.26 + 0.12 + 0.36,
        red.mass,
        "Table 5.1 rounds the masses",
    )
    return art


def _physics_appendix(quick: bool) -> Artifacts:
    """Sec. 7.3: Table 5.3 with each physics extension (illustrative parameters)."""
    from ._experiments import physics_comparison

    baseline, _ = _thesis_arm_comparison()
    table = physics_comparison(baseline=baseline)
    art = Artifacts()
    for name in table["extension"].unique():
        part = table[table["extension"] == name].dropna(axis=1, how="all")
        art.tables[f"appendix_physics_{name.replace('-', '_')}"] = part.drop(columns="extension")
    return art


def _robustness_appendix(quick: bool) -> Artifacts:
    """Sec. 7.3: QDD, SEA and QDD+SEA under torque-sensor noise and load disturbance."""
    from ._experiments import robustness

    result = robustness(2 if quick else 5)
    art = Artifacts()
    art.tables["appendix_robustness_summary"] = result.summary
    art.tables["appendix_robustness_runs"] = result.runs
    return art


def _leg_tuning(quick: bool) -> Artifacts:
    import pandas as pd

    from ._leg import LEG_ALPHAS, LEG_TUNING_ALPHAS, squat_profile, tune_leg

    art = Artifacts()
    for kind in ("dd", "redundant"):
        profile = squat_profile("high", cycle=1.5) if quick else squat_profile("high")
        alphas = (6.1, 7.1, 8.1) if quick else LEG_TUNING_ALPHAS
        out = tune_leg(kind, alphas, profile=profile)
        frame = pd.concat([sw.assign(step=step + 1) for step, sw in enumerate(out["sweeps"])])
        art.tables[f"fig3_6_6_1_{kind}_leg_tuning"] = frame
        for j, joint in enumerate(("ankle", "knee", "hip")):
            art.compare(
                "Sec. 3.3.1/6.1",
                f"{kind} {joint}",
                "alpha",
                LEG_ALPHAS[kind][j],
                out["alphas"][j],
                "rule: next α improves < 15 % (jointlab's)",
            )
        art.figures[f"fig3_6_6_1_{kind}_leg_tuning"] = functools.partial(
            _plot_leg_tuning, out["sweeps"], out["alphas"]
        )
    return art


def _plot_leg_tuning(sweeps, alphas):
    from .plotting import _pyplot

    plt = _pyplot()
    fig, ax = plt.subplots(1, 3, figsize=(12, 3.5))
    for axis, sweep, name, alpha in zip(ax, sweeps, ("ankle", "knee", "hip"), alphas, strict=True):
        axis.plot(sweep["alpha"], sweep["rms_error_rad"], ".-")
        axis.axvline(alpha, color="k", ls=":", label=f"α = {alpha:g}")
        axis.set_yscale("log")
        axis.set_title(name)
        axis.set_xlabel("α")
        axis.legend()
    ax[0].set_ylabel("RMS error [rad]")
    fig.tight_layout()
    return fig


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
)


def _relative(row: dict[str, Any]) -> float:
    thesis, value = row["thesis"], row["jointlab"]
    return abs(value - thesis) / abs(thesis) if thesis else math.inf


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    keys = [k for k in CAPTIONS if path.stem.startswith(k)]
    caption = CAPTIONS[max(keys, key=len)] if keys else path.stem
    return (
        f'<figure><img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'
        f"<figcaption>Thesis: <i>{html.escape(caption)}</i> — jointlab: "
        f"{html.escape(path.name)}</figcaption></figure>"
    )


def _index_html(sections, comparison, summary) -> str:
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>jointlab report"
        "</title><style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
        "img{max-width:100%;border:1px solid #ddd;margin:8px 0}"
        "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;"
        "padding:2px 6px}.bad{background:#fdd}.ok{background:#dfd}</style>"
        # count script errors where the browser test can read them
        "<script>window.onerror=function(){var d=document.documentElement.dataset;"
        "d.errors=String(Number(d.errors||0)+1)}</script></head><body>",
        "<h1>jointlab: the thesis, reproduced</h1>",
        f"<p>{html.escape(summary)}</p>",
    ]
    for chapter in sorted({s[0].chapter for s in sections}):
        parts.append(f"<h2>Chapter {chapter}</h2>")
        for exp, figures, seconds, tables in sections:
            if exp.chapter != chapter:
                continue
            parts.append(
                f"<h3>{html.escape(exp.title)}</h3><p>feeds "
                f"{html.escape(', '.join(exp.feeds))}; {seconds:.1f} s</p>"
            )
            parts += [_img(p) for p in figures]
            for name, frame in tables.items():
                parts.append(f"<p><b>{html.escape(name)}</b> ({html.escape(name)}.csv)</p>")
                parts.append(frame.to_html(index=False, float_format=lambda v: f"{v:.4g}"))
    parts.append(
        "<h2>Every thesis number</h2><table><tr><th>table</th><th>row</th>"
        "<th>column</th><th>thesis</th><th>jointlab</th><th>ratio</th>"
        "<th>note</th></tr>"
    )
    for row in comparison:
        rel = row["relative_difference"]
        cls = "ok" if rel <= 0.05 else "bad"
        ratio = row["jointlab"] / row["thesis"] if row["thesis"] else float("nan")
        parts.append(
            f"<tr class='{cls}'><td>{html.escape(row['table'])}</td>"
            f"<td>{html.escape(row['row'])}</td><td>{html.escape(row['column'])}</td>"
            f"<td>{row['thesis']:.6g}</td><td>{row['jointlab']:.6g}</td>"
            f"<td>{ratio:.4f}</td><td>{html.escape(row['note'])}</td></tr>"
        )
    parts.append(
        "</table><script>document.body.dataset.images=String("
        "Array.from(document.images).filter(i=>i.complete&&i.naturalWidth>0).length)"
        "</script></body></html>"
    )
    return "\n".join(parts)


def reproduce(
    out: Path | str = "jointlab-report",
    *,
    only: Sequence[str] | None = None,
    quick: bool = False,
    force: bool = False,
    log: Callable[[str], None] | None = None,
) -> dict[str, Any]:
    """Run the experiments and write the report into `out`; returns the summary.

    `only` takes chapter numbers ("3"–"6") or experiment keys.  An existing `out` that
    is not a jointlab report is refused unless `force`; the report is built in a
    temporary folder beside `out` and moved into place only when complete.
    """
    import pandas as pd

    from .plotting import save_figure

    out = Path(out)
    if out.exists() and not (out / MARKER).exists() and not force:
        raise FileExistsError(f"{out} exists and is not a jointlab report; use --force")
    chosen = [
        e
        for e in EXPERIMENTS
        if (not only or e.chapter in only or e.key in only)
        and (e.quick or not quick or bool(only and e.key in only))
    ]
    if not chosen:
        valid = sorted({e.chapter for e in EXPERIMENTS} | {e.key for e in EXPERIMENTS})
        raise ValueError(f"--only matches no experiment; valid: {', '.join(valid)}")
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.", dir=out.parent))
    try:
        sections, comparison, timings = [], [], {}
        for i, exp in enumerate(chosen, start=1):
            if log:
                log(f"[{i}/{len(chosen)}] {exp.title} ...")
            start = time.perf_counter()
            art = exp.run(quick)
            figures = []
            for name, make in art.figures.items():
                path = tmp / f"{name}.png"
                save_figure(make(), path)
                figures.append(path)
            for name, frame in art.tables.items():
                frame.to_csv(tmp / f"{name}.csv", index=False)
                (tmp / f"{name}.md").write_text(frame.to_markdown(index=False), "utf-8")
            for row in art.comparisons:
                comparison.append(row | {"relative_difference": _relative(row)})
            seconds = time.perf_counter() - start
            timings[exp.key] = seconds
            sections.append((exp, figures, seconds, art.tables if exp.show_tables else {}))
            if log:
                log(f"[{i}/{len(chosen)}] {exp.title}: {seconds:.1f} s")
        frame = pd.DataFrame(
            comparison,
            columns=[
                "table",
                "row",
                "column",
                "thesis",
                "jointlab",
                "relative_difference",
                "note",
            ],
        )
        frame.to_csv(tmp / "comparison.csv", index=False)
        rel = frame["relative_difference"]
        counts = {
            "within_1pct": int((rel <= 0.01).sum()),
            "within_5pct": int(((rel > 0.01) & (rel <= 0.05)).sum()),
            "beyond_5pct": int((rel > 0.05).sum()),
        }
        summary_text = (
            f"{len(frame)} thesis numbers: {counts['within_1pct']} within 1 %, "
            f"{counts['within_5pct']} within 5 %, {counts['beyond_5pct']} beyond"
            f"{' (quick run)' if quick else ''}."
        )
        (tmp / "index.html").write_text(_index_html(sections, comparison, summary_text), "utf-8")
        (tmp / MARKER).write_text("jointlab report\n", "utf-8")
        if out.exists():
            shutil.rmtree(out)
        os.replace(tmp, out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return {
        "out": str(out),
        "experiments": timings,
        "numbers": len(frame),
        **counts,
        "summary": summary_text,
    }
