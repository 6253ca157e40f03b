"""The compiled field of a planar chain (the 3-DOF leg) for :mod:`jointlab.sim.kernel_numba`.

The chain's field is the arm's, joint by joint: the same pure functions of
:mod:`jointlab.sim.system` (:func:`~jointlab.sim.system.loop_forces`,
:func:`~jointlab.sim.system.loop_rates`, :func:`~jointlab.sim.system.joint_rates`,
:func:`~jointlab.sim.system.motor_rates`) on one joint's scalars, the chain's M(q) and
h + G from :mod:`jointlab.models.chain` (:func:`~jointlab.models.chain.chain_kinematics`,
:func:`~jointlab.models.chain.chain_mass`, :func:`~jointlab.models.chain.chain_bias`,
which ``_ChainArrays`` calls on columns of candidates), the squat's q*(t) from
:mod:`jointlab.models.squat` (:func:`~jointlab.models.squat.squat_cycle`,
:func:`~jointlab.models.squat.squat_height`, :func:`~jointlab.models.squat.squat_angles`),
and the n×n solve (:func:`solve`, Cholesky: M is symmetric positive definite).

:func:`lanes_rate` picks the field by the type of its `tape` argument, so that the
integrators of :mod:`jointlab.sim.kernel_numba` (one loop for every robot) compile once
per robot: the arm's tape (the tasks' pieces, the disturbances), or the chain's scratch
(signals, M, force, work) of :func:`jointlab.sim.kernel._chain_scratch`.  The loops step
a block of candidates together, one lane each; the chain's field runs lane by lane
(:func:`chain_lanes`) and writes each lane's signals (in the order of
:func:`jointlab.sim.kernel.signals` for n joints; the arm's
:data:`jointlab.sim.kernel.SIGNALS` is its one-joint case) into the block's signal
rows, as the arm's does.
"""

from __future__ import annotations

from typing import Any

import numba
from numba import types
from numba.extending import overload, register_jitable

from jointlab.models import chain as _chain
from jointlab.models import squat as _squat
from jointlab.sim import system as _model
from jointlab.sim.kernel import (
    CHAIN,
    GRAVITY,
    J_COM,
    J_COM_INERTIA,
    J_ELASTIC,
    J_HELD,
    J_KINETIC_POINT,
    J_LENGTH,
    J_MASS,
    J_PARAMS,
    J_POINT,
    J_RIGID,
    S_CYCLE,
    S_CYCLES,
    S_MOVES,
    S_SHAPE,
)
from jointlab.sim.system import (
    JOINT_ACCUMULATORS,
    MOTOR_ACCUMULATORS,
    DriveTerms,
    Forces,
    LoopTerms,
)

for fn in (
    _chain._rows,
    _chain.chain_work_rows,
    _chain.chain_kinematics,
    _chain.chain_mass,
    _chain.chain_bias,
    _squat.minimum_jerk,
    _squat.squat_cycle,
    _squat.squat_height,
    _squat.squat_angles,
):
    register_jitable(fn)
njit: Any = numba.njit  # its stubs do not list the _nrt option
chain_work_rows, chain_kinematics = _chain.chain_work_rows, _chain.chain_kinematics
chain_mass, chain_bias = _chain.chain_mass, _chain.chain_bias
squat_cycle, squat_height, squat_angles = (
    _squat.squat_cycle,
    _squat.squat_height,
    _squat.squat_angles,
)
loop_forces, loop_rates = _model.loop_forces, _model.loop_rates
joint_rates, motor_rates = _model.joint_rates, _model.motor_rates
reflected_inertia = _model.reflected_inertia
n_joint_acc, n_motor_acc = len(JOINT_ACCUMULATORS), len(MOTOR_ACCUMULATORS)
DIFFERENCE_STEP = _squat.DIFFERENCE_STEP
N_FORCES = len(Forces._fields)


