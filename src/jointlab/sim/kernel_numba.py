"""The compiled loops of :mod:`jointlab.sim.kernel` (numba; imported only when it runs).

Module-level, so that numba caches them on disk; :mod:`jointlab.sim.kernel` sets the
cache folder before importing this module.

Compiled without numba's reference-counted runtime (``_nrt=False``): the caller
allocates the outputs and the scratch rows.  With it, every call and every array view
in the step loop counted references with atomic operations, which cost several times
the arithmetic of a step.
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numba.extending import register_jitable

from jointlab.models.arm import arm_bias, arm_mass
from jointlab.models.noise import noise_rate_terms, noise_terms
from jointlab.models.physics import coulomb_friction_torque, envelope_margin, thermal_step
from jointlab.models.references import (
    chirp_frequency,
    chirp_phase,
    chirp_rate,
    chirp_signal,
    sinusoid_generator_rate,
    sinusoid_signal,
)
from jointlab.models.task import piece_value_rate
from jointlab.sim import system as _model
from jointlab.sim.integrate import DIVERGENCE_LIMIT
from jointlab.sim.kernel import (
    AMPLITUDE,
    BJ,
    CUT,
    ELASTIC,
    F0,
    F1,
    GRAVITY,
    INERTIA,
    KD,
    KP,
    LOAD_ROW,
    NOISE_ROW,
    OFFSET,
    OMEGA,
    REFERENCE,
    RIGID,
    SINUSOID,
    SWEEP_TIME,
    TASK,
    TASK_BREAK,
    TASK_DURATION,
    TASK_PERIODIC,
    TASK_PIECE,
    TASK_PIECES,
    TKD,
    TKP,
    K,
)
from jointlab.sim.kernel_chain import (  # the arm's field or the chain's
    motor_accumulators,
    rate,
    signal,
    signal_count,
)
from jointlab.sim.system import JOINT_ACCUMULATORS, DriveTerms, LoopTerms

for fn in (
    _model._clip,
    _model.loop_forces,
    _model.loop_rates,
    _model.joint_rates,
    _model.motor_rates,
    _model.reflected_inertia,
    coulomb_friction_torque,
    envelope_margin,
    thermal_step,
    arm_mass,
    arm_bias,
    sinusoid_signal,
    sinusoid_generator_rate,
    chirp_phase,
    chirp_frequency,
    chirp_signal,
    chirp_rate,
    piece_value_rate,
    noise_terms,
    noise_rate_terms,
):
    register_jitable(fn)
njit: Any = numba.njit  # its stubs do not list the _nrt option
loop_forces, loop_rates = _model.loop_forces, _model.loop_rates
joint_rates = _model.joint_rates
reflected_inertia = _model.reflected_inertia
n_joint_acc = len(JOINT_ACCUMULATORS)


@njit(cache=True, _nrt=False, inline="always")
def drive(row, start):
    return DriveTerms(row[start], row[start + 1], row[start + 2], row[start + 3], row[start + 4])


@njit(cache=True, _nrt=False)
def task_reference(t, row, tape):
    """A sampled task's r and dr/dt at time t: this candidate's pieces of the tape."""
    breaks, mid, coefficients = tape[0], tape[1], tape[2]
    a, b, n = int(row[TASK_PIECE]), int(row[TASK_BREAK]), int(row[TASK_PIECES])
    return piece_value_rate(
        t,
        breaks[b : b + n + 1],
        mid[a : a + n],
        coefficients[:, a : a + n],
        row[TASK_DURATION],
        row[TASK_PERIODIC] != 0.0,
    )


@njit(cache=True, _nrt=False)
def chirp_reference(t, row, st):
    """A chirp's r and dr/dt at time t (its rate only where the SEA's error-derivative
    form reads it, as on the numpy path)."""
    sweep = int(row[REFERENCE])
    a, f0, f1, big_t = row[AMPLITUDE], row[F0], row[F1], row[SWEEP_TIME]
    value = chirp_signal(t, a, f0, f1, big_t, sweep)
    rate = 0.0
    if st.elastic and st.error_form and not st.split and st.demand != 2:
        rate = chirp_rate(t, a, f0, f1, big_t, sweep)
    return value, rate


@njit(cache=True, _nrt=False)
def disturbance(t, sinusoids, i):
    """Candidate i's sum of sinusoids at t and its exact rate
    (jointlab.models.noise.noise_terms, noise_rate_terms): ``sinusoids`` (amplitude, ω,
    φ) × (candidates, components) of the tape."""
    value = rate = 0.0
    for c in range(sinusoids.shape[2]):
        a, w, p = sinusoids[0, i, c], sinusoids[1, i, c], sinusoids[2, i, c]
        value += noise_terms(t, a, w, p)
        rate += noise_rate_terms(t, a, w, p)
    return value, rate


@njit(cache=True, _nrt=False, inline="always")
def reference(t, x, row, st, gen, tape):
    """The reference r and its rate dr/dt at time t.  ``tape``: every task's pieces,
    (breaks, midpoints, coefficients) laid end to end (jointlab.sim.kernel).

    The task's and the chirp's branches are functions of their own: inlined here, their
    array slices and calls made every call of the field several times dearer, taken or
    not (measured: 23 ns against 1.7 ns per call on a sinusoid)."""
    kind = row[REFERENCE]
    if kind == SINUSOID:  # from its generator states
        return sinusoid_signal(row[OFFSET], x[gen]), x[gen + 1]
    if kind == TASK:
        return task_reference(t, row, tape)
    return chirp_reference(t, row, st)


@njit(cache=True, _nrt=False)
def arm_rate(t, x, dx, row, st, locked, lay, joff, moff, tape):
    """The arm's closed-loop field at (t, x) for one candidate (parameters `row`), into dx
    (the loops call it through :func:`rate`, which picks the arm's or the chain's field);
    returns its signals, in the order of :data:`jointlab.sim.kernel.SIGNALS` (motor 0's
    torque and speed, motor 1's, then q, q̇, q̈, r, τ*, the joint torque, τ*_s, τ_e, the
    measured τ_e and the load)."""
    q, v = x[lay[0]], x[lay[1]]
    theta = omega = low = 0.0
    if st.elastic:
        theta, omega = x[lay[2]], x[lay[3]]
    if st.split:
        low = x[lay[4]]
    gen = lay[5]
    ref, ref_rate = reference(t, x, row, st, gen, tape)
    gains = LoopTerms(row[KP], row[KD], row[BJ], row[K], row[TKP], row[TKD], row[CUT])
    rigid, elastic = drive(row, RIGID), drive(row, ELASTIC)
    noise = noise_rate = load = 0.0  # the torque-sensor noise, the load (tape rows)
    if row[NOISE_ROW] >= 0.0:
        noise, noise_rate = disturbance(t, tape[3], int(row[NOISE_ROW]))
    if row[LOAD_ROW] >= 0.0:
        load = disturbance(t, tape[4], int(row[LOAD_ROW]))[0]
    f = loop_forces(
        st, q, v, theta, omega, low, ref, 0.0, noise, noise_rate, load, gains, rigid, elastic
    )
    accel = 0.0
    if not locked:  # the arm's M and bias (jointlab.models.arm), plus the rigid drive's n² J
        mass = arm_mass(row[INERTIA], q)
        if st.rigid:
            mass = mass + reflected_inertia(rigid.ratio, rigid.inertia)
        accel = (f.force - arm_bias(row[GRAVITY], q)) / mass
    r = loop_rates(st, f, accel, v, omega, ref_rate, 0.0, gains, rigid, elastic)
    dx[lay[0]] = v
    dx[lay[1]] = accel
    if st.elastic:
        dx[lay[2]] = omega
        dx[lay[3]] = r.sea_accel
    if st.split:
        dx[lay[4]] = f.split_rate
    if gen >= 0:
        dx[gen], dx[gen + 1] = sinusoid_generator_rate(x[gen], x[gen + 1], row[OMEGA])
    friction = gains.joint_friction
    jr = joint_rates(ref - q, f.demand - r.joint_torque, r.sea_error, v, friction, load)
    for k in range(n_joint_acc):
        if joff[k] >= 0:
            dx[joff[k]] = jr[k]
    if st.rigid:
        tau0, w0, c0, kt0, r0, b0 = (
            f.rigid_torque,
            f.rigid_speed,
            f.rigid_coulomb,
            row[RIGID + 5],
            row[RIGID + 6],
            rigid.damping,
        )
    else:
        tau0, w0, c0, kt0, r0, b0 = (
            r.sea_torque,
            omega,
            r.sea_coulomb,
            row[ELASTIC + 5],
            row[ELASTIC + 6],
            elastic.damping,
        )
    motor_accumulators(dx, moff, 0, tau0, w0, kt0, r0, b0, c0)
    tau1 = w1 = 0.0
    if st.rigid and st.elastic:  # motor 1: the SEA's
        tau1, w1 = r.sea_torque, omega
        kt1, r1 = row[ELASTIC + 5], row[ELASTIC + 6]
        motor_accumulators(dx, moff, 1, tau1, w1, kt1, r1, elastic.damping, r.sea_coulomb)
    return (
        tau0,
        w0,
        tau1,
        w1,
        q,
        v,
        accel,
        ref,
        f.demand,
        r.joint_torque,
        f.sea_demand,
        f.spring_torque,
        f.measured,
        load,
    )


@njit(cache=True, _nrt=False, inline="always")
def keep(rec, row, k, sig, cols):
    """Record sample k of the signals `sig` into row `row` of the series block `rec`
    (column cols[s] for signal s of :data:`jointlab.sim.kernel.SIGNALS`, −1: not kept)."""
    for s in range(signal_count(sig)):
        if cols[s] >= 0:
            rec[row, k, cols[s]] = signal(sig, s)


@njit(cache=True, _nrt=False)
def motor_physics(i, k, sig, steady_index, n_motors, physics):
    """The collector's per-sample physics (jointlab.sim.simulate._Collector.sample) for
    candidate i at sample k: the winding temperature rise stepped by
    jointlab.models.physics.thermal_step from the sampled heat power, its peak, and
    from the steady window on the smallest margin to the voltage envelope
    (jointlab.models.physics.envelope_margin).  ``physics``: (flags [on, envelope,
    four-quadrant, thermal], dt, motor data (batch, motors, 5: Kt, R, V, R_th, τ_th),
    margin, rise, peak rise, heat power), the last four (batch, motors), in place."""
    flags, dt, data, margin, rise, peak_rise, heat = physics
    for m in range(n_motors):
        torque, speed = signal(sig, 2 * m), signal(sig, 2 * m + 1)
        kt, resistance = data[i, m, 0], data[i, m, 1]
        if flags[3] != 0:
            power = (torque / kt) ** 2 * resistance
            if k > 0:
                step = thermal_step(
                    rise[i, m], heat[i, m], power, dt[0], data[i, m, 3], data[i, m, 4]
                )
                rise[i, m] = step
                # np.maximum, as the collector: a NaN (a motor without thermal data)
                # propagates, where max() would drop it
                peak_rise[i, m] = np.maximum(peak_rise[i, m], step)
            heat[i, m] = power
        if flags[1] != 0 and k >= steady_index:
            voltage = data[i, m, 2]
            if flags[2] != 0:
                got = envelope_margin(torque, speed, kt, resistance, voltage, "four-quadrant")
            else:
                got = envelope_margin(torque, speed, kt, resistance, voltage, "symmetric")
            margin[i, m] = np.minimum(margin[i, m], got)


@njit(cache=True, _nrt=False, inline="always")
def take(
    i,
    k,
    x,
    n_dyn,
    sig,
    steady_index,
    last,
    steady,
    final,
    final_state,
    peak_t,
    peak_w,
    n_motors,
    rec,
    rec_rows,
    cols,
    physics,
):
    """Sample k of candidate i (what jointlab.sim.simulate's collector keeps), and its
    recorded signals in row rec_rows[i] of `rec` (where ``cols`` keeps any); with the
    physics checks on, the winding temperature and the envelope margin (`physics`)."""
    if rec_rows.shape[0] > 0:
        keep(rec, rec_rows[i], k, sig, cols)
    if physics[0][0] != 0:
        motor_physics(i, k, sig, steady_index, n_motors, physics)
    if k == steady_index:
        for c in range(n_dyn, x.shape[0]):
            steady[i, c - n_dyn] = x[c]
    if k == last:
        for c in range(x.shape[0]):
            final_state[i, c] = x[c]
            if c >= n_dyn:
                final[i, c - n_dyn] = x[c]
    if k >= steady_index:  # motor m's torque and speed: signals 2m, 2m + 1
        peak_t[i, 0] = max(peak_t[i, 0], abs(signal(sig, 0)))
        peak_w[i, 0] = max(peak_w[i, 0], abs(signal(sig, 1)))
        if n_motors > 1:
            peak_t[i, 1] = max(peak_t[i, 1], abs(signal(sig, 2)))
            peak_w[i, 1] = max(peak_w[i, 1], abs(signal(sig, 3)))
        for m in range(2, n_motors):  # a chain's further motors
            peak_t[i, m] = max(peak_t[i, m], abs(signal(sig, 2 * m)))
            peak_w[i, m] = max(peak_w[i, m], abs(signal(sig, 2 * m + 1)))


@njit(cache=True, _nrt=False, inline="always")
def escaped(x, n_dyn):
    for c in range(n_dyn):
        if not abs(x[c]) <= DIVERGENCE_LIMIT:
            return True
    return False


@njit(cache=True, _nrt=False)
def dead_samples(
    i,
    k,
    x,
    f,
    row,
    st,
    locked,
    lay,
    joff,
    moff,
    tape,
    dt,
    n_dyn,
    n_samples,
    steady_index,
    steady,
    final,
    final_state,
    peak_t,
    peak_w,
    n_motors,
    rec,
    rec_rows,
    cols,
    physics,
):
    """Samples k, k + 1, … of candidate i, which diverged at sample k: as on the numpy
    path (jointlab.sim.simulate._run), its state is zero from then on and each sample
    takes the signals of that state at the sample's time."""
    for c in range(x.shape[0]):
        x[c] = 0.0
    for j in range(k, n_samples):
        sig = rate(j * dt, x, f, row, st, locked, lay, joff, moff, tape)
        take(
            i,
            j,
            x,
            n_dyn,
            sig,
            steady_index,
            n_samples - 1,
            steady,
            final,
            final_state,
            peak_t,
            peak_w,
            n_motors,
            rec,
            rec_rows,
            cols,
            physics,
        )


@njit(cache=True, _nrt=False, inline="always")
def remainder(t, s, ds, out, lin, n_dyn, row, st, locked, lay, joff, moff, tape):
    """N = f − L s on the dynamic rows at the stage (t, s), into `out` (ds: scratch for
    the field), as jointlab.sim.integrate.ExponentialRK4._remainder forms it."""
    rate(t, s, ds, row, st, locked, lay, joff, moff, tape)
    for a in range(n_dyn):
        lx = 0.0
        for c in range(n_dyn):
            lx += lin[a, c] * s[c]
        out[a] = ds[a] - lx


@njit(cache=True, _nrt=False, inline="always")
def half_stage(m, u, v, w, scale, out, n_dyn):
    """out = [E½ Q][u; scale·v − w] on the dynamic rows (an ETDRK4 stage)."""
    for a in range(n_dyn):
        acc = 0.0
        for c in range(n_dyn):
            acc += m[a, c] * u[c]
        for c in range(n_dyn):
            acc += m[a, n_dyn + c] * (scale * v[c] - w[c])
        out[a] = acc


@njit(cache=True, _nrt=False)
def etdrk4_start(
    ts, h, x, f, y, work, half, full, lin, n_dyn, row, st, locked, lay, joff, moff, tape
):
    """One ETDRK4 step's dynamic states from (ts, x), f the field there, into y[:n_dyn]:
    the stages of jointlab.sim.integrate.ExponentialRK4.step (its matrices `half`, `full`
    and Jacobian `lin`), at ts + h/2, ts + h/2 and ts + h.  The accumulators of the
    stages are x's; the caller integrates them on the end points, as ExponentialAdams."""
    n = x.shape[0]
    a, b, c, ds = work[4], work[5], work[6], work[7]
    nu, na, nb, nc, zero = work[8], work[9], work[10], work[11], work[12]
    for k in range(n_dyn):
        lx = 0.0
        for j in range(n_dyn):
            lx += lin[k, j] * x[j]
        nu[k] = f[k] - lx
        zero[k] = 0.0
    for k in range(n_dyn, n):
        a[k] = b[k] = c[k] = x[k]
    half_stage(half, x, nu, zero, 1.0, a, n_dyn)  # a = [E½ Q][x; N(x)]
    remainder(ts + 0.5 * h, a, ds, na, lin, n_dyn, row, st, locked, lay, joff, moff, tape)
    half_stage(half, x, na, zero, 1.0, b, n_dyn)  # b = [E½ Q][x; N(a)]
    remainder(ts + 0.5 * h, b, ds, nb, lin, n_dyn, row, st, locked, lay, joff, moff, tape)
    half_stage(half, a, nb, nu, 2.0, c, n_dyn)  # c = [E½ Q][a; 2N(b) − N(x)]
    remainder(ts + h, c, ds, nc, lin, n_dyn, row, st, locked, lay, joff, moff, tape)
    for k in range(n_dyn):  # x⁺ = [E f1 2f2 f3][x; N(x); N(a) + N(b); N(c)]
        acc = 0.0
        for j in range(n_dyn):
            acc += full[k, j] * x[j]
        for j in range(n_dyn):
            acc += full[k, n_dyn + j] * nu[j]
        for j in range(n_dyn):
            acc += full[k, 2 * n_dyn + j] * (na[j] + nb[j])
        for j in range(n_dyn):
            acc += full[k, 3 * n_dyn + j] * nc[j]
        y[k] = acc


@njit(nogil=True, cache=True, _nrt=False)
def run_rk4(
    x0,
    table,
    st,
    locked,
    lay,
    joff,
    moff,
    tape,
    n_dyn,
    n_motors,
    h,
    nsub,
    n_samples,
    steady_index,
    dt,
    steady,
    final,
    final_state,
    peak_t,
    peak_w,
    died,
    rec,
    rec_rows,
    cols,
    physics,
    work,
):
    batch, n = x0.shape
    x, f, k2, k3, k4, y = work[0], work[1], work[2], work[3], work[4], work[5]
    for i in range(batch):
        row = table[i]
        for c in range(n):
            x[c] = x0[i, c]
        sig = rate(0.0, x, f, row, st, locked, lay, joff, moff, tape)
        take(
            i,
            0,
            x,
            n_dyn,
            sig,
            steady_index,
            n_samples - 1,
            steady,
            final,
            final_state,
            peak_t,
            peak_w,
            n_motors,
            rec,
            rec_rows,
            cols,
            physics,
        )
        for k in range(1, n_samples):
            tk = k * dt
            for j in range(nsub):
                ts = tk - dt + j * h  # the step's start, as jointlab.sim.simulate times it
                for c in range(n):
                    y[c] = x[c] + (0.5 * h) * f[c]
                rate(ts + 0.5 * h, y, k2, row, st, locked, lay, joff, moff, tape)
                for c in range(n):
                    y[c] = x[c] + (0.5 * h) * k2[c]
                rate(ts + 0.5 * h, y, k3, row, st, locked, lay, joff, moff, tape)
                for c in range(n):
                    y[c] = x[c] + h * k3[c]
                rate(ts + h, y, k4, row, st, locked, lay, joff, moff, tape)
                for c in range(n):
                    x[c] = x[c] + (h / 6.0) * (f[c] + 2.0 * (k2[c] + k3[c]) + k4[c])
                sig = rate(ts + h, x, f, row, st, locked, lay, joff, moff, tape)
            if escaped(x, n_dyn):
                died[i] = k * dt
                dead_samples(
                    i,
                    k,
                    x,
                    f,
                    row,
                    st,
                    locked,
                    lay,
                    joff,
                    moff,
                    tape,
                    dt,
                    n_dyn,
                    n_samples,
                    steady_index,
                    steady,
                    final,
                    final_state,
                    peak_t,
                    peak_w,
                    n_motors,
                    rec,
                    rec_rows,
                    cols,
                    physics,
                )
                break
            take(
                i,
                k,
                x,
                n_dyn,
                sig,
                steady_index,
                n_samples - 1,
                steady,
                final,
                final_state,
                peak_t,
                peak_w,
                n_motors,
                rec,
                rec_rows,
                cols,
                physics,
            )


@njit(nogil=True, cache=True, _nrt=False)
def run_etdab4(
    x0,
    table,
    st,
    locked,
    lay,
    joff,
    moff,
    tape,
    n_dyn,
    n_motors,
    h,
    nsub,
    n_samples,
    steady_index,
    dt,
    mats,
    rows,
    lin_rows,
    order,
    start_half,
    start_full,
    start_lin,
    starts,
    steady,
    final,
    final_state,
    peak_t,
    peak_w,
    died,
    rec,
    rec_rows,
    cols,
    physics,
    work,
    hist,
):
    batch, n = x0.shape
    r = rows.shape[0]
    x, f, y, g = work[0], work[1], work[2], work[3]
    for i in range(batch):
        row = table[i]
        for c in range(n):
            x[c] = x0[i, c]
        for b in range(order * r):
            hist[b] = 0.0
        filled = 0
        sig = rate(0.0, x, f, row, st, locked, lay, joff, moff, tape)
        take(
            i,
            0,
            x,
            n_dyn,
            sig,
            steady_index,
            n_samples - 1,
            steady,
            final,
            final_state,
            peak_t,
            peak_w,
            n_motors,
            rec,
            rec_rows,
            cols,
            physics,
        )
        for k in range(1, n_samples):
            tk = k * dt
            for j in range(nsub):
                ts = tk - dt + j * h  # the step's start, as jointlab.sim.simulate times it
                # the history N_n, N_n−1, … flat (order × r), newest first: shifted by
                # one step, element by element (a slice copy of overlapping memory
                # allocates a temporary)
                for b in range(order * r - 1, r - 1, -1):
                    hist[b] = hist[b - r]
                for a in range(r):  # N = f − L x on the nonlinear rows
                    lx = 0.0
                    for c in range(n_dyn):
                        lx += lin_rows[i, a, c] * x[c]
                    hist[a] = f[rows[a]] - lx
                filled = min(filled + 1, order)
                if starts and filled < order:  # an input of time: ETDRK4 while it fills
                    etdrk4_start(
                        ts,
                        h,
                        x,
                        f,
                        y,
                        work,
                        start_half[i],
                        start_full[i],
                        start_lin[i],
                        n_dyn,
                        row,
                        st,
                        locked,
                        lay,
                        joff,
                        moff,
                        tape,
                    )
                else:
                    m = mats[filled - 1, i]
                    width = filled * r
                    for a in range(n_dyn):  # x⁺ = [E hβ0 …][x; N_n; …]: two flat loops
                        acc = 0.0
                        for c in range(n_dyn):
                            acc += m[a, c] * x[c]
                        for b in range(width):
                            acc += m[a, n_dyn + b] * hist[b]
                        y[a] = acc
                for c in range(n_dyn, n):
                    y[c] = x[c]
                sig = rate(ts + h, y, g, row, st, locked, lay, joff, moff, tape)
                for c in range(n_dyn, n):  # accumulators: trapezoidal rule
                    y[c] = x[c] + (0.5 * h) * (f[c] + g[c])
                for c in range(n):
                    x[c] = y[c]
                    f[c] = g[c]
            if escaped(x, n_dyn):
                died[i] = k * dt
                dead_samples(
                    i,
                    k,
                    x,
                    f,
                    row,
                    st,
                    locked,
                    lay,
                    joff,
                    moff,
                    tape,
                    dt,
                    n_dyn,
                    n_samples,
                    steady_index,
                    steady,
                    final,
                    final_state,
                    peak_t,
                    peak_w,
                    n_motors,
                    rec,
                    rec_rows,
                    cols,
                    physics,
                )
                break
            take(
                i,
                k,
                x,
                n_dyn,
                sig,
                steady_index,
                n_samples - 1,
                steady,
                final,
                final_state,
                peak_t,
                peak_w,
                n_motors,
                rec,
                rec_rows,
                cols,
                physics,
            )


KERNELS = {"rk4": run_rk4, "etdab4": run_etdab4}

Structure = _model.Structure


@njit(cache=True, _nrt=False)
def field_rate(
    t,
    x,
    dx,
    row,
    demand,
    rigid,
    elastic,
    split,
    coulomb,
    coulomb_speed,
    error_form,
    locked,
    lay,
    joff,
    moff,
    breaks,
    mid,
    coefficients,
    noise,
    load,
):
    """:func:`rate` called from Python (jointlab.sim.kernel.Field): the structure's
    fields and the tape's arrays come one by one, plain values that numba's dispatcher
    types in a fraction of the time a named tuple takes."""
    st = Structure(demand, rigid, elastic, split, coulomb, coulomb_speed, error_form)
    tape = (breaks, mid, coefficients, noise, load)
    return rate(t, x, dx, row, st, locked, lay, joff, moff, tape)


@njit(cache=True, _nrt=False)
def chain_field_rate(
    t,
    x,
    dx,
    row,
    demand,
    rigid,
    elastic,
    split,
    coulomb,
    coulomb_speed,
    error_form,
    locked,
    lay,
    joff,
    moff,
    signals,
    mass,
    force,
    work,
):
    """:func:`rate` of a chain called from Python (jointlab.sim.kernel.Field), as
    :func:`field_rate` is the arm's: the chain's scratch (signals, M, force, work of
    jointlab.sim.kernel._chain_scratch) comes one array at a time; the signals are
    written into `signals` (jointlab.sim.kernel.signals order) and nothing is returned."""
    st = Structure(demand, rigid, elastic, split, coulomb, coulomb_speed, error_form)
    rate(t, x, dx, row, st, locked, lay, joff, moff, (signals, mass, force, work))
