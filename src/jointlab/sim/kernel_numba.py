"""The compiled loops of :mod:`jointlab.sim.kernel` (numba; imported only when it runs).

Module-level, so that numba caches them on disk; :mod:`jointlab.sim.kernel` sets the
cache folder before importing this module.

The loops step a block of candidates together, lane by lane (:data:`jointlab.sim.
kernel.LANES` of them): every state, stage and parameter is a row over the block's
lanes, and each operation is a loop over the lanes, which the compiler may turn into
vector instructions (it does for the integrators' updates, and for the arm's arithmetic
under the rigid drive's structure, :func:`rigid_position_lanes`; under the others the
branches on the structure's run-time fields keep that loop scalar).  Each lane's
arithmetic is the one-candidate arithmetic, in the same order, so a lane's numbers do
not depend on its neighbours.  The arm's field
(:func:`arm_lanes`) copies the lanes' parameters and states into fixed rows of one
scratch array, takes the calls of each lane's inputs (its reference, noise, load and
gravity moment), then runs the model's arithmetic (:func:`arm_core`) over the lanes on
that scratch alone, at offsets the compiler knows: no run-time overlap checks between
arrays, and no negative-index wrap (:func:`cell`).

Compiled without numba's reference-counted runtime (``_nrt=False``): the caller
allocates the outputs and the scratch.  With it, every call and every array view in the
step loop counted references with atomic operations, which cost several times the
arithmetic of a step.  Compiled with numpy's error model: a division by zero gives inf
or nan, as on the numpy path, instead of a branch out of the loop that would keep the
compiler from vectorising it.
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
    CORE_PARAMS,
    CUT,
    ELASTIC,
    F0,
    F1,
    GRAVITY,
    INERTIA,
    KD,
    KP,
    LANES,
    LOAD_ROW,
    NOISE_ROW,
    OFFSET,
    OMEGA,
    REFERENCE,
    RIGID,
    SCRATCH_INPUTS,
    SCRATCH_RATES,
    SCRATCH_SIGNALS,
    SCRATCH_STATES,
    SINUSOID,
    SLOT_JOINT,
    SLOT_MOTOR,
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
from jointlab.sim.kernel_chain import lanes_rate
from jointlab.sim.system import JOINT_ACCUMULATORS, MOTOR_ACCUMULATORS, DriveTerms, LoopTerms

# the model's pure functions, inlined where they are called: the lane loops vectorise
# only what they see whole
inlined: tuple[Any, ...] = (
    _model._clip,
    _model.loop_forces,
    _model.loop_rates,
    _model.joint_rates,
    _model.motor_rates,
    _model.reflected_inertia,
    coulomb_friction_torque,
    arm_mass,
    arm_bias,
    sinusoid_signal,
    sinusoid_generator_rate,
)
called: tuple[Any, ...] = (
    envelope_margin,
    thermal_step,
    chirp_phase,
    chirp_frequency,
    chirp_signal,
    chirp_rate,
    piece_value_rate,
    noise_terms,
    noise_rate_terms,
)
for fn in inlined:
    register_jitable(inline="always", _nrt=False, error_model="numpy")(fn)
for fn in called:
    register_jitable(_nrt=False, error_model="numpy")(fn)
njit: Any = numba.njit  # its stubs do not list the _nrt option
loop_forces, loop_rates = _model.loop_forces, _model.loop_rates
joint_rates, motor_rates = _model.joint_rates, _model.motor_rates
reflected_inertia = _model.reflected_inertia
n_joint_acc, n_motor_acc = len(JOINT_ACCUMULATORS), len(MOTOR_ACCUMULATORS)
POSITION = _model.DEMAND_CODES["position"]
OPTIONS = {"cache": True, "_nrt": False, "error_model": "numpy"}


@njit(**OPTIONS)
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


@njit(**OPTIONS)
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


@njit(**OPTIONS)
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


@njit(inline="always", **OPTIONS)
def reference(t, s, c, row, st, tape):
    """The reference r and its rate dr/dt at time t: a sinusoid's from its generator
    states (s, c), a task's from the tape (breaks, midpoints, coefficients laid end to
    end, jointlab.sim.kernel), a chirp's from its formula.  The task's and the chirp's
    branches are functions of their own: inlined, their slices and calls made every
    call dearer, taken or not."""
    kind = row[REFERENCE]
    if kind == SINUSOID:
        return sinusoid_signal(row[OFFSET], s), c
    if kind == TASK:
        return task_reference(t, row, tape)
    return chirp_reference(t, row, st)


@njit(inline="always", **OPTIONS)
def cell(row, b):
    """Where lane b of row `row` of the arm field's scratch is in the flat scratch
    (jointlab.sim.kernel.SCRATCH_ROWS rows of LANES): an unsigned index, for which numba
    adds no negative-index wrap, so that the compiler sees each row's lanes as one
    contiguous run at a known offset from every other row's."""
    return np.uint64(row * LANES + b)


