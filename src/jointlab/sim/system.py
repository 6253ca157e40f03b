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

from enum import StrEnum
from typing import Any, Literal, NamedTuple

import numpy as np

from jointlab.constants import Demand
from jointlab.models.physics import coulomb_friction_torque
from jointlab.sim.packing import (  # noqa: F401  (their home was here: re-exported)
    Params,
    _DriveArrays,
    check_structure,
    drive_structure,
    pack,
)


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


def _or_zero(value: np.ndarray | None) -> np.ndarray | float:
    return 0.0 if value is None else value


def _drive_terms(drive: _DriveArrays | None) -> DriveTerms | None:
    if drive is None:
        return None
    coulomb = 0.0 if drive.coulomb is None else drive.coulomb
    return DriveTerms(drive.ratio, drive.inertia, drive.damping, drive.limit, coulomb)


def _solve(mass: np.ndarray, force: np.ndarray) -> np.ndarray:
    if mass.shape[-1] == 1:
        return force / mass[:, :, 0]
    return np.linalg.solve(mass, force[:, :, None])[:, :, 0]


DEMAND_CODES: dict[str, int] = {"position": 0, "torque": 1, "zero": 2}
"""The demand source as the integer the model's pure functions branch on."""


class Structure(NamedTuple):
    """What a batch's closed loop contains: plain ints, bools and floats, so that the
    model's pure functions branch on them under numpy and under a compiler alike."""

    demand: int  # DEMAND_CODES
    rigid: bool
    elastic: bool
    split: bool
    coulomb: bool
    coulomb_speed: float  # ω_s [rad/s]
    error_form: bool  # the SEA loop's derivative acts on the error, not the measurement


class DriveTerms(NamedTuple):
    """One drive's parameters at the motor shaft: arrays (batch, n_joints) or scalars."""

    ratio: Any  # n
    inertia: Any  # J [kg·m²]
    damping: Any  # B [N·m·s/rad]
    limit: Any  # clip bound of the motor torque, inf when not saturating [N·m]
    coulomb: Any  # τ_c [N·m]; 0 where Physics.coulomb is off


class LoopTerms(NamedTuple):
    """The controller's and the joint's parameters: arrays (batch, n_joints) or scalars
    (0 where the structure has no such part)."""

    kp: Any  # [N·m/rad]
    kd: Any  # [N·m·s/rad]
    joint_friction: Any  # B_j [N·m·s/rad]
    stiffness: Any  # k [N·m/rad]
    torque_kp: Any  # [1/rad] at the motor (SEA torque loop)
    torque_kd: Any
    cutoff: Any  # ω_c [rad/s]


class Forces(NamedTuple):
    """The loop's torques before the link acceleration is known (:func:`loop_forces`)."""

    demand: Any  # τ* [N·m]
    sea_demand: Any  # τ*_s [N·m]
    split_rate: Any  # d(low)/dt of the split filter [N·m/s]
    rigid_torque: Any  # τ_m of the rigid drive [N·m]
    rigid_speed: Any  # ω_m = n q̇ [rad/s]
    rigid_coulomb: Any  # [N·m]
    spring_torque: Any  # τ_e [N·m]
    measured: Any  # τ_e as the sensor reads it [N·m]
    measured_rate: Any  # dτ_e/dt as read [N·m/s]
    force: Any  # generalised force on the link, without M and the bias [N·m]


class Rates(NamedTuple):
    """The loop's remaining terms once the link acceleration is known (:func:`loop_rates`)."""

    sea_torque: Any  # τ_m of the elastic drive [N·m]
    sea_accel: Any  # θ̈ [rad/s²]
    sea_coulomb: Any  # [N·m]
    sea_error: Any  # τ*_s − τ_e [N·m]
    joint_torque: Any  # torque the actuator delivers to the link [N·m]


def reflected_inertia(ratio, inertia):
    """A rigid drive's rotor inertia seen at the link, n² J (Eq. 2.4). [kg·m²]

    Elementwise; the numpy path adds it to the robot's mass matrix and the compiled
    kernel (:mod:`jointlab.sim.kernel`) to the arm's M.
    """
    return ratio**2 * inertia


