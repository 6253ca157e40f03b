"""The one closed-loop model behind every simulation.

A batch of cases (robot + one actuator and controller per joint + reference) is packed
into arrays of shape (batch, n_joints).  Actuators contribute *terms*:

* a rigid drive adds reflected inertia n²J and damping n²B to the link coordinate and
  applies n τ_m to it (Eq. 2.4; DD is n = 1 without gearhead, Eq. 2.3);
* an elastic drive adds a motor coordinate θ with J θ̈ + B θ̇ + (k/n)(θ/n − q) = τ_s and
  applies the spring torque τ_e = k (θ/n − q) to the link (Eq. 2.6–2.8, SPEC-NOTES);
* a redundant joint has both, plus the state of the low-pass split (Fig. 5.3).

The state also carries *accumulators*, integrals of loss powers, motor work and squared
errors, so energies come out of the integrator at its own order of accuracy and sweeps
need not keep time series.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from enum import StrEnum
from typing import Literal, TypeVar

import numpy as np

from jointlab.components.actuators import AbstractActuator, Drive
from jointlab.constants import Demand
from jointlab.models.case import Case, ReferenceArrays, RobotArrays
from jointlab.models.noise import NoiseArrays
from jointlab.models.physics import Physics, coulomb_friction_torque, drive_coulomb

_T = TypeVar("_T")


class StateName(StrEnum):
    """Names of the slices of the closed loop's state (:attr:`ClosedLoop.slices`), in
    state order: the dynamic states, then the accumulators (time integrals), then the
    extensions' accumulators.  Each member equals its string ("heat" == StateName.HEAT),
    so ``slices["heat"]`` works too; code in jointlab spells them through this enum."""

    Q = "q"  # link angles [rad]
    V = "v"  # link speeds [rad/s]
    THETA = "theta"  # SEA motor angles [rad]
    OMEGA = "omega"  # SEA motor speeds [rad/s]
    SPLIT = "split"  # low-pass split state, the SEA's share of the demand [N·m]
    GENERATOR = "generator"  # reference generator states
    POS_ERR2 = "pos_err2"  # ∫(q* − q)² dt per joint [rad²·s]
    TORQUE_ERR2 = "torque_err2"  # ∫(τ* − τ)² dt per joint [N²·m²·s]
    SEA_ERR2 = "sea_err2"  # ∫(τ*_s − τ_e)² dt per joint [N²·m²·s]
    JOINT_FRICTION = "joint_friction"  # ∫B_j q̇² dt per joint [J]
    HEAT = "heat"  # ∫(τ_m/K_t)² R dt per motor [J]
    FRICTION = "friction"  # ∫(B_m + B_g) ω_m² dt per motor [J]
    WORK = "work"  # ∫τ_m ω_m dt per motor [J]
    SUPPLY_NO_REGEN = "supply_no_regen"  # ∫max(I²R + τ_m ω_m, 0) dt per motor [J]
    COULOMB = "coulomb"  # ∫τ_c ω_m tanh(ω_m/ω_s) dt per motor (Physics.coulomb) [J]
    LOAD_WORK = "load_work"  # ∫τ_load q̇ dt per joint (Disturbances.load) [J]


def _col(values) -> np.ndarray:
    return np.asarray(values, dtype=float)


@dataclass(frozen=True)
class _DriveArrays:
    """Batched drive parameters at the motor shaft, each of shape (batch, n_joints)."""

    ratio: np.ndarray
    inertia: np.ndarray
    damping: np.ndarray
    kt: np.ndarray
    resistance: np.ndarray
    stall: np.ndarray
    no_load: np.ndarray
    limit: np.ndarray  # clip bound of the motor torque: stall if saturating, else inf
    voltage: np.ndarray  # nominal voltage [V]
    coulomb: np.ndarray | None = None  # τ_c of motor + gearhead [N·m] (Physics.coulomb)
    # first-order winding model (Physics.thermal); NaN where the catalogue gives none
    thermal_resistance: np.ndarray | None = None
    thermal_time_constant: np.ndarray | None = None
    max_temperature: np.ndarray | None = None

    @staticmethod
    def pack(
        drives: list[list[Drive]], saturate: np.ndarray, physics: Physics | None = None
    ) -> _DriveArrays:
        def get(f):
            return _col([[f(d) for d in row] for row in drives])

        def optional(f):
            return get(lambda d: math.nan if f(d) is None else f(d))

        physics = physics or Physics()
        stall = get(lambda d: d.motor.stall_torque)
        thermal = {}
        if physics.thermal:
            thermal = dict(
                thermal_resistance=optional(lambda d: d.motor.thermal_resistance),
                thermal_time_constant=optional(lambda d: d.motor.thermal_time_constant),
                max_temperature=optional(lambda d: d.motor.max_winding_temperature),
            )
        return _DriveArrays(
            ratio=get(lambda d: d.ratio),
            inertia=get(lambda d: d.inertia),
            damping=get(lambda d: d.damping),
            kt=get(lambda d: d.motor.torque_constant),
            resistance=get(lambda d: d.motor.winding_resistance),
            stall=stall,
            no_load=get(lambda d: d.motor.no_load_speed),
            limit=np.where(saturate, stall, np.inf),
            voltage=get(lambda d: d.motor.nominal_voltage),
            coulomb=get(lambda d: drive_coulomb(d) or 0.0) if physics.coulomb else None,
            **thermal,
        )


@dataclass(frozen=True)
class Params:
    """A packed batch: the arrays the core integrates.  Built by :func:`pack`."""

    robot: RobotArrays
    reference: ReferenceArrays
    kp: np.ndarray
    kd: np.ndarray
    rigid: _DriveArrays | None
    elastic: _DriveArrays | None
    stiffness: np.ndarray | None
    torque_kp: np.ndarray | None
    torque_kd: np.ndarray | None
    torque_derivative: str
    cutoff: np.ndarray | None  # ω_c [rad/s]
    physics: Physics = field(default_factory=Physics)
    torque_noise: NoiseArrays | None = None  # on the SEA's measured τ_e and τ̇_e [N·m]
    load: NoiseArrays | None = None  # external torque on the links [N·m]

    @property
    def batch(self) -> int:
        return self.kp.shape[0]

    @property
    def n_joints(self) -> int:
        return self.kp.shape[1]

    def unsaturated(self) -> Params:
        """The same batch with motor saturation switched off."""

        def free(d):
            return None if d is None else replace(d, limit=np.full_like(d.limit, np.inf))

        return replace(self, rigid=free(self.rigid), elastic=free(self.elastic))


_STRUCTURES = {("dd",): "dd", ("qdd",): "qdd", ("sea",): "sea", ("qdd", "sea"): "redundant"}


def drive_structure(actuator: AbstractActuator) -> str:
    """The actuator kind its drives make: "dd" (a rigid drive without gearhead), "qdd"
    (a geared rigid drive), "sea" (an elastic drive), "redundant" (both).

    Read from the parts the core packs (``rigid``, ``elastic``), not from a label.
    """
    names = tuple(name for name, _ in actuator.drives)
    if names not in _STRUCTURES or (actuator.elastic is None) != (actuator.spring is None):
        raise ValueError(
            f"{type(actuator).__name__} has drives {names} and spring {actuator.spring!r}; "
            "the core needs a rigid drive, an elastic drive with its spring, or both"
        )
    return _STRUCTURES[names]


def check_structure(cases: Sequence[Case]) -> None:
    """Raise ValueError, naming the case, unless all cases share one structure: robot
    type, actuator structure (the drives of each joint, :func:`drive_structure`),
    torque-loop derivative form, reference type, physics and which disturbance signals
    are present (their seeds and sizes may differ)."""
    if not cases:
        raise ValueError("cases is empty")
    first = cases[0]
    kinds = _joint_structures(first, 0)
    derivative = {j.controller.torque.derivative for j in first.joints if j.controller.torque}
    for i, case in enumerate(cases):
        if type(case.robot) is not type(first.robot):
            raise ValueError(
                f"cases[{i}].robot is a {type(case.robot).__name__}, not like cases[0]"
            )
        if (found := _joint_structures(case, i)) != kinds:
            raise ValueError(
                f"cases[{i}] has actuator kinds {found!r} unlike cases[0] {kinds!r}; "
                "simulate one actuator kind per call"
            )
        d = {j.controller.torque.derivative for j in case.joints if j.controller.torque}
        if d != derivative:
            raise ValueError(f"cases[{i}] uses another torque-loop derivative form than cases[0]")
        if type(case.reference) is not type(first.reference):
            raise ValueError(f"cases[{i}].reference is not of the type of cases[0].reference")
        if case.physics != first.physics:
            raise ValueError(f"cases[{i}].physics differs from cases[0].physics")
        if _signals(case) != _signals(first):
            raise ValueError(
                f"cases[{i}] has disturbance signals {_signals(case)} unlike cases[0] "
                f"{_signals(first)}; simulate them in separate calls"
            )


def _joint_structures(case: Case, i: int) -> tuple[str, ...]:
    """Each joint's :func:`drive_structure`; the core packs the drives of joint 0's
    structure for every joint, so a case whose joints differ in it is refused."""
    kinds = tuple(drive_structure(j.actuator) for j in case.joints)
    present = {(j.actuator.rigid is not None, j.actuator.elastic is not None) for j in case.joints}
    if len(present) > 1:
        raise ValueError(
            f"cases[{i}] mixes joints with and without a rigid or elastic drive {kinds!r}; "
            "every joint of a case needs the same drives"
        )
    return kinds


def _signals(case: Case) -> tuple[bool, bool]:
    d = case.disturbances
    return (d is not None and d.torque_noise is not None, d is not None and d.load is not None)


def pack(cases: Sequence[Case]) -> Params:
    """Pack cases of one structure (same actuator kind, robot type and loop form)."""
    check_structure(cases)
    first = cases[0]
    derivative = {j.controller.torque.derivative for j in first.joints if j.controller.torque}
    nj = first.robot.n_joints
    joints = [case.joints for case in cases]

    def table(get) -> np.ndarray:
        return _col([[get(j) for j in row] for row in joints])

    saturate = table(lambda j: j.controller.saturate).astype(bool)
    physics = first.physics
    has_rigid = first.joints[0].actuator.rigid is not None
    has_elastic = first.joints[0].actuator.elastic is not None
    rigid = elastic = None
    stiffness = torque_kp = torque_kd = cutoff = None
    if has_rigid:
        rigid = _DriveArrays.pack(
            [[_present(j.actuator.rigid) for j in row] for row in joints], saturate, physics
        )
    if has_elastic:  # Joint guarantees a spring and a torque loop (and a split if both)
        elastic = _DriveArrays.pack(
            [[_present(j.actuator.elastic) for j in row] for row in joints], saturate, physics
        )
        stiffness = table(lambda j: _present(j.actuator.spring).stiffness)
        torque_kp = table(lambda j: _present(j.controller.torque).kp)
        torque_kd = table(lambda j: _present(j.controller.torque).kd)
    if has_rigid and has_elastic:
        cutoff = table(lambda j: _present(j.controller.split).cutoff_rad_s)
    disturbances = [c.disturbances for c in cases]
    references: list = [c.reference for c in cases]  # all of one type (checked above)
    robots: list = [c.robot for c in cases]
    return Params(
        robot=type(first.robot).pack(robots),
        reference=type(first.reference).pack(references, nj),
        kp=table(lambda j: j.controller.position.kp),
        kd=table(lambda j: j.controller.position.kd),
        rigid=rigid,
        elastic=elastic,
        stiffness=stiffness,
        torque_kp=torque_kp,
        torque_kd=torque_kd,
        torque_derivative=derivative.pop() if derivative else "measured",
        cutoff=cutoff,
        physics=physics,
        torque_noise=NoiseArrays.pack(disturbances, "torque_noise", nj) if has_elastic else None,
        load=NoiseArrays.pack(disturbances, "load", nj),
    )


def _present(value: _T | None) -> _T:
    """A part that Joint's checks guarantee (narrows the type)."""
    if value is None:
        raise ValueError("a joint lacks a part its actuator kind needs")
    return value