@njit(inline="always", **OPTIONS)
def drive(sc, start, b):
    """A drive's terms of lane b, from the scratch's parameter rows."""
    return DriveTerms(
        sc[cell(start, b)],
        sc[cell(start + 1, b)],
        sc[cell(start + 2, b)],
        sc[cell(start + 3, b)],
        sc[cell(start + 4, b)],
    )


@njit(inline="always", **OPTIONS)
def arm_core(sc, b, st, locked):
    """The arm's closed-loop field of lane b: the model's pure functions
    (jointlab.sim.system) on the lane's parameters, states and inputs, read from the
    rows of the scratch `sc` (jointlab.sim.kernel.SCRATCH_*), into its rate rows (in
    the order of jointlab.sim.kernel.arm_slots) and signal rows
    (:data:`jointlab.sim.kernel.SIGNALS`).  Every row is read whole, the absent states
    as their 0, since a load under a condition would keep the loop from being
    vectorised."""
    x0, u0 = SCRATCH_STATES, SCRATCH_INPUTS
    q, v = sc[cell(x0, b)], sc[cell(x0 + 1, b)]
    theta, omega, low = sc[cell(x0 + 2, b)], sc[cell(x0 + 3, b)], sc[cell(x0 + 4, b)]
    ref, ref_rate = sc[cell(u0, b)], sc[cell(u0 + 1, b)]
    noise, noise_rate, load = sc[cell(u0 + 2, b)], sc[cell(u0 + 3, b)], sc[cell(u0 + 4, b)]
    gains = LoopTerms(
        sc[cell(KP, b)],
        sc[cell(KD, b)],
        sc[cell(BJ, b)],
        sc[cell(K, b)],
        sc[cell(TKP, b)],
        sc[cell(TKD, b)],
        sc[cell(CUT, b)],
    )
    rigid, elastic = drive(sc, RIGID, b), drive(sc, ELASTIC, b)
    f = loop_forces(
        st, q, v, theta, omega, low, ref, 0.0, noise, noise_rate, load, gains, rigid, elastic
    )
    accel = 0.0
    if not locked:  # the arm's M and bias (jointlab.models.arm), plus the rigid drive's n² J
        mass = arm_mass(sc[cell(INERTIA, b)], q)
        if st.rigid:
            mass = mass + reflected_inertia(rigid.ratio, rigid.inertia)
        accel = (f.force - sc[cell(u0 + 5, b)]) / mass  # the bias: an input row
    r = loop_rates(st, f, accel, v, omega, ref_rate, 0.0, gains, rigid, elastic)
    y = SCRATCH_RATES
    sc[cell(y, b)] = v
    sc[cell(y + 1, b)] = accel
    sc[cell(y + 2, b)] = omega
    sc[cell(y + 3, b)] = r.sea_accel
    sc[cell(y + 4, b)] = f.split_rate
    # the generator's rates (0 states where there is none, then not kept)
    rate_s, rate_c = sinusoid_generator_rate(
        sc[cell(x0 + 5, b)], sc[cell(x0 + 6, b)], sc[cell(OMEGA, b)]
    )
    sc[cell(y + 5, b)], sc[cell(y + 6, b)] = rate_s, rate_c
    jr = joint_rates(
        ref - q, f.demand - r.joint_torque, r.sea_error, v, gains.joint_friction, load
    )
    for k in range(n_joint_acc):
        sc[cell(y + SLOT_JOINT + k, b)] = jr[k]
    if st.rigid:
        tau0, w0, c0, kt0, r0, b0 = (
            f.rigid_torque,
            f.rigid_speed,
            f.rigid_coulomb,
            sc[cell(RIGID + 5, b)],
            sc[cell(RIGID + 6, b)],
            rigid.damping,
        )
    else:
        tau0, w0, c0, kt0, r0, b0 = (
            r.sea_torque,
            omega,
            r.sea_coulomb,
            sc[cell(ELASTIC + 5, b)],
            sc[cell(ELASTIC + 6, b)],
            elastic.damping,
        )
    m0 = motor_rates(tau0, w0, kt0, r0, b0, c0)
    for a in range(n_motor_acc):
        sc[cell(y + SLOT_MOTOR + a, b)] = m0[a]
    # motor 1, the SEA's where the joint has both drives (elsewhere its rows are not kept
    # and its signals are 0); computed either way, since stores under a condition would
    # keep the loop from being vectorised
    both = st.rigid and st.elastic
    tau1 = r.sea_torque if both else 0.0
    w1 = omega if both else 0.0
    m1 = motor_rates(
        tau1,
        w1,
        sc[cell(ELASTIC + 5, b)],
        sc[cell(ELASTIC + 6, b)],
        elastic.damping,
        r.sea_coulomb,
    )
    for a in range(n_motor_acc):
        sc[cell(y + SLOT_MOTOR + n_motor_acc + a, b)] = m1[a]
    z = SCRATCH_SIGNALS
    sc[cell(z, b)], sc[cell(z + 1, b)], sc[cell(z + 2, b)] = tau0, w0, tau1
    sc[cell(z + 3, b)], sc[cell(z + 4, b)], sc[cell(z + 5, b)] = w1, q, v
    sc[cell(z + 6, b)], sc[cell(z + 7, b)], sc[cell(z + 8, b)] = accel, ref, f.demand
    sc[cell(z + 9, b)], sc[cell(z + 10, b)] = r.joint_torque, f.sea_demand
    sc[cell(z + 11, b)], sc[cell(z + 12, b)] = f.spring_torque, f.measured
    sc[cell(z + 13, b)] = load


