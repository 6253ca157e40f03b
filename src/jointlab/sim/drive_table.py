"""The motor and gearbox data the feasibility checks read, one array per datum.

:class:`DriveTable` is built once per batch (:meth:`DriveTable.of`) and read by every
check of :mod:`jointlab.sim.feasibility` and by the screen's limits
(:mod:`jointlab.design.screen_limits`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True, eq=False)
class DriveTable:
    """The motor and gearbox data every check reads, shape (batch, n_motors) each.

    Limits follow MGDB's convention: NaN = not given (None in the catalogue), ``inf`` =
    no limit.  ``has_gearbox`` is False for a direct drive, whose gearbox fields are NaN.

    Attributes
    ----------
    kt, resistance, damping, ratio : ndarray
        k_t [N·m/A], R [Ω], B_m + B_g [N·m·s/rad], n [-].
    nominal_current : ndarray
        I_nom. [A]
    intermittent_torque, intermittent_speed, continuous_speed : ndarray
        Motor limits. [N·m], [rad/s], [rad/s]
    gear_continuous_torque, gear_intermittent_torque : ndarray
        Gearbox output torque limits. [N·m]
    rth1, rth2 : ndarray
        Winding–housing and housing–ambient thermal resistances. [K/W]
    has_gearbox : ndarray of bool
    """

    kt: np.ndarray
    resistance: np.ndarray
    damping: np.ndarray
    ratio: np.ndarray
    nominal_current: np.ndarray
    intermittent_torque: np.ndarray
    intermittent_speed: np.ndarray
    continuous_speed: np.ndarray
    gear_continuous_torque: np.ndarray
    gear_intermittent_torque: np.ndarray
    rth1: np.ndarray
    rth2: np.ndarray
    has_gearbox: np.ndarray

    @classmethod
    def of(cls, cases: Sequence[Any]) -> DriveTable:
        """The table of `cases` (their ``motors``, in motor order).

        A catalogue's parts recur across its candidates, so each motor's and each
        gearhead's data is read once; only damping and ratio are read per drive.
        """

        def num(v: float | None) -> float:
            return math.nan if v is None else float(v)

        def motor_data(m) -> tuple[float, ...]:
            return (
                m.torque_constant,
                m.winding_resistance,
                num(m.nominal_current),
                num(m.max_intermittent_torque),
                num(m.max_intermittent_speed),
                num(m.max_continuous_speed),
                num(m.thermal_resistance_winding_housing),
                num(m.thermal_resistance_housing_ambient),
            )

        def gear_data(g) -> tuple[float, ...]:
            if g is None:
                return (math.nan, math.nan, 0.0)
            return (num(g.max_continuous_torque), num(g.max_intermittent_torque), 1.0)

        motors: dict[int, tuple[float, ...]] = {}
        gears: dict[int, tuple[float, ...]] = {}
        own, motor_rows, gear_rows = [], [], []
        for case in cases:
            own_row, motor_row, gear_row = [], [], []
            for _, d in case.motors:
                m, g = d.motor, d.gearhead
                if id(m) not in motors:
                    motors[id(m)] = motor_data(m)
                if id(g) not in gears:
                    gears[id(g)] = gear_data(g)
                own_row.append((d.damping, d.ratio))
                motor_row.append(motors[id(m)])
                gear_row.append(gears[id(g)])
            own.append(own_row)
            motor_rows.append(motor_row)
            gear_rows.append(gear_row)

        def columns(rows: list) -> list[np.ndarray]:
            table = np.array(rows, dtype=float)
            return [table[:, :, k] for k in range(table.shape[2])]

        kt, resistance, i_nom, t_int, w_int, w_cont, rth1, rth2 = columns(motor_rows)
        damping, ratio = columns(own)
        gear_cont, gear_int, has_gear = columns(gear_rows)
        return cls(
            kt=kt,
            resistance=resistance,
            damping=damping,
            ratio=ratio,
            nominal_current=i_nom,
            intermittent_torque=t_int,
            intermittent_speed=w_int,
            continuous_speed=w_cont,
            gear_continuous_torque=gear_cont,
            gear_intermittent_torque=gear_int,
            rth1=rth1,
            rth2=rth2,
            has_gearbox=has_gear > 0.5,
        )

    @property
    def continuous_torque(self) -> np.ndarray:
        """k_t I_nom; NaN where I_nom is not given, inf where it has no limit. [N·m]"""
        return self.kt * self.nominal_current

    @property
    def thermal_resistance(self) -> np.ndarray:
        """Winding to ambient R_th1 + R_th2 (R_th1 alone where R_th2 is not given:
        MGDB's lumped value). [K/W]"""
        return self.rth1 + np.where(np.isnan(self.rth2), 0.0, self.rth2)
