"""``jointlab select qdd|sea|leg``: components by weighted costs (Ch. 4, Sec. 7.3)."""

from __future__ import annotations

import argparse
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

from jointlab.cli.options import (
    SPEEDS,
    add_budget_option,
    add_selection_options,
    count_positive,
    executor,
    float_list,
    parse_weights,
    path,
    positive,
    progress,
    selection_options,
    task_settings,
    user_parts,
)
from jointlab.cli.output import Figure, emit, records, to_json
from jointlab.components.actuators import QuasiDirectDrive, SeriesElastic
from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.design.leg_selection import LEG_SELECTION_WEIGHTS, LegSelection, select_leg
from jointlab.design.selection import (
    QDD_WEIGHTS,
    SEA_WEIGHTS,
    SelectionResult,
    mass_budget,
    select_qdd,
    select_sea,
    validate_weights,
)
from jointlab.models.design_file import find_part
from jointlab.plotting import (
    plot_cost_maps,
    plot_feasibility,
    plot_total_by_motor,
)
from jointlab.thesis.designs import SEA_MOTOR, SELECTION_TORQUE_ALPHA, thesis_actuator
from jointlab.thesis.leg import squat_profile
from jointlab.thesis.numbers import THESIS_TABLE_6_2

if TYPE_CHECKING:
    import pandas as pd


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``select qdd``, ``select sea`` and ``select leg``."""
    select = commands.add_parser("select", help="choose components by weighted costs (Ch. 4)")
    kinds = select.add_subparsers(dest="kind", required=True)
    qdd = kinds.add_parser("qdd", help="motor × gearhead for the QDD (Sec. 4.1)")
    add_selection_options(qdd, "0.3,0.2,0.5")
    _add_screen_top(qdd)
    sea = kinds.add_parser("sea", help="gearhead × spring (× motor) for the SEA (Sec. 4.2)")
    add_selection_options(sea, "0.3,0.3,0.3,0.1")
    _add_screen_top(sea)
    sea.add_argument(
        "--motor",
        action="append",
        metavar="ID",
        help="SEA motor id (repeatable; default Table 4.3's)",
    )
    sea.add_argument(
        "--all-motors", action="store_true", help="every motor (Table 4.6, or all of --motors)"
    )
    sea.add_argument(
        "--alpha",
        type=positive,
        default=SELECTION_TORQUE_ALPHA,
        help="α of the torque loop during selection",
    )
    sleg = kinds.add_parser(
        "leg", help="QDD, SEA and cutoff per joint of the 3-DOF leg (Sec. 7.3, future work)"
    )
    sleg.add_argument(
        "--speed",
        choices=SPEEDS,
        default="all",
        help="the three-speed squat (13.5 s) or one speed's 4.5-s cycle",
    )
    sleg.add_argument(
        "--cutoffs",
        default="0.5,1,2,3,5",
        help="candidate cutoffs [Hz] for every joint, or ankle/knee/hip sets like 1/1/3",
    )
    sleg.add_argument(
        "--weights",
        default="0.3,0.2,0.5,0",
        help="weights of E1 reflected inertia, E2 friction, E3 heat, E4 mass",
    )
    sleg.add_argument(
        "--mass-limit",
        default="0.988",
        metavar="KG|none",
        help="heavier QDD+SEA actuators are infeasible (default the DD's 0.988 kg)",
    )
    sleg.add_argument("--out", type=path, metavar="DIR", help="write tables and a figure")
    add_budget_option(sleg)
    sleg.add_argument("--json", action="store_true", help="print one JSON object")
    select.set_defaults(handler=run)


def _add_screen_top(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--screen-top",
        type=count_positive,
        metavar="K",
        help="screen every candidate, simulate only the K best (default: simulate all)",
    )
    p.add_argument(
        "--max-simulations",
        type=count_positive,
        metavar="N",
        help="allow up to N closed-loop simulations without --screen-top (default 200000; "
        "a larger brute force is refused before it starts)",
    )


def run(args: argparse.Namespace) -> int:
    """Run ``select qdd``, ``select sea`` or ``select leg``."""
    return {"qdd": run_qdd, "sea": run_sea, "leg": run_leg}[args.kind](args)


# --- QDD and SEA (Ch. 4) ---


def _selection_figures(
    result: SelectionResult, figures: dict[str, Callable[[], Figure]]
) -> dict[str, Callable[[], Figure]]:
    """`figures`, and the chosen candidate's feasibility whenever one is chosen."""
    if result.chosen is not None:
        rank = result.chosen["rank"]
        figures["feasibility_chosen.png"] = lambda: plot_feasibility(
            result.simulate_candidate(rank), title=f"chosen, rank {rank}"
        )
    return figures