@njit(**OPTIONS)
def core_lanes(sc, nb, st, locked):
    """:func:`arm_core` on lanes 0…nb−1 of the scratch `sc`.  The structure's fields
    are run-time values here, and the branches on them keep the compiler from
    vectorising the loop (its remark: too many memory checks needed)."""
    for b in range(nb):
        arm_core(sc, b, st, locked)


@njit(**OPTIONS)
def rigid_position_lanes(sc, nb, coulomb_speed, error_form):
    """:func:`core_lanes` for a rigid drive alone under position demand, without the
    split, Coulomb friction or a held link (the DD and QDD arm, the sweeps' and
    selections' usual structure): the same model's arithmetic with that structure as
    constants, so that its branches fold away and the compiler vectorises the loop
    over the lanes (8 wide under AVX-512).  The same numbers, bit for bit: each lane's
    operations and their order are those of the scalar loop."""
    st = _model.Structure(POSITION, True, False, False, False, coulomb_speed, error_form)
    for b in range(nb):
        arm_core(sc, b, st, False)


@njit(**OPTIONS)
def arm_lanes(t, x, dx, i0, nb, table, st, locked, layout, tape, lanes):
    """The arm's field on lanes 0…nb−1 (candidates i0…i0+nb−1) at (t, x): the rates into
    dx, the signals into the scratch's signal rows.  First the lanes' parameters and
    states into the scratch's rows (``lanes``' flat scratch), then each lane's inputs
    (calls: its reference, noise, load and the arm's gravity moment), then the
    arithmetic over the lanes (:func:`rigid_position_lanes` or :func:`core_lanes`), then
    the rates into their state rows (``lanes``' map, −1: absent)."""
    sc, p, slots = lanes[1], lanes[3], lanes[4]
    for k in range(CORE_PARAMS):
        for b in range(nb):
            sc[cell(k, b)] = p[k, np.uint64(i0 + b)]  # unsigned: contiguous loads
    # q, v, θ, ω, the split, the generator's two: the state rows of the first seven rate
    # rows (jointlab.sim.kernel._slots; 0 where absent)
    for j in range(7):
        src = slots[j]
        if src >= 0:
            for b in range(nb):
                sc[cell(SCRATCH_STATES + j, b)] = x[src, b]
        else:
            for b in range(nb):
                sc[cell(SCRATCH_STATES + j, b)] = 0.0
    x0, u0 = SCRATCH_STATES, SCRATCH_INPUTS
    for b in range(nb):
        row = table[i0 + b]
        ref, ref_rate = reference(t, sc[cell(x0 + 5, b)], sc[cell(x0 + 6, b)], row, st, tape)
        noise = noise_rate = load = 0.0  # the torque-sensor noise, the load (tape rows)
        if row[NOISE_ROW] >= 0.0:
            noise, noise_rate = disturbance(t, tape[3], int(row[NOISE_ROW]))
        if row[LOAD_ROW] >= 0.0:
            load = disturbance(t, tape[4], int(row[LOAD_ROW]))[0]
        sc[cell(u0, b)], sc[cell(u0 + 1, b)], sc[cell(u0 + 2, b)] = ref, ref_rate, noise
        sc[cell(u0 + 3, b)], sc[cell(u0 + 4, b)] = noise_rate, load
        sc[cell(u0 + 5, b)] = arm_bias(row[GRAVITY], sc[cell(x0, b)])
    if st.demand == POSITION and st.rigid and not (st.elastic or st.split or st.coulomb or locked):
        rigid_position_lanes(sc, nb, st.coulomb_speed, st.error_form)
    else:
        core_lanes(sc, nb, st, locked)
    for k in range(slots.shape[0]):
        r = slots[k]
        if r >= 0:
            for b in range(nb):
                dx[r, b] = sc[cell(SCRATCH_RATES + k, b)]