def _clip(value, limit):
    """value clipped to ±limit (limit = inf: unchanged, bit for bit)."""
    return np.minimum(np.maximum(value, -limit), limit)


def loop_forces(
    st: Structure,
    q,
    v,
    theta,
    omega,
    low,
    ref,
    zero,
    noise,
    noise_rate,
    load,
    gains,
    rigid,
    elastic,
) -> Forces:
    """Demand, drive torques and the force on the link (Eq. 2.3–2.8, Fig. 5.3).

    A pure function of plain values: every argument is an array of shape
    (batch, n_joints) or a scalar, every operation elementwise, so the same code runs
    under numpy on a batch and compiled (:mod:`jointlab.sim.kernel`) on one candidate.
    ``zero`` is 0 of the arguments' shape; ``noise``, ``noise_rate`` (on the SEA's
    torque sensor) and ``load`` (on the link) are 0 where absent.  ``rigid``, ``elastic``
    are :class:`DriveTerms` (any value where ``st`` has no such drive).
    """
    if st.demand == 0:  # position loop
        demand = gains.kp * (ref - q) - gains.kd * v
    elif st.demand == 1:
        demand = ref + zero
    else:
        demand = zero
    if st.split:  # redundant: the SEA gets the low-pass part (Fig. 5.3)
        split_rate = gains.cutoff * (demand - low)
        sea_demand, rigid_demand = low, demand - low
    else:
        split_rate = zero
        sea_demand = rigid_demand = demand
    force = -gains.joint_friction * v
    rigid_torque = rigid_speed = rigid_coulomb = zero
    if st.rigid:
        n = rigid.ratio
        rigid_torque = _clip(rigid_demand / n, rigid.limit)
        rigid_speed = n * v
        force = force + n * rigid_torque - n**2 * rigid.damping * v
        if st.coulomb:  # reflected through n to the link
            rigid_coulomb = coulomb_friction_torque(rigid.coulomb, rigid_speed, st.coulomb_speed)
            force = force - n * rigid_coulomb
    spring_torque = measured = measured_rate = zero
    if st.elastic:
        n, k = elastic.ratio, gains.stiffness
        spring_torque = k * (theta / n - q)
        spring_rate = k * (omega / n - v)
        force = force + spring_torque
        measured = spring_torque + noise  # the torque sensor's reading, not the truth
        measured_rate = spring_rate + noise_rate
    force = force + load
    return Forces(
        demand,
        sea_demand,
        split_rate,
        rigid_torque,
        rigid_speed,
        rigid_coulomb,
        spring_torque,
        measured,
        measured_rate,
        force,
    )


def loop_rates(st: Structure, f: Forces, accel, v, omega, ref_rate, zero, gains, rigid, elastic):
    """The SEA's torque loop and motor, and the joint torque, given the link
    acceleration (Eq. 2.6–2.8, 4.x): a pure elementwise function like :func:`loop_forces`.

    ``ref_rate`` is dr/dt, used by the error-derivative form only.  Returns :class:`Rates`.
    """
    sea_torque = sea_accel = sea_coulomb = sea_error = zero
    if st.elastic:
        n = elastic.ratio
        sea_error = f.sea_demand - f.spring_torque
        command = f.sea_demand / n + gains.torque_kp * (f.sea_demand - f.measured)
        if not st.error_form:
            command = command - gains.torque_kd * f.measured_rate
        else:  # dτ*_s/dt
            if st.split:
                demand_rate = f.split_rate
            elif st.demand == 0:
                demand_rate = gains.kp * (ref_rate - v) - gains.kd * accel
            elif st.demand == 1:
                demand_rate = ref_rate + zero
            else:
                demand_rate = zero
            command = command + gains.torque_kd * (demand_rate - f.measured_rate)
        sea_torque = _clip(command, elastic.limit)
        sea_net = sea_torque - elastic.damping * omega - f.spring_torque / n
        if st.coulomb:  # on the motor coordinate θ
            sea_coulomb = coulomb_friction_torque(elastic.coulomb, omega, st.coulomb_speed)
            sea_net = sea_net - sea_coulomb
        sea_accel = sea_net / elastic.inertia
    joint_torque = zero
    if st.rigid:
        # torque the rigid drive delivers to the link, net of its own rotor and friction
        n = rigid.ratio
        joint_torque = (
            joint_torque + n * f.rigid_torque - n**2 * (rigid.inertia * accel + rigid.damping * v)
        )
        if st.coulomb:
            joint_torque = joint_torque - n * f.rigid_coulomb
    if st.elastic:
        joint_torque = joint_torque + f.spring_torque
    return Rates(sea_torque, sea_accel, sea_coulomb, sea_error, joint_torque)