def format_selection(result: SelectionResult, extra: dict[str, Any]) -> str:
    """The readable ranking, choice and passed-over candidates of a selection."""
    table = result.table
    names = [n for n, _, _ in result.cost_names]
    cols = ["rank", "motor_id", "gearhead_id"]
    cols += ["spring_id"] if "spring_id" in table else []
    cols += ["gear_ratio", "mass_kg", *names, "total", "feasible"]
    lines = [
        f"{result.kind.upper()} selection: {len(table)} candidates, weights "
        f"{', '.join(f'{w:g}' for w in result.weights)}"
    ]
    lines += [f"  {n}: {meaning} [{unit}]" for n, meaning, unit in result.cost_names]
    lines.append(table[cols].head(10).to_string(index=False, float_format=lambda v: f"{v:.5g}"))
    if result.chosen is None:
        lines.append(f"\nnothing chosen: {result.reason}")
    else:
        c = result.chosen
        what = f"{c['motor_name']} + {c['gearhead_name']}"
        if "spring_name" in c:
            what += f" + {c['spring_name']}"
        lines.append(f"\nchosen (rank {c['rank']}): {what}")
    for row in result.passed_over:
        lines.append(
            f"  passed over rank {row['rank']} ({row['motor_id']} + {row['gearhead_id']}): "
            + "; ".join(row["violated"])
        )
    for key, value in extra.items():
        if key == "settings":
            value = {k: v for k, v in value.items() if v is not None}
            if not value:
                continue
        lines.append(f"{key}: {value}")
    return "\n".join(lines)


def run_qdd(args: argparse.Namespace) -> int:
    """Select the QDD's motor and gearhead; exit 1 if none is feasible."""
    user = user_parts(args)
    base = thesis_catalog().from_table("4.1")
    motors, gearheads = user.motors or base.motors, user.gearheads or base.gearheads
    weights = parse_weights(args.weights)
    validate_weights(weights, len(QDD_WEIGHTS), "--weights")
    kwargs, todo = selection_options(args, "select qdd")
    with progress(args, "QDD selection") as update, executor(args) as pool:
        result = select_qdd(
            motors,
            gearheads,
            weights=weights,
            progress=update,
            executor=pool,
            chunk_size=args.chunk_size,
            compatible=user.compatible,
            screen_top=args.screen_top,
            max_simulations=args.max_simulations,
            **kwargs,
        )
    extra = {}
    if result.chosen is not None:
        chosen = QuasiDirectDrive(
            next(m for m in motors if m.id == result.chosen["motor_id"]),
            next(g for g in gearheads if g.id == result.chosen["gearhead_id"]),
        )
        extra["mass_budget"] = mass_budget(
            chosen, thesis_actuator("sea"), thesis_actuator("dd").mass
        )
    figures: dict[str, Callable[[], Figure]] = {"cost_maps.png": lambda: plot_cost_maps(result)}
    if result.chosen is None or result.chosen["rank"] != 1:
        figures["feasibility_rank1.png"] = lambda: plot_feasibility(
            result.simulate_candidate(1), title="rank 1"
        )
    extra["settings"] = task_settings(args, todo)
    emit(
        args,
        result.to_dict() | extra,
        lambda: format_selection(result, extra),
        files={"ranking.csv": result.table, "selection.json": to_json(result.to_dict())},
        figures=_selection_figures(result, figures),
    )
    return 0 if result.chosen is not None else 1


def run_sea(args: argparse.Namespace) -> int:
    """Select the SEA's gearhead and spring (and motor); exit 1 if none is feasible."""
    user = user_parts(args)
    full = thesis_catalog()
    t44 = full.from_table("4.4")
    pool = user.motors or full.motors
    if args.motor:
        source = Catalog(pool)
        motors = tuple(find_part(source, "motor", mid, "--motor") for mid in args.motor)
    elif args.all_motors:
        motors = user.motors or full.from_table("4.6").motors
    else:
        motors = user.motors or (full.motor(SEA_MOTOR),)
    gearheads, springs = user.gearheads or t44.gearheads, user.springs or t44.springs
    pairs = None
    if user.compatible is not None:  # a real catalogue: only its compatible pairs
        pairs = list(Catalog(tuple(motors), tuple(gearheads), compatible=user.compatible).pairs())
        if not pairs:
            raise ValueError(
                f"--catalog {args.catalog}: no compatible (motor, gearhead) pair among the "
                "chosen motors"
            )
    weights = parse_weights(args.weights)
    validate_weights(weights, len(SEA_WEIGHTS), "--weights")
    kwargs, todo = selection_options(args, "select sea")
    with progress(args, "SEA selection") as update, executor(args) as chunks:
        result = select_sea(
            motors,
            gearheads,
            springs,
            weights=weights,
            alpha=args.alpha,
            progress=update,
            executor=chunks,
            chunk_size=args.chunk_size,
            pairs=pairs,
            screen_top=args.screen_top,
            max_simulations=args.max_simulations,
            **kwargs,
        )
    extra: dict[str, object] = {}
    if result.chosen is not None:
        c = result.chosen
        chosen = SeriesElastic(
            next(m for m in motors if m.id == c["motor_id"]),
            next(g for g in gearheads if g.id == c["gearhead_id"]),
            next(k for k in springs if k.id == c["spring_id"]),
        )
        extra["mass_budget"] = mass_budget(
            thesis_actuator("qdd"), chosen, thesis_actuator("dd").mass
        )
    extra["settings"] = task_settings(args, todo)
    per_motor = result.per_motor()

    def text() -> str:
        lines = [format_selection(result, extra)]
        if len(motors) > 1:
            names = ["motor_id", "gear_ratio", "stiffness_Nm_rad", "E1", "E2", "E3", "E4", "total"]
            lines.append("\nbest per motor (Table 4.7):")
            lines.append(
                per_motor[names].to_string(index=False, float_format=lambda v: f"{v:.5g}")
            )
        return "\n".join(lines)

    figures: dict[str, Callable[[], Figure]] = {"cost_maps.png": lambda: plot_cost_maps(result)}
    if len(motors) > 1:
        figures["total_by_motor.png"] = lambda: plot_total_by_motor(result)
    emit(
        args,
        result.to_dict() | extra | {"per_motor": records(per_motor.drop(columns="violated"))},
        text,
        files={
            "ranking.csv": result.table,
            "selection.json": to_json(result.to_dict()),
            "per_motor.csv": per_motor,
        },
        figures=_selection_figures(result, figures),
    )
    return 0 if result.chosen is not None else 1


