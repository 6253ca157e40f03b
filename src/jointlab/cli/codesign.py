"""``jointlab codesign``: parts, loop α's and cutoff chosen together (Sec. 7.3)."""

from __future__ import annotations

import argparse

from jointlab.cli.options import add_budget_option, count, count_positive, path, progress
from jointlab.cli.output import emit, to_json
from jointlab.constants import FAMILIES
from jointlab.design.codesign import CodesignResult, codesign
from jointlab.design.codesign_config import CodesignConfig
from jointlab.plotting import plot_codesign_front


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``codesign``."""
    cod = commands.add_parser(
        "codesign", help="choose parts, loop α's and cutoff together (Sec. 7.3)"
    )
    cod.add_argument("--config", type=path, metavar="FILE.toml", help="task, bounds, budget")
    cod.add_argument("--family", choices=FAMILIES, help="actuator family")
    cod.add_argument("--maxiter", type=count, help="DE generations per weight vector")
    cod.add_argument("--popsize", type=count_positive, help="DE population multiplier")
    cod.add_argument("--seed", type=count, help="random seed")
    cod.add_argument("--out", type=path, metavar="DIR", help="front.csv, archive.csv, PNG")
    cod.add_argument("--plot", type=path, metavar="FILE", help="write the front as PNG")
    add_budget_option(cod)
    cod.add_argument("--json", action="store_true", help="print one JSON object")
    cod.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Run the co-design; exit 1 if its front is empty (no feasible design)."""
    if args.plot and not args.plot.parent.is_dir():
        raise FileNotFoundError(f"--plot {args.plot}: folder does not exist")
    overrides = {
        key: getattr(args, key)
        for key in ("family", "maxiter", "popsize", "seed")
        if getattr(args, key) is not None
    }
    if args.config:
        config = CodesignConfig.from_toml(args.config, **overrides)
    else:
        config = CodesignConfig(**overrides)
    with progress(args, f"co-design ({config.family})") as update:
        result = codesign(config, progress=update)
    summary = result.to_dict()
    emit(
        args,
        summary,
        lambda: format_text(result),
        files={
            "front.csv": result.front,
            "archive.csv": result.archive,
            "codesign.json": to_json(summary),
        },
        figures={"front.png": lambda: plot_codesign_front(result)},
        to_paths={"plot": lambda: plot_codesign_front(result)},
    )
    return 0 if len(result.front) else 1


def format_text(result: CodesignResult) -> str:
    """The readable budget, task, thesis design, front and dominance verdict."""
    c = result.config
    lines = [
        f"co-design of the {c.family} joint: {result.evaluations} evaluations, "
        f"{len(result.archive)} designs simulated ({int(result.archive['feasible'].sum())} "
        f"feasible), {len(c.weights)} DE runs, {result.runtime_s:.1f} s",
        f"task: {c.frequency_hz:g} Hz, {c.amplitude:.4g} rad, load {c.load_mass:g} kg, "
        f"{c.duration:g} s (steady from {c.steady_from:g} s)",
    ]
    columns = [
        *(f"{v}_id" if f"{v}_id" in result.front else v for v in c.variables()),
        "energy_J",
        "rms_error_rad",
        "mass_kg",
        "dominates_thesis",
    ]
    thesis = {k: result.thesis.get(k) for k in columns if k != "dominates_thesis"}
    lines.append(
        "thesis design: "
        + ", ".join(
            f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in thesis.items()
        )
    )
    lines.append(f"front ({len(result.front)} designs, lowest energy first):")
    if len(result.front):
        lines.append(
            result.front[columns].to_string(index=False, float_format=lambda v: f"{v:.4g}")
        )
    lines.append(str(result.dominance))
    return "\n".join(lines)