JOINT_SIGNALS = (
    "q",
    "dq",
    "ddq",
    "reference",
    "demand",
    "joint_torque",
    "sea_demand",
    "spring_torque",
    "measured_spring_torque",
    "load_torque",
)
"""The per-joint signals :meth:`ClosedLoop.evaluate` can return, in the order of a
trajectory table's columns and of the compiled field's joint signals
(:func:`jointlab.sim.kernel.signals`); the motor torques and speeds are per motor."""


JOINT_ACCUMULATORS = (
    StateName.POS_ERR2,
    StateName.TORQUE_ERR2,
    StateName.SEA_ERR2,
    StateName.JOINT_FRICTION,
    StateName.LOAD_WORK,
)
"""The per-joint accumulators, in the order :func:`joint_rates` returns their rates."""


def joint_rates(pos_err, torque_err, sea_err, v, joint_friction, load):
    """Rates of the per-joint accumulators (:data:`JOINT_ACCUMULATORS`), elementwise.

    An accumulator whose slice is empty (no SEA, no load) is computed and dropped.
    """
    return (
        pos_err**2,  # [rad²]
        torque_err**2,  # [N²·m²]
        sea_err**2,  # [N²·m²]
        joint_friction * v**2,  # [W]
        load * v,  # [W]
    )


MOTOR_ACCUMULATORS = (
    StateName.HEAT,
    StateName.FRICTION,
    StateName.WORK,
    StateName.SUPPLY_NO_REGEN,
    StateName.COULOMB,
)
"""The per-motor accumulators, in the order :func:`motor_rates` returns their rates.  To
add one: a :class:`StateName`, its size in :class:`ClosedLoop`, a name here and one rate
line in :func:`motor_rates`; the numpy and the compiled path both pick it up."""


