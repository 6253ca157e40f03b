"""``jointlab catalog``: list a component catalogue, or write a synthetic one."""

from __future__ import annotations

import argparse
import re
from typing import Any

from jointlab.cli.options import add_catalog_option, arm_catalog, count, float_list, path
from jointlab.cli.output import emit
from jointlab.components.catalog import Catalog
from jointlab.components.synthetic import MAX_PARTS, synthetic_catalog, write_catalog
from jointlab.errors import BudgetError


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``catalog``."""
    cat = commands.add_parser("catalog", help="list a component catalogue")
    cat.add_argument("--table", help="only the components of one thesis table, e.g. 4.1")
    add_catalog_option(cat)
    cat.add_argument("--motors", type=path)
    cat.add_argument("--gearheads", type=path)
    cat.add_argument("--springs", type=path)
    cat.add_argument("--json", action="store_true")
    cat.add_argument(
        "--synthetic",
        metavar="M,G,S",
        help="write a seeded synthetic catalogue of M motors, G gearheads, S springs to --out",
    )
    cat.add_argument("--seed", type=count, default=0, help="seed of --synthetic")
    cat.add_argument("--out", type=path, metavar="DIR", help="folder for --synthetic's CSVs")
    cat.set_defaults(handler=run)


def to_dict(catalog: Catalog) -> dict[str, Any]:
    """The JSON object of ``jointlab catalog --json``: every part's fields (SI units), and
    ``counts`` {motors, gearheads, springs, compatible_pairs} (:meth:`Catalog.counts`)."""
    return {
        "motors": [
            vars(m)
            | {"torque_constant": m.torque_constant, "winding_resistance": m.winding_resistance}
            for m in catalog.motors
        ],
        "gearheads": [vars(g) for g in catalog.gearheads],
        "springs": [vars(s) for s in catalog.springs],
        "counts": catalog.counts(),
    }


def thesis_tables(catalog: Catalog) -> list[str]:
    """The thesis tables the parts of `catalog` come from ("Table 4.1, ..." sources)."""
    found = set()
    sources = [
        p.source for parts in (catalog.motors, catalog.gearheads, catalog.springs) for p in parts
    ]
    for source in sources:
        match = re.match(r"Table (\d+\.\d+),", source)
        if match:
            found.add(match.group(1))
    found |= {"4.6"} if "4.4" in found else set()  # 4.6 repeats 4.4's gearheads and springs
    return sorted(found, key=lambda t: tuple(int(x) for x in t.split(".")))


def format_text(rows: dict[str, Any]) -> str:
    """One line per part: id, name, source; then the counts."""
    lines = []
    for part in ("motors", "gearheads", "springs"):
        items = rows[part]
        lines.append(f"{part} ({len(items)})")
        lines += [f"  {i['id']:<10} {i['name']:<34} {i['source']}" for i in items]
    c = rows["counts"]
    lines.append(
        f"{c['motors']} motors, {c['gearheads']} gearheads, {c['springs']} springs, "
        f"{c['compatible_pairs']} compatible (motor, gearhead) pairs"
    )
    return "\n".join(lines)


def write_synthetic(args: argparse.Namespace) -> int:
    """Write a seeded synthetic catalogue into --out; print the files written."""
    counts = float_list(args.synthetic, "--synthetic")
    if len(counts) != 3 or any(c != int(c) or c < 1 for c in counts):
        raise ValueError("--synthetic takes MOTORS,GEARHEADS,SPRINGS, positive integers")
    if args.out is None:
        raise ValueError("--synthetic needs --out DIR for the CSV files")
    for value, part in zip(counts, ("motors", "gearheads", "springs"), strict=True):
        if value > MAX_PARTS:
            raise BudgetError(
                f"--synthetic: {value:.0f} {part} is over the {MAX_PARTS:,} parts of one kind "
                "a synthetic catalogue may have (memory budget)"
            )
    made = synthetic_catalog(*(int(c) for c in counts), seed=args.seed)
    args.out.mkdir(parents=True, exist_ok=True)  # only once there is something to write
    for written in write_catalog(made, args.out):
        print(written)
    return 0


def run(args: argparse.Namespace) -> int:
    """List the catalogue (or one thesis table of it), or write a synthetic one."""
    if args.synthetic:
        return write_synthetic(args)
    catalog = arm_catalog(args)
    if args.table is not None:
        full, catalog = catalog, catalog.from_table(args.table)
        if not (catalog.motors or catalog.gearheads or catalog.springs):
            raise ValueError(
                f"--table {args.table}: no component of this catalogue is from that table; "
                f"valid tables: {', '.join(thesis_tables(full))}"
            )
    rows = to_dict(catalog)
    emit(args, rows, lambda: format_text(rows))
    return 0
