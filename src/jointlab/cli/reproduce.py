"""``jointlab reproduce``: the thesis's experiments as a report folder."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from jointlab.cli.options import path
from jointlab.cli.output import emit
from jointlab.report.reproduce import reproduce


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``reproduce``."""
    rep = commands.add_parser("reproduce", help="the thesis's experiments as a report")
    rep.add_argument("--out", type=path, default=Path("jointlab-report"), metavar="DIR")
    rep.add_argument("--only", nargs="+", metavar="CHAPTER", help="chapters (3-6) or keys")
    rep.add_argument("--quick", action="store_true", help="smaller sweeps, for CI")
    rep.add_argument("--force", action="store_true", help="replace a DIR that is no report")
    rep.add_argument("--json", action="store_true")
    rep.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Write the report (progress to stderr); print its summary."""

    def log(line: str) -> None:
        if not args.json:
            print(line, file=sys.stderr, flush=True)

    summary = reproduce(args.out, only=args.only, quick=args.quick, force=args.force, log=log)
    lines = [f"report: {summary['out']}/index.html", str(summary["summary"])]
    lines += [f"  {key:<16} {seconds:6.1f} s" for key, seconds in summary["experiments"].items()]
    emit(args, summary, "\n".join(lines))  # reproduce wrote --out itself
    return 0
