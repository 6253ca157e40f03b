"""``jointlab map``: the torque-tracking map of the redundant joint (Fig. 5.12)."""

from __future__ import annotations

import argparse
from typing import Any

import numpy as np

from jointlab.cli.options import (
    MAX_SWEEP,
    add_budget_option,
    add_executor_options,
    count_positive,
    executor,
    float_list,
    path,
    positive,
)
from jointlab.cli.options import progress as progress_bar
from jointlab.cli.output import emit, to_json
from jointlab.design.redundant import MAP_LEVELS, TorqueMap, torque_map
from jointlab.errors import BudgetError
from jointlab.thesis.designs import TORQUE_ALPHA


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``map``."""
    tmap = commands.add_parser(
        "map", help="torque-tracking map of the redundant joint (Fig. 5.12)"
    )
    tmap.add_argument(
        "--freqs", type=count_positive, default=17, help="log-spaced input frequencies"
    )
    tmap.add_argument("--fmin", type=positive, default=0.01, help="[Hz]")
    tmap.add_argument("--fmax", type=positive, default=100.0, help="[Hz]")
    tmap.add_argument(
        "--amplitudes", type=count_positive, default=18, help="linearly spaced amplitudes"
    )
    tmap.add_argument("--amin", type=positive, default=1.0, help="[N·m]")
    tmap.add_argument("--amax", type=positive, default=35.0, help="[N·m]")
    tmap.add_argument("--cutoffs", default="1,2,3,5,6,8", help="low-pass cutoffs [Hz]")
    tmap.add_argument("--torque-alpha", type=positive, default=TORQUE_ALPHA)
    tmap.add_argument("--no-saturate", action="store_true", help="let the motors exceed stall")
    tmap.add_argument(
        "--band",
        metavar="LOW,HIGH",
        help="expected input band [Hz]: recommend the cutoff with the smallest mean error there",
    )
    tmap.add_argument(
        "--amplitude",
        metavar="A|LOW,HIGH",
        help="expected amplitude [N·m] (default: the whole amplitude range)",
    )
    tmap.add_argument("--out", type=path, metavar="DIR")
    add_executor_options(tmap, chunks=False)
    add_budget_option(tmap)
    tmap.add_argument("--json", action="store_true")
    tmap.set_defaults(handler=run)


def recommend(args: argparse.Namespace, result: TorqueMap) -> dict[str, Any] | None:
    """The cutoff recommended for --band and --amplitude (None without --band)."""
    if not args.band:
        return None
    band = float_list(args.band, "--band")
    amplitude = (
        float_list(args.amplitude, "--amplitude") if args.amplitude else [args.amin, args.amax]
    )
    if len(band) != 2 or len(amplitude) not in (1, 2):
        raise ValueError("--band takes LOW,HIGH [Hz]; --amplitude takes A or LOW,HIGH")
    wanted: float | tuple[float, float] = (
        amplitude[0] if len(amplitude) == 1 else (amplitude[0], amplitude[1])
    )
    return result.recommend((band[0], band[1]), wanted)


def format_text(
    args: argparse.Namespace, result: TorqueMap, recommendation: dict[str, Any] | None
) -> str:
    """The readable share of the map below 5 % and 11 % per cutoff, and the recommendation."""
    lines = [
        f"torque-tracking map: {len(result.frequencies)} frequencies × "
        f"{len(result.amplitudes)} amplitudes × {len(result.cutoffs)} cutoffs, saturation "
        f"{'off' if args.no_saturate else 'on'}"
    ]
    for i, c in enumerate(result.cutoffs):
        lines.append(
            f"  cutoff {c:g} Hz: {result.area_below(0.05)[i]:.0%} of the grid below 5 %,"
            f" {result.area_below(0.11)[i]:.0%} below 11 %"
        )
    if recommendation:
        lines.append(
            f"recommended cutoff for {args.band} Hz: {recommendation['cutoff_Hz']:g} Hz "
            f"(mean error {recommendation['mean_error']:.2%}, "
            f"max {recommendation['max_error']:.2%})"
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Map the redundant joint's torque tracking over frequency × amplitude × cutoff."""
    if args.fmin >= args.fmax or args.amin >= args.amax:
        raise ValueError("need --fmin < --fmax and --amin < --amax")
    freqs = np.geomspace(args.fmin, args.fmax, args.freqs)
    amps = np.linspace(args.amin, args.amax, args.amplitudes)
    cutoffs = float_list(args.cutoffs, "--cutoffs")
    size = args.freqs * args.amplitudes * len(cutoffs)
    if size > MAX_SWEEP:
        raise BudgetError(
            f"--freqs × --amplitudes × --cutoffs = {size:,} candidates, over the "
            f"{MAX_SWEEP:,} a sweep may have (memory budget)"
        )
    with progress_bar(args, "torque map") as update, executor(args) as pool:
        result = torque_map(
            freqs,
            amps,
            cutoffs,
            saturate=not args.no_saturate,
            alpha=args.torque_alpha,
            executor=pool,
            progress=update,
        )
    recommendation = recommend(args, result)
    data = result.to_dict(MAP_LEVELS) | {"recommendation": recommendation}
    emit(
        args,
        data,
        lambda: format_text(args, result, recommendation),
        files={"torque_map.csv": result.to_pandas(), "torque_map.json": to_json(data, None)},
        figures={"torque_map.png": lambda: result.plot(MAP_LEVELS)},
    )
    return 0