@njit(inline="always", **OPTIONS)
def keep(rec, row, k, sig, lane, cols):
    """Record sample k of lane `lane`'s signals `sig` into row `row` of the series block
    `rec` (column cols[s] for signal s of :func:`jointlab.sim.kernel.signals`, −1: not
    kept)."""
    for s in range(sig.shape[0]):
        if cols[s] >= 0:
            rec[row, k, cols[s]] = sig[s, lane]


@njit(**OPTIONS)
def motor_physics(i, k, sig, lane, steady_index, n_motors, physics):
    """The collector's per-sample physics (jointlab.sim.simulate._Collector.sample) for
    candidate i at sample k: the winding temperature rise stepped by
    jointlab.models.physics.thermal_step from the sampled heat power, its peak, and
    from the steady window on the smallest margin to the voltage envelope
    (jointlab.models.physics.envelope_margin).  ``physics``: (flags [on, envelope,
    four-quadrant, thermal], dt, motor data (batch, motors, 5: Kt, R, V, R_th, τ_th),
    margin, rise, peak rise, heat power), the last four (batch, motors), in place."""
    flags, dt, data, margin, rise, peak_rise, heat = physics
    for m in range(n_motors):
        torque, speed = sig[2 * m, lane], sig[2 * m + 1, lane]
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


@njit(inline="always", **OPTIONS)
def take_sample(i, k, x, lane, sig, slot, kept):
    """Sample k of candidate i but its peaks: lane `lane` of the states x and lane `slot`
    of the signals `sig` (what jointlab.sim.simulate's collector keeps); its recorded
    signals in row rec_rows[i] of the series block, where ``cols`` keeps any; with the
    physics checks on, the winding temperature and the envelope margin; the steady and
    final states.  ``kept``: (n_dyn, steady index, last sample, n_motors, steady, final,
    final_state, peak torque, peak speed, series block, rec_rows, cols, physics)."""
    n_dyn, steady_index, last, n_motors = kept[0], kept[1], kept[2], kept[3]
    steady, final, final_state = kept[4], kept[5], kept[6]
    rec, rec_rows, cols, physics = kept[9], kept[10], kept[11], kept[12]
    if rec_rows.shape[0] > 0:
        keep(rec, rec_rows[i], k, sig, slot, cols)
    if physics[0][0] != 0:
        motor_physics(i, k, sig, slot, steady_index, n_motors, physics)
    n = x.shape[0]
    if k == steady_index:
        for c in range(n_dyn, n):
            steady[i, c - n_dyn] = x[c, lane]
    if k == last:
        for c in range(n):
            final_state[i, c] = x[c, lane]
            if c >= n_dyn:
                final[i, c - n_dyn] = x[c, lane]


@njit(inline="always", **OPTIONS)
def take_peaks(i, sig, slot, kept):
    """Candidate i's peak motor torques and speeds so far, with lane `slot` of the
    signals (motor m's torque and speed: signals 2m, 2m + 1); from the steady window
    on."""
    n_motors, peak_t, peak_w = kept[3], kept[7], kept[8]
    for m in range(n_motors):
        peak_t[i, m] = max(peak_t[i, m], abs(sig[2 * m, slot]))
        peak_w[i, m] = max(peak_w[i, m], abs(sig[2 * m + 1, slot]))


@njit(inline="always", **OPTIONS)
def take(i, k, x, lane, sig, slot, kept):
    """Sample k of candidate i (:func:`take_sample`, then :func:`take_peaks` from the
    steady window on)."""
    take_sample(i, k, x, lane, sig, slot, kept)
    if k >= kept[1]:
        take_peaks(i, sig, slot, kept)


