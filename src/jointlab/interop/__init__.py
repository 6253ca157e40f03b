"""Interoperability with other tools: MJCF export and the closed loop on MuJoCo.

Layer: above ``design``, below ``report`` and ``cli``.  MuJoCo itself (the ``mujoco``
extra) is imported only by the closed-loop runner.
"""

from jointlab.interop.closed_loop import (
    STABILITY_FACTOR,
    MujocoRun,
    MujocoRunError,
    cross_check,
    mujoco_timestep,
    simulate_mujoco,
)
from jointlab.interop.mjcf import (
    MjcfExportError,
    MjcfJoint,
    mjcf_joints,
    to_mjcf,
    write_mjcf,
)

__all__ = [
    "STABILITY_FACTOR",
    "MjcfExportError",
    "MjcfJoint",
    "MujocoRun",
    "MujocoRunError",
    "cross_check",
    "mjcf_joints",
    "mujoco_timestep",
    "simulate_mujoco",
    "to_mjcf",
    "write_mjcf",
]
