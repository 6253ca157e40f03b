"""The report of ``jointlab design``: design.json, tables, figures and ``index.html``.

Laid out like the reproduce report (:mod:`jointlab.report.html`): the summary first (the
recommended design, its energy against DD, each feasibility margin, why the others
lost), a table of contents, then one section per step of the method.  Built in a
temporary folder beside `out` and moved into place only when complete
(:func:`jointlab.files.check_report_folder`, :func:`jointlab.files.publish_report_folder`):
jointlab never deletes or replaces what it did not write.
"""

from __future__ import annotations

import html
import json
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any

from jointlab.design.joint import DesignResult
from jointlab.files import (
    check_report_folder,
    make_build_folder,
    publish_report_folder,
    remove_build_folder,
)
from jointlab.report.html import _img, page, wide
from jointlab.tables import json_ready

if TYPE_CHECKING:
    import pandas as pd

NAMES = {"dd": "DD", "qdd": "QDD", "sea": "SEA", "redundant": "QDD+SEA"}
TOP_ROWS = 10
"""Ranking rows shown in the page (the CSV holds all)."""


def designs_table(result: DesignResult) -> pd.DataFrame:
    """One row per actuator type: parts, mass, gains, energies, feasibility. [SI]"""
    import pandas as pd

    rows = []
    for d in result.to_dict()["designs"]:
        row: dict[str, Any] = {"actuator": d["actuator"], "feasible": d["feasible"]}
        if "parts" in d:
            row["parts"] = " + ".join(d["parts"].values())
            row["mass_kg"] = d["mass_kg"]
            for window in ("full", "steady"):
                for key, value in d["energy"][window].items():
                    row[f"{window}_{key}"] = value
            row["position_kp"] = d["gains"]["position"]["kp"]
            row["position_kd"] = d["gains"]["position"]["kd"]
            row["torque_kp"] = d["gains"].get("torque", {}).get("kp")
            row["torque_kd"] = d["gains"].get("torque", {}).get("kd")
            row["cutoff_Hz"] = d["gains"].get("cutoff_Hz")
            row["violations"] = "; ".join(d["violations"])
        else:
            row["violations"] = d["reason"]
        rows.append(row)
    return pd.DataFrame(rows)


def margins_table(result: DesignResult) -> pd.DataFrame:
    """Every limit check that ran, per design: value, limit, margin (limit − value)."""
    import pandas as pd

    rows = []
    for d in result.to_dict()["designs"]:
        for c in d.get("checks", []):
            if c["ran"]:
                rows.append(
                    {
                        "actuator": d["actuator"],
                        "check": c["name"],
                        "subject": c["subject"],
                        "value": c["value"],
                        "limit": c["limit"],
                        "margin": c["margin"],
                        "unit": c["unit"],
                        "passed": c["passed"],
                    }
                )
    return pd.DataFrame(
        rows,
        columns=["actuator", "check", "subject", "value", "limit", "margin", "unit", "passed"],
    )


def task_table(result: DesignResult) -> pd.DataFrame | None:
    """Over a duty cycle, one row per design × task: weight, losses, feasibility; None
    for one task."""
    import pandas as pd

    rows = []
    for d in result.to_dict()["designs"]:
        for t in d.get("tasks", []):
            rows.append(
                {
                    "actuator": d["actuator"],
                    "task": t["source"],
                    "weight": t["weight"],
                    "steady_total_J": t["energy"]["steady"]["total_J"],
                    "full_total_J": t["energy"]["full"]["total_J"],
                    "rms_error_steady_rad": t["rms_error_rad"]["steady"],
                    "feasible": t["feasible"],
                    "violations": "; ".join(t["violations"]),
                }
            )
    return pd.DataFrame(rows) if rows else None