@njit(inline="always", **OPTIONS)
def peak_lanes(nb, sig, dead, peaks, n_motors):
    """The block's running peaks (row 2m: motor m's |torque|, 2m + 1: its |speed|, the
    rows of the signals) with this sample of the live lanes: :func:`take_peaks`'s max,
    in a lane loop the compiler vectorises; a dead lane keeps its value."""
    for m in range(2 * n_motors):
        for b in range(nb):
            got = max(peaks[m, b], abs(sig[m, b]))
            peaks[m, b] = got if dead[b] == 0 else peaks[m, b]


@njit(inline="always", **OPTIONS)
def keep_peaks(i0, nb, peaks, kept):
    """The block's running peaks into its candidates' rows of the peak arrays, once, at
    the end of the block's live samples (the rows were 0 until then, the collector's
    start; :func:`dead_samples` goes on from there with :func:`take_peaks`)."""
    n_motors, peak_t, peak_w = kept[3], kept[7], kept[8]
    for b in range(nb):
        for m in range(n_motors):
            peak_t[i0 + b, m] = peaks[2 * m, b]
            peak_w[i0 + b, m] = peaks[2 * m + 1, b]


@njit(inline="always", **OPTIONS)
def start_peaks(nb, peaks):
    """The block's running peaks at 0, as the collector's peak arrays start."""
    for m in range(peaks.shape[0]):
        for b in range(nb):
            peaks[m, b] = 0.0


@njit(inline="always", **OPTIONS)
def take_lanes(i0, nb, k, x, sig, dead, kept, peaks):
    """Sample k of every live lane of the block (candidates i0…i0+nb−1): what
    :func:`take` does, with the lane loop inside each part, the first part's loop run
    only at the samples where it does something (recording, physics checks, the steady
    window's start, the last sample), and the peaks kept in the block's rows `peaks`
    (:func:`peak_lanes`, written out by :func:`keep_peaks`)."""
    steady_index, last, rec_rows, physics = kept[1], kept[2], kept[10], kept[12]
    if rec_rows.shape[0] > 0 or physics[0][0] != 0 or k == steady_index or k == last:
        for b in range(nb):
            if dead[b] == 0:
                take_sample(i0 + b, k, x, b, sig, b, kept)
    if k >= steady_index:
        peak_lanes(nb, sig, dead, peaks, kept[3])


@njit(**OPTIONS)
def escape(i0, nb, k, x, n_dyn, dt, died, dead, since):
    """Mark the lanes whose dynamic states left the divergence limit at sample k: their
    time in ``died``, their first dead sample in ``since``; their states are zero from
    then on (their later samples are taken by :func:`dead_samples`)."""
    for b in range(nb):
        if dead[b] != 0:
            for c in range(x.shape[0]):
                x[c, b] = 0.0
            continue
        for c in range(n_dyn):
            if not abs(x[c, b]) <= DIVERGENCE_LIMIT:
                died[i0 + b] = k * dt
                dead[b], since[b] = 1, k
                for j in range(x.shape[0]):
                    x[j, b] = 0.0
                break


@njit(**OPTIONS)
def dead_samples(i0, nb, dead, since, dt, table, st, locked, layout, tape, lanes, kept):
    """The samples of the block's lanes that diverged: as on the numpy path
    (jointlab.sim.simulate._run), a candidate's state is zero from its divergence on and
    each sample takes the signals of that state at the sample's time.  Run once the
    block is done, on lane 0 of the scratch."""
    work, sig = lanes[0], lanes[2]
    z, dz = work[11], work[12]  # lane 0 of whole rows: the loops' own array type
    n_samples = kept[2] + 1
    for b in range(nb):
        if dead[b] == 0:
            continue
        for c in range(z.shape[0]):
            z[c, 0] = 0.0
        for j in range(since[b], n_samples):
            lanes_rate(j * dt, z, dz, i0 + b, 1, table, st, locked, layout, tape, lanes)
            take(i0 + b, j, z, 0, sig, 0, kept)


@njit(**OPTIONS)
def start_block(i0, nb, x0, x, dead):
    """Lanes 0…nb−1 of the block at the initial states of candidates i0…i0+nb−1."""
    for b in range(nb):
        dead[b] = 0
        for c in range(x.shape[0]):
            x[c, b] = x0[i0 + b, c]


