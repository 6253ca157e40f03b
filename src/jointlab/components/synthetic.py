"""Synthetic catalogues of realistic size and spread, for sweeps at scale (benchmarks).

Motor parameters follow power laws in the rated power, fitted (least squares in log-log)
to the motors the thesis ships (Tables 3.1, 4.1, 4.3, 4.6: 60–600 W), with a log-normal
scatter of about the spread among those motors at one power.  Gearheads follow the
planetary pattern of Table 4.1 (one stage up to 6:1 at 90 %, each further stage ×0.9)
and springs span Table 4.4's stiffnesses.  Nothing here is a real product: the point is
catalogues of any size with physically plausible, reproducible (seeded) rows.
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np

from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.components.parts import Gearhead, Motor, Spring
from jointlab.errors import BudgetError
from jointlab.files import atomic_write_text

VOLTAGES = (12.0, 18.0, 24.0, 36.0, 48.0, 60.0)
"""Nominal voltages drawn from. [V]"""
MAX_PARTS = 1_000_000
"""Most parts of one kind a synthetic catalogue may have (about 1 GB of Python objects
per million motors): beyond it, :func:`synthetic_catalog` refuses before drawing."""

POWER_RANGE = (20.0, 600.0)
"""Rated power, drawn log-uniformly. [W]"""
RATIO_RANGE = (3.0, 100.0)
"""Gear ratio, drawn log-uniformly."""
STIFFNESS_RANGE = (100.0, 5000.0)
"""Spring stiffness, drawn log-uniformly. [N·m/rad]"""
SCATTER = 0.15
"""Log-normal scatter (σ of ln) around each power law."""

_FITTED = ("mass", "rotor_inertia", "viscous_friction", "no_load_speed", "stall_torque")


def motor_scaling(motors: tuple[Motor, ...] | None = None) -> dict[str, tuple[float, float]]:
    """Power laws value = a · (P / 100 W)^b of each motor parameter, as {name: (a, b)},
    fitted by least squares on log values over `motors` (the thesis's by default), one
    point per rated power."""
    motors = motors if motors is not None else thesis_catalog().motors
    power = np.array([m.power for m in motors])
    if len(motors) < 2 or not np.isfinite(power).all() or np.ptp(power) == 0:
        raise ValueError("motor_scaling needs motors of at least two different rated powers")
    # one point per rated power (the mean of its log values), so that the many 60–120 W
    # rows do not outweigh the one 600 W motor
    levels = np.unique(power)
    x = np.log(levels / 100.0)
    out = {}
    for name in _FITTED:
        values = np.log([getattr(m, name) for m in motors])
        y = [values[power == level].mean() for level in levels]
        b, log_a = np.polyfit(x, y, 1)
        out[name] = (float(np.exp(log_a)), float(b))
    return out


def synthetic_catalog(
    n_motors: int, n_gearheads: int, n_springs: int = 1, *, seed: int = 0
) -> Catalog:
    """A seeded catalogue of `n_motors` motors, `n_gearheads` gearheads, `n_springs` springs.

    Ids are ``SM-1``, ``SG-1``, ``SS-1``…; names carry the drawn rated power, voltage,
    ratio or stiffness.  The same arguments give the same catalogue.
    """
    for name, value in (
        ("n_motors", n_motors),
        ("n_gearheads", n_gearheads),
        ("n_springs", n_springs),
    ):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"{name} must be a positive integer, got {value!r}")
        if value > MAX_PARTS:
            raise BudgetError(
                f"{name} = {value} is over the {MAX_PARTS:,} parts a synthetic catalogue "
                "may have (memory budget)"
            )
    rng = np.random.default_rng(seed)
    law = motor_scaling()

    def log_uniform(bounds, size):
        lo, hi = np.log(bounds)
        return np.exp(rng.uniform(lo, hi, size))

    power = log_uniform(POWER_RANGE, n_motors)
    voltage = rng.choice(VOLTAGES, n_motors)
    drawn = {
        name: a * (power / 100.0) ** b * np.exp(SCATTER * rng.standard_normal(n_motors))
        for name, (a, b) in law.items()
    }
    motors = tuple(
        Motor(
            id=f"SM-{i + 1}",
            name=f"synthetic {power[i]:.0f} W {voltage[i]:.0f} V",
            mass=float(drawn["mass"][i]),
            rotor_inertia=float(drawn["rotor_inertia"][i]),
            viscous_friction=float(drawn["viscous_friction"][i]),
            no_load_speed=float(drawn["no_load_speed"][i]),
            stall_torque=float(drawn["stall_torque"][i]),
            nominal_voltage=float(voltage[i]),
            power=float(power[i]),
            source="synthetic",
        )
        for i in range(n_motors)
    )
    ratio = log_uniform(RATIO_RANGE, n_gearheads)
    stages = np.maximum(1, np.ceil(np.log(ratio) / math.log(6.0) - 1e-9)).astype(int)
    gearheads = tuple(
        Gearhead(
            id=f"SG-{i + 1}",
            name=f"synthetic planetary {ratio[i]:.1f}:1, {stages[i]} stage(s)",
            mass=float(
                0.26 * (1 + 0.4 * (stages[i] - 1)) * np.exp(SCATTER * rng.standard_normal())
            ),
            inertia=float(log_uniform((4e-7, 2e-6), 1)[0]),
            ratio=float(ratio[i]),
            efficiency=float(0.9 ** stages[i]),
            source="synthetic",
        )
        for i in range(n_gearheads)
    )
    stiffness = log_uniform(STIFFNESS_RANGE, n_springs)
    springs = tuple(
        Spring(
            id=f"SS-{i + 1}",
            name=f"synthetic torsion spring {stiffness[i]:.0f} N·m/rad",
            stiffness=float(stiffness[i]),
            source="synthetic",
        )
        for i in range(n_springs)
    )
    return Catalog(motors, gearheads, springs)


def write_catalog(catalog: Catalog, folder: Path | str) -> list[Path]:
    """Write `catalog` as motors.csv, gearheads.csv and springs.csv in the loader's
    columns (SI); each file appears whole or not at all."""
    folder = Path(folder)
    if not folder.is_dir():
        raise FileNotFoundError(f"{folder}: no such folder")

    def rows(header, items, values):
        text = io.StringIO()
        writer = csv.writer(text, lineterminator="\n")
        writer.writerow(header)
        writer.writerows(values(item) for item in items)
        return text.getvalue()

    files = {
        "motors.csv": rows(
            (
                "id,name,power_W,nominal_voltage_V,mass_kg,rotor_inertia_kgm2,"
                "viscous_friction_Nms_rad,no_load_speed_rad_s,stall_torque_Nm"
            ).split(","),
            catalog.motors,
            lambda m: (
                m.id,
                m.name,
                repr(m.power),
                repr(m.nominal_voltage),
                repr(m.mass),
                repr(m.rotor_inertia),
                repr(m.viscous_friction),
                repr(m.no_load_speed),
                repr(m.stall_torque),
            ),
        ),
        "gearheads.csv": rows(
            "id,name,mass_kg,inertia_kgm2,ratio,efficiency".split(","),
            catalog.gearheads,
            lambda g: (
                g.id,
                g.name,
                repr(g.mass),
                repr(g.inertia),
                repr(g.ratio),
                repr(g.efficiency),
            ),
        ),
        "springs.csv": rows(
            "id,name,stiffness_Nm_rad,mass_kg".split(","),
            catalog.springs,
            lambda s: (s.id, s.name, repr(s.stiffness), repr(s.mass)),
        ),
    }
    out = []
    for name, text in files.items():
        atomic_write_text(folder / name, text)
        out.append(folder / name)
    return out
