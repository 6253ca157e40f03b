"""Every number the thesis prints that jointlab compares against, grouped by its table.

Reference data only: the report, the CLI and the tests import it; the library (``design/``
and below) never does, so no algorithm can be tuned to a printed value.  Each group cites
its table, section or equation of the thesis (``shared/seed/000_60c5bd4b4c86391f.txt``).
The α's the thesis chose are *inputs* of its designs as well; they are defined once, in
:mod:`jointlab.thesis.designs` and :mod:`jointlab.thesis.leg`, and only referred to here.
"""

from __future__ import annotations

from typing import Any

from jointlab.thesis.designs import POSITION_ALPHA, TORQUE_ALPHA
from jointlab.thesis.leg import LEG_ALPHAS

# --- Ch. 3: gain tuning ------------------------------------------------------------------

SEC_3_1: dict[str, float] = {
    # Sec. 3.1: the position loop of the DD arm, "α = 17.1 was selected ... K_p = 428.81,
    # K_d = 7.25"; its error "about 0.2 rad" and phase shift "less than 20 ms"
    "alpha": POSITION_ALPHA,
    "position_kp": 428.81,
    "position_kd": 7.25,
    "rms_error_rad": 0.2,
    "phase_lag_bound_s": 0.020,
}
"""The position loop of Sec. 3.1 (gains [-], error [rad], lag bound [s])."""

SEC_4_2_4: dict[str, float] = {
    # Sec. 4.2.4: the SEA torque loop re-tuned, "α = 5.1 ... K_p = 0.96, K_d = 0.0013"
    "alpha": TORQUE_ALPHA,
    "torque_kp": 0.96,
    "torque_kd": 1.3e-3,
}
"""The SEA torque loop of Sec. 4.2.4 (gains [-])."""

THESIS_GAINS: dict[str, float] = {
    "position_kp": SEC_3_1["position_kp"],
    "position_kd": SEC_3_1["position_kd"],
    "torque_kp": SEC_4_2_4["torque_kp"],
    "torque_kd": SEC_4_2_4["torque_kd"],
}
"""Gains the thesis's text prints (Sec. 3.1, 4.2.4) — reference data only."""

LEG_ALPHAS_SEC_3_3_1_6_1 = LEG_ALPHAS
"""α per joint (ankle, knee, hip) the thesis chose for the DD leg (Sec. 3.3.1) and the
redundant leg (Sec. 6.1); the same values drive :func:`jointlab.thesis.leg.leg_case`."""

# --- Ch. 4: component selection ----------------------------------------------------------

TABLE_4_2: dict[str, float] = {
    # Table 4.2: the chosen QDD motor and gearbox
    "gear_ratio": 6.0,
    "stall_torque_Nm": 1.69,
    "no_load_speed_rad_s": 586.43,
    "motor_mass_kg": 0.1491,
    "gearhead_mass_kg": 0.26,
}
"""The chosen QDD (Table 4.2): ratio [-], stall torque [N·m], no-load speed [rad/s],
masses [kg]."""

TABLE_4_5: dict[str, float] = {
    # Table 4.5: the chosen SEA gearbox and spring
    "gear_ratio": 26,
    "stiffness_Nm_rad": 910,
}
"""The chosen SEA (Table 4.5): ratio [-] and spring stiffness [N·m/rad]."""

TABLE_4_7: dict[int, tuple[float, float, float, float]] = {
    # Table 4.7: absolute costs E1..E4 of each motor (No. 1-8) at n = 26, k = 910
    1: (0.39121, 0.00021, 214.701, 202.439),
    2: (0.39121, 0.00016, 154.018, 257.133),
    3: (0.39122, 0.00016, 154.930, 255.797),
    4: (0.39121, 0.00019, 188.576, 218.702),
    5: (0.39121, 0.00021, 214.701, 202.439),
    6: (0.39121, 0.00016, 154.126, 257.192),
    7: (0.39121, 0.00017, 155.047, 255.363),
    8: (0.39121, 0.00018, 188.619, 219.349),
}
"""Table 4.7: (E1, E2, E3, E4) per motor number at the Table 4.5 gearbox and spring."""

# --- Ch. 5: the 1-DOF arm ------------------------------------------------------------------

TABLE_5_1: dict[str, float] = {
    # Table 5.1: component masses, rounded as printed [kg]
    "qdd_motor_mass_kg": 0.15,
    "qdd_gearhead_mass_kg": 0.26,
    "sea_motor_mass_kg": 0.12,
    "sea_gearhead_mass_kg": 0.36,
}
"""Masses of Table 5.1 (rounded as printed). [kg]"""

THESIS_ENERGY_4_5_S: dict[str, dict[str, float]] = {
    # Tables 5.2 and 5.3: heat and friction loss over 4.5 s [J]
    "dd": {"heat_J": 2001.0, "friction_J": 0.53, "total_J": 2001.53},
    "qdd": {"heat_J": 1261.0, "friction_J": 9.15, "total_J": 1270.15},
    "sea": {"heat_J": 261.25, "friction_J": 154.86, "total_J": 416.11},
    "redundant": {"heat_J": 472.52, "friction_J": 163.94, "total_J": 636.46},
}
"""Energy figures the thesis prints for the 1-DOF comparison (Tables 5.2, 5.3). [J]"""

TABLE_5_3_REDUCTION: dict[str, float] = {
    # Table 5.3: total loss below the DD's, "36.5 % / 68.2 % / 79.2 % ↓"
    "qdd": 0.365,
    "redundant": 0.682,
    "sea": 0.792,
}
"""Share of the DD's total loss saved (Table 5.3). [-]"""

SEC_5_3_1: dict[str, float] = {
    # Sec. 5.3.1 (Fig. 5.5): "from 5 Hz, error level was lowered by about 3.5 % of the
    # amplitude"
    "cutoff_Hz": 5.0,
    "rms_error_pct": 3.5,
}
"""The redundant joint's chirp error at the chosen cutoff (Sec. 5.3.1). [Hz], [%]"""

SEC_5_3_2: dict[str, float] = {
    # Sec. 5.3.2: the map's amplitudes reach "35 Nm, which is nearly the sum of QDD and
    # SEA maximum joint torques"
    "torque_capacity_Nm": 35.0,
}
"""The redundant joint's torque capacity, as the thesis reads it (Sec. 5.3.2). [N·m]"""

# --- Ch. 6: the 3-DOF leg ------------------------------------------------------------------

TABLE_6_1: dict[str, tuple[tuple[float, float], ...]] = {
    # Table 6.1: (K_p, K_d) of the position loops, ankle, knee, hip
    "dd": ((1085.40, 61.59), (499.13, 24.11), (44.67, 3.13)),
    "redundant": ((1040.00, 60.28), (419.37, 22.115), (72.71, 3.96)),
}
"""Position gains per leg joint (Table 6.1): (K_p, K_d) for ankle, knee, hip. [-]"""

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
"""The thesis's leg energies per joint (ankle, knee, hip) and in total (Table 6.2). [J]"""

# --- Ch. 7: conclusions --------------------------------------------------------------------

SEC_7_2: dict[str, float] = {
    # Sec. 7.2: "higher torques than DD actuator, having its limit at 13.3 Nm" (Table 3.1)
    "dd_torque_limit_Nm": 13.3,
}
"""The DD's torque limit the redundant design is measured against (Sec. 7.2). [N·m]"""