@njit(nogil=True, **OPTIONS)
def run_rk4(
    x0,
    table,
    st,
    locked,
    layout,
    tape,
    h,
    nsub,
    n_samples,
    dt,
    died,
    kept,
    lanes,
):
    """Classical RK4 of every candidate, a block of lanes at a time (the stages of
    jointlab.sim.integrate.ClassicalRK4, at its stage times)."""
    batch = x0.shape[0]
    work, sig, dead, since = lanes[0], lanes[2], lanes[5], lanes[6]
    n, width = work.shape[1], work.shape[2]
    x, f, y, k2, k3, k4 = work[0], work[1], work[2], work[4], work[5], work[6]
    peaks = work[18]  # the block's running peaks (take_lanes)
    n_dyn = kept[0]
    for i0 in range(0, batch, width):
        nb = min(width, batch - i0)
        start_block(i0, nb, x0, x, dead)
        lanes_rate(0.0, x, f, i0, nb, table, st, locked, layout, tape, lanes)
        start_peaks(nb, peaks)
        take_lanes(i0, nb, 0, x, sig, dead, kept, peaks)
        for k in range(1, n_samples):
            tk = k * dt
            for j in range(nsub):
                ts = tk - dt + j * h  # the step's start, as jointlab.sim.simulate times it
                for c in range(n):
                    for b in range(nb):
                        y[c, b] = x[c, b] + (0.5 * h) * f[c, b]
                lanes_rate(ts + 0.5 * h, y, k2, i0, nb, table, st, locked, layout, tape, lanes)
                for c in range(n):
                    for b in range(nb):
                        y[c, b] = x[c, b] + (0.5 * h) * k2[c, b]
                lanes_rate(ts + 0.5 * h, y, k3, i0, nb, table, st, locked, layout, tape, lanes)
                for c in range(n):
                    for b in range(nb):
                        y[c, b] = x[c, b] + h * k3[c, b]
                lanes_rate(ts + h, y, k4, i0, nb, table, st, locked, layout, tape, lanes)
                for c in range(n):
                    for b in range(nb):
                        x[c, b] = x[c, b] + (h / 6.0) * (
                            f[c, b] + 2.0 * (k2[c, b] + k3[c, b]) + k4[c, b]
                        )
                lanes_rate(ts + h, x, f, i0, nb, table, st, locked, layout, tape, lanes)
            escape(i0, nb, k, x, n_dyn, dt, died, dead, since)
            take_lanes(i0, nb, k, x, sig, dead, kept, peaks)
        keep_peaks(i0, nb, peaks, kept)
        dead_samples(i0, nb, dead, since, dt, table, st, locked, layout, tape, lanes, kept)


@njit(inline="always", **OPTIONS)
def linear_part(lin, s, out, n_dyn, nb):
    """out = L s on the dynamic rows, lane by lane (L per lane: (n_dyn, n_dyn, lanes))."""
    for a in range(n_dyn):
        for b in range(nb):
            out[a, b] = 0.0
        for c in range(n_dyn):
            for b in range(nb):
                out[a, b] += lin[a, c, b] * s[c, b]


@njit(inline="always", **OPTIONS)
def remainder(t, s, ds, out, lin, n_dyn, i0, nb, table, st, locked, layout, tape, lanes):
    """N = f − L s on the dynamic rows at the stage (t, s), into `out` (ds: scratch for
    the field), as jointlab.sim.integrate.ExponentialRK4._remainder forms it."""
    lanes_rate(t, s, ds, i0, nb, table, st, locked, layout, tape, lanes)
    linear_part(lin, s, out, n_dyn, nb)
    for a in range(n_dyn):
        for b in range(nb):
            out[a, b] = ds[a, b] - out[a, b]


@njit(inline="always", **OPTIONS)
def half_stage(m, u, v, w, scale, out, n_dyn, nb):
    """out = [E½ Q][u; scale·v − w] on the dynamic rows (an ETDRK4 stage; m per lane:
    (n_dyn, 2 n_dyn, lanes))."""
    for a in range(n_dyn):
        for b in range(nb):
            out[a, b] = 0.0
        for c in range(n_dyn):
            for b in range(nb):
                out[a, b] += m[a, c, b] * u[c, b]
        for c in range(n_dyn):
            for b in range(nb):
                out[a, b] += m[a, n_dyn + c, b] * (scale * v[c, b] - w[c, b])


