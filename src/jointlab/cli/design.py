"""``jointlab design``: the thesis's whole method on the user's joint (task, arm, parts).

Thin: it reads the files, calls :func:`jointlab.design.joint.design_joint`, prints the
outcome and writes the report (:mod:`jointlab.report.design_report`).  The --task,
--robot and --catalog parsing here is private and minimal; the shared helpers of
:mod:`jointlab.cli.options` replace it once they exist.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from jointlab.cli.options import path, positive, progress
from jointlab.cli.output import emit
from jointlab.components.catalog import Catalog, load_catalog, thesis_catalog
from jointlab.components.mgdb import is_mgdb, load_mgdb
from jointlab.design.joint import DesignResult, design_joint
from jointlab.errors import UnknownComponentError
from jointlab.files import check_report_folder
from jointlab.models.arm import Arm
from jointlab.models.robot_file import load_robot
from jointlab.models.task import Task, load_task

BUILT_IN = ("thesis", "maxon", "faulhaber", "tmotor")


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``design``."""
    p = commands.add_parser(
        "design",
        help="DD, QDD, SEA and QDD+SEA for your task and arm, and which to build",
        description="Run the thesis's method (gains, DD baseline, QDD E1-E3, SEA Fig. 4.4 "
        "and α re-tune, redundant cutoff, closed-loop runs) on a task and an arm.",
    )
    p.add_argument(
        "--task",
        type=path,
        action="append",
        required=True,
        metavar="FILE",
        help="joint-angle task CSV (t, q); one task",
    )
    p.add_argument(
        "--task-weights",
        metavar="W1,W2",
        help="weights of several --task (a duty cycle; not supported by design yet)",
    )
    p.add_argument(
        "--robot", type=path, metavar="FILE", help="arm TOML ([arm]); default the thesis's arm"
    )
    p.add_argument(
        "--catalog",
        default="thesis",
        metavar="NAME|DIR",
        help="thesis (default: its candidate tables), maxon, faulhaber, tmotor, an MGDB "
        "folder, or a folder with motors.csv, gearheads.csv, springs.csv",
    )
    p.add_argument(
        "--mass-limit", type=positive, metavar="KG", help="mass budget of each actuator [kg]"
    )
    p.add_argument("--dd-motor", metavar="ID", help="the DD baseline's motor id")
    p.add_argument("--out", type=path, metavar="DIR", help="write the report into DIR")
    p.add_argument("--json", action="store_true", help="print design.json's object")
    p.set_defaults(handler=run)


def _task(args: argparse.Namespace) -> Task:
    if len(args.task) > 1 or args.task_weights is not None:
        raise ValueError(
            "--task: design takes one task; several tasks with --task-weights (a duty "
            "cycle) are not supported by design yet"
        )
    file = args.task[0]
    try:
        return load_task(file)
    except OSError as error:
        raise ValueError(f"--task {file}: {error.strerror or error}") from error


def _robot(args: argparse.Namespace) -> Arm:
    if args.robot is None:
        return Arm()
    try:
        robot = load_robot(args.robot)
    except OSError as error:
        raise ValueError(f"--robot {args.robot}: {error.strerror or error}") from error
    if not isinstance(robot, Arm):
        raise ValueError(
            f"--robot {args.robot}: design needs a 1-DOF arm (an [arm] table), got a chain"
        )
    return robot


def _catalog(text: str) -> Catalog:
    if text == "thesis":
        return thesis_catalog()
    if text in BUILT_IN or is_mgdb(text):
        return load_mgdb(text).catalog
    folder = Path(text)
    if not folder.is_dir():
        raise ValueError(
            f"--catalog {text}: neither a built-in catalogue ({', '.join(BUILT_IN)}) nor a folder"
        )
    files = {p: folder / f"{p}.csv" for p in ("motors", "gearheads", "springs")}
    missing = [f.name for f in files.values() if not f.is_file()]
    if missing:
        raise ValueError(f"--catalog {text}: the folder lacks {', '.join(missing)}")
    return load_catalog(files["motors"], files["gearheads"], files["springs"])


def format_design(result: DesignResult) -> str:
    """The readable outcome: one line per design, then the recommendation."""
    data = result.to_dict()
    lines = [
        f"task {data['task']['source']} ({data['task']['duration_s']:g} s, bandwidth "
        f"{data['task']['bandwidth_Hz']:.3g} Hz); position α {result.position_alpha:g}, "
        f"SEA torque α {result.torque_alpha}, cutoff {result.cutoff_hz} Hz"
    ]
    for d in data["designs"]:
        if "energy" not in d:
            lines.append(f"  {d['actuator']:>9}: none ({d['reason']})")
            continue
        ids = " + ".join(d["parts"].values())
        e = d["energy"]["steady"]
        lines.append(
            f"  {d['actuator']:>9}: {ids}; steady loss {e['total_J']:.4g} J "
            f"(heat {e['heat_J']:.4g}, friction {e['friction_J']:.4g}); "
            f"{'feasible' if d['feasible'] else 'infeasible: ' + '; '.join(d['violations'])}"
        )
    rec = data["recommended"]
    lines.append(f"recommended: {rec['actuator']}. {rec['why']}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Design the joint; exit 1 if no design is feasible."""
    task = _task(args)
    robot = _robot(args)
    catalog = _catalog(args.catalog)
    if args.dd_motor is not None:
        try:
            catalog.motor(args.dd_motor)
        except UnknownComponentError as error:
            raise ValueError(f"--dd-motor: {error}") from error
    if args.out is not None:
        check_report_folder(args.out)  # before the long run
    with progress(args, "design") as update:
        result = design_joint(
            task,
            robot,
            catalog,
            mass_limit=args.mass_limit,
            dd_motor=args.dd_motor,
            progress=update,
        )
    if args.out is not None:
        from jointlab.report.design_report import write_design_report

        write_design_report(result, args.out)
    emit(args, result.to_dict(), lambda: format_design(result))  # prints; writes nothing
    return 0 if result.recommended is not None else 1