@register_jitable
def solve(a, b):
    """Solve a y = b in place for a symmetric positive definite a (n×n): its Cholesky
    factor overwrites a's lower triangle, y overwrites b."""
    n = b.shape[0]
    for j in range(n):
        d = a[j, j]
        for k in range(j):
            d -= a[j, k] * a[j, k]
        d = d**0.5
        a[j, j] = d
        for i in range(j + 1, n):
            s = a[i, j]
            for k in range(j):
                s -= a[i, k] * a[j, k]
            a[i, j] = s / d
    for i in range(n):  # L z = b
        s = b[i]
        for k in range(i):
            s -= a[i, k] * b[k]
        b[i] = s / a[i, i]
    for i in range(n - 1, -1, -1):  # Lᵀ y = z
        s = b[i]
        for k in range(i + 1, n):
            s -= a[k, i] * b[k]
        b[i] = s / a[i, i]


@register_jitable
def motor_accumulators(dx, moff, m, torque, speed, kt, resistance, damping, coulomb):
    """The per-motor accumulators' rates (jointlab.sim.system.motor_rates) of motor
    slot m into dx (``moff``: each accumulator's first column, −1 where absent): each of
    the chain's motors."""
    mr = motor_rates(torque, speed, kt, resistance, damping, coulomb)
    for a in range(n_motor_acc):
        if moff[a] >= 0:
            dx[moff[a] + m] = mr[a]


@register_jitable
def at(row, p, n, k):
    """Joint k's parameter p of the chain's table row (parameter-major blocks)."""
    return row[CHAIN + p * n + k]


@register_jitable
def joint_drive(row, p, n, k):
    """Joint k's drive whose parameters start at p (J_RIGID, J_ELASTIC)."""
    return DriveTerms(
        at(row, p, n, k),
        at(row, p + 1, n, k),
        at(row, p + 2, n, k),
        at(row, p + 3, n, k),
        at(row, p + 4, n, k),
    )


@register_jitable
def joint_gains(row, n, k):
    """Joint k's controller and joint parameters (the arm's KP … CUT, per joint)."""
    return LoopTerms(
        at(row, 0, n, k),
        at(row, 1, n, k),
        at(row, 2, n, k),
        at(row, 3, n, k),
        at(row, 4, n, k),
        at(row, 5, n, k),
        at(row, 6, n, k),
    )


@register_jitable
def squat_at(t, row, base):
    """The squat's (q1, q2, q3) at t (:class:`jointlab.models.squat.SquatProfile.value`)
    from its parameters at column `base` of the row."""
    s = base + S_SHAPE
    cycle = row[base + S_CYCLE]
    index = squat_cycle(t, cycle, row[base + S_CYCLES])
    move = row[base + S_MOVES + int(index)]
    y = squat_height(t, index, move, cycle, row[s + 2], row[s + 3])
    return squat_angles(
        y,
        row[s],
        row[s + 1],
        row[s + 2],
        row[s + 3],
        row[s + 4],
        row[s + 5],
        row[s + 6],
        row[s + 7],
    )


@register_jitable
def squat_reference(t, row, n, work, ref, ref_rate, with_rate):
    """The squat's q* at t into work[ref:ref + 3], and where `with_rate` its central
    difference (:meth:`~jointlab.models.squat.SquatProfile.value_and_derivative`) into
    work[ref_rate:ref_rate + 3]."""
    base = CHAIN + J_PARAMS * n
    a, b, c = squat_at(t, row, base)
    work[ref], work[ref + 1], work[ref + 2] = a, b, c
    if with_rate:
        dt = DIFFERENCE_STEP
        a1, b1, c1 = squat_at(t + dt, row, base)
        a2, b2, c2 = squat_at(t - dt, row, base)
        work[ref_rate] = (a1 - a2) / (2 * dt)
        work[ref_rate + 1] = (b1 - b2) / (2 * dt)
        work[ref_rate + 2] = (c1 - c2) / (2 * dt)
    else:
        work[ref_rate] = work[ref_rate + 1] = work[ref_rate + 2] = 0.0


