"""The reports' self-contained ``index.html``: one page shell (summary first, a table of
contents, a layout that fits a 1280-px-wide window) for ``reproduce`` and ``design``."""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path
from typing import Any

CAPTIONS = {
    # the thesis's captions, by the prefix of jointlab's figure files
    "fig3_2": "Figure 3.2: Test Results of Gain Tuning Simulations",
    "fig3_4": "Figure 3.4: Gain Tuning Simulations, with Different Gearboxes and Springs",
    "fig4_7": "Figure 4.7: Test Results of Gain Tuning Simulations",
    "fig4_1": "Figure 4.1: Colormaps of Scaled Costs of QDD Optimization",
    "fig4_2": "Figure 4.2: Feasibility Check of the Minimal Choice",
    "fig4_3": "Figure 4.3: Feasibility Check of the Alternative Choice",
    "fig4_5": "Figure 4.5: Colormaps of Scaled Costs of SEA Optimization",
    "fig4_6": "Figure 4.6: Feasibility Check of the Minimal Choice",
    "fig5_9": "Figure 5.8 / 5.9: Position Tracking and Joint Torque, with an Additional Load;"
    " Torque Tracking Check of Redundant Actuator",
    "fig4_8": "Figure 4.8: Colormaps of Total Costs of SEA Optimization, with Motors",
    "fig5_1_5_2": "Figure 5.1: Position Tracking and Joint Torque; Figure 5.2: Power Loss of "
    "Actuators (for QDD+SEA: Figures 5.7, 5.13 and 5.14)",
    "fig5_10_5_11": "Figure 5.10: QDD Motor Torques, of Single and Redundant Actuators; "
    "Figure 5.11: Power Loss of Actuators, with an Additional Load",
    "fig5_4": "Figure 5.4: Torque Tracking of Single SEA, with a Chirp Signal",
    "fig5_5": "Figure 5.5: Torque Distribution, with 5Hz of Cutoff Frequency",
    "fig5_6": "Figure 5.6: Distributed and Actual Joint Torques of SEA, with ωc = 5Hz",
    "fig5_12": "Figure 5.12: Torque Tracking Performance Check for Redundant Actuator",
    "fig6_2_6_4": "Figure 3.7 / 6.2: Position Tracking and Joint Torques; Figure 6.3: Torque "
    "Distribution, SEA Torque Tracking and Motor Torques; Figure 6.4: Power Loss",
    "fig3_6_6_1": "Figure 3.6 / 6.1: Test Results of Gain Tuning Simulations",
}


def _relative(row: dict[str, Any]) -> float:
    thesis, value = row["thesis"], row["jointlab"]
    return abs(value - thesis) / abs(thesis) if thesis else math.inf


def _img(path: Path, caption: str | None = None) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    if caption is None:
        keys = [k for k in CAPTIONS if path.stem.startswith(k)]
        thesis = CAPTIONS[max(keys, key=len)] if keys else path.stem
        caption_html = f"Thesis: <i>{html.escape(thesis)}</i> — jointlab: "
    else:
        caption_html = f"{html.escape(caption)} — "
    return (
        f'<figure><img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'
        f"<figcaption>{caption_html}{html.escape(path.name)}</figcaption></figure>"
    )


STYLE = (
    # fits a 1280-px-wide window: the page never scrolls sideways; a wide table scrolls
    # inside its own box (div.wide), long words wrap, images shrink to the column
    "*{box-sizing:border-box}"
    "body{font-family:sans-serif;max-width:1100px;margin:auto;padding:0 16px;"
    "overflow-wrap:anywhere}"
    "img{max-width:100%;height:auto;border:1px solid #ddd;margin:8px 0}figure{margin:0}"
    "div.wide{max-width:100%;overflow-x:auto}"
    "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;"
    "padding:2px 6px;overflow-wrap:normal}.bad{background:#fdd}.ok{background:#dfd}"
    "nav.toc{background:#f6f6f6;padding:4px 12px;margin:12px 0}nav.toc li{margin:2px 0}"
    ".summary{border-left:4px solid #48c;padding:4px 12px;background:#f4f8fc}"
)
PAGE_SCRIPT = (
    # count script errors where the browser test can read them
    "<script>window.onerror=function(){var d=document.documentElement.dataset;"
    "d.errors=String(Number(d.errors||0)+1)}</script>"
)
END_SCRIPT = (
    "<script>document.body.dataset.images=String("
    "Array.from(document.images).filter(i=>i.complete&&i.naturalWidth>0).length);"
    # the page's width as laid out (and again once every image has loaded): the browser
    # test checks that it fits the window
    "function w(){document.body.dataset.scrollWidth="
    "String(document.scrollingElement.scrollWidth)}w();window.addEventListener('load',w)"
    "</script>"
)


