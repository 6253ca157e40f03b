"""Every number the thesis prints that jointlab compares against, with its table.

Reference data only: the report and the CLI import it; the library never does."""

from __future__ import annotations

from typing import Any

THESIS_TABLE_6_2: dict[str, dict[str, Any]] = {
    # Table 6.2: heat and friction per joint over 13.5 s [J]
    "dd": {
        "heat_J": (4509.41, 4041.67, 72.59),
        "friction_J": (1.76e-3, 7.06e-3, 3.97e-3),
        "total_J": 8623.68,
    },
    "redundant": {
        "heat_J": (444.62, 405.02, 29.96),
        "friction_J": (1.10, 4.45, 2.62),
        "total_J": 887.76,
    },
}
"""The thesis's leg energies (reference data only)."""


THESIS_ENERGY_4_5_S = {
    # Tables 5.2 and 5.3: heat and friction loss over 4.5 s [J]
    "dd": {"heat_J": 2001.0, "friction_J": 0.53, "total_J": 2001.53},
    "qdd": {"heat_J": 1261.0, "friction_J": 9.15, "total_J": 1270.15},
    "sea": {"heat_J": 261.25, "friction_J": 154.86, "total_J": 416.11},
    "redundant": {"heat_J": 472.52, "friction_J": 163.94, "total_J": 636.46},
}
"""Energy figures the thesis prints for the 1-DOF comparison (reference data only)."""


THESIS_GAINS = {
    "position_kp": 428.81,
    "position_kd": 7.25,
    "torque_kp": 0.96,
    "torque_kd": 1.3e-3,
}
"""Gains the thesis's text prints (Sec. 3.1, 4.2.4) — reference data only."""