def _energy_figure(result: DesignResult):
    from jointlab.plotting import _pyplot

    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(7, 3.5))
    labels, heat, friction = [], [], []
    for d in result.designs:
        e = d.energy("steady")
        if e is None:
            continue
        labels.append(NAMES[d.actuator])
        heat.append(e["heat_J"])
        friction.append(e["friction_J"])
    ax.bar(labels, heat, label="heat")
    ax.bar(labels, friction, bottom=heat, label="friction")
    ax.set_ylabel("loss over the steady window [J]")
    ax.legend()
    fig.tight_layout()
    return fig


def _figures(result: DesignResult) -> dict[str, tuple[Callable[[], Any], str]]:
    from jointlab import plotting

    figs: dict[str, tuple[Callable[[], Any], str]] = {
        "energy.png": (lambda: _energy_figure(result), "Losses of the designs, steady window"),
        "position_alpha_sweep.png": (
            lambda: plotting.plot_position_sweep(
                result.sweeps["position_alpha"], result.position_alpha
            ),
            "Position α sweep on the DD arm (as Fig. 3.2)",
        ),
        "qdd_cost_maps.png": (
            lambda: plotting.plot_cost_maps(result.qdd_selection),
            "QDD scaled costs (as Fig. 4.1)",
        ),
        "sea_cost_maps.png": (
            lambda: plotting.plot_cost_maps(result.sea_selection),
            "SEA scaled costs (as Fig. 4.5)",
        ),
    }
    if result.sweeps["torque_alpha"] is not None:
        figs["torque_alpha_sweep.png"] = (
            lambda: plotting.plot_torque_sweep(result.sweeps["torque_alpha"], result.torque_alpha),
            "SEA torque α re-tune, link locked (as Fig. 4.7)",
        )
    several = result.duty is not None and len(result.duty.tasks) > 1
    on = f"the first task, {result.task.source}" if several else "the task"
    for d in result.designs:
        if d.result is not None:
            figs[f"run_{d.actuator}.png"] = (
                d.result.plot,
                f"{NAMES[d.actuator]}: closed loop on {on} (as Fig. 5.1, 5.2)",
            )
            figs[f"feasibility_{d.actuator}.png"] = (
                partial(plotting.plot_feasibility, d.result, title=NAMES[d.actuator]),
                f"{NAMES[d.actuator]}: motor torque and speed against their limits"
                + (f" on {on}" if several else "")
                + " (as Fig. 4.2)",
            )
    return figs


def _tables(result: DesignResult) -> dict[str, pd.DataFrame]:
    tables = {
        "designs": designs_table(result),
        "margins": margins_table(result),
        "dd_candidates": result.sweeps["dd"],
        "position_alpha_sweep": result.sweeps["position_alpha"],
        "qdd_ranking": result.qdd_selection.table,
        "sea_ranking": result.sea_selection.table,
    }
    for key in ("torque_alpha", "cutoff"):
        if result.sweeps[key] is not None:
            tables[f"{key}_sweep"] = result.sweeps[key]
    per_task = task_table(result)
    if per_task is not None:
        tables["designs_per_task"] = per_task
    return tables


def _html_table(frame: pd.DataFrame, rows: int | None = None) -> str:
    shown = frame if rows is None else frame.head(rows)
    return wide(shown.to_html(index=False, float_format=lambda v: f"{v:.4g}", na_rep=""))


