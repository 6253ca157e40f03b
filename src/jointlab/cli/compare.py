"""``jointlab compare arm``: DD, QDD, SEA and QDD+SEA on the 1-DOF arm (Tables 5.2, 5.3)."""

from __future__ import annotations

import argparse
import dataclasses
from typing import TYPE_CHECKING

from jointlab.cli.design_options import check_flag_ids, design_file, design_spec
from jointlab.cli.options import (
    ACTUATORS,
    Run,
    add_arm_options,
    arm_catalog,
    arm_robot,
    path,
    physics,
    runs,
    with_illustrative,
)
from jointlab.cli.output import emit, records, to_json
from jointlab.design.studies import compare_arm
from jointlab.models.case import Joint
from jointlab.models.design_file import design_joint, design_position
from jointlab.thesis.numbers import THESIS_ENERGY_4_5_S

if TYPE_CHECKING:
    import pandas as pd

NUMBERS = ("mass_kg", "heat_J", "friction_J", "total_J", "rms_error_rad", "phase_lag_ms")


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``compare arm``."""
    compare = commands.add_parser("compare", help="compare DD, QDD, SEA and QDD+SEA")
    compare_robots = compare.add_subparsers(dest="robot", required=True)
    carm = compare_robots.add_parser("arm", help="Tables 5.2 and 5.3 on the 1-DOF arm")
    add_arm_options(carm)
    carm.add_argument("--out", type=path, metavar="DIR", help="write the table as CSV and JSON")
    compare.set_defaults(handler=run)


def custom_design(args: argparse.Namespace) -> bool:
    """Whether --design, a part flag or --catalog NAME|DIR replaces a thesis design."""
    flags: tuple[str, ...] = ("design", "motor", "gearhead", "spring", "dd_motor")
    flags += ("qdd_motor", "qdd_gearhead", "sea_motor", "sea_gearhead", "sea_spring")
    return any(getattr(args, f, None) is not None for f in flags)


def weighted_table(tables: list[pd.DataFrame], weights: list[float]) -> pd.DataFrame:
    """The duty cycle's table: energies and errors as the weighted sums of the tasks',
    ``reduction_vs_dd`` from the summed totals, feasible and ok only if on every task."""
    out = tables[0].copy()
    for column in NUMBERS[1:]:
        if column in out:
            values = [t[column].astype(float) for t in tables]
            out[column] = sum(w * v for w, v in zip(weights, values, strict=True))
    dd = out.loc[out["actuator"] == "dd", "total_J"]
    if len(dd):
        out["reduction_vs_dd"] = 1.0 - out["total_J"] / float(dd.iloc[0])
    out["feasible"] = [all(t["feasible"].iloc[i] for t in tables) for i in range(len(out))]
    out["status"] = [
        next((t["status"].iloc[i] for t in tables if t["status"].iloc[i] != "ok"), "ok")
        for i in range(len(out))
    ]
    return out


def task_keys(rows: list[dict], todo: list[Run], from_files: bool) -> list[dict]:
    """Every row with ``task``: "sinusoid" (the built-in motion), the --task file, or
    the list of a duty cycle's files with ``task_weights`` (normalised, in order)."""
    labels = [r.label for r in todo] if from_files else ["sinusoid"]
    for row in rows:
        row["task"] = labels[0] if len(labels) == 1 else labels
        if len(labels) > 1:
            row["task_weights"] = [r.weight for r in todo]
    return rows


def run(args: argparse.Namespace) -> int:
    """Compare the four actuators; exit 1 unless every run is ok."""
    catalog = with_illustrative(args, arm_catalog(args))
    arm = arm_robot(args)
    file = design_file(args)
    if file is None and any(getattr(args, p, None) for p in ("motor", "gearhead", "spring")):
        raise ValueError(
            "--motor/--gearhead/--spring on compare arm name the parts of the --design's "
            "type; give --design FILE, or use --dd-motor, --qdd-motor, ... per actuator"
        )
    check_flag_ids(args, catalog)
    specs = {kind: design_spec(args, kind, file) for kind in ACTUATORS}
    # the same position gains drive every actuator: pole placement on the DD arm (Sec. 3.1)
    gains = dataclasses.replace(specs["dd"], gains_motor=file.gains_motor if file else None)
    position = design_position(gains, dataclasses.replace(arm, load_mass=0.0), catalog)
    joints: dict[str, Joint] | None = None
    if custom_design(args) or args.catalog is not None:
        joints = {
            kind: design_joint(spec, catalog, position=position, saturate=args.saturate)
            for kind, spec in specs.items()
        }
    control = specs["redundant"]
    tables, comparison = [], None
    todo = runs(args, "compare arm", torque=True)
    for run_ in todo:
        comparison = compare_arm(
            arm=arm,
            reference=run_.reference,
            cutoff_hz=control.cutoff_hz,
            saturate=args.saturate,
            options=run_.options,
            catalog=catalog,
            position=position,
            torque_alpha=control.torque_alpha,
            derivative=control.torque_derivative,
            physics=physics(args),
            reference_energies=THESIS_ENERGY_4_5_S,
            joints=joints,
        )
        tables.append(comparison.table)
    assert comparison is not None
    table = tables[0] if len(tables) == 1 else weighted_table(tables, [r.weight for r in todo])
    rows = task_keys(records(table), todo, bool(args.task))
    t0 = args.steady_from
    window = ", ".join(f"[{t0:g}, {r.options.duration:g}] s" for r in todo)
    what = (
        ""
        if not args.task
        else " on " + ", ".join(f"{r.label} (weight {r.weight:.3g})" for r in todo)
    )
    emit(
        args,
        rows,
        f"1-DOF arm: DD, QDD, SEA, QDD+SEA{what}; energies over the steady window {window}\n"
        + table.to_string(index=False, float_format=lambda v: f"{v:.4g}"),
        files={
            "arm_comparison.csv": table,
            "arm_comparison.json": to_json(rows, indent=None),
        },
        figures={"arm_comparison.png": comparison.plot},
    )
    return 0 if (table["status"] == "ok").all() else 1
