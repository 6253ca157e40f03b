"""Figures.  Numerics never import this module; matplotlib is imported lazily here."""

from __future__ import annotations

from typing import Any

import numpy as np

from jointlab.constants import JOINT_NAMES


def _pyplot():
    import matplotlib

    if matplotlib.get_backend().lower() not in (
        "agg",
        "module://matplotlib_inline.backend_inline",
    ):
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def plot_simulation(result, ax=None):
    """Tracking, joint torque, loss power, and for an SEA the torque distribution.

    Thesis Fig. 5.1, 5.2; with an SEA also Fig. 5.13 (the SEA's demand against its
    spring torque, and for the redundant joint the QDD's share).

    Parameters
    ----------
    result : SimulationResult
        A result with recorded series.
    ax : sequence of three matplotlib Axes, optional
        Where to draw; a new figure is made when omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    frame = result.to_pandas()
    distribution = "sea_demand" in frame
    if ax is None:
        rows = 4 if distribution else 3
        fig, ax = plt.subplots(rows, 1, figsize=(8, 2.7 * rows), sharex=True)
    else:
        fig = ax[0].figure
    t = frame["t"]
    ax[0].plot(t, frame["reference"], "k--", label="reference q*")
    ax[0].plot(t, frame["q"], label="q")
    ax[0].set_ylabel("angle [rad]")
    ax[0].legend(loc="upper right")
    ax[1].plot(t, frame["demand"], "k--", label="demand τ*")
    ax[1].plot(t, frame["joint_torque"], label="joint torque")
    ax[1].set_ylabel("torque [N·m]")
    ax[1].legend(loc="upper right")
    power = result.power(window_s=0.05)
    for column in power.columns[1:]:
        ax[2].plot(power["t"], power[column], label=column.replace("_W", ""))
    ax[2].set_ylabel("power [W] (50-ms moving average)")
    ax[2].legend(loc="upper right")
    if distribution and len(ax) > 3:
        ax[3].plot(t, frame["sea_demand"], "k--", label="SEA demand τ*_s")
        ax[3].plot(t, frame["spring_torque"], label="SEA spring torque τ_e")
        if "qdd_torque" in frame:
            ratio = result.case.joints[0].actuator.rigid.ratio
            ax[3].plot(t, ratio * frame["qdd_torque"], label="QDD n τ_q")
        ax[3].set_ylabel("torque [N·m]")
        ax[3].legend(loc="upper right")
    ax[-1].set_xlabel("time [s]")
    fig.tight_layout()
    return fig


FIGURE_FORMATS = ("png", "pdf", "svg")
"""File suffixes a figure may be saved under; the format follows the suffix."""


def _figure_format(path) -> str:
    """The format a figure's path names by its suffix; a ValueError for any other."""
    from pathlib import Path

    path = Path(path)
    fmt = path.suffix.lower().lstrip(".") or "png"
    if fmt not in FIGURE_FORMATS:
        raise ValueError(
            f"cannot save a figure as {path.name!r}: the suffix must be one of "
            + ", ".join(f".{f}" for f in FIGURE_FORMATS)
        )
    return fmt


def save_figure(fig, path) -> None:
    """Save a figure in the format its suffix names (PNG, PDF or SVG), then close it.

    Written through :func:`jointlab.files.atomic_write`: never half-written, a special
    file is written in place and a symlink is followed.
    """
    from jointlab.files import atomic_write

    try:
        fmt = _figure_format(path)
        atomic_write(path, lambda target: fig.savefig(target, dpi=110, format=fmt))
    finally:
        _pyplot().close(fig)


def _save_pickled(blob: bytes, path: str) -> None:
    """The background process's half of :class:`FigureWriter`: unpickle, then save."""
    import pickle

    _pyplot()
    save_figure(pickle.loads(blob), path)


