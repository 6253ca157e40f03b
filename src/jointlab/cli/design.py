"""``jointlab design``: the thesis's whole method on the user's joint (task, arm, parts).

Thin: it reads the files, calls :func:`jointlab.design.joint.design_joint`, prints the
outcome and writes the report (:mod:`jointlab.report.design_report`).  --task,
--robot and --catalog are the shared options of :mod:`jointlab.cli.options` (``thesis``
or no --catalog: the thesis's candidate tables).
"""

from __future__ import annotations

import argparse

from jointlab.cli.options import (
    add_catalog_option,
    add_task_options,
    arm_catalog,
    check_task,
    duty_cycle,
    path,
    positive,
    progress,
    robot_file,
)
from jointlab.cli.output import emit
from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.design.joint import DesignResult, design_joint
from jointlab.errors import UnknownComponentError
from jointlab.files import check_report_folder
from jointlab.models.arm import Arm
from jointlab.models.task import DutyCycle


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``design``."""
    p = commands.add_parser(
        "design",
        help="DD, QDD, SEA and QDD+SEA for your task and arm, and which to build",
        description="Run the thesis's method (gains, DD baseline, QDD E1-E3, SEA Fig. 4.4 "
        "and α re-tune, redundant cutoff, closed-loop runs) on a task and an arm.",
    )
    add_task_options(p, robot="arm")
    add_catalog_option(p)
    p.set_defaults(motors=None, gearheads=None, springs=None)
    p.add_argument(
        "--mass-limit", type=positive, metavar="KG", help="mass budget of each actuator [kg]"
    )
    p.add_argument("--dd-motor", metavar="ID", help="the DD baseline's motor id")
    p.add_argument("--out", type=path, metavar="DIR", help="write the report into DIR")
    p.add_argument("--json", action="store_true", help="print design.json's object")
    p.set_defaults(handler=run)


def _task(args: argparse.Namespace) -> DutyCycle:
    """The task of --task, or the duty cycle of several --task with --task-weights."""
    duty = duty_cycle(args)
    if duty is None:
        raise ValueError("--task: design needs a task file (t, q columns; docs/tasks.md)")
    for task in duty.tasks:
        check_task(task, 1, torque=False, command="design")
    return duty


def _catalog(args: argparse.Namespace) -> Catalog:
    """--catalog: "thesis" or none is the thesis's candidate tables; else as every command."""
    if args.catalog is None or str(args.catalog) == "thesis":
        return thesis_catalog()
    return arm_catalog(args)


def format_design(result: DesignResult) -> str:
    """The readable outcome: one line per design, then the recommendation."""
    data = result.to_dict()
    tasks = ", ".join(
        f"{t['source']} ({t['duration_s']:g} s, bandwidth {t['bandwidth_Hz']:.3g} Hz"
        + (f", weight {t['weight']:.3g})" if len(data["tasks"]) > 1 else ")")
        for t in data["tasks"]
    )
    lines = [
        f"{'task' if len(data['tasks']) == 1 else 'duty cycle'} {tasks}; position α "
        f"{result.position_alpha:g}, SEA torque α {result.torque_alpha}, cutoff "
        f"{result.cutoff_hz} Hz"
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
    """Design the joint (on the duty cycle of several --task); exit 1 if no design is
    feasible."""
    duty = _task(args)
    robot = robot_file(args, "arm") or Arm()
    assert isinstance(robot, Arm)  # robot_file(..., "arm") refuses a chain
    catalog = _catalog(args)
    if args.dd_motor is not None:
        try:
            catalog.motor(args.dd_motor)
        except UnknownComponentError as error:
            raise ValueError(f"--dd-motor: {error}") from error
    if args.out is not None:
        check_report_folder(args.out)  # before the long run
    with progress(args, "design") as update:
        result = design_joint(
            duty,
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
