"""``jointlab export mjcf``: a design as a MuJoCo model (docs/mujoco.md).

A thin command: it builds the thesis's case for the chosen actuator (arm, or the leg with
``--leg``), asks :func:`jointlab.interop.to_mjcf` for the text and writes it atomically.
With ``--check`` it first runs the design's closed loop on MuJoCo against jointlab's own
simulation (:func:`jointlab.interop.cross_check`) and prints that row.
Register it with ``export.add_parser(subparsers)``; the parsed arguments carry
``handler=run``.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path

from jointlab.constants import ACTUATOR_KINDS, LEG_KINDS
from jointlab.errors import JointlabError
from jointlab.files import atomic_write_text
from jointlab.interop.mjcf import to_mjcf
from jointlab.models.case import Case

ACTUATORS = ACTUATOR_KINDS
LEG_ACTUATORS = LEG_KINDS


class ExportArgumentError(JointlabError, ValueError):
    """A command-line argument of ``jointlab export`` is unusable; the message names it."""


def add_parser(subparsers) -> argparse.ArgumentParser:
    """Add ``export`` (with its ``mjcf`` subcommand) to the ``jointlab`` subparsers.

    Parameters
    ----------
    subparsers : argparse._SubParsersAction
        The ``jointlab`` command table.

    Returns
    -------
    argparse.ArgumentParser
        The ``export mjcf`` parser.
    """
    export = subparsers.add_parser("export", help="export a design to another tool's format")
    formats = export.add_subparsers(dest="format", required=True)
    mjcf = formats.add_parser(
        "mjcf",
        help="MuJoCo MJCF of the arm (or the leg) with the chosen actuators",
        description="Write the arm, or with --leg the planar 3-DOF leg, carrying the "
        "thesis's actuator of the chosen kind as MJCF: armature n²(J_m+J_g), damping "
        "n²(B_m+B_g), motor gear n, SEA as a rotor hinge and a tendon spring.",
    )
    mjcf.add_argument(
        "--actuator", choices=ACTUATORS, help="joint actuator (or the type of --design)"
    )
    mjcf.add_argument(
        "--leg",
        action="store_true",
        help="the 3-DOF squatting leg of Ch. 6 (actuator dd or redundant) instead of the arm",
    )
    mjcf.add_argument(
        "--saturate",
        action="store_true",
        help="ctrllimited motors: clip each motor torque at its stall torque",
    )
    mjcf.add_argument(
        "--timestep", type=float, default=1e-3, help="MuJoCo option/timestep (RK4) [s]"
    )
    mjcf.add_argument("--out", type=Path, required=True, metavar="FILE.xml", help="MJCF file")
    mjcf.add_argument(
        "--robot",
        dest="robot_file",
        type=Path,
        metavar="FILE",
        help="a robot TOML: an [arm], or with --leg a chain of three [[link]] tables",
    )
    mjcf.add_argument(
        "--design",
        type=Path,
        metavar="FILE",
        help="a design TOML (actuator, part ids, α's, cutoff) for the arm's joint",
    )
    mjcf.add_argument(
        "--check",
        action="store_true",
        help="before writing, run the design's closed loop on MuJoCo (RK4, jointlab's "
        "controller) and on jointlab, and print the cross-check; exit 1 when it misses "
        "the targets (heat and friction within 1 %%, RMS link-angle difference < 1e-3 rad)",
    )
    mjcf.add_argument("--json", action="store_true", help="print JSON: out, check")
    mjcf.set_defaults(handler=run)
    return mjcf


def check_design(case: Case, leg: bool) -> dict:
    """The cross-check row of `case` (:func:`jointlab.interop.cross_check`) with
    ``within_targets``: the arm on the thesis's 5-s test (steady window from 0.5 s), the
    leg over its whole squat from the profile's posture."""
    from jointlab.interop.closed_loop import cross_check
    from jointlab.report.mujoco_appendix import TARGETS
    from jointlab.sim.simulate import SimOptions

    if leg:
        from jointlab.models.squat import SquatProfile

        profile = case.reference
        if not isinstance(profile, SquatProfile):  # leg_case's reference is its squat
            raise ExportArgumentError("--check with --leg: the leg's reference is not a squat")
        options = SimOptions(duration=profile.duration, steady_from=0.0, initial_angle="reference")
    else:
        options = SimOptions()
    row = cross_check(case, options)
    row["within_targets"] = all(row[key] < limit for key, limit in TARGETS.items())
    return row


