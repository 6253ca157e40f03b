"""MJCF export: a jointlab design as a MuJoCo model (the arm of Sec. 2.3, the leg of Ch. 6).

The mapping, term by term (docs/mujoco.md):

* **Links.**  Every hinge turns about −y, so a positive angle lifts the link from +x
  towards +z; with gravity −z and q = 0 horizontal, MuJoCo's gravity torque on the arm is
  m g d cos q (Eq. 2.3).  Link k carries its mass at d_k along its x axis and its
  inertia about the centre of mass, I_k − m_k d_k²; the leg's actuator point masses are
  folded into the link they ride on (parallel-axis theorem).  An arm's tip load is a point
  mass folded in the same way; a weight-only load (the thesis's reading) becomes an
  equivalent body with jointlab's joint inertia and weight moment, exact for a fixed
  hinge.
* **Rigid drive (DD, QDD, the QDD of the redundant joint).**  On the link hinge:
  ``armature`` = n² (J_m + J_g) and ``damping`` = f_v + n² (B_m + B_g), the reflected
  terms of Eq. 2.4 (DD: n = 1, no gearhead, Eq. 2.3); a ``motor`` actuator with
  ``gear`` = n whose control is the motor torque τ_m.
* **Elastic drive (SEA, the SEA of the redundant joint).**  A rotor body on its own hinge
  at the gearbox output, angle φ = θ / n, with the same armature, damping and gear-n
  motor; a fixed tendon L = φ − q of ``stiffness`` k and ``springlength`` 0 couples it to
  the link, so the spring torque on the link is k (θ/n − q) and on the motor shaft
  −(k/n)(θ/n − q), exactly jointlab's Eq. 2.6–2.8.  The rotor hangs on the world, as in
  jointlab's model, where the rotor's kinetic energy is ½ J θ̇² alone.
* **Limits.**  ``ctrlrange`` = ± the motor's stall torque; ``ctrllimited`` follows the
  controller's ``saturate`` (jointlab's ``--saturate``).

The export needs no MuJoCo install: it writes text.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from xml.sax.saxutils import quoteattr

from jointlab.components.actuators import AbstractActuator, Drive
from jointlab.errors import JointlabError
from jointlab.files import atomic_write_text
from jointlab.models.arm import Arm
from jointlab.models.case import Case
from jointlab.models.chain import PlanarChain

ROTOR_BODY_INERTIA = 1e-10
"""Inertia given to each rotor body itself [kg·m²]: MuJoCo refuses a moving body without
inertia, and the rotor's inertia is all in the hinge's armature.  It adds at most 1e-10 to
n² J (≥ 1e-4 for the thesis's drives), a relative 1e-6 or less."""

LINK_AXIS = "0 -1 0"
"""Hinge axis of every joint: −y turns +x towards +z (q > 0 lifts the link)."""


class MjcfExportError(JointlabError, ValueError):
    """A design that the MJCF export cannot represent exactly; the message names the field."""


@dataclass(frozen=True)
class _Link:
    """One link's inertial as MuJoCo sees it: mass, centre along x, inertia about it."""

    mass: float
    com: float
    inertia: float  # about the centre of mass, about the hinge axis [kg·m²]
    length: float


@dataclass(frozen=True)
class MjcfJoint:
    """What the export puts on one joint (also what tests and docs read back).

    Parameters
    ----------
    name : str
        Link hinge name ("q1", …).
    armature : float
        Reflected inertia of the rigid drive, n² (J_m + J_g); 0 without one. [kg·m²]
    damping : float
        Joint friction plus reflected drive damping, f_v + n² (B_m + B_g). [N·m·s/rad]
    rigid : tuple or None
        (motor name, gear n, stall torque [N·m]) of the rigid drive.
    elastic : tuple or None
        (motor name, gear n, stall torque [N·m], armature [kg·m²], damping [N·m·s/rad],
        stiffness [N·m/rad]) of the elastic drive.
    """

    name: str
    armature: float
    damping: float
    rigid: tuple[str, float, float] | None
    elastic: tuple[str, float, float, float, float, float] | None


def _num(value: float) -> str:
    """A float as MJCF text, round-trip exact."""
    return repr(float(value))


def _robot_links(robot: Arm | PlanarChain) -> list[_Link]:
    if isinstance(robot, Arm):
        # one body with the joint inertia I jointlab uses and the weight moment K g it
        # feels (link, plus the load as a point mass or, thesis reading, as a weight only)
        moment = robot.gravity_stiffness / robot.gravity  # K = m d + m_load L [kg·m]
        total = robot.link_mass + robot.load_mass
        com = moment / total
        inertia = robot.inertia - total * com**2
        if inertia <= 0:
            # a weight without inertia: an equivalent body nearer the axis, exact for the
            # fixed hinge (only I and K enter): centre c = I / 2K, mass K / c
            com = robot.inertia / (2.0 * moment)
            total = moment / com
            inertia = robot.inertia - total * com**2
        return [_Link(total, com, inertia, robot.length)]
    if not isinstance(robot, PlanarChain):
        raise MjcfExportError(f"robot must be an Arm or a PlanarChain, got {type(robot).__name__}")
    if robot.energy_model != "consistent":
        raise MjcfExportError(
            f"PlanarChain.energy_model={robot.energy_model!r}: Appendix A's energy has no "
            "rigid-body equivalent; export the 'consistent' chain"
        )
    n = robot.n_joints
    point = robot.joint_masses or (0.0,) * n
    links = []
    for k in range(n):
        m, d, length = robot.link_masses[k], robot.com_distances[k], robot.lengths[k]
        parts = [(m, d, robot.link_inertias[k] - m * d * d)]
        if k + 1 < n and point[k + 1] > 0:  # the actuator at joint k+1 rides on link k
            parts.append((point[k + 1], length, 0.0))
        mass = sum(p[0] for p in parts)
        com = sum(p[0] * p[1] for p in parts) / mass
        inertia = sum(p[2] + p[0] * (p[1] - com) ** 2 for p in parts)
        if inertia <= 0:
            raise MjcfExportError(
                f"PlanarChain link {k + 1}: inertia about the centre of mass is 0; MuJoCo "
                "needs a positive one (link_inertias must exceed m d²)"
            )
        links.append(_Link(mass, com, inertia, length))
    return links


def _motor_names(n_joints: int, actuators: Sequence[AbstractActuator]) -> list[dict[str, str]]:
    """jointlab's motor names per joint, as Case.motors spells them ('qdd', 'sea2', …)."""
    out = []
    for j, actuator in enumerate(actuators):
        suffix = "" if n_joints == 1 else str(j + 1)
        names = {}
        if actuator.rigid is not None:
            names["rigid"] = ("dd" if actuator.rigid.gearhead is None else "qdd") + suffix
        if actuator.elastic is not None:
            names["elastic"] = "sea" + suffix
        out.append(names)
    return out


def mjcf_joints(
    robot: Arm | PlanarChain, actuators: Sequence[AbstractActuator]
) -> tuple[MjcfJoint, ...]:
    """The per-joint terms of the export (Eq. 2.4, 2.6–2.8), one :class:`MjcfJoint` each.

    Parameters
    ----------
    robot : Arm or PlanarChain
        The robot (its joint friction f_v goes into the hinge damping).
    actuators : sequence of actuators
        One per joint.
    """
    n = robot.n_joints
    if len(actuators) != n:
        raise MjcfExportError(f"robot has {n} joint(s), got {len(actuators)} actuator(s)")
    if isinstance(robot, Arm):
        friction: Sequence[float] = (robot.joint_friction,)
    else:
        friction = robot.joint_friction or (0.0,) * n
    names = _motor_names(n, actuators)
    out = []
    for j, actuator in enumerate(actuators):
        rigid: Drive | None = actuator.rigid
        elastic: Drive | None = actuator.elastic
        armature = 0.0 if rigid is None else rigid.reflected_inertia
        damping = friction[j] + (0.0 if rigid is None else rigid.reflected_damping)
        rigid_part = None
        if rigid is not None:
            rigid_part = (names[j]["rigid"], rigid.ratio, rigid.motor.stall_torque)
        elastic_part = None
        if elastic is not None:
            spring = actuator.spring
            if spring is None:
                raise MjcfExportError(f"joint {j + 1}: an elastic drive needs a spring")
            elastic_part = (
                names[j]["elastic"],
                elastic.ratio,
                elastic.motor.stall_torque,
                elastic.reflected_inertia,
                elastic.reflected_damping,
                spring.stiffness,
            )
        out.append(MjcfJoint(f"q{j + 1}", armature, damping, rigid_part, elastic_part))
    return tuple(out)


def _resolve(
    design: Case | AbstractActuator,
    robot: Arm | PlanarChain | None,
    saturate: bool | None,
) -> tuple[Arm | PlanarChain, list[AbstractActuator], list[bool]]:
    if isinstance(design, Case):
        if robot is not None:
            raise MjcfExportError("robot: give it only with an actuator, a Case has its own")
        if design.physics.coulomb:
            raise MjcfExportError(
                "Case.physics.coulomb: jointlab's smoothed Coulomb friction has no exact "
                "MJCF form (MuJoCo's frictionloss is a hard constraint); export without it"
            )
        actuators: list[AbstractActuator] = [j.actuator for j in design.joints]
        limits = [j.controller.saturate for j in design.joints]
        if saturate is not None:
            limits = [saturate] * len(limits)
        return design.robot, actuators, limits
    if isinstance(design, AbstractActuator):
        robot = robot or Arm()
        return robot, [design] * robot.n_joints, [bool(saturate)] * robot.n_joints
    raise MjcfExportError(f"design must be a Case or an actuator, got {type(design).__name__}")


def to_mjcf(
    design: Case | AbstractActuator,
    *,
    robot: Arm | PlanarChain | None = None,
    saturate: bool | None = None,
    timestep: float = 1e-3,
    model_name: str | None = None,
) -> str:
    """MJCF text of a design: the arm or the leg with its actuators (Eq. 2.3–2.8).

    Parameters
    ----------
    design : Case or actuator
        A case (its robot, its joints' actuators and ``saturate``), or one actuator,
        put on every joint of `robot`.
    robot : Arm or PlanarChain, optional
        With an actuator only; the thesis's arm by default.
    saturate : bool, optional
        ``ctrllimited`` of the motors; by default the case's controllers' ``saturate``
        (False for a bare actuator).
    timestep : float
        ``option/timestep``; the integrator is RK4. [s]
    model_name : str, optional
        ``mujoco/@model``.

    Returns
    -------
    str
        The MJCF document.
    """
    if not (math.isfinite(timestep) and timestep > 0):
        raise MjcfExportError(f"timestep must be a finite number > 0, got {timestep!r}")
    robot, actuators, limits = _resolve(design, robot, saturate)
    links = _robot_links(robot)
    joints = mjcf_joints(robot, actuators)
    kinds = "+".join(sorted({a.kind for a in actuators}))
    what = "arm" if isinstance(robot, Arm) else f"{robot.n_joints}-link planar chain"
    name = model_name or f"jointlab {what}, {kinds}"
    gravity = robot.gravity
    lines = [
        f"<mujoco model={quoteattr(name)}>",
        "  <!-- written by jointlab (docs/mujoco.md): q = 0 horizontal, gravity -z;",
        "       armature = n^2 (J_m + J_g), damping = f_v + n^2 (B_m + B_g), gear = n,",
        "       SEA: rotor hinge at the gearbox output, tendon stiffness k -->",
        '  <compiler angle="radian" autolimits="false"/>',
        f'  <option timestep="{_num(timestep)}" integrator="RK4" gravity="0 0 {_num(-gravity)}"/>',
        "  <default>",
        '    <geom contype="0" conaffinity="0" rgba="0.6 0.6 0.7 1"/>',
        "  </default>",
        "  <worldbody>",
    ]
    indent = "    "
    for k, (link, joint) in enumerate(zip(links, joints, strict=True)):
        pos = "0 0 0" if k == 0 else f"{_num(links[k - 1].length)} 0 0"
        small = link.inertia / 100.0  # about the link's own axis: a slender link
        lines += [
            f'{indent}<body name="link{k + 1}" pos="{pos}">',
            f'{indent}  <joint name="{joint.name}" type="hinge" axis="{LINK_AXIS}" '
            f'armature="{_num(joint.armature)}" damping="{_num(joint.damping)}"/>',
            f'{indent}  <inertial pos="{_num(link.com)} 0 0" mass="{_num(link.mass)}" '
            f'diaginertia="{_num(small)} {_num(link.inertia)} {_num(link.inertia)}"/>',
            f'{indent}  <geom type="capsule" fromto="0 0 0 {_num(link.length)} 0 0" '
            'size="0.015"/>',
        ]
        indent += "  "
    for _ in links:
        indent = indent[:-2]
        lines.append(f"{indent}</body>")
    for joint, actuator in zip(joints, actuators, strict=True):
        if joint.elastic is None:
            continue
        motor, _, _, armature, damping, _ = joint.elastic
        drive = actuator.elastic
        # the rotor's weight acts on its axis: no torque; MuJoCo needs a mass > 0
        mass = max(drive.mass if drive is not None else 0.0, 1e-6)
        lines += [
            f'    <body name="{motor}_rotor">',
            f'      <joint name="{motor}_rotor" type="hinge" axis="{LINK_AXIS}" '
            f'armature="{_num(armature)}" damping="{_num(damping)}"/>',
            f'      <inertial pos="0 0 0" mass="{_num(mass)}" '
            f'diaginertia="{ROTOR_BODY_INERTIA!r} {ROTOR_BODY_INERTIA!r} '
            f'{ROTOR_BODY_INERTIA!r}"/>',
            "    </body>",
        ]
    lines.append("  </worldbody>")
    springs = [j for j in joints if j.elastic is not None]
    if springs:
        lines.append("  <tendon>")
        for joint in springs:
            assert joint.elastic is not None
            motor, *_, stiffness = joint.elastic
            lines += [
                f'    <fixed name="{motor}_spring" stiffness="{_num(stiffness)}" '
                'springlength="0">',
                f'      <joint joint="{motor}_rotor" coef="1"/>',
                f'      <joint joint="{joint.name}" coef="-1"/>',
                "    </fixed>",
            ]
        lines.append("  </tendon>")
    lines.append("  <actuator>")
    # motor order of Case.motors: every rigid drive by joint, then every elastic one
    for part in ("rigid", "elastic"):
        for joint, limited in zip(joints, limits, strict=True):
            spec = joint.rigid if part == "rigid" else joint.elastic
            if spec is None:
                continue
            motor, ratio, stall = spec[0], spec[1], spec[2]
            target = joint.name if part == "rigid" else f"{motor}_rotor"
            lines.append(
                f'    <motor name="{motor}" joint="{target}" gear="{_num(ratio)}" '
                f'ctrllimited="{str(limited).lower()}" '
                f'ctrlrange="{_num(-stall)} {_num(stall)}"/>'
            )
    lines += ["  </actuator>", "</mujoco>", ""]
    return "\n".join(lines)


def write_mjcf(design: Case | AbstractActuator, path: Path | str, **options) -> Path:
    """Write :func:`to_mjcf` of `design` to `path` atomically; keyword options go to it.

    Parameters
    ----------
    design : Case or actuator
        What to export.
    path : path
        The .xml file; its folder must exist.

    Returns
    -------
    Path
        The path written.
    """
    path = Path(path)
    atomic_write_text(path, to_mjcf(design, **options))
    return path


__all__ = [
    "LINK_AXIS",
    "ROTOR_BODY_INERTIA",
    "MjcfExportError",
    "MjcfJoint",
    "mjcf_joints",
    "to_mjcf",
    "write_mjcf",
]
