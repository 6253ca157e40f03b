"""The report's self-contained ``index.html``."""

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


def _img(path: Path) -> str:
    data = base64.b64encode(path.read_bytes()).decode()
    keys = [k for k in CAPTIONS if path.stem.startswith(k)]
    caption = CAPTIONS[max(keys, key=len)] if keys else path.stem
    return (
        f'<figure><img alt="{html.escape(path.stem)}" src="data:image/png;base64,{data}">'
        f"<figcaption>Thesis: <i>{html.escape(caption)}</i> — jointlab: "
        f"{html.escape(path.name)}</figcaption></figure>"
    )


def _index_html(sections, comparison, summary) -> str:
    parts = [
        "<!doctype html><html><head><meta charset='utf-8'><title>jointlab report"
        "</title><style>body{font-family:sans-serif;max-width:1100px;margin:auto}"
        "img{max-width:100%;border:1px solid #ddd;margin:8px 0}"
        "table{border-collapse:collapse;font-size:13px}td,th{border:1px solid #ccc;"
        "padding:2px 6px}.bad{background:#fdd}.ok{background:#dfd}</style>"
        # count script errors where the browser test can read them
        "<script>window.onerror=function(){var d=document.documentElement.dataset;"
        "d.errors=String(Number(d.errors||0)+1)}</script></head><body>",
        "<h1>jointlab: the thesis, reproduced</h1>",
        f"<p>{html.escape(summary)}</p>",
    ]
    for chapter in sorted({s[0].chapter for s in sections}):
        parts.append(f"<h2>Chapter {chapter}</h2>")
        for exp, figures, seconds, tables in sections:
            if exp.chapter != chapter:
                continue
            parts.append(
                f"<h3>{html.escape(exp.title)}</h3><p>feeds "
                f"{html.escape(', '.join(exp.feeds))}; {seconds:.1f} s</p>"
            )
            parts += [_img(p) for p in figures]
            for name, frame in tables.items():
                parts.append(f"<p><b>{html.escape(name)}</b> ({html.escape(name)}.csv)</p>")
                parts.append(frame.to_html(index=False, float_format=lambda v: f"{v:.4g}"))
    parts.append(
        "<h2>Every thesis number</h2><table><tr><th>table</th><th>row</th>"
        "<th>column</th><th>thesis</th><th>jointlab</th><th>ratio</th>"
        "<th>note</th></tr>"
    )
    for row in comparison:
        rel = row["relative_difference"]
        cls = "ok" if rel <= 0.05 else "bad"
        ratio = row["jointlab"] / row["thesis"] if row["thesis"] else float("nan")
        parts.append(
            f"<tr class='{cls}'><td>{html.escape(row['table'])}</td>"
            f"<td>{html.escape(row['row'])}</td><td>{html.escape(row['column'])}</td>"
            f"<td>{row['thesis']:.6g}</td><td>{row['jointlab']:.6g}</td>"
            f"<td>{ratio:.4f}</td><td>{html.escape(row['note'])}</td></tr>"
        )
    parts.append(
        "</table><script>document.body.dataset.images=String("
        "Array.from(document.images).filter(i=>i.complete&&i.naturalWidth>0).length)"
        "</script></body></html>"
    )
    return "\n".join(parts)
