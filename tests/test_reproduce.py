"""`jointlab reproduce`: a report that is whole or absent."""

import re

import pandas as pd
import pytest

import jointlab.report.reproduce as rep
from jointlab.cli import main
from jointlab.report.experiments import EXPERIMENTS, READINGS, Experiment


@pytest.mark.slow
def test_reproduce_chapter_3_writes_a_self_contained_report(tmp_path):
    out = tmp_path / "report"
    summary = rep.reproduce(out, only=["3"], quick=True)
    page = (out / "index.html").read_text()
    images = re.findall(r'<img alt="[^"]+" src="data:image/png;base64,', page)
    assert len(images) == len(list(out.glob("*.png"))) == 3  # every figure embedded
    frame = pd.read_csv(out / "comparison.csv")
    assert list(frame.columns) == [
        "table",
        "row",
        "column",
        "thesis",
        "jointlab",
        "relative_difference",
        "note",
        "reading",
    ]
    known = set(READINGS)
    assert all(set(r.split("; ")) <= known for r in frame["reading"])
    assert frame[["thesis", "jointlab", "relative_difference"]].notna().all().all()
    kp = frame[(frame["table"] == "Sec. 3.1") & (frame["column"] == "Kp")].iloc[0]
    assert kp["relative_difference"] < 1e-4
    assert summary["numbers"] == len(frame) and (out / "position_alpha_sweep.md").exists()
    # running again replaces the report in place
    rep.reproduce(out, only=["position-tuning"], quick=True)
    assert not (out / "torque_alpha_sweep.csv").exists()


def test_existing_folder_is_kept_unless_forced(tmp_path, capsys):
    precious = tmp_path / "data"
    precious.mkdir()
    (precious / "notes.txt").write_text("keep me")
    assert main(["reproduce", "--out", str(precious), "--only", "position-tuning"]) == 2
    assert "is not a jointlab report" in capsys.readouterr().err
    assert (precious / "notes.txt").read_text() == "keep me"


def test_an_interrupted_run_leaves_nothing(tmp_path, monkeypatch):
    def broken(quick):
        raise RuntimeError("interrupted")

    monkeypatch.setattr(
        rep, "EXPERIMENTS", (rep.EXPERIMENTS[0], Experiment("x", "3", "x", (), broken))
    )
    out = tmp_path / "report"
    with pytest.raises(RuntimeError, match="interrupted"):
        rep.reproduce(out, quick=True)
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_only_names_the_valid_choices(tmp_path):
    with pytest.raises(ValueError, match="valid: 3, 4, 5, 6"):
        rep.reproduce(tmp_path / "r", only=["9"])


@pytest.mark.slow
def test_report_renders_in_headless_chromium(tmp_path):
    """Every figure loads and no script fails; the screenshot is kept with the report
    (under ./jointlab-report-ci in CI, as an artefact)."""
    import os
    import shutil
    import subprocess
    from pathlib import Path

    browser = shutil.which("chromium")
    if browser is None:
        pytest.skip("Debian's chromium is not installed (.ci/run installs it)")
    ci = os.environ.get("CI") == "true"
    out = Path(__file__).resolve().parents[1] / "jointlab-report-ci" if ci else tmp_path / "r"
    rep.reproduce(out, only=["3"], quick=True, force=ci)
    flags = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp_path / 'profile'}",
    ]
    page = (out / "index.html").as_uri()
    dom = subprocess.run(
        [browser, *flags, "--dump-dom", page], capture_output=True, text=True, timeout=120
    ).stdout
    shot = out.with_name(f"{out.name}-screenshot.png")  # beside the report, not in it
    subprocess.run(
        [browser, *flags, "--window-size=1200,1600", f"--screenshot={shot}", page],
        capture_output=True,
        timeout=120,
    )
    figures = len(list(out.glob("*.png")))
    assert f'data-images="{figures}"' in dom  # every <img> complete with a width
    assert "data-errors" not in dom
    assert shot.read_bytes()[:4] == b"\x89PNG"
    assert scroll_width(browser, flags, page) <= 1280  # no sideways scrolling at 1280 px
    assert dom.index('id="summary"') < dom.index('class="toc"') < dom.index("<h2 id=")


def headless(tmp_path):
    """The chromium binary and its flags, or skip the test."""
    import shutil

    browser = shutil.which("chromium")
    if browser is None:
        pytest.skip("Debian's chromium is not installed (.ci/run installs it)")
    return browser, [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        f"--user-data-dir={tmp_path / 'profile'}",
    ]


