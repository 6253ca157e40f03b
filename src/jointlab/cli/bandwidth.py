"""``jointlab bandwidth``: the SEA torque bandwidth and the redundant cutoff (Sec. 5.3.1)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from jointlab.cli.options import add_budget_option, float_list, path, positive, progress
from jointlab.cli.output import emit
from jointlab.constants import CHIRP_METHODS
from jointlab.design.redundant import BandwidthStudy, bandwidth_study
from jointlab.models.references import Chirp
from jointlab.thesis.designs import TORQUE_ALPHA

if TYPE_CHECKING:
    import pandas as pd


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``bandwidth``."""
    bw = commands.add_parser("bandwidth", help="SEA torque bandwidth and cutoff (Sec. 5.3.1)")
    bw.add_argument("--torque-alpha", type=positive, default=TORQUE_ALPHA)
    bw.add_argument("--f0", type=positive, default=0.01, help="chirp start [Hz]")
    bw.add_argument("--f1", type=positive, default=100.0, help="chirp end [Hz]")
    bw.add_argument("--sweep-time", type=positive, default=100.0, help="chirp length [s]")
    bw.add_argument("--chirp", choices=CHIRP_METHODS, default="linear")
    bw.add_argument(
        "--cutoffs",
        default="0.5,1,2,3,5,8,12,20",
        help="cutoffs of the redundant joint's chirp test [Hz]",
    )
    bw.add_argument("--out", type=path, metavar="DIR")
    add_budget_option(bw)
    bw.add_argument("--json", action="store_true")
    bw.set_defaults(handler=run)


def cutoff_table(study: BandwidthStudy) -> pd.DataFrame:
    """The redundant joint's chirp error per cutoff: cutoff_Hz, rms_error_per_amplitude."""
    import pandas as pd

    return pd.DataFrame(
        {
            "cutoff_Hz": [float(c) for c in study.cutoffs],
            "rms_error_per_amplitude": [float(e) for e in study.sweep.rms_error],
        }
    )


def format_text(args: argparse.Namespace, study: BandwidthStudy) -> str:
    """The readable bandwidth, frequency response and chirp errors."""
    lines = [
        f"SEA torque loop at α = {args.torque_alpha:g}: -3 dB bandwidth "
        f"{study.bandwidth_hz:.1f} Hz (analytic, link locked)",
        study.response.to_string(index=False, float_format=lambda v: f"{v:.4g}"),
        f"\nchirp {args.f0:g}-{args.f1:g} Hz over {args.sweep_time:g} s: SEA alone "
        f"RMS error {study.single.rms_error[0]:.2%} of the amplitude",
    ]
    for c, e in zip(study.cutoffs, study.sweep.rms_error, strict=True):
        lines.append(f"  redundant, cutoff {c:g} Hz: RMS error {e:.2%}")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run the bandwidth study: analytic response, SEA chirp, redundant cutoff sweep."""
    cutoffs = float_list(args.cutoffs, "--cutoffs")
    with progress(args, "SEA chirp and cutoff sweep") as update:
        study = bandwidth_study(
            args.torque_alpha,
            Chirp(1.0, args.f0, args.f1, args.sweep_time, args.chirp),
            cutoffs,
            progress=update,
        )
    emit(
        args,
        study.to_dict(),
        lambda: format_text(args, study),
        files={
            "frequency_response.csv": study.response,
            "sea_chirp_error.csv": study.single.table,
            "cutoff_sweep.csv": cutoff_table(study),
        },
        figures={
            "frequency_response.png": lambda: study.plot("response"),
            "sea_chirp.png": lambda: study.plot("sea_chirp"),
            "cutoff_sweep.png": lambda: study.plot("cutoff_sweep"),
            "redundant_chirp.png": lambda: study.plot("distribution"),
        },
    )
    return 0