def summary_html(result: DesignResult) -> str:
    """The summary block: recommendation, energy against DD, every margin, why not the rest."""
    data = result.to_dict()
    rec = data["recommended"]["actuator"]
    out = []
    if rec is None:
        out.append("<p><b>No design is feasible.</b></p>")
    else:
        d = next(x for x in data["designs"] if x["actuator"] == rec)
        parts = ", ".join(f"{k} {v}" for k, v in d["parts"].items())
        out.append(
            f"<p><b>Recommended: {NAMES[rec]}</b> ({html.escape(parts)}; "
            f"{d['mass_kg']:.3g} kg).</p>"
        )
    out.append(f"<p>{html.escape(data['recommended']['why'])}</p>")
    out.append(f"<p>{tasks_text(data)}</p>")
    dd = data["designs"][0].get("energy")
    rows = [
        "<table><tr><th>design</th><th>steady loss [J]</th><th>vs DD</th><th>full-run loss "
        "[J]</th><th>feasible</th><th>smallest margin</th></tr>"
    ]
    for d in data["designs"]:
        name = NAMES[d["actuator"]]
        if "energy" not in d:
            rows.append(
                f"<tr class='bad'><td>{name}</td><td colspan='5'>"
                f"{html.escape(d['reason'])}</td></tr>"
            )
            continue
        steady = d["energy"]["steady"]["total_J"]
        versus = f"{100 * (steady / dd['steady']['total_J'] - 1):+.1f} %" if dd else ""
        ran = [(k, m) for k, m in d["margins"].items() if m["margin"] is not None]
        tight = min(ran, key=lambda km: km[1]["margin"]) if ran else None
        tight_text = f"{tight[0]} {tight[1]['margin']:.3g} {tight[1]['unit']}" if tight else ""
        cls = "ok" if d["feasible"] else "bad"
        rows.append(
            f"<tr class='{cls}'><td>{name}</td><td>{steady:.4g}</td><td>{versus}</td>"
            f"<td>{d['energy']['full']['total_J']:.4g}</td><td>{d['feasible']}</td>"
            f"<td>{html.escape(tight_text)}</td></tr>"
        )
    rows.append("</table>")
    out.append(wide("".join(rows)))
    margins = ["<p>Every feasibility margin (limit − value; positive is within):</p><ul>"]
    for d in data["designs"]:
        if "margins" not in d:
            continue
        items = ", ".join(
            f"{k} {m['margin']:.3g} {m['unit']}"
            for k, m in d["margins"].items()
            if m["margin"] is not None
        )
        margins.append(f"<li><b>{NAMES[d['actuator']]}</b>: {html.escape(items)}</li>")
    margins.append("</ul>")
    out.append("".join(margins))
    return "".join(out)


def tasks_text(data: dict[str, Any]) -> str:
    """One sentence (HTML) naming the task, or the duty cycle's tasks and weights."""
    tasks = data.get("tasks") or [{**data["task"], "weight": 1.0}]
    if len(tasks) == 1:
        return f"Task: {html.escape(str(tasks[0]['source']))}."
    items = ", ".join(
        f"{html.escape(str(t['source']))} (weight {100 * t['weight']:.3g} %)" for t in tasks
    )
    return (
        f"Duty cycle of {len(tasks)} tasks: {items}; energies are the weighted sums over the "
        "tasks, a design is feasible only if feasible on every task, each margin is the "
        "worst over the tasks."
    )


def _task_html(task: dict[str, Any]) -> str:
    return (
        f"<p>Task {html.escape(task['source'])}: {task['samples']} samples over "
        f"{task['duration_s']:g} s, bandwidth {task['bandwidth_Hz']:.3g} Hz, "
        f"{'periodic' if task['periodic'] else 'not periodic'}"
        + (f", weight {task['weight']:.3g}" if "weight" in task else "")
        + ".</p>"
    )


