"""`jointlab reproduce`: the thesis's experiments, declared as data, written as a report.

Each :class:`Experiment` names the thesis figures and tables it feeds and runs on the
library alone; the report is a thin layer that collects their figures, tables and
thesis comparisons.  It is built in a temporary folder and moved into place at the end.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

from jointlab.files import (
    REPORT_MARKER,
    check_report_folder,
    make_build_folder,
    publish_report_folder,
    remove_build_folder,
)
from jointlab.report.experiments import EXPERIMENTS
from jointlab.report.html import _index_html, _relative

MARKER = REPORT_MARKER


def reproduce(
    out: Path | str = "jointlab-report",
    *,
    only: Sequence[str] | None = None,
    quick: bool = False,
    force: bool = False,
    log: Callable[[str], None] | None = None,
    background: bool | None = None,
) -> dict[str, Any]:
    """Run the experiments and write the report into `out`; returns the summary.

    `only` takes chapter numbers ("3"–"6") or experiment keys.  `out` is checked before
    any experiment runs (:func:`jointlab.files.check_report_folder`): it may be new or
    empty, or a jointlab report holding only the files it wrote, which is replaced.  The
    report is built in a temporary folder beside `out` and moved into place only when
    complete.  `force` is kept for compatibility and never widens that: a folder with
    anything jointlab did not write is refused, with or without it.

    The figures are rendered in a background process while the next experiment runs
    (:class:`jointlab.plotting.FigureWriter`; the same pixels): `background` as there,
    default where more than one core is usable and more than one experiment is chosen.
    An experiment's seconds therefore count drawing its figures, not rendering them.
    """
    import pandas as pd

    from jointlab.plotting import FigureWriter

    out = check_report_folder(out)
    chosen = [
        e
        for e in EXPERIMENTS
        if (not only or e.chapter in only or e.key in only)
        and (e.quick or not quick or bool(only and e.key in only))
        and (not e.named_only or bool(only and (e.key in only or e.chapter in only)))
    ]
    if not chosen:
        valid = sorted({e.chapter for e in EXPERIMENTS} | {e.key for e in EXPERIMENTS})
        raise ValueError(f"--only matches no experiment; valid: {', '.join(valid)}")
    tmp = make_build_folder(out)
    try:
        if background is None and len(chosen) == 1:
            background = False
        with FigureWriter(background) as figures_out:
            sections, comparison, timings = _run_experiments(chosen, quick, tmp, figures_out, log)
        frame = pd.DataFrame(
            comparison,
            columns=[
                "table",
                "row",
                "column",
                "thesis",
                "jointlab",
                "relative_difference",
                "note",
                "reading",
            ],
        )
        frame.to_csv(tmp / "comparison.csv", index=False)
        rel = frame["relative_difference"]
        counts = {
            "within_1pct": int((rel <= 0.01).sum()),
            "within_5pct": int(((rel > 0.01) & (rel <= 0.05)).sum()),
            "beyond_5pct": int((rel > 0.05).sum()),
        }
        summary_text = (
            f"{len(frame)} thesis numbers: {counts['within_1pct']} within 1 %, "
            f"{counts['within_5pct']} within 5 %, {counts['beyond_5pct']} beyond"
            f"{' (quick run)' if quick else ''}."
        )
        (tmp / "index.html").write_text(_index_html(sections, comparison, summary_text), "utf-8")
        publish_report_folder(tmp, out)
    except BaseException:
        remove_build_folder(tmp)
        raise
    return {
        "out": str(out),
        "experiments": timings,
        "numbers": len(frame),
        **counts,
        "summary": summary_text,
    }


def _run_experiments(chosen, quick, tmp, figures_out, log):
    """Run each chosen experiment, writing its figures and tables into `tmp`."""
    sections, comparison, timings = [], [], {}
    for i, exp in enumerate(chosen, start=1):
        if log:
            log(f"[{i}/{len(chosen)}] {exp.title} ...")
        start = time.perf_counter()
        art = exp.run(quick)
        figures = []
        for name, make in art.figures.items():
            path = tmp / f"{name}.png"
            figures_out.save(make(), path)
            figures.append(path)
        for name, frame in art.tables.items():
            frame.to_csv(tmp / f"{name}.csv", index=False)
            (tmp / f"{name}.md").write_text(frame.to_markdown(index=False), "utf-8")
        for row in art.comparisons:
            comparison.append(row | {"relative_difference": _relative(row)})
        seconds = time.perf_counter() - start
        timings[exp.key] = seconds
        sections.append((exp, figures, seconds, art.tables if exp.show_tables else {}))
        if log:
            log(f"[{i}/{len(chosen)}] {exp.title}: {seconds:.1f} s")
    return sections, comparison, timings
