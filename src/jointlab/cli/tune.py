"""``jointlab tune position|torque|leg``: α sweeps for gain tuning (Sec. 3.1, 3.2)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING, Any

from jointlab.cli.options import (
    SPEEDS,
    Run,
    add_budget_option,
    add_catalog_option,
    add_task_options,
    check_task,
    duty_cycle,
    non_negative,
    parse_alphas,
    path,
    positive,
    progress,
    robot_file,
    task_settings,
    thesis_gains,
    user_parts,
)
from jointlab.cli.output import emit, records
from jointlab.components.actuators import SeriesElastic
from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.constants import LEG_KINDS
from jointlab.design.duty import combine_frames, task_options
from jointlab.design.leg import LEG_TUNING_ALPHAS, tune_leg
from jointlab.design.tuning import (
    POSITION_ALPHAS,
    TORQUE_ALPHAS,
    propose_alpha,
    sweep_position_alpha,
    sweep_torque_alpha,
    thesis_tuning_seas,
)
from jointlab.models.arm import Arm
from jointlab.plotting import plot_position_sweep, plot_torque_sweep
from jointlab.thesis.leg import LEG_ALPHAS, squat_profile

if TYPE_CHECKING:
    import pandas as pd


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``tune position``, ``tune leg`` and ``tune torque``."""
    tune = commands.add_parser("tune", help="α sweeps for gain tuning (Sec. 3.1, 3.2)")
    loops = tune.add_subparsers(dest="loop", required=True)
    pos = loops.add_parser("position", help="position loop of the DD arm (Fig. 3.2)")
    pos.add_argument("--alphas", help="START:STOP:STEP or a comma list (default 1.1:49.1:1)")
    pos.add_argument(
        "--rule",
        choices=("lag", "within"),
        help="propose by phase lag below --bound (default), or error within --tolerance "
        "(default with --task: a task's phase lag is not defined)",
    )
    pos.add_argument("--bound", type=positive, default=0.020, help="phase-lag bound [s]")
    pos.add_argument(
        "--tolerance", type=non_negative, default=0.05, help="relative slack over the best error"
    )
    pos.add_argument("--out", type=path, metavar="DIR")
    add_task_options(pos, "arm")
    add_budget_option(pos)
    pos.add_argument("--json", action="store_true")
    tleg = loops.add_parser("leg", help="three-step per-joint tuning of the leg (Fig. 3.6, 6.1)")
    tleg.add_argument("--actuator", choices=LEG_KINDS, required=True)
    tleg.add_argument("--speed", choices=SPEEDS, default="all")
    tleg.add_argument("--alphas", help="START:STOP:STEP or a comma list (default 1.1:10.1:1)")
    tleg.add_argument(
        "--tolerance",
        type=positive,
        default=0.15,
        help="stop where the next α improves the error by less than this",
    )
    add_task_options(tleg, "chain")
    add_budget_option(tleg)
    tleg.add_argument("--json", action="store_true")
    tq = loops.add_parser("torque", help="SEA torque loop, link locked (Fig. 3.4, 4.7)")
    tq.add_argument(
        "--sea",
        action="append",
        metavar="MOTOR,GEARHEAD,SPRING",
        help="an SEA by ids (repeatable; default: Table 4.4 min/median/max pairs)",
    )
    tq.add_argument("--alphas", help="START:STOP:STEP or a comma list (default 1.1:149.1:2)")
    tq.add_argument(
        "--rule",
        choices=("relative", "within"),
        default="relative",
        help="propose by error below --bound × RMS demand, or within --tolerance",
    )
    tq.add_argument("--bound", type=positive, default=0.02, help="relative RMS error bound [-]")
    tq.add_argument("--tolerance", type=non_negative, default=0.05)
    add_catalog_option(tq)
    tq.add_argument("--motors", type=path)
    tq.add_argument("--gearheads", type=path)
    tq.add_argument("--springs", type=path)
    tq.add_argument("--out", type=path, metavar="DIR")
    add_task_options(tq, "arm")
    add_budget_option(tq)
    tq.add_argument("--json", action="store_true")
    tune.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Run ``tune position``, ``tune torque`` or ``tune leg``."""
    return {"position": run_position, "torque": run_torque, "leg": run_leg}[args.loop](args)


STEADY_FROM = 0.5
"""Start of the steady window of a task's sweep [s], as the thesis's motion test (0.5 s
of 5 s); a task shorter than 5 s starts it at a tenth of its length."""


def tuning_runs(args: argparse.Namespace, command: str, joints: int = 1) -> list[Run] | None:
    """One run per --task (angle tasks, `joints` columns); None without --task."""
    duty = duty_cycle(args)
    if duty is None:
        return None
    out = []
    for task, weight in zip(duty.tasks, duty.weights or (), strict=True):
        check_task(task, joints, False, command)
        steady = min(STEADY_FROM, task.duration / 10)
        out.append(Run(task.source, task, task_options(task, steady_from=steady), weight))
    return out


def arm_file(args: argparse.Namespace) -> Arm | None:
    """The arm of --robot (None without it)."""
    robot = robot_file(args, "arm")
    return robot if isinstance(robot, Arm) else None


def sweeps(todo: list[Run] | None, columns: tuple[str, ...], sweep_one) -> pd.DataFrame:
    """The sweep of the thesis's motion (``todo`` None) or of each task, combined as the
    duty cycle's weighted sums of `columns`."""
    if todo is None:
        return sweep_one(None, None)
    frames = [sweep_one(r.reference, r.options) for r in todo]
    if len(frames) == 1:
        return frames[0]
    return combine_frames([r.weight for r in todo], frames, columns)