def scroll_width(browser, flags, page, width=1280):
    """document.scrollingElement.scrollWidth of `page` in a `width`-px-wide window [px]."""
    import subprocess

    dom = subprocess.run(
        [browser, *flags, f"--window-size={width},1000", "--dump-dom", page],
        capture_output=True,
        text=True,
        timeout=120,
    ).stdout
    found = re.search(r'data-scroll-width="(\d+)"', dom)
    assert found, "the page did not record its width"
    return int(found.group(1))


def test_the_width_check_sees_a_page_too_wide(tmp_path):
    browser, flags = headless(tmp_path)
    page = tmp_path / "wide.html"
    page.write_text(
        "<html><body><div style='width:2000px'>x</div><script>document.body.dataset."
        "scrollWidth=String(document.scrollingElement.scrollWidth)</script></body></html>"
    )
    assert scroll_width(browser, flags, page.as_uri()) >= 2000


@pytest.mark.slow
def test_design_report_fits_1280_px_in_headless_chromium(tmp_path):
    """The design report: summary first, contents, every figure loads, no script error,
    no sideways scrolling in a 1280-px-wide window."""
    import subprocess

    import numpy as np

    import jointlab as jl
    from jointlab.design.joint import Candidates, design_joint
    from jointlab.report.design_report import write_design_report

    browser, flags = headless(tmp_path)
    t = np.arange(1001) / 1000
    task = jl.Task(t, jl.thesis.designs.thesis_reference().value(t), source="short.csv")
    cat = jl.thesis_catalog()
    parts = jl.Catalog(
        (cat.motor("M3.1-1"), cat.motor("M4.1-5"), cat.motor("M4.3-1")),
        (cat.gearhead("G4.1-3"), cat.gearhead("G4.4-1")),
        (cat.spring("S4.4-11"),),
    )
    result = design_joint(task, jl.Arm(), candidates=Candidates.from_catalog(parts, "test"))
    out = write_design_report(result, tmp_path / "design")
    page = (out / "index.html").as_uri()
    dom = subprocess.run(
        [browser, *flags, "--dump-dom", page], capture_output=True, text=True, timeout=120
    ).stdout
    assert f'data-images="{len(list(out.glob("*.png")))}"' in dom
    assert "data-errors" not in dom
    assert dom.index('id="summary"') < dom.index('class="toc"') < dom.index("<h2 id=")
    assert scroll_width(browser, flags, page) <= 1280


def test_a_named_only_appendix_runs_only_when_named(tmp_path, monkeypatch):
    from jointlab.report.experiments import Artifacts

    ran = []

    def experiment(key):
        def run(quick):
            ran.append(key)
            return Artifacts()

        return run

    monkeypatch.setattr(
        rep,
        "EXPERIMENTS",
        (
            Experiment("short", "3", "short", (), experiment("short")),
            Experiment("long", "7", "long", (), experiment("long"), named_only=True),
        ),
    )
    rep.reproduce(tmp_path / "a", quick=False)
    assert ran == ["short"]
    rep.reproduce(tmp_path / "b", only=["long"])
    assert ran == ["short", "long"]
    assert any(e.key == "maxon" and e.named_only for e in EXPERIMENTS)


@pytest.mark.slow
def test_figures_rendered_in_the_background_make_the_same_report(tmp_path, monkeypatch):
    import threading

    import matplotlib.image as mpimg
    import numpy as np

    from jointlab.plotting import FigureWriter

    used = []
    leave = FigureWriter.__exit__

    def record(self, *exc):
        used.append(self.background and self._pool is not None)
        return leave(self, *exc)

    monkeypatch.setattr(FigureWriter, "__exit__", record)
    # an earlier test may have left threads here (distributed's IO loops), which would
    # keep the writer from forking (tests/test_figure_writer.py tests that guard)
    monkeypatch.setattr(threading, "active_count", lambda: 1)
    apart = rep.reproduce(tmp_path / "in_process", only=["3"], quick=True, background=False)
    behind = rep.reproduce(tmp_path / "background", only=["3"], quick=True, background=True)
    assert used == [False, True]  # the second report's figures went to the worker
    assert {k: v for k, v in apart.items() if k not in ("out", "experiments")} == {
        k: v for k, v in behind.items() if k not in ("out", "experiments")
    }
    names = sorted(p.name for p in (tmp_path / "in_process").iterdir())
    assert names == sorted(p.name for p in (tmp_path / "background").iterdir())
    pngs = [n for n in names if n.endswith(".png")]
    assert len(pngs) == 3
    for name in names:
        a, b = tmp_path / "in_process" / name, tmp_path / "background" / name
        if name.endswith(".png"):
            assert np.array_equal(mpimg.imread(a), mpimg.imread(b)), name
        elif name.endswith((".csv", ".md")):
            assert a.read_bytes() == b.read_bytes(), name