def design_case(args: argparse.Namespace) -> Case:
    """The case to export: the arm (or the leg) with the chosen actuator kind, on the
    robot of --robot and with the design of --design where given.

    This is the one place that turns arguments into a design.
    """
    from dataclasses import replace

    from jointlab.models.robot_file import load_robot

    robot = load_robot(args.robot_file) if getattr(args, "robot_file", None) else None
    design = getattr(args, "design", None)
    if args.leg:
        from jointlab.models.chain import PlanarChain
        from jointlab.thesis.leg import leg_case

        if design is not None:
            raise ExportArgumentError(
                "--design with --leg: the leg carries the thesis's leg designs; export a "
                "design file's joint on the arm"
            )
        if args.actuator not in LEG_ACTUATORS:
            raise ExportArgumentError(
                f"--actuator {args.actuator} with --leg: the leg takes "
                f"{' or '.join(LEG_ACTUATORS)}"
            )
        case = leg_case(args.actuator, saturate=args.saturate)
        if robot is None:
            return case
        if not isinstance(robot, PlanarChain) or robot.n_joints != 3:
            raise ExportArgumentError(
                f"--robot {args.robot_file} with --leg: needs a chain of three [[link]] tables"
            )
        return replace(case, robot=robot)
    from jointlab.models.arm import Arm

    if robot is not None and not isinstance(robot, Arm):
        raise ExportArgumentError(
            f"--robot {args.robot_file}: a chain; the arm needs an [arm] table (or add --leg)"
        )
    if design is None and robot is None:
        from jointlab.thesis.designs import thesis_case

        return thesis_case(args.actuator, saturate=args.saturate)
    from jointlab.cli.design_options import THESIS_PARTS
    from jointlab.models.design_file import DesignSpec, load_design
    from jointlab.models.design_file import design_case as compose

    if design is None:  # the thesis's design, its gains placed on the user's arm
        spec = DesignSpec(args.actuator, THESIS_PARTS[args.actuator], source="--actuator")
    else:
        spec = load_design(design)
    if args.actuator is not None and args.actuator != spec.actuator:
        raise ExportArgumentError(
            f"--actuator {args.actuator}, but --design {design} is a {spec.actuator} design"
        )
    return compose(spec, robot=robot, saturate=args.saturate)


def _check(args: argparse.Namespace) -> Path:
    if args.actuator is None and getattr(args, "design", None) is None:
        raise ExportArgumentError("give --actuator KIND or --design FILE")
    if args.actuator is not None and args.actuator not in ACTUATORS:
        raise ExportArgumentError(
            f"--actuator must be one of {', '.join(ACTUATORS)}, got {args.actuator!r}"
        )
    if not (math.isfinite(args.timestep) and args.timestep > 0):
        raise ExportArgumentError(f"--timestep must be a finite number > 0, got {args.timestep}")
    out = Path(args.out)
    if out.is_dir():
        raise ExportArgumentError(f"--out {out} is a folder; name the .xml file to write")
    if not out.parent.is_dir():
        raise ExportArgumentError(f"--out {out}: folder {out.parent} does not exist")
    return out


def run(args: argparse.Namespace) -> int:
    """Write the MJCF; 0 on success (and, with --check, within the targets), 1 where the
    check misses them (the file is written), 2 (with a message naming the argument, and
    nothing written) on bad input or where the check cannot run."""
    try:
        out = _check(args)
        case = design_case(args)
        text = to_mjcf(case, timestep=args.timestep)
        row = check_design(case, args.leg) if getattr(args, "check", False) else None
        atomic_write_text(out, text)
    except (JointlabError, ValueError, OSError) as error:
        print(f"jointlab export mjcf: error: {error}", file=sys.stderr)
        return 2
    if getattr(args, "json", False):
        print(json.dumps({"out": str(out), "check": row}, indent=2))
    else:
        print(f"wrote {out}")
        if row is not None:
            print(
                f"MuJoCo cross-check ({row['design']}, window {row['window_s']} s): heat "
                f"{row['heat_jointlab_J']:.6g} J (jointlab) / {row['heat_mujoco_J']:.6g} J "
                f"(MuJoCo), {row['heat_rel_diff']:.1e} apart; friction "
                f"{row['friction_rel_diff']:.1e} apart; RMS Δq {row['rms_q_diff_rad']:.1e} "
                f"rad; {'within' if row['within_targets'] else 'MISSES'} the targets"
            )
    return 0 if row is None or row["within_targets"] else 1