@njit(**OPTIONS)
def etdrk4_start(ts, h, x, f, y, n_dyn, i0, nb, table, st, locked, layout, tape, lanes):
    """One ETDRK4 step's dynamic states from (ts, x), f the field there, into y[:n_dyn]:
    the stages of jointlab.sim.integrate.ExponentialRK4.step (its matrices `half`, `full`
    and Jacobian `lin` per lane, the scratch's start rows), at ts + h/2, ts + h/2 and
    ts + h.  The accumulators of the stages are x's; the caller integrates them on the
    end points, as ExponentialAdams."""
    work = lanes[0]
    half, full, lin = lanes[10], lanes[11], lanes[12]
    n = x.shape[0]
    a, bs, c, ds = work[7], work[8], work[9], work[10]
    nu, na, nbb, nc, zero = work[13], work[14], work[15], work[16], work[17]
    linear_part(lin, x, nu, n_dyn, nb)
    for k in range(n_dyn):
        for b in range(nb):
            nu[k, b] = f[k, b] - nu[k, b]
            zero[k, b] = 0.0
    for k in range(n_dyn, n):
        for b in range(nb):
            a[k, b] = bs[k, b] = c[k, b] = x[k, b]
    half_stage(half, x, nu, zero, 1.0, a, n_dyn, nb)  # a = [E½ Q][x; N(x)]
    remainder(ts + 0.5 * h, a, ds, na, lin, n_dyn, i0, nb, table, st, locked, layout, tape, lanes)
    half_stage(half, x, na, zero, 1.0, bs, n_dyn, nb)  # b = [E½ Q][x; N(a)]
    remainder(
        ts + 0.5 * h, bs, ds, nbb, lin, n_dyn, i0, nb, table, st, locked, layout, tape, lanes
    )
    half_stage(half, a, nbb, nu, 2.0, c, n_dyn, nb)  # c = [E½ Q][a; 2N(b) − N(x)]
    remainder(ts + h, c, ds, nc, lin, n_dyn, i0, nb, table, st, locked, layout, tape, lanes)
    for k in range(n_dyn):  # x⁺ = [E f1 2f2 f3][x; N(x); N(a) + N(b); N(c)]
        for b in range(nb):
            y[k, b] = 0.0
        for j in range(n_dyn):
            for b in range(nb):
                y[k, b] += full[k, j, b] * x[j, b]
        for j in range(n_dyn):
            for b in range(nb):
                y[k, b] += full[k, n_dyn + j, b] * nu[j, b]
        for j in range(n_dyn):
            for b in range(nb):
                y[k, b] += full[k, 2 * n_dyn + j, b] * (na[j, b] + nbb[j, b])
        for j in range(n_dyn):
            for b in range(nb):
                y[k, b] += full[k, 3 * n_dyn + j, b] * nc[j, b]


@njit(**OPTIONS)
def load_block(i0, nb, source, target):
    """Each lane's matrices: target[..., b] = source[i0 + b] (source (batch, p, q))."""
    for b in range(nb):
        for u in range(source.shape[1]):
            for v in range(source.shape[2]):
                target[u, v, b] = source[i0 + b, u, v]


