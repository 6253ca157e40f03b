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