class FigureWriter:
    """Saves figures as :func:`save_figure` does, rendering them in a background process.

    Rendering a report's PNGs is single-threaded matplotlib work, about a third of
    `jointlab reproduce`; this lets it run on another core while the caller computes the
    next experiment.  Each figure is pickled (matplotlib's own figure pickling) and
    handed to one worker process, which unpickles and saves it; the pixels are those of
    a figure saved in process.  The worker is forked (Linux only; elsewhere every figure
    is saved in process): a spawned one would re-run a caller's script that lacks an
    ``if __name__ == "__main__":`` guard.  It is forked at the first figure, and only if
    this process then runs one thread (a fork copies only the calling thread, and a lock
    another one holds stays held in the child); else every figure is saved in process.
    A figure that cannot be pickled is saved in process instead; if the worker dies, the
    figure it was writing is an error (a RuntimeError naming it), and the later ones are
    saved in process.  Use it as a context manager: leaving the block normally waits for
    every figure and raises the first error; leaving it by an exception cancels the
    figures not yet started and waits for the one being written, so that nothing is
    written after the block.

    Parameters
    ----------
    background : bool, optional
        Render in a background process (on Linux).  Default: where this process may use
        more than one core.
    pending : int
        Figures handed over but not yet saved, at most; :meth:`save` waits for the
        oldest beyond that (each holds its pickled figure, tens of MB for the leg's).
    """

    def __init__(self, background: bool | None = None, pending: int = 4):
        import os
        import sys

        if background is None:
            cores = (
                len(os.sched_getaffinity(0))
                if hasattr(os, "sched_getaffinity")
                else os.cpu_count() or 1
            )
            background = cores > 1
        self._background = bool(background) and sys.platform.startswith("linux")
        self._limit = max(1, int(pending))
        self._pool: Any = None  # a concurrent.futures.ProcessPoolExecutor once started
        self._pending: list[tuple[Any, str]] = []  # (future, path), oldest first

    @property
    def background(self) -> bool:
        """Whether the next picklable figure goes to the background process."""
        return self._background

    def save(self, fig, path) -> None:
        """Save `fig` under `path` (its suffix picks the format) and close it."""
        import pickle

        _figure_format(path)
        blob = None
        if self._background:
            try:
                blob = pickle.dumps(fig, protocol=pickle.HIGHEST_PROTOCOL)
            except (pickle.PicklingError, AttributeError, TypeError):
                blob = None
        if blob is None:
            save_figure(fig, path)
            return
        _pyplot().close(fig)
        future = self._submit(blob, str(path))
        if future is None:
            _save_pickled(blob, str(path))
            return
        self._pending.append((future, str(path)))
        while len(self._pending) > self._limit:
            self._finish(self._pending.pop(0))

    def wait(self) -> None:
        """Wait until every figure handed over is saved; raises the first error."""
        while self._pending:
            self._finish(self._pending.pop(0))

    def close(self, cancel: bool = False) -> None:
        """Stop the worker; with `cancel`, drop the figures it has not started."""
        try:
            if not cancel:
                self.wait()
        finally:
            if self._pool is not None:
                self._pool.shutdown(wait=True, cancel_futures=cancel)
                self._pool = None
            self._pending = []

    def __enter__(self) -> FigureWriter:
        return self

    def __exit__(self, kind, error, trace) -> None:
        self.close(cancel=kind is not None)

    def _submit(self, blob: bytes, path: str):
        from concurrent.futures.process import BrokenProcessPool

        try:
            if self._pool is None:
                import multiprocessing
                import threading
                from concurrent.futures import ProcessPoolExecutor

                if threading.active_count() > 1:
                    # a fork copies one thread: a lock another thread holds stays held
                    # in the child, which may then deadlock
                    self._background = False
                    return None

                self._pool = ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork"))
            return self._pool.submit(_save_pickled, blob, path)
        except (BrokenProcessPool, RuntimeError, OSError):
            self._background = False
            return None

    def _finish(self, item) -> None:
        from concurrent.futures.process import BrokenProcessPool

        future, path = item
        try:
            future.result()
        except BrokenProcessPool as error:
            self._background = False
            raise RuntimeError(
                f"the process writing the figures stopped while writing {path}"
            ) from error