@njit(nogil=True, **OPTIONS)
def run_etdab4(
    x0,
    table,
    st,
    locked,
    layout,
    tape,
    h,
    nsub,
    n_samples,
    dt,
    mats,
    rows,
    lin_rows,
    order,
    start_half,
    start_full,
    start_lin,
    starts,
    died,
    kept,
    lanes,
):
    """ETDAB4 of every candidate, a block of lanes at a time (the steps of
    jointlab.sim.integrate.ExponentialAdams, its matrices `mats` per order filled,
    under an input of time its ETDRK4 starter while the history fills)."""
    batch = x0.shape[0]
    work, sig, dead, since = lanes[0], lanes[2], lanes[5], lanes[6]
    hist, step, lin, half, full, lin_start = (
        lanes[7],
        lanes[8],
        lanes[9],
        lanes[10],
        lanes[11],
        lanes[12],
    )
    n, width = work.shape[1], work.shape[2]
    r = rows.shape[0]
    x, f, y, g = work[0], work[1], work[2], work[3]
    peaks = work[18]  # the block's running peaks (take_lanes)
    n_dyn = kept[0]
    for i0 in range(0, batch, width):
        nb = min(width, batch - i0)
        start_block(i0, nb, x0, x, dead)
        for m in range(order):
            load_block(i0, nb, mats[m], step[m])
        load_block(i0, nb, lin_rows, lin)
        if starts:
            load_block(i0, nb, start_half, half)
            load_block(i0, nb, start_full, full)
            load_block(i0, nb, start_lin, lin_start)
        for q in range(order * r):
            for b in range(nb):
                hist[q, b] = 0.0
        filled = 0
        lanes_rate(0.0, x, f, i0, nb, table, st, locked, layout, tape, lanes)
        start_peaks(nb, peaks)
        take_lanes(i0, nb, 0, x, sig, dead, kept, peaks)
        for k in range(1, n_samples):
            tk = k * dt
            for j in range(nsub):
                ts = tk - dt + j * h  # the step's start, as jointlab.sim.simulate times it
                # the history N_n, N_n−1, … (order × r rows), newest first, shifted by
                # one step
                for q in range(order * r - 1, r - 1, -1):
                    for b in range(nb):
                        hist[q, b] = hist[q - r, b]
                for a in range(r):  # N = f − L x on the nonlinear rows
                    for b in range(nb):
                        hist[a, b] = 0.0
                    for c in range(n_dyn):
                        for b in range(nb):
                            hist[a, b] += lin[a, c, b] * x[c, b]
                    ra = rows[a]
                    for b in range(nb):
                        hist[a, b] = f[ra, b] - hist[a, b]
                filled = min(filled + 1, order)
                if starts and filled < order:  # an input of time: ETDRK4 while it fills
                    etdrk4_start(
                        ts, h, x, f, y, n_dyn, i0, nb, table, st, locked, layout, tape, lanes
                    )
                else:
                    m = step[filled - 1]
                    used = filled * r
                    for a in range(n_dyn):  # x⁺ = [E hβ0 …][x; N_n; …]
                        for b in range(nb):
                            y[a, b] = 0.0
                        for c in range(n_dyn):
                            for b in range(nb):
                                y[a, b] += m[a, c, b] * x[c, b]
                        for q in range(used):
                            for b in range(nb):
                                y[a, b] += m[a, n_dyn + q, b] * hist[q, b]
                for c in range(n_dyn, n):
                    for b in range(nb):
                        y[c, b] = x[c, b]
                lanes_rate(ts + h, y, g, i0, nb, table, st, locked, layout, tape, lanes)
                for c in range(n_dyn):
                    for b in range(nb):
                        x[c, b] = y[c, b]
                        f[c, b] = g[c, b]
                for c in range(n_dyn, n):  # accumulators: trapezoidal rule, in place
                    for b in range(nb):
                        x[c, b] = x[c, b] + (0.5 * h) * (f[c, b] + g[c, b])
                        f[c, b] = g[c, b]
            escape(i0, nb, k, x, n_dyn, dt, died, dead, since)
            take_lanes(i0, nb, k, x, sig, dead, kept, peaks)
        keep_peaks(i0, nb, peaks, kept)
        dead_samples(i0, nb, dead, since, dt, table, st, locked, layout, tape, lanes, kept)


KERNELS = {"rk4": run_rk4, "etdab4": run_etdab4}

Structure = _model.Structure


@njit(**OPTIONS)
def one_lane(t, x, dx, table, st, locked, layout, tape, lanes):
    """The field of one candidate (parameters: the one row of `table`) at (t, x), into
    dx and lane 0 of the scratch's signal rows, through the lanes' field on one lane
    (the scratch's parameter rows hold the same row: jointlab.sim.kernel._lanes)."""
    work = lanes[0]
    x1, dx1 = work[0], work[1]
    for c in range(x.shape[0]):
        x1[c, 0] = x[c]
    lanes_rate(t, x1, dx1, 0, 1, table, st, locked, layout, tape, lanes)
    for c in range(x.shape[0]):
        dx[c] = dx1[c, 0]


@njit(**OPTIONS)
def field_rate(
    t,
    x,
    dx,
    table,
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
    lanes,
    *tape,
):
    """The field called from Python (jointlab.sim.kernel.Field), the arm's or a chain's
    by its tape (the arm's five arrays, or the chain's scratch: signals, M, force, work
    of jointlab.sim.kernel._chain_scratch): the structure's fields and the tape's arrays
    come one by one, plain values that numba's dispatcher types in a fraction of the
    time a named tuple takes; the signals are written into lane 0 of the scratch's
    signal rows."""
    st = Structure(demand, rigid, elastic, split, coulomb, coulomb_speed, error_form)
    one_lane(t, x, dx, table, st, locked, (lay, joff, moff), tape, lanes)


@njit(**OPTIONS)
def gathered_rate(
    t,
    sources,
    plan,
    scales,
    x,
    dx,
    table,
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
    lanes,
    *tape,
):
    """:func:`field_rate` at a state first gathered from another engine's arrays
    (jointlab.sim.kernel.Field.gather): x[plan[j, 0]] = scales[j] ·
    sources[plan[j, 1]][plan[j, 2]] for every row j of `plan` (checked where it was
    made), the other entries of x as they are."""
    for j in range(plan.shape[0]):
        x[plan[j, 0]] = scales[j] * sources[plan[j, 1]][plan[j, 2]]
    st = Structure(demand, rigid, elastic, split, coulomb, coulomb_speed, error_form)
    one_lane(t, x, dx, table, st, locked, (lay, joff, moff), tape, lanes)
