"""``jointlab robustness``: QDD, SEA, QDD+SEA under sensor noise and load disturbance."""

from __future__ import annotations

import argparse

from jointlab.cli.options import (
    add_budget_option,
    check_window,
    count_positive,
    non_negative,
    path,
    positive,
)
from jointlab.cli.output import emit, to_json
from jointlab.design.studies import RobustnessResult, robustness
from jointlab.sim.simulate import SimOptions


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``robustness``."""
    rob = commands.add_parser(
        "robustness", help="QDD, SEA, QDD+SEA under sensor noise and load disturbance (7.3)"
    )
    rob.add_argument("--seeds", type=count_positive, default=5, help="seeds 0..N-1")
    rob.add_argument(
        "--noise-rms", type=non_negative, default=0.05, help="SEA torque-sensor noise [N·m]"
    )
    rob.add_argument("--noise-bandwidth", type=positive, default=100.0, help="[Hz]")
    rob.add_argument(
        "--disturbance-rms", type=non_negative, default=0.5, help="load torque on the link [N·m]"
    )
    rob.add_argument("--disturbance-bandwidth", type=positive, default=5.0, help="[Hz]")
    rob.add_argument("--duration", type=positive, default=5.0, help="simulated time [s]")
    rob.add_argument(
        "--steady-from", type=non_negative, default=0.5, help="start of the steady window [s]"
    )
    rob.add_argument("--out", type=path, metavar="DIR", help="runs and summary as CSV, JSON")
    add_budget_option(rob)
    rob.add_argument("--json", action="store_true", help="print one JSON object")
    rob.set_defaults(handler=run)


def format_text(result: RobustnessResult) -> str:
    """The readable settings and per-actuator summary."""
    st = result.settings
    return (
        f"{len(st['seeds'])} seeds; torque-sensor noise {st['noise_rms_Nm']:g} N·m RMS "
        f"up to {st['noise_bandwidth_Hz']:g} Hz; load disturbance "
        f"{st['disturbance_rms_Nm']:g} N·m RMS up to {st['disturbance_bandwidth_Hz']:g} Hz\n"
        + result.summary.to_string(index=False, float_format=lambda v: f"{v:.4g}")
    )


def run(args: argparse.Namespace) -> int:
    """Run the robustness study; exit 1 unless every run is ok."""
    check_window(args)
    result = robustness(
        args.seeds,
        noise_rms=args.noise_rms,
        noise_bandwidth_hz=args.noise_bandwidth,
        disturbance_rms=args.disturbance_rms,
        disturbance_bandwidth_hz=args.disturbance_bandwidth,
        options=SimOptions(duration=args.duration, steady_from=args.steady_from),
    )
    data = result.to_dict()
    emit(
        args,
        data,
        format_text(result),
        files={
            "robustness_runs.csv": result.runs,
            "robustness_summary.csv": result.summary,
            "robustness.json": to_json(data),
        },
    )
    return 0 if (result.runs["status"] == "ok").all() else 1