def run_position(args: argparse.Namespace) -> int:
    """Sweep the position loop's α and propose one by --rule."""
    alphas = parse_alphas(args.alphas) if args.alphas is not None else list(POSITION_ALPHAS)
    todo = tuning_runs(args, "tune position")
    if args.rule is None:
        args.rule = "lag" if todo is None else "within"
    elif args.rule == "lag" and todo is not None:
        raise ValueError(
            "--rule lag with --task: the phase lag is measured against a sinusoid only; "
            "use --rule within"
        )
    arm = arm_file(args)
    with progress(args, "position α sweep") as update:
        sweep = sweeps(
            todo,
            ("rms_error_rad", "rms_error_steady_rad", "phase_lag_s"),
            lambda reference, options: sweep_position_alpha(
                alphas, arm=arm, reference=reference, options=options, progress=update
            ),
        )
    if args.rule == "lag":
        rule = f"smallest α with phase lag <= {args.bound:g} s"
        alpha = propose_alpha(sweep["alpha"], sweep["phase_lag_s"], rule="below", bound=args.bound)
    else:
        rule = f"smallest α with RMS error within {args.tolerance:.0%} of the best"
        alpha = propose_alpha(sweep["alpha"], sweep["rms_error_rad"], tolerance=args.tolerance)
    row = sweep[sweep["alpha"] == alpha].iloc[0]
    out = {
        "rule": rule,
        "proposed_alpha": alpha,
        "kp": float(row["kp"]),
        "kd": float(row["kd"]),
        "sweep": records(sweep),
        "settings": task_settings(args, todo or []),
    }
    emit(
        args,
        out,
        sweep.to_string(index=False, float_format=lambda v: f"{v:.4g}")
        + f"\n\nproposed α = {alpha:g} ({rule}): Kp = {row['kp']:.2f}, Kd = {row['kd']:.3f}",
        files={"position_alpha_sweep.csv": sweep},
        figures={"position_alpha_sweep.png": lambda: plot_position_sweep(sweep, alpha)},
    )
    return 0


def _seas(args: argparse.Namespace) -> list[SeriesElastic]:
    """The SEAs of --sea (ids in the user's and the built-in catalogue), or the thesis's."""
    catalog = user_parts(args)  # read (and checked) even without --sea
    if not args.sea:
        return thesis_tuning_seas()
    full = thesis_catalog()
    merged = Catalog(
        catalog.motors or full.motors,
        catalog.gearheads or full.gearheads,
        catalog.springs or full.springs,
    )
    seas = []
    for text in args.sea:
        parts = text.split(",")
        if len(parts) != 3:
            raise ValueError(f"--sea takes MOTOR,GEARHEAD,SPRING ids, got {text!r}")
        seas.append(
            SeriesElastic(
                merged.motor(parts[0]), merged.gearhead(parts[1]), merged.spring(parts[2])
            )
        )
    return seas