def motor_rates(torque, speed, kt, resistance, damping, coulomb):
    """Rates of the per-motor accumulators (:data:`MOTOR_ACCUMULATORS`), elementwise. [W]

    torque τ_m [N·m], speed ω_m [rad/s], kt [N·m/A], resistance R [Ω], damping B
    [N·m·s/rad], coulomb the Coulomb torque [N·m] (0 where off).
    """
    current = torque / kt
    heat = current**2 * resistance  # copper loss (τ_m/K_t)² R
    work = torque * speed  # motor work
    return (
        heat,
        damping * speed**2,  # viscous friction
        work,
        np.maximum(heat + work, 0.0),  # supply power V·I = I²R + τ_m ω_m, no regeneration
        coulomb * speed,  # Coulomb friction
    )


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
        self._reflected = None
        if params.rigid is not None:
            r = params.rigid
            self._reflected = reflected_inertia(r.ratio, r.inertia)[:, :, None] * np.eye(nj)
        # the model's parameters as the pure functions (loop_forces, loop_rates) take them
        self.structure = Structure(
            demand=DEMAND_CODES[demand],
            rigid=params.rigid is not None,
            elastic=params.elastic is not None,
            split=params.cutoff is not None,
            coulomb=params.physics.coulomb,
            coulomb_speed=float(params.physics.coulomb_speed),
            error_form=params.torque_derivative != "measured",
        )
        self.gains = LoopTerms(
            kp=params.kp,
            kd=params.kd,
            joint_friction=params.robot.joint_friction,
            stiffness=_or_zero(params.stiffness),
            torque_kp=_or_zero(params.torque_kp),
            torque_kd=_or_zero(params.torque_kd),
            cutoff=_or_zero(params.cutoff),
        )
        self.rigid = _drive_terms(params.rigid)
        self.elastic = _drive_terms(params.elastic)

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
        The physics is in the pure functions :func:`loop_forces`, :func:`loop_rates`,
        :func:`joint_rates` and :func:`motor_rates`; this method reads the state, adds the
        robot's mass matrix and bias, and lays the rates out in state order.
        """
        p = self.params
        s = self.slices
        st = self.structure
        q, v = x[:, s[StateName.Q]], x[:, s[StateName.V]]
        zeros = np.zeros_like(q)
        generator = x[:, s[StateName.GENERATOR]]
        ref = p.reference.signal(t, generator)
        theta = omega = low = zeros
        if st.elastic:
            theta, omega = x[:, s[StateName.THETA]], x[:, s[StateName.OMEGA]]
        if st.split:
            low = x[:, s[StateName.SPLIT]]
        noise: np.ndarray | float = 0.0
        noise_rate: np.ndarray | float = 0.0
        load: np.ndarray | float = 0.0
        if p.torque_noise is not None:
            noise, noise_rate = p.torque_noise.value(t), p.torque_noise.rate(t)
        if p.load is not None:
            load = p.load.value(t)
        f = loop_forces(
            st, q, v, theta, omega, low, ref, zeros, noise, noise_rate, load,
            self.gains, self.rigid, self.elastic,
        )  # fmt: skip

        if self.locked_link:
            accel = zeros
        else:
            mass = p.robot.mass_matrix(q)
            if self._reflected is not None:
                mass = mass + self._reflected
            net = f.force - p.robot.bias(q, v)
            if self._locked is not None:
                held = self._locked
                mass = mass.copy()
                mass[:, held, :] = 0.0
                mass[:, :, held] = 0.0
                mass[:, held, held] = 1.0
                net = np.where(held, 0.0, net)
            accel = _solve(mass, net)
        ref_rate = zeros
        if st.elastic and st.error_form and not st.split and st.demand != 2:
            ref_rate = p.reference.rate(t, generator)
        r = loop_rates(
            st, f, accel, v, omega, ref_rate, zeros, self.gains, self.rigid, self.elastic
        )

        dyn = [v, accel]
        if st.elastic:
            dyn += [omega, r.sea_accel]
        if st.split:
            dyn.append(f.split_rate)
        dyn.append(p.reference.state_derivative(generator))
        if dynamics_only:
            return np.concatenate(dyn, axis=1)

        def motors(rigid_value, elastic_value):
            parts = ([rigid_value] if st.rigid else []) + ([elastic_value] if st.elastic else [])
            return parts[0] if len(parts) == 1 else np.concatenate(parts, axis=1)

        tau_m = motors(f.rigid_torque, r.sea_torque)
        w_m = motors(f.rigid_speed, omega)
        dx = np.empty((x.shape[0], self.n_state))
        dx[:, : self.n_dynamic] = np.concatenate(dyn, axis=1)
        rates = zip(
            JOINT_ACCUMULATORS,
            joint_rates(
                ref - q, f.demand - r.joint_torque, r.sea_error, v, self.gains.joint_friction, load
            ),
            strict=True,
        )
        for name, rate in rates:
            if s[name].stop > s[name].start:
                dx[:, s[name]] = rate
        coulomb = motors(f.rigid_coulomb, r.sea_coulomb)
        rates = zip(
            MOTOR_ACCUMULATORS,
            motor_rates(tau_m, w_m, self._kt, self._resistance, self._damping, coulomb),
            strict=True,
        )
        for name, rate in rates:
            if s[name].stop > s[name].start:
                dx[:, s[name]] = rate
        if not signals:
            return dx
        out = {
            "q": q,
            "dq": v,
            "ddq": accel,
            "reference": ref,
            "demand": f.demand,
            "joint_torque": r.joint_torque,
            "motor_torque": tau_m,
            "motor_speed": w_m,
        }
        if st.elastic:
            out["sea_demand"] = f.sea_demand
            out["spring_torque"] = f.spring_torque
            if p.torque_noise is not None:
                out["measured_spring_torque"] = f.measured
        if p.load is not None:
            out["load_torque"] = load
        return dx, out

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