def _solve(mass: np.ndarray, force: np.ndarray) -> np.ndarray:
    if mass.shape[-1] == 1:
        return force / mass[:, :, 0]
    return np.linalg.solve(mass, force[:, :, None])[:, :, 0]


class ClosedLoop:
    """Right-hand side of the closed loop for one packed batch.

    Parameters
    ----------
    params : Params
        The packed batch.
    demand : {"position", "torque", "zero"}
        Source of the joint-torque demand τ*.
    locked_link : bool
        Hold the link at q = 0 (the torque-tracking test of Fig. 4.4).
    locked_joints : tuple of bool, optional
        Hold these joints at their initial angle while the others move (the three-step
        gain tuning of Sec. 3.3.1): their rows and columns of M become the identity and
        their forces zero, so q̈ = 0 there and the free joints' equations are exact.
    """

    def __init__(
        self,
        params: Params,
        demand: Demand = "position",
        locked_link: bool = False,
        locked_joints: tuple[bool, ...] | None = None,
    ):
        self.params = params
        self.demand = demand
        self.locked_link = locked_link
        self._locked = None
        if locked_joints is not None and any(locked_joints):
            if len(locked_joints) != params.n_joints:
                raise ValueError(
                    f"locked_joints needs {params.n_joints} values, got {len(locked_joints)}"
                )
            self._locked = np.asarray(locked_joints, dtype=bool)
        self.locked_joints = locked_joints
        nj = params.n_joints
        n_motors = nj * ((params.rigid is not None) + (params.elastic is not None))
        elastic = nj if params.elastic is not None else 0
        sizes = {
            StateName.Q: nj,
            StateName.V: nj,
            StateName.THETA: elastic,
            StateName.OMEGA: elastic,
            StateName.SPLIT: nj if params.cutoff is not None else 0,
            StateName.GENERATOR: params.reference.n_states,
            # accumulators: integrals over time
            StateName.POS_ERR2: nj,
            StateName.TORQUE_ERR2: nj,
            StateName.SEA_ERR2: elastic,
            StateName.JOINT_FRICTION: nj,
            StateName.HEAT: n_motors,
            StateName.FRICTION: n_motors,
            StateName.WORK: n_motors,
            StateName.SUPPLY_NO_REGEN: n_motors,
            # extensions (jointlab.Physics, Disturbances): empty when off
            StateName.COULOMB: n_motors if params.physics.coulomb else 0,
            StateName.LOAD_WORK: nj if params.load is not None else 0,
        }
        assert list(sizes) == list(StateName)  # one layout, in the enum's order
        self.slices: dict[StateName, slice] = {}
        start = 0
        for name, size in sizes.items():
            self.slices[name] = slice(start, start + size)
            start += size
        self.n_state = start
        self.n_dynamic = self.slices[StateName.GENERATOR].stop
        # the closed loop's own states (link, motors, filter), without the reference
        # generator, whose ±iω would otherwise show among the loop's poles
        self.loop_states = np.arange(self.slices[StateName.GENERATOR].start)
        self.n_motors = n_motors
        # constants of the batch, assembled once: motor arrays in motor order, and the
        # rigid drives' reflected inertia as a diagonal matrix on the link coordinates
        motors = [d for d in (params.rigid, params.elastic) if d is not None]
        self._kt = np.concatenate([m.kt for m in motors], axis=1)
        self._resistance = np.concatenate([m.resistance for m in motors], axis=1)
        self._damping = np.concatenate([m.damping for m in motors], axis=1)
        self._coulomb_speed = params.physics.coulomb_speed
        self._saturating = any(
            np.isfinite(m.limit).any() for m in (params.rigid, params.elastic) if m is not None
        )
        self._reflected = None
        if params.rigid is not None:
            r = params.rigid
            self._reflected = (r.ratio**2 * r.inertia)[:, :, None] * np.eye(nj)

    @property
    def accumulators(self) -> dict[StateName, slice]:
        """The non-empty accumulator slices, as columns of the accumulator block
        ``x[:, n_dynamic:]`` (not of the whole state)."""
        n = self.n_dynamic
        return {
            name: slice(sl.start - n, sl.stop - n)
            for name, sl in self.slices.items()
            if sl.start >= n and sl.stop > sl.start
        }

    def initial_state(self, angle: float | Literal["reference"] = 0.0) -> np.ndarray:
        """At rest at q = angle (or at the reference's start), springs relaxed (θ = n q),
        filters and integrals empty."""
        p = self.params
        x = np.zeros((p.batch, self.n_state))
        z0 = p.reference.initial_states()
        if self.locked_link:
            start: float | np.ndarray = 0.0
        elif angle == "reference":
            start = p.reference.signal(0.0, z0)
        else:
            start = angle
        x[:, self.slices[StateName.Q]] = start
        if p.elastic is not None:
            x[:, self.slices[StateName.THETA]] = p.elastic.ratio * x[:, self.slices[StateName.Q]]
        x[:, self.slices[StateName.GENERATOR]] = z0
        return x

    def evaluate(self, t: float, x: np.ndarray, signals: bool = False, dynamics_only=False):
        """Time derivative of the state; with ``signals`` also a dict of named signals.

        ``dynamics_only`` returns just the first ``n_dynamic`` columns (no accumulators).
        """
        p = self.params
        s = self.slices
        q, v = x[:, s[StateName.Q]], x[:, s[StateName.V]]
        zeros = np.zeros_like(q)

        generator = x[:, s[StateName.GENERATOR]]
        ref = p.reference.signal(t, generator)
        if self.demand == "position":
            demand = p.kp * (ref - q) - p.kd * v
        elif self.demand == "torque":
            demand = ref + zeros
        else:
            demand = zeros

        rigid, elastic = p.rigid, p.elastic
        d_low = None
        if p.cutoff is not None:  # redundant: SEA gets the low-pass part (Fig. 5.3)
            low = x[:, s[StateName.SPLIT]]
            d_low = p.cutoff * (demand - low)
            sea_demand, rigid_demand = low, demand - low
        else:
            sea_demand = rigid_demand = demand

        force = -p.robot.joint_friction * v
        joint_torque = zeros
        if rigid is not None:
            rigid_torque = rigid_demand / rigid.ratio
            if self._saturating:
                rigid_torque = np.clip(rigid_torque, -rigid.limit, rigid.limit)
            rigid_speed = rigid.ratio * v
            force = force + rigid.ratio * rigid_torque - rigid.ratio**2 * rigid.damping * v
            if rigid.coulomb is not None:  # reflected through n to the link
                rigid_coulomb = coulomb_friction_torque(
                    rigid.coulomb, rigid_speed, self._coulomb_speed
                )
                force = force - rigid.ratio * rigid_coulomb
        if elastic is not None:
            theta, omega = x[:, s[StateName.THETA]], x[:, s[StateName.OMEGA]]
            n, k = elastic.ratio, p.stiffness
            spring_torque = k * (theta / n - q)
            spring_rate = k * (omega / n - v)
            force = force + spring_torque
            measured, measured_rate = spring_torque, spring_rate
            if p.torque_noise is not None:  # the torque sensor's reading, not the truth
                measured = spring_torque + p.torque_noise.value(t)
                measured_rate = spring_rate + p.torque_noise.rate(t)
        if p.load is not None:
            load_torque = p.load.value(t)
            force = force + load_torque

        if self.locked_link:
            accel = zeros
        else:
            mass = p.robot.mass_matrix(q)
            if self._reflected is not None:
                mass = mass + self._reflected
            net = force - p.robot.bias(q, v)
            if self._locked is not None:
                held = self._locked
                mass = mass.copy()
                mass[:, held, :] = 0.0
                mass[:, :, held] = 0.0
                mass[:, held, held] = 1.0
                net = np.where(held, 0.0, net)
            accel = _solve(mass, net)

        if elastic is not None:
            error = sea_demand - spring_torque
            command = sea_demand / n + p.torque_kp * (sea_demand - measured)
            if p.torque_derivative == "measured":
                command = command - p.torque_kd * measured_rate
            else:
                command = command + p.torque_kd * (
                    self._demand_rate(t, generator, v, accel, d_low) - measured_rate
                )
            sea_torque = command
            if self._saturating:
                sea_torque = np.clip(command, -elastic.limit, elastic.limit)
            sea_net = sea_torque - elastic.damping * omega - spring_torque / n
            if elastic.coulomb is not None:  # on the motor coordinate θ
                sea_coulomb = coulomb_friction_torque(elastic.coulomb, omega, self._coulomb_speed)
                sea_net = sea_net - sea_coulomb
            sea_accel = sea_net / elastic.inertia

        dyn = [v, accel]
        if elastic is not None:
            dyn += [omega, sea_accel]
        if d_low is not None:
            dyn.append(d_low)
        dyn.append(p.reference.state_derivative(generator))
        if dynamics_only:
            return np.concatenate(dyn, axis=1)

        if rigid is not None:
            # torque the rigid drive delivers to the link, net of its own rotor and friction
            joint_torque = (
                joint_torque
                + rigid.ratio * rigid_torque
                - rigid.ratio**2 * (rigid.inertia * accel + rigid.damping * v)
            )
            if rigid.coulomb is not None:
                joint_torque = joint_torque - rigid.ratio * rigid_coulomb
        if elastic is not None:
            joint_torque = joint_torque + spring_torque

        torques, speeds = [], []
        if rigid is not None:
            torques.append(rigid_torque)
            speeds.append(rigid_speed)
        if elastic is not None:
            torques.append(sea_torque)
            speeds.append(omega)
        tau_m = torques[0] if len(torques) == 1 else np.concatenate(torques, axis=1)
        w_m = speeds[0] if len(speeds) == 1 else np.concatenate(speeds, axis=1)
        current = tau_m / self._kt

        pos_err = ref - q
        torque_err = demand - joint_torque
        parts = [*dyn, pos_err**2, torque_err**2]
        if elastic is not None:
            parts.append(error**2)
        parts += [
            p.robot.joint_friction * v**2,
            current**2 * self._resistance,
            self._damping * w_m**2,
            tau_m * w_m,
            np.maximum(current**2 * self._resistance + tau_m * w_m, 0.0),  # V·I, no regen
        ]
        if p.physics.coulomb:
            frictions = []
            if rigid is not None:
                frictions.append(rigid_coulomb)
            if elastic is not None:
                frictions.append(sea_coulomb)
            parts.append(np.concatenate(frictions, axis=1) * w_m)
        if p.load is not None:
            parts.append(load_torque * v)
        dx = np.concatenate(parts, axis=1)
        if not signals:
            return dx
        out = {
            "q": q,
            "dq": v,
            "ddq": accel,
            "reference": ref,
            "demand": demand,
            "joint_torque": joint_torque,
            "motor_torque": tau_m,
            "motor_speed": w_m,
        }
        if elastic is not None:
            out["sea_demand"] = sea_demand
            out["spring_torque"] = spring_torque
            if p.torque_noise is not None:
                out["measured_spring_torque"] = measured
        if p.load is not None:
            out["load_torque"] = load_torque
        return dx, out

    def _demand_rate(self, t, generator, v, accel, d_low):
        """dτ*_s/dt for the error-derivative form of the SEA loop."""
        p = self.params
        if d_low is not None:
            return d_low
        rate = p.reference.rate(t, generator)
        if self.demand == "position":
            return p.kp * (rate - v) - p.kd * accel
        if self.demand == "torque":
            return rate + np.zeros_like(v)
        return np.zeros_like(v)

    def stored_energy(self, x: np.ndarray) -> np.ndarray:
        """Kinetic plus potential (gravity and spring) energy of each candidate. [J]"""
        p = self.params
        s = self.slices
        q, v = x[:, s[StateName.Q]], x[:, s[StateName.V]]
        mass = p.robot.mass_matrix(q)
        kinetic = 0.5 * np.einsum("bj,bjk,bk->b", v, mass, v)
        potential = p.robot.potential_energy(q)
        if p.rigid is not None:
            kinetic = kinetic + 0.5 * (p.rigid.ratio**2 * p.rigid.inertia * v**2).sum(axis=1)
        if p.elastic is not None:
            theta, omega = x[:, s[StateName.THETA]], x[:, s[StateName.OMEGA]]
            kinetic = kinetic + 0.5 * (p.elastic.inertia * omega**2).sum(axis=1)
            defl = theta / p.elastic.ratio - q
            potential = potential + 0.5 * (p.stiffness * defl**2).sum(axis=1)
        return kinetic + potential
