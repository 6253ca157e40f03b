"""Experiment layer: the 1-DOF actuator comparison of thesis Sec. 5.2 and 5.4."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from ._actuators import ActuatorKind
from ._catalog import Catalog
from ._control import PositionPD, TorqueDerivative
from ._references import Sinusoid
from ._results import SimulationResult
from ._robots import Arm
from ._simulate import SimOptions, simulate
from ._thesis import (
    CUTOFF_HZ,
    THESIS_ENERGY_4_5_S,
    TORQUE_ALPHA,
    thesis_case,
    thesis_position_pd,
    thesis_reference,
)

if TYPE_CHECKING:
    import pandas as pd

KINDS: tuple[ActuatorKind, ...] = ("dd", "qdd", "sea", "redundant")


def is_thesis_setting(
    arm: Arm, reference: Sinusoid, cutoff_hz: float, saturate: bool, options: SimOptions
) -> bool:
    """True when the arm comparison runs at the settings behind Tables 5.2 and 5.3."""
    return (
        arm == Arm()
        and reference == thesis_reference()
        and cutoff_hz == CUTOFF_HZ
        and not saturate
        and (options.duration, options.steady_from) == (5.0, 0.5)
        and (options.demand, options.locked_link) == ("position", False)
    )


def compare_arm(
    *,
    arm: Arm | None = None,
    reference: Sinusoid | None = None,
    cutoff_hz: float = CUTOFF_HZ,
    saturate: bool = False,
    options: SimOptions | None = None,
    catalog: Catalog | None = None,
    kinds: tuple[ActuatorKind, ...] = KINDS,
    position: PositionPD | None = None,
    torque_alpha: float = TORQUE_ALPHA,
    derivative: TorqueDerivative = "measured",
) -> tuple[pd.DataFrame, dict[str, SimulationResult]]:
    """DD, QDD, SEA and QDD+SEA on the same arm and reference (Tables 5.2, 5.3).

    Energies are over the steady window of ``options``.  Every actuator gets the same
    position gains (``position``, default the thesis's α = 17.1 design on the DD arm).
    At the thesis's settings the table also holds the thesis's printed values and
    jointlab's ratio to them.

    Returns
    -------
    (DataFrame, dict)
        One row per actuator, and the simulation result of each.
    """
    import pandas as pd

    arm = arm or Arm()
    reference = reference or thesis_reference()
    options = options or SimOptions()
    position = position or thesis_position_pd(catalog=catalog)
    results: dict[str, SimulationResult] = {
        kind: simulate(
            thesis_case(
                kind,
                arm=arm,
                reference=reference,
                cutoff_hz=cutoff_hz,
                saturate=saturate,
                catalog=catalog,
            ),
            options,
        )[0]
        for kind in kinds
    }
    with_thesis = is_thesis_setting(arm, reference, cutoff_hz, saturate, options) and (
        position == thesis_position_pd(catalog=catalog)
        and torque_alpha == TORQUE_ALPHA
        and derivative == "measured"
    )
    base = results["dd"].energy()["total_J"] if "dd" in results else math.nan
    rows = []
    for kind, res in results.items():
        e = res.energy("steady")
        row = {
            "actuator": kind,
            "status": res.status,
            "mass_kg": res.case.joints[0].actuator.mass,
            "heat_J": e["heat_J"],
            "friction_J": e["friction_J"],
            "total_J": e["total_J"],
            "reduction_vs_dd": 1.0 - e["total_J"] / base,
            "rms_error_rad": res.rms_error("full"),
            "phase_lag_ms": 1e3 * res.phase_lag,
            "feasible": bool(res.batch.feasible[0]),
        }
        if with_thesis:
            for key in ("heat_J", "friction_J", "total_J"):
                thesis = THESIS_ENERGY_4_5_S[kind][key]
                row[f"thesis_{key}"] = thesis
                row[f"ratio_{key[:-2]}"] = e[key] / thesis
        rows.append(row)
    return pd.DataFrame(rows), results