def _grid(table, rows, cols, value):
    pivot = table.pivot_table(index=rows, columns=cols, values=value, aggfunc="first")
    return pivot.sort_index().sort_index(axis=1)


def plot_cost_maps(selection, motor_id=None, ax=None):
    """Colormaps of the scaled costs W_i E_i and the total (Fig. 4.1, 4.5).

    QDD: motor × gearhead.  SEA: gear ratio × stiffness for one motor (default: the
    chosen one's).
    """
    plt = _pyplot()
    table = selection.table.copy()
    names = [n for n, _, _ in selection.cost_names]
    panels = [f"W{n[1:]}{n}" for n in names] + ["total"]
    if selection.kind == "qdd":
        rows, cols, title = "motor_id", "gearhead_id", "QDD"
    else:
        if motor_id is None:
            motor_id = (selection.chosen or selection.table.iloc[0])["motor_id"]
        table = table[table["motor_id"] == motor_id]
        rows, cols, title = "gear_ratio", "stiffness_Nm_rad", f"SEA, motor {motor_id}"
    if ax is None:
        fig, ax = plt.subplots(1, len(panels), figsize=(4.2 * len(panels), 4), squeeze=False)
        ax = ax[0]
    fig = ax[0].figure
    for axis, column in zip(ax, panels, strict=False):
        grid = _grid(table, rows, cols, column).astype(float)
        image = axis.imshow(grid.to_numpy(), origin="lower", aspect="auto", cmap="viridis")
        axis.set_xticks(range(grid.shape[1]), [str(c) for c in grid.columns], rotation=90)
        axis.set_yticks(range(grid.shape[0]), [str(r) for r in grid.index])
        axis.set_xlabel(cols)
        axis.set_ylabel(rows)
        axis.set_title(column)
        fig.colorbar(image, ax=axis)
    fig.suptitle(f"Scaled costs, {title}")
    fig.tight_layout()
    return fig