# --- the leg, per joint (Sec. 7.3) ---


def parse_leg_cutoffs(text: str) -> list[float] | list[list[float]]:
    """'0.5,1,2' (one set for every joint) or 'A/B/C' (a set per joint: ankle/knee/hip)."""
    sets = [float_list(part, "--cutoffs") for part in text.split("/")]
    if len(sets) == 1:
        return sets[0]
    if len(sets) != 3:
        raise ValueError(
            f"--cutoffs takes one set or 3 sets separated by '/' (ankle/knee/hip), got "
            f"{len(sets)} sets in {text!r}"
        )
    return sets


def parse_mass_limit(text: str) -> float | None:
    """--mass-limit of ``select leg``: one number [kg] or 'none'."""
    if text.strip().lower() == "none":
        return None
    value = float_list(text, "--mass-limit")
    if len(value) != 1:
        raise ValueError(f"--mass-limit takes one number [kg] or 'none', got {text!r}")
    return value[0]


def run_leg(args: argparse.Namespace) -> int:
    """Select QDD, SEA and cutoff per leg joint; exit 1 if no per-joint design is feasible."""
    cutoffs = parse_leg_cutoffs(args.cutoffs)
    weights = parse_weights(args.weights)
    validate_weights(weights, len(LEG_SELECTION_WEIGHTS), "--weights")
    result = select_leg(
        profile=squat_profile(args.speed),
        cutoffs=cutoffs,
        weights=weights,
        mass_limit=parse_mass_limit(args.mass_limit),
    )
    table_6_2 = THESIS_TABLE_6_2["redundant"]  # the thesis's per-joint leg, for comparison
    data = result.to_dict(table_6_2) | {"speed": args.speed}
    table = result.to_pandas(table_6_2)
    files: dict[str, Any] = {
        "leg_selection.json": to_json(data),
        "leg_comparison.csv": table,
    }
    for joint, ranking in result.rankings.items():
        files[f"ranking_{joint}.csv"] = ranking.head(200)
    figures = (
        {"leg_selection.png": lambda: result.plot(reference=table_6_2)}
        if result.batch is not None
        else {}
    )
    emit(args, data, lambda: format_leg(args, result, data, table), files=files, figures=figures)
    ok = result.designs is not None and data["feasible"].get("per_joint", False)
    return 0 if ok else 1


def format_leg(
    args: argparse.Namespace, result: LegSelection, data: dict[str, Any], table: pd.DataFrame
) -> str:
    """The readable per-joint choice, the comparison table and the timing."""
    lines = [
        f"per-joint selection for the leg, squat speed {args.speed} "
        f"({result.profile.duration:g} s); weights {', '.join(f'{w:g}' for w in result.weights)}"
        f"; mass limit {result.mass_limit if result.mass_limit is not None else 'none'} kg"
    ]
    for entry in data["joints"]:
        c = entry["chosen"]
        count = f"{entry['feasible_candidates']} of {entry['candidates']}"
        lines.append(f"{entry['joint']}: {count} candidates feasible")
        if c is not None:
            lines.append(
                f"  QDD {c['qdd_motor_name']} + {c['qdd_gearhead_name']}; SEA "
                f"{c['sea_motor_name']} + {c['sea_gearhead_name']} + {c['stiffness_Nm_rad']:g}"
                f" N·m/rad; cutoff {c['cutoff_Hz']:g} Hz; {c['mass_kg']:.3f} kg (rank "
                f"{c['rank']})"
            )
    if result.designs is None:
        lines.append(f"\nnothing chosen: {result.reason}")
    lines.append("")
    lines.append(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    t = result.timing_s
    lines.append(f"\nscreen {t['screen']:.1f} s, simulation {t['simulate']:.1f} s")
    return "\n".join(lines)
