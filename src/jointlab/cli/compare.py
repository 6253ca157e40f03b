"""``jointlab compare arm``: DD, QDD, SEA and QDD+SEA on the 1-DOF arm (Tables 5.2, 5.3)."""

from __future__ import annotations

import argparse

from jointlab.cli.options import add_arm_options, arm_setup, path, physics
from jointlab.cli.output import emit, records, to_json
from jointlab.design.studies import compare_arm
from jointlab.thesis.numbers import THESIS_ENERGY_4_5_S


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``compare arm``."""
    compare = commands.add_parser("compare", help="compare DD, QDD, SEA and QDD+SEA")
    compare_robots = compare.add_subparsers(dest="robot", required=True)
    carm = compare_robots.add_parser("arm", help="Tables 5.2 and 5.3 on the 1-DOF arm")
    add_arm_options(carm)
    carm.add_argument("--out", type=path, metavar="DIR", help="write the table as CSV and JSON")
    compare.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Compare the four actuators; exit 1 unless every run is ok."""
    catalog, arm, reference, position, options = arm_setup(args)
    comparison = compare_arm(
        arm=arm,
        reference=reference,
        cutoff_hz=args.cutoff,
        saturate=args.saturate,
        options=options,
        catalog=catalog,
        position=position,
        torque_alpha=args.torque_alpha,
        derivative=args.torque_derivative,
        physics=physics(args),
        reference_energies=THESIS_ENERGY_4_5_S,
    )
    table = comparison.table
    rows = records(table)
    window = f"[{args.steady_from:g}, {args.duration:g}] s"
    emit(
        args,
        rows,
        f"1-DOF arm: DD, QDD, SEA, QDD+SEA; energies over the steady window {window}\n"
        + table.to_string(index=False, float_format=lambda v: f"{v:.4g}"),
        files={
            "arm_comparison.csv": table,
            "arm_comparison.json": to_json(rows, indent=None),
        },
        figures={"arm_comparison.png": comparison.plot},
    )
    return 0 if (table["status"] == "ok").all() else 1