def plot_total_by_motor(selection, ax=None):
    """Total cost over gear ratio × stiffness, one panel per motor (Fig. 4.8)."""
    plt = _pyplot()
    motors = list(dict.fromkeys(selection.table.sort_values("motor_id")["motor_id"]))
    cols = min(4, len(motors))
    rows = -(-len(motors) // cols)
    if ax is None:
        fig, ax = plt.subplots(rows, cols, figsize=(4 * cols, 3.5 * rows), squeeze=False)
        ax = ax.ravel()
    fig = ax[0].figure
    values = selection.table["total"].astype(float)
    vmin, vmax = values.min(), values.max()
    for axis, motor in zip(ax, motors, strict=False):
        grid = _grid(
            selection.table[selection.table["motor_id"] == motor],
            "gear_ratio",
            "stiffness_Nm_rad",
            "total",
        ).astype(float)
        image = axis.imshow(
            grid.to_numpy(), origin="lower", aspect="auto", cmap="viridis", vmin=vmin, vmax=vmax
        )
        axis.set_title(motor)
        axis.set_xticks(range(grid.shape[1]), [f"{c:g}" for c in grid.columns], rotation=90)
        axis.set_yticks(range(grid.shape[0]), [f"{r:g}" for r in grid.index])
    fig.colorbar(image, ax=list(ax))
    fig.suptitle("Total cost by motor (gear ratio × stiffness)")
    return fig


def plot_feasibility(result, ax=None, title=""):
    """Motor torque and speed against stall torque and no-load speed (Fig. 4.2, 4.3, 4.6)."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    fig = ax[0].figure
    frame = result.to_pandas()
    t = frame["t"]
    start = result.batch.options.steady_index * result.batch.options.output_step
    for m, (name, drive) in enumerate(result.case.motors):
        for axis, key, limit, unit in (
            (ax[0], "torque", drive.motor.stall_torque, "N·m"),
            (ax[1], "speed", drive.motor.no_load_speed, "rad/s"),
        ):
            (line,) = axis.plot(t, frame[f"{name}_{key}"], label=f"{name} {key}")
            axis.axhline(limit, color=line.get_color(), ls="--", lw=0.8)
            axis.axhline(-limit, color=line.get_color(), ls="--", lw=0.8)
            axis.set_ylabel(f"motor {key} [{unit}]")
            axis.set_ylim(-1.6 * limit, 1.6 * limit) if m == 0 else None
    for axis in ax:
        axis.axvspan(0, start, color="0.9", label="outside the steady window")
        axis.set_xlabel("time [s]")
        axis.legend(loc="upper right", fontsize=8)
    fig.suptitle(title or "Feasibility: dashed lines are the limits")
    fig.tight_layout()
    return fig


def plot_position_sweep(sweep, chosen=None, ax=None):
    """RMS error and phase lag against α of the position loop (Fig. 3.2)."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    fig = ax[0].figure
    ax[0].plot(sweep["alpha"], sweep["rms_error_rad"], ".-")
    ax[0].set_ylabel("RMS error [rad]")
    ax[1].plot(sweep["alpha"], 1e3 * sweep["phase_lag_s"], ".-")
    ax[1].set_ylabel("phase lag [ms]")
    for axis in ax:
        axis.set_xlabel("α")
        if chosen is not None:
            axis.axvline(chosen, color="k", ls=":", label=f"α = {chosen:g}")
            axis.legend()
    fig.tight_layout()
    return fig


def plot_torque_sweep(sweep, chosen=None, ax=None):
    """RMS torque-tracking error against α for each gearhead × spring (Fig. 3.4, 4.7)."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(7, 4.5))
    fig = ax.figure
    for (ratio, k), part in sweep.groupby(["gear_ratio", "stiffness_Nm_rad"]):
        ax.semilogy(part["alpha"], part["rms_torque_error_Nm"], label=f"n = {ratio:g}, k = {k:g}")
    if chosen is not None:
        ax.axvline(chosen, color="k", ls=":", label=f"α = {chosen:g}")
    ax.set_xlabel("α")
    ax.set_ylabel("RMS torque error [N·m] (link locked)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_frequency_response(response, bandwidth_hz=None, ax=None):
    """Analytic and simulated gain and phase of the SEA torque loop (beside Fig. 5.4)."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    fig = ax[0].figure
    f = response["frequency_Hz"]
    ax[0].semilogx(f, 20 * np.log10(response["analytic_gain"]), label="analytic (linear model)")
    ax[0].semilogx(f, 20 * np.log10(response["simulated_gain"]), "o", ms=3, label="simulated")
    ax[0].axhline(-3, color="0.6", ls=":")
    if bandwidth_hz is not None:
        ax[0].axvline(bandwidth_hz, color="k", ls=":", label=f"-3 dB at {bandwidth_hz:.1f} Hz")
    ax[0].set_ylabel("|τ_e / τ*| [dB]")
    ax[0].legend(fontsize=8)
    ax[1].semilogx(f, np.degrees(response["analytic_phase_rad"]))
    ax[1].semilogx(f, np.degrees(response["simulated_phase_rad"]), "o", ms=3)
    ax[1].set_ylabel("phase [deg]")
    ax[1].set_xlabel("frequency [Hz]")
    fig.tight_layout()
    return fig


def plot_chirp_tracking(chirp_result, index=0, labels=None, ax=None):
    """Demand and delivered torque over a chirp, and the error by frequency (Fig. 5.4-5.6)."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(2, 1, figsize=(9, 6))
    fig = ax[0].figure
    r = chirp_result.result
    t = r.time
    ax[0].plot(t, r.series["demand"][index, :, 0], "k", lw=0.5, label="demand τ*")
    key = "spring_torque" if "spring_torque" in r.series else "joint_torque"
    ax[0].plot(t, r.series[key][index, :, 0], lw=0.5, label=key.replace("_", " "))
    if "sea_demand" in r.series and "spring_torque" in r.series and r.series["sea_demand"].size:
        ax[0].plot(t, r.series["sea_demand"][index, :, 0], lw=0.5, label="SEA demand τ*_s")
    ax[0].set_xlabel("time [s]")
    ax[0].set_ylabel("torque [N·m]")
    ax[0].legend(fontsize=8, loc="upper left")
    table = chirp_result.table
    mid = np.sqrt(table["f_low_Hz"] * table["f_high_Hz"])
    cols = [c for c in table.columns if c.startswith("case")]
    for i, col in enumerate(cols):
        label = labels[i] if labels else col
        ax[1].loglog(mid, table[col], label=label)
    ax[1].set_xlabel("instantaneous frequency [Hz]")
    ax[1].set_ylabel("RMS error / amplitude [-]")
    ax[1].legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_cutoff_sweep(cutoffs, errors, ax=None):
    """RMS torque error of the redundant joint against the cutoff (Fig. 5.5, left)."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(figsize=(6, 4))
    fig = ax.figure
    ax.plot(cutoffs, 100 * np.asarray(errors), "o-")
    ax.set_xlabel("cutoff frequency [Hz]")
    ax.set_ylabel("RMS error [% of amplitude]")
    fig.tight_layout()
    return fig


def _percent(value):
    """A contour label: a fraction as a whole percentage (a module-level function, so
    that the figure can be pickled)."""
    return f"{100 * value:.0f} %"


def plot_torque_map(torque_map, levels=(0.05, 0.11), ax=None):
    """Normalised torque error over frequency × amplitude, one panel per cutoff (Fig. 5.12)."""
    plt = _pyplot()
    cutoffs = torque_map.cutoffs
    cols = min(3, len(cutoffs))
    rows = -(-len(cutoffs) // cols)
    if ax is None:
        fig, ax = plt.subplots(
            rows, cols, figsize=(4.5 * cols, 3.8 * rows), squeeze=False, layout="constrained"
        )
        ax = ax.ravel()
    fig = ax[0].figure
    f, a = np.meshgrid(torque_map.frequencies, torque_map.amplitudes)
    top = max(0.3, float(np.nanmax(torque_map.error)))
    for axis, cutoff, err in zip(ax, cutoffs, torque_map.error, strict=False):
        image = axis.contourf(
            f, a, 100 * err, levels=np.linspace(0, 100 * top, 21), cmap="viridis"
        )
        lines = axis.contour(f, a, err, levels=list(levels), colors=["w", "y"])
        axis.clabel(lines, fmt=_percent, fontsize=7)
        axis.set_xscale("log")
        axis.set_title(f"cutoff {cutoff:g} Hz")
        axis.set_xlabel("input frequency [Hz]")
        axis.set_ylabel("amplitude [N·m]")
    fig.colorbar(image, ax=list(ax), label="RMS error [% of amplitude]")
    return fig


def plot_load_comparison(results, ax=None):
    """QDD motor torque alone and in the redundant joint under a load (Fig. 5.10, 5.11)."""
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
    fig = ax[0].figure
    for kind, res in results.items():
        frame = res.to_pandas()
        if "qdd_torque" in frame:
            (line,) = ax[0].plot(frame["t"], frame["qdd_torque"], label=f"QDD in {kind}")
        power = res.power(window_s=0.05)
        total = sum(power[c] for c in power.columns[1:])
        ax[1].plot(power["t"], total, label=kind)
    stall = next(iter(results.values())).case.joints[0].actuator.rigid.motor.stall_torque
    for sign in (1, -1):
        ax[0].axhline(sign * stall, color="k", ls="--", lw=0.8)
    ax[0].set_ylim(-3 * stall, 3 * stall)
    ax[0].set_ylabel("QDD motor torque [N·m]")
    ax[1].set_ylabel("loss power [W] (50-ms average)")
    for axis in ax:
        axis.set_xlabel("time [s]")
        axis.legend(fontsize=8)
    fig.tight_layout()
    return fig


def plot_leg(result, ax=None):
    """Tracking, joint torques, torque distribution and loss power per joint of the leg
    (Fig. 3.7, 6.2, 6.3, 6.4)."""
    plt = _pyplot()
    b, i = result.batch, result.index
    s = {k: v[i] for k, v in b.series.items()}
    names = JOINT_NAMES
    rows = 4 if "sea_demand" in s else 3
    if ax is None:
        fig, ax = plt.subplots(rows, 3, figsize=(13, 2.6 * rows), sharex=True, squeeze=False)
    fig = ax[0][0].figure
    t = b.time
    power = result.power(window_s=0.05)
    for j, name in enumerate(names):
        ax[0][j].plot(t, s["reference"][:, j], "k--", label="q*")
        ax[0][j].plot(t, s["q"][:, j], label="q")
        ax[0][j].set_title(name)
        ax[1][j].plot(t, s["joint_torque"][:, j], label="joint torque")
        ax[1][j].plot(t, s["demand"][:, j], "k--", lw=0.8, label="demand τ*")
        row = 2
        if rows == 4:
            ax[2][j].plot(t, s["sea_demand"][:, j], "k--", label="SEA demand")
            ax[2][j].plot(t, s["spring_torque"][:, j], label="SEA spring torque")
            row = 3
        for column in power.columns[1:]:
            if column.split("_")[0].endswith(str(j + 1)):
                ax[row][j].plot(power["t"], power[column], label=column.replace("_W", ""))
        for r in range(rows):
            ax[r][j].legend(fontsize=7, loc="upper right")
        ax[-1][j].set_xlabel("time [s]")
    ax[0][0].set_ylabel("angle [rad]")
    ax[1][0].set_ylabel("torque [N·m]")
    if rows == 4:
        ax[2][0].set_ylabel("torque [N·m]")
    ax[-1][0].set_ylabel("power [W]")
    fig.tight_layout()
    return fig


def plot_codesign_front(result, ax=None):
    """The co-design front: energy against tracking error coloured by mass, and the two
    projections on mass; every feasible design evaluated in grey, the thesis design as a
    red star (thesis Sec. 7.3, future work 2).

    Parameters
    ----------
    result : CodesignResult
        From :func:`jointlab.codesign`.
    ax : matplotlib Axes or sequence of three Axes, optional
        One Axes draws only energy against error; three draw all panels.  A new figure
        with three panels is made when omitted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(1, 3, figsize=(15, 4.4), layout="constrained")
    axes = list(ax) if isinstance(ax, list | tuple | np.ndarray) else [ax]
    fig = axes[0].figure
    front, archive, thesis = result.front, result.archive, result.thesis
    feasible = archive[archive["feasible"]]
    names = ("energy_J", "rms_error_rad", "mass_kg")
    labels = {
        "energy_J": "energy loss, steady window [J]",
        "rms_error_rad": f"RMS tracking error ({result.config.error_window}) [rad]",
        "mass_kg": "actuator mass [kg]",
    }
    pairs = [("rms_error_rad", "energy_J"), ("mass_kg", "energy_J"), ("mass_kg", "rms_error_rad")]

    def col(frame, name):
        return frame[name].to_numpy(dtype=float, na_value=np.nan)

    mass = col(front, "mass_kg")
    for axis, (x, y) in zip(axes, pairs, strict=False):
        axis.scatter(col(feasible, x), col(feasible, y), s=6, c="0.8", label="feasible, evaluated")
        image = axis.scatter(
            col(front, x), col(front, y), s=28, c=mass, cmap="viridis", label="front"
        )
        axis.scatter(
            [thesis[x]],
            [thesis[y]],
            marker="*",
            s=220,
            c="red",
            edgecolors="k",
            label="thesis design" + ("" if thesis["feasible"] else " (infeasible)"),
        )
        dominating = front[front["dominates_thesis"]]
        if len(dominating):
            axis.scatter(
                col(dominating, x),
                col(dominating, y),
                s=60,
                facecolors="none",
                edgecolors="red",
                label="dominates the thesis design",
            )
        axis.set_xlabel(labels[x])
        axis.set_ylabel(labels[y])
        axis.set_yscale("log")
    axes[0].set_xscale("log")
    axes[0].legend(fontsize=8)
    if len(front):
        fig.colorbar(image, ax=axes, label=labels[names[2]])
    fig.suptitle(
        f"Co-design front, {result.config.family}: {len(front)} of "
        f"{len(archive)} designs evaluated"
    )
    return fig


def plot_leg_tuning(sweeps, alphas, ax=None):
    """RMS error over α in each step of the leg's tuning, the chosen α marked
    (Fig. 3.6, 6.1).

    Parameters
    ----------
    sweeps : sequence of three DataFrames
        Per step (ankle, knee, hip): ``alpha`` and ``rms_error_rad`` [rad].
    alphas : sequence of three float
        The chosen α per joint.
    ax : sequence of three matplotlib Axes, optional

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    if ax is None:
        fig, ax = plt.subplots(1, 3, figsize=(12, 3.5))
    fig = ax[0].figure
    for axis, sweep, name, alpha in zip(ax, sweeps, JOINT_NAMES, alphas, strict=True):
        axis.plot(sweep["alpha"], sweep["rms_error_rad"], ".-")
        axis.axvline(alpha, color="k", ls=":", label=f"α = {alpha:g}")
        axis.set_yscale("log")
        axis.set_title(name)
        axis.set_xlabel("α")
        axis.legend()
    ax[0].set_ylabel("RMS error [rad]")
    fig.tight_layout()
    return fig


def plot_leg_selection(selection, ax=None, reference=None):
    """Loss per joint and in total: the one-design leg against the per-joint leg.

    Bars are heat + friction over the run from the closed-loop simulation
    (:class:`LegSelection`); `reference`'s figures (Table 6.2, passed by the caller) are
    added for the 13.5-s squat.  The
    per-joint axis is logarithmic because the hip's loss is orders below the others.

    Parameters
    ----------
    selection : LegSelection
        A simulated selection.
    ax : sequence of two matplotlib Axes, optional
    reference : mapping, optional
        Table 6.2's redundant leg (see :meth:`LegSelection.to_pandas`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    plt = _pyplot()
    table = selection.to_pandas(reference)
    if ax is None:
        fig, ax = plt.subplots(
            1, 2, figsize=(10, 4), gridspec_kw={"width_ratios": [3, 1]}, squeeze=True
        )
    fig = ax[0].figure
    labels = {
        "table_6_2": "thesis Table 6.2",
        "one_design": "one design (jointlab)",
        "per_joint": "per-joint design",
    }
    designs = [d for d in labels if d in set(table["design"])]
    width = 0.8 / max(len(designs), 1)
    for panel, joints in ((ax[0], list(JOINT_NAMES)), (ax[1], ["total"])):
        for k, design in enumerate(designs):
            rows = table[table["design"] == design].set_index("joint").loc[joints]
            x = np.arange(len(joints)) + (k - (len(designs) - 1) / 2) * width
            bars = panel.bar(x, rows["loss_J"].astype(float), width, label=labels[design])
            panel.bar_label(bars, fmt="%.3g", fontsize=7)
        panel.set_xticks(np.arange(len(joints)), joints)
    ax[0].set_yscale("log")
    ax[0].set_ylabel("heat + friction [J]")
    ax[0].set_title(f"loss per joint over {selection.profile.duration:g} s")
    ax[1].set_title("leg total")
    ax[0].legend(fontsize=8)
    fig.tight_layout()
    return fig