def torque_proposals(
    args: argparse.Namespace, sweep: pd.DataFrame
) -> tuple[str, list[dict[str, Any]]]:
    """The rule of --rule, and the α it proposes for each SEA of the sweep."""
    proposals = []
    keys = ["motor_id", "gearhead_id", "spring_id"]
    rule = ""
    for ids, part in sweep.groupby(keys, sort=False):
        if args.rule == "relative":
            rule = f"smallest α with RMS error <= {args.bound:.1%} of the RMS demand"
            alpha = propose_alpha(
                part["alpha"], part["relative_error"], rule="below", bound=args.bound
            )
        else:
            rule = f"smallest α with RMS error within {args.tolerance:.0%} of the best"
            alpha = propose_alpha(
                part["alpha"], part["rms_torque_error_Nm"], tolerance=args.tolerance
            )
        row = part[part["alpha"] == alpha].iloc[0]
        proposals.append(
            dict(zip(keys, ids, strict=True))
            | {
                "gear_ratio": float(row["gear_ratio"]),
                "stiffness_Nm_rad": float(row["stiffness_Nm_rad"]),
                "alpha": alpha,
                "kp": float(row["kp"]),
                "kd": float(row["kd"]),
                "relative_error": float(row["relative_error"]),
            }
        )
    return rule, proposals


def run_torque(args: argparse.Namespace) -> int:
    """Sweep the SEA torque loop's α (link locked) and propose one per SEA by --rule."""
    seas = _seas(args)
    alphas = parse_alphas(args.alphas) if args.alphas is not None else list(TORQUE_ALPHAS)
    todo = tuning_runs(args, "tune torque")
    arm = arm_file(args)
    position = thesis_gains(arm) if arm is not None else None
    columns = (
        "rms_demand_Nm",
        "rms_torque_error_Nm",
        "relative_error",
        "rms_torque_error_steady_Nm",
    )
    with progress(args, "torque α sweep") as update:
        sweep = sweeps(
            todo,
            columns,
            lambda reference, options: sweep_torque_alpha(
                seas,
                alphas,
                arm=arm,
                reference=reference,
                position=position,
                options=options,
                progress=update,
            ),
        )
    rule, proposals = torque_proposals(args, sweep)
    lines = [f"proposed α ({rule}):"]
    for p in proposals:
        lines.append(
            f"  n = {p['gear_ratio']:g}, k = {p['stiffness_Nm_rad']:g}: α = {p['alpha']:g}"
            f" (Kp {p['kp']:.3g}, Kd {p['kd']:.3g}, error {p['relative_error']:.2%})"
        )
    chosen = proposals[0]["alpha"] if len(proposals) == 1 else None
    emit(
        args,
        {
            "rule": rule,
            "proposed": proposals,
            "sweep": records(sweep),
            "settings": task_settings(args, todo or []),
        },
        "\n".join(lines),
        files={"torque_alpha_sweep.csv": sweep},
        figures={"torque_alpha_sweep.png": lambda: plot_torque_sweep(sweep, chosen)},
    )
    return 0


def run_leg(args: argparse.Namespace) -> int:
    """Tune the leg joint by joint (ankle, then knee, then hip), on the chain of --robot
    (its gains placed on that chain) or the thesis's leg."""
    alphas = parse_alphas(args.alphas) if args.alphas is not None else list(LEG_TUNING_ALPHAS)
    todo = tuning_runs(args, "tune leg", joints=3)
    if todo is not None and len(todo) > 1:
        raise ValueError(
            f"--task: tune leg takes one task ({len(todo)} given): its three-step tuning "
            "chooses each joint's α on one motion"
        )
    profile = todo[0].reference if todo else squat_profile(args.speed)
    chain = robot_file(args, "chain")
    if chain is not None and chain.n_joints != 3:
        raise ValueError(
            f"--robot {args.robot_file}: {chain.n_joints} link(s); the leg needs 3 "
            "(ankle, knee, hip)"
        )
    with progress(args, "leg α sweeps") as update:
        out = tune_leg(
            args.actuator,
            alphas,
            profile=profile,  # type: ignore[arg-type]
            tolerance=args.tolerance,
            progress=update,
            robot=chain,  # type: ignore[arg-type]
        )
    rule = f"smallest α after which the next improves the RMS error by < {args.tolerance:.0%}"
    tuning = out.to_dict()
    data = {
        "actuator": args.actuator,
        "rule": rule,
        "alphas": tuning["alphas"],
        "thesis_alphas": list(LEG_ALPHAS[args.actuator]),
        "gains": tuning["gains"],
        "sweeps": tuning["sweeps"],
        "settings": task_settings(args, todo or []),
    }
    lines = []
    for name, sweep in zip(
        ("ankle (knee, hip held)", "knee (hip held)", "hip"), out.sweeps, strict=True
    ):
        lines.append(f"{name}:")
        lines.append(sweep.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    lines.append(f"chosen α {list(out.alphas)} (thesis {list(LEG_ALPHAS[args.actuator])}); {rule}")
    for g in out.gains:
        lines.append(f"  {g['joint']}: Kp {g['kp']:.2f}, Kd {g['kd']:.3f}")
    emit(args, data, "\n".join(lines))
    return 0