@njit(cache=True, _nrt=False)
def chain_rate(t, x, dx, row, st, locked, lay, joff, moff, tape):
    """The closed loop's field at (t, x) of one chain candidate (parameters `row`, laid
    out by :func:`jointlab.sim.kernel._pack`), into dx, and its signals into the
    scratch's first array (:func:`jointlab.sim.kernel.signals` order; without numba's
    runtime a compiled function returns no array it did not get).  ``tape``: the
    candidate's scratch (signals, M, force, work)."""
    sig, mass, force, work = tape
    n = mass.shape[0]
    fo = chain_work_rows(n)  # then each joint's Forces, q*, dq*/dt
    ref, ref_rate = fo + N_FORCES * n, fo + (N_FORCES + 1) * n
    q, v = x[lay[0] : lay[0] + n], x[lay[1] : lay[1] + n]
    with_rate = st.elastic and st.error_form and not st.split and st.demand != 2
    squat_reference(t, row, n, work, ref, ref_rate, with_rate)
    for k in range(n):
        theta = omega = low = 0.0
        if st.elastic:
            theta, omega = x[lay[2] + k], x[lay[3] + k]
        if st.split:
            low = x[lay[4] + k]
        gains = joint_gains(row, n, k)
        rigid, elastic = joint_drive(row, J_RIGID, n, k), joint_drive(row, J_ELASTIC, n, k)
        f = loop_forces(
            st, q[k], v[k], theta, omega, low, work[ref + k], 0.0, 0.0, 0.0, 0.0,
            gains, rigid, elastic,
        )  # fmt: skip
        for j in range(N_FORCES):
            work[fo + N_FORCES * k + j] = f[j]
    if locked:
        for k in range(n):
            force[k] = 0.0
    else:  # M(q) q̈ = F − h − G, M with the rigid drives' n² J on its diagonal
        # the links' parameters: views of the row (a view cannot be returned without
        # numba's runtime, so they are taken here)
        c = CHAIN
        link_mass = row[c + J_MASS * n : c + (J_MASS + 1) * n]
        com_inertia = row[c + J_COM_INERTIA * n : c + (J_COM_INERTIA + 1) * n]
        com = row[c + J_COM * n : c + (J_COM + 1) * n]
        length = row[c + J_LENGTH * n : c + (J_LENGTH + 1) * n]
        point = row[c + J_POINT * n : c + (J_POINT + 1) * n]
        kinetic = row[c + J_KINETIC_POINT * n : c + (J_KINETIC_POINT + 1) * n]
        chain_kinematics(q, length, com, work)
        chain_mass(link_mass, com_inertia, kinetic, work, mass)
        chain_bias(link_mass, com, length, kinetic, point, row[GRAVITY], v, work, force)
        for k in range(n):
            if st.rigid:
                ratio, inertia = at(row, J_RIGID, n, k), at(row, J_RIGID + 1, n, k)
                mass[k, k] = mass[k, k] + reflected_inertia(ratio, inertia)
            force[k] = work[fo + N_FORCES * k + N_FORCES - 1] - force[k]
        for k in range(n):  # a held joint (locked_joints): M's row and column the
            if at(row, J_HELD, n, k) != 0.0:  # identity, its force zero, so q̈_k = 0
                for j in range(n):
                    mass[k, j] = 0.0
                    mass[j, k] = 0.0
                mass[k, k] = 1.0
                force[k] = 0.0
        solve(mass, force)  # force: q̈ now
    s = 4 * n  # the joints' signals after the 2n motors' torque and speed
    for m in range(n, 2 * n):
        sig[2 * m] = sig[2 * m + 1] = 0.0
    for k in range(n):
        o = fo + N_FORCES * k
        f = Forces(
            work[o], work[o + 1], work[o + 2], work[o + 3], work[o + 4],
            work[o + 5], work[o + 6], work[o + 7], work[o + 8], work[o + 9],
        )  # fmt: skip
        accel = force[k]
        omega = x[lay[3] + k] if st.elastic else 0.0
        gains = joint_gains(row, n, k)
        rigid, elastic = joint_drive(row, J_RIGID, n, k), joint_drive(row, J_ELASTIC, n, k)
        r = loop_rates(st, f, accel, v[k], omega, work[ref_rate + k], 0.0, gains, rigid, elastic)
        dx[lay[0] + k] = v[k]
        dx[lay[1] + k] = accel
        if st.elastic:
            dx[lay[2] + k] = omega
            dx[lay[3] + k] = r.sea_accel
        if st.split:
            dx[lay[4] + k] = f.split_rate
        ref_k = work[ref + k]
        jr = joint_rates(
            ref_k - q[k], f.demand - r.joint_torque, r.sea_error, v[k], gains.joint_friction, 0.0
        )
        for a in range(n_joint_acc):
            if joff[a] >= 0:
                dx[joff[a] + k] = jr[a]
        m = k  # motor order: the rigid drives, then the elastic ones
        if st.rigid:
            kt, resistance = at(row, J_RIGID + 5, n, k), at(row, J_RIGID + 6, n, k)
            torque, speed = f.rigid_torque, f.rigid_speed
            motor_accumulators(
                dx, moff, m, torque, speed, kt, resistance, rigid.damping, f.rigid_coulomb
            )
            sig[2 * m], sig[2 * m + 1] = torque, speed
            m += n
        if st.elastic:
            kt, resistance = at(row, J_ELASTIC + 5, n, k), at(row, J_ELASTIC + 6, n, k)
            motor_accumulators(
                dx, moff, m, r.sea_torque, omega, kt, resistance, elastic.damping, r.sea_coulomb
            )
            sig[2 * m], sig[2 * m + 1] = r.sea_torque, omega
        sig[s + k] = q[k]
        sig[s + n + k] = v[k]
        sig[s + 2 * n + k] = accel
        sig[s + 3 * n + k] = ref_k
        sig[s + 4 * n + k] = f.demand
        sig[s + 5 * n + k] = r.joint_torque
        sig[s + 6 * n + k] = f.sea_demand
        sig[s + 7 * n + k] = f.spring_torque
        sig[s + 8 * n + k] = f.measured  # a chain has no sensor noise here (coverage)
        sig[s + 9 * n + k] = 0.0  # nor a load


