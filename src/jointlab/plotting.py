"""Figures.  Numerics never import this module; matplotlib is imported lazily here."""

from __future__ import annotations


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
    """Tracking, joint torque and loss power of one simulation (thesis Fig. 5.1, 5.2).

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
    if ax is None:
        fig, ax = plt.subplots(3, 1, figsize=(8, 8), sharex=True)
    else:
        fig = ax[0].figure
    frame = result.to_pandas()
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
    ax[2].set_xlabel("time [s]")
    ax[2].legend(loc="upper right")
    fig.tight_layout()
    return fig


def save_figure(fig, path) -> None:
    """Save a figure as PNG through a temporary file, then close it."""
    import os
    import tempfile
    from pathlib import Path

    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".png", dir=path.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    finally:
        _pyplot().close(fig)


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