def anchor(text: str) -> str:
    """An HTML id made of the letters and digits of `text`."""
    return "".join(c if c.isalnum() else "-" for c in text.lower()).strip("-") or "s"


def wide(table_html: str) -> str:
    """A table inside a box that scrolls sideways on its own (the page never does)."""
    return f"<div class='wide'>{table_html}</div>"


def page(title: str, summary_html: str, sections: list[tuple[int, str, str]]) -> str:
    """A self-contained report page: title, summary first, table of contents, sections.

    Parameters
    ----------
    title : str
        The page's title and heading.
    summary_html : str
        The summary block (already HTML).
    sections : list of (level, heading, body html)
        Level 2 or 3 headings, in order; each gets an id and a line in the contents.
    """
    toc, body, seen = [], [], set()
    for level, heading, content in sections:
        key = anchor(heading)
        while key in seen:
            key += "-"
        seen.add(key)
        indent = "" if level <= 2 else " style='margin-left:1.5em'"
        toc.append(f"<li{indent}><a href='#{key}'>{html.escape(heading)}</a></li>")
        body.append(f"<h{level} id='{key}'>{html.escape(heading)}</h{level}>{content}")
    return "\n".join(
        [
            f"<!doctype html><html><head><meta charset='utf-8'>"
            f"<meta name='viewport' content='width=device-width, initial-scale=1'>"
            f"<title>{html.escape(title)}</title><style>{STYLE}</style>{PAGE_SCRIPT}"
            "</head><body>",
            f"<h1>{html.escape(title)}</h1>",
            f"<section class='summary' id='summary'><h2>Summary</h2>{summary_html}</section>",
            "<nav class='toc'><h2>Contents</h2><ul>" + "".join(toc) + "</ul></nav>",
            *body,
            END_SCRIPT + "</body></html>",
        ]
    )


def _index_html(sections, comparison, summary) -> str:
    """The reproduce report: summary, contents, one section per chapter, every number."""
    blocks: list[tuple[int, str, str]] = []
    for chapter in sorted({s[0].chapter for s in sections}):
        blocks.append((2, f"Chapter {chapter}", ""))
        for exp, figures, seconds, tables in sections:
            if exp.chapter != chapter:
                continue
            parts = [
                f"<p>feeds {html.escape(', '.join(exp.feeds))}; {seconds:.1f} s</p>",
                *(_img(p) for p in figures),
            ]
            for name, frame in tables.items():
                parts.append(f"<p><b>{html.escape(name)}</b> ({html.escape(name)}.csv)</p>")
                parts.append(wide(frame.to_html(index=False, float_format=lambda v: f"{v:.4g}")))
            blocks.append((3, exp.title, "".join(parts)))
    rows = [
        "<table><tr><th>table</th><th>row</th><th>column</th><th>thesis</th>"
        "<th>jointlab</th><th>ratio</th><th>note</th></tr>"
    ]
    for row in comparison:
        rel = row["relative_difference"]
        cls = "ok" if rel <= 0.05 else "bad"
        ratio = row["jointlab"] / row["thesis"] if row["thesis"] else float("nan")
        rows.append(
            f"<tr class='{cls}'><td>{html.escape(row['table'])}</td>"
            f"<td>{html.escape(row['row'])}</td><td>{html.escape(row['column'])}</td>"
            f"<td>{row['thesis']:.6g}</td><td>{row['jointlab']:.6g}</td>"
            f"<td>{ratio:.4f}</td><td>{html.escape(row['note'])}</td></tr>"
        )
    rows.append("</table>")
    blocks.append((2, "Every thesis number", wide("".join(rows))))
    return page("jointlab: the thesis, reproduced", f"<p>{html.escape(summary)}</p>", blocks)