@njit(cache=True, _nrt=False)
def chain_lanes(t, x, dx, i0, nb, table, st, locked, layout, tape, lanes):
    """The chain's field on lanes 0…nb−1 (candidates i0…i0+nb−1) at (t, x), for the
    lane loops of :mod:`jointlab.sim.kernel_numba`: :func:`chain_rate` lane by lane on
    a contiguous copy of the lane's state (the scratch's chain rows), its rates into
    dx and its signals into the lanes' signal rows."""
    sig, one = lanes[2], lanes[13]
    x1, dx1 = one[0], one[1]
    lay, joff, moff = layout
    n = x.shape[0]
    for b in range(nb):
        for c in range(n):
            x1[c] = x[c, b]
        chain_rate(t, x1, dx1, table[i0 + b], st, locked, lay, joff, moff, tape)
        for c in range(n):
            dx[c, b] = dx1[c]
        signals = tape[0]
        for s in range(signals.shape[0]):
            sig[s, b] = signals[s]


def lanes_rate(t, x, dx, i0, nb, table, st, locked, layout, tape, lanes):
    """The closed loop's field on lanes 0…nb−1 of a block, for the compiled integrators:
    the arm's (:func:`jointlab.sim.kernel_numba.arm_lanes`) or the chain's
    (:func:`chain_lanes`), by the type of `tape` (compiled code only)."""
    raise NotImplementedError("lanes_rate is compiled only (jointlab.sim.kernel_numba)")


def _is_chain(tape) -> bool:
    """The chain's scratch (signals, M, force, work: arrays of 1, 2, 1 and 1 dimensions),
    not the arm's tape (five arrays, the second of one dimension)."""
    if not isinstance(tape, types.BaseTuple) or len(tape) != 4:
        return False
    members: Any = tape  # numba's tuple type iterates over its members' types
    second = list(members)[1]
    return isinstance(second, types.Array) and second.ndim == 2


LANE_OPTIONS: Any = {"_nrt": False, "error_model": "numpy"}  # numba's stubs omit _nrt


@overload(lanes_rate, jit_options=LANE_OPTIONS)
def _lanes_rate(t, x, dx, i0, nb, table, st, locked, layout, tape, lanes):
    if _is_chain(tape):
        return chain_lanes.py_func
    from jointlab.sim.kernel_numba import arm_lanes

    # a call of the compiled field, optimised on its own: one call per block of lanes
    def arm(t, x, dx, i0, nb, table, st, locked, layout, tape, lanes):
        arm_lanes(t, x, dx, i0, nb, table, st, locked, layout, tape, lanes)

    return arm
