"""Figures rendered in a background process (`jointlab.plotting.FigureWriter`)."""

from __future__ import annotations

import os
import threading
import time

import matplotlib.image as mpimg
import matplotlib.pyplot as plt
import numpy as np
import pytest

from jointlab.plotting import FigureWriter, _percent, save_figure


@pytest.fixture(autouse=True)
def _fork_despite_threads(request, monkeypatch):
    """Fork the worker even where an earlier test in this process left threads behind
    (distributed's IO loops live on after a Dask cluster closes), which would make the
    writer save in process; the thread guard itself has its own test."""
    if "other_threads" not in request.node.name:
        monkeypatch.setattr(threading, "active_count", lambda: 1)


def _figure(seed=0, formatter=None):
    """A dense line (a chirp-like 50,000 samples) and a labelled contour, as the report's."""
    rng = np.random.default_rng(seed)
    fig, ax = plt.subplots(1, 2, figsize=(8, 3))
    t = np.linspace(0, 10, 50_000)
    ax[0].plot(t, np.sin(2 * np.pi * t**2) + 0.05 * rng.standard_normal(t.size), lw=0.5)
    x, y = np.meshgrid(np.linspace(0, 1, 30), np.linspace(0, 1, 20))
    ax[1].contourf(x, y, x * y, levels=11)
    lines = ax[1].contour(x, y, x * y, levels=[0.2, 0.5], colors=["w", "y"])
    ax[1].clabel(lines, fmt=formatter or _percent, fontsize=7)
    fig.tight_layout()
    return fig


def _pixels(path):
    return mpimg.imread(path)


def test_the_background_process_writes_the_same_pixels(tmp_path):
    save_figure(_figure(), tmp_path / "direct.png")
    figures = [_figure(), _figure(seed=1)]
    with FigureWriter(background=True) as writer:
        writer.save(figures[0], tmp_path / "background.png")
        writer.save(figures[1], tmp_path / "other.pdf")
        assert writer.background
    assert np.array_equal(_pixels(tmp_path / "direct.png"), _pixels(tmp_path / "background.png"))
    assert (tmp_path / "other.pdf").read_bytes().startswith(b"%PDF")
    assert not any(plt.fignum_exists(fig.number) for fig in figures)  # closed here too


def test_a_figure_that_cannot_be_pickled_is_saved_in_process(tmp_path):
    save_figure(_figure(), tmp_path / "direct.png")
    with FigureWriter(background=True) as writer:
        writer.save(_figure(formatter=lambda v: f"{100 * v:.0f} %"), tmp_path / "local.png")
        assert writer.background
    assert np.array_equal(_pixels(tmp_path / "direct.png"), _pixels(tmp_path / "local.png"))


def test_a_bad_suffix_is_refused_before_anything_is_written(tmp_path):
    with FigureWriter(background=True) as writer, pytest.raises(ValueError, match=r"\.png"):
        writer.save(_figure(), tmp_path / "f.jpg")
    assert list(tmp_path.iterdir()) == []


class _SlowToLoad:
    """Unpickled, it takes half a second (a figure slow to render)."""

    def __reduce__(self):
        return (time.sleep, (0.5,))


def test_nothing_is_written_after_an_interrupted_block(tmp_path):
    figures = [_figure(seed=i) for i in range(6)]
    for fig in figures:
        fig.slow_to_load = _SlowToLoad()
    with pytest.raises(KeyboardInterrupt), FigureWriter(background=True, pending=10) as writer:
        for i, fig in enumerate(figures):
            writer.save(fig, tmp_path / f"f{i}.png")
        raise KeyboardInterrupt
    written = sorted(p.name for p in tmp_path.iterdir())
    time.sleep(1.5)
    assert sorted(p.name for p in tmp_path.iterdir()) == written
    # at most the figure being written and those already in the pool's call queue
    # (concurrent.futures queues one more than its workers); the rest were dropped
    assert len(written) <= 3


class _ExitOnLoad:
    """Unpickled, it ends the process that loads it (the worker dying mid-figure)."""

    def __reduce__(self):
        return (os._exit, (3,))


def test_a_dead_worker_is_an_error_that_names_the_figure(tmp_path):
    fig = _figure()
    fig.exit_on_load = _ExitOnLoad()
    with pytest.raises(RuntimeError, match="stopped while writing .*dies.png"):
        with FigureWriter(background=True) as writer:
            writer.save(fig, tmp_path / "dies.png")
    assert not (tmp_path / "dies.png").exists()
    assert not writer.background


def test_in_process_when_asked(tmp_path):
    with FigureWriter(background=False) as writer:
        writer.save(_figure(), tmp_path / "f.png")
        assert (tmp_path / "f.png").exists()


def test_a_process_running_other_threads_is_not_forked(tmp_path):
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        save_figure(_figure(), tmp_path / "direct.png")
        with FigureWriter(background=True) as writer:
            writer.save(_figure(), tmp_path / "f.png")
            assert not writer.background  # saved in process
    finally:
        release.set()
        other.join()
    assert np.array_equal(_pixels(tmp_path / "direct.png"), _pixels(tmp_path / "f.png"))