def _sections(result: DesignResult, images: dict[str, tuple[Path, str]]) -> list:
    import pandas as pd

    data = result.to_dict()
    tables = _tables(result)

    def img(name: str) -> str:
        return _img(*images[name]) if name in images else ""

    settings = "".join(
        f"<tr><td>{html.escape(str(k))}</td><td>{html.escape(json.dumps(json_ready(v)))}</td></tr>"
        for k, v in data["settings"].items()
    )
    tasks = data["tasks"] if len(data.get("tasks", ())) > 1 else [data["task"]]
    s = [
        (
            2,
            "The task and the arm" if len(tasks) == 1 else "The tasks and the arm",
            "".join(_task_html(t) for t in tasks) + _html_table(pd.DataFrame([data["robot"]])),
        ),
        (
            2,
            "The designs",
            _html_table(tables["designs"])
            + (
                "<p>On each task of the duty cycle (designs_per_task.csv):</p>"
                + _html_table(tables["designs_per_task"])
                if "designs_per_task" in tables
                else ""
            )
            + img("energy.png"),
        ),
        (2, "Feasibility margins", _html_table(tables["margins"])),
        (
            2,
            "Step 1: DD baseline and position gains",
            _html_table(tables["dd_candidates"]) + f"<p>α = {result.position_alpha:g} "
            f"({html.escape(data['settings']['position_alpha_rule'])}).</p>"
            + img("position_alpha_sweep.png"),
        ),
        (
            2,
            "Step 2: QDD selection (E1–E3)",
            f"<p>The best {TOP_ROWS} of {len(tables['qdd_ranking'])} (qdd_ranking.csv).</p>"
            + _html_table(tables["qdd_ranking"], TOP_ROWS)
            + img("qdd_cost_maps.png"),
        ),
        (
            2,
            "Step 3: SEA selection (Fig. 4.4) and α re-tune",
            f"<p>The best {TOP_ROWS} of {len(tables['sea_ranking'])} (sea_ranking.csv).</p>"
            + _html_table(tables["sea_ranking"], TOP_ROWS)
            + img("sea_cost_maps.png")
            + f"<p>Torque α = {result.torque_alpha} "
            f"({html.escape(data['settings']['torque_alpha_rule'])}).</p>"
            + img("torque_alpha_sweep.png"),
        ),
        (
            2,
            "Step 4: the redundant joint's cutoff",
            f"<p>{html.escape(data['settings']['cutoff_rule'])}; SEA bandwidth "
            f"{data['settings']['sea_bandwidth_Hz']} Hz; chosen {result.cutoff_hz} Hz.</p>"
            + (_html_table(tables["cutoff_sweep"]) if "cutoff_sweep" in tables else ""),
        ),
        (2, "Step 5: closed-loop runs on the task", ""),
    ]
    for d in result.designs:
        if d.result is not None:
            s.append(
                (
                    3,
                    NAMES[d.actuator],
                    img(f"run_{d.actuator}.png") + img(f"feasibility_{d.actuator}.png"),
                )
            )
    s.append((2, "Settings", wide(f"<table>{settings}</table>")))
    return s


def write_design_report(result: DesignResult, out: Path | str) -> Path:
    """Write the design report into `out` (new, empty, or an earlier jointlab report).

    Files: ``design.json``, ``designs.csv``, ``margins.csv`` (over a duty cycle also
    ``designs_per_task.csv``), the tables behind each step
    (``*_ranking.csv``, ``*_sweep.csv``, ``dd_candidates.csv``), figures (``*.png``) and
    a self-contained ``index.html``.  Returns the resolved folder.
    """
    from jointlab.plotting import FigureWriter

    out = check_report_folder(out)
    payload = json.dumps(json_ready(result.to_dict()), indent=2, allow_nan=False)
    tables = _tables(result)
    figures = _figures(result)
    tmp = make_build_folder(out)
    try:
        (tmp / "design.json").write_text(payload + "\n", "utf-8")
        for name, frame in tables.items():
            frame.to_csv(tmp / f"{name}.csv", index=False)
        images = {}
        with FigureWriter() as figures_out:
            for name, (draw, caption) in figures.items():
                figures_out.save(draw(), tmp / name)
                images[name] = (tmp / name, caption)
        more = len(result.duty.tasks) - 1 if result.duty is not None else 0
        title = f"jointlab design: {Path(result.task.source).name}" + (
            f" + {more} more task{'s' if more > 1 else ''}" if more else ""
        )
        text = page(title, summary_html(result), _sections(result, images))
        (tmp / "index.html").write_text(text, "utf-8")
        publish_report_folder(tmp, out)
    except BaseException:
        remove_build_folder(tmp)
        raise
    return out
