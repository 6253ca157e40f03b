"""The compiled backend: the closed loop's pure functions under numba, one fused loop.

The model is written once, in :mod:`jointlab.sim.system`: :func:`~jointlab.sim.system.
loop_forces`, :func:`~jointlab.sim.system.loop_rates`, :func:`~jointlab.sim.system.
joint_rates` and :func:`~jointlab.sim.system.motor_rates` are elementwise functions of
plain values.  :meth:`ClosedLoop.evaluate <jointlab.sim.system.ClosedLoop.evaluate>` calls
them on numpy arrays of a whole batch; here numba compiles the very same functions
(``register_jitable``) and calls them on each candidate's scalars, inside a loop over
time.  No numpy dispatch per step, which costs about ten times the arithmetic of the
small arrays a step works on.  The loops step a block of :data:`LANES` candidates
together, one lane each, every operation a loop over the lanes (each lane's arithmetic
is the one-candidate arithmetic, in the same order); LLVM turns the integrators' updates
into vector instructions, and its cost model keeps the arm's arithmetic scalar.  The
kernels release the GIL; a group is split over one thread per core (:func:`threads`).
numba caches them on disk, keyed by a hash of the sources they compile
(:func:`_cache_dir`): the first run on a machine compiles for about a minute per
integrator and robot, later processes load them in about a second.

What the compiled path covers (:func:`coverage` says why a group is not covered, and
:func:`jointlab.sim.simulate.simulate` then runs that group on numpy, with the same
results to rounding):

* the 1-DOF arm (:class:`jointlab.Arm`) with a :class:`jointlab.Sinusoid`, a
  :class:`jointlab.Chirp` (:func:`~jointlab.models.references.chirp_signal` and
  :func:`~jointlab.models.references.chirp_rate`, at each stage's time) or a sampled
  :class:`jointlab.models.task.Task` reference (its pieces on a tape, read by
  :func:`~jointlab.models.task.piece_value_rate`);
* the planar chain (:class:`jointlab.models.chain.PlanarChain`, the 3-DOF leg) under its
  :class:`~jointlab.models.squat.SquatProfile`: its field
  (:mod:`jointlab.sim.kernel_chain`) calls the same loop functions joint by joint, the
  chain's M(q) and h + G (:func:`~jointlab.models.chain.chain_mass`,
  :func:`~jointlab.models.chain.chain_bias`) and the squat's q*(t)
  (:func:`~jointlab.models.squat.squat_angles`), both energy models, and solves the
  n×n system (held joints, ``locked_joints``, as on numpy: their rows and columns of M
  the identity, their forces zero); the same integrator loops step it
  (:func:`jointlab.sim.kernel_chain.lanes_rate` picks the field by its argument's type);
* every actuator structure (DD, QDD, SEA, QDD+SEA), every demand, the locked link, both
  SEA derivative forms, saturation, and ``Physics(coulomb=True)``;
* the integrators ``rk4`` and ``etdab4`` (the ETDAB4 matrices are formed by
  :class:`jointlab.sim.integrate.ExponentialAdams` itself; under a chirp or a task
  ETDAB4 starts with ETDRK4 steps while its history fills, and the kernel takes them
  with the matrices of the stepper's own :class:`~jointlab.sim.integrate.ExponentialRK4`
  starter, at the same stage times);
* streamed metrics and recorded time series (``SimOptions(record=True)``: the kernel
  writes every sample's signals, :data:`SIGNALS`, into the collector's series block).

* torque-sensor noise and load disturbances (:mod:`jointlab.models.noise`: each
  candidate's sinusoids on the tape, summed from
  :func:`~jointlab.models.noise.noise_terms` and
  :func:`~jointlab.models.noise.noise_rate_terms`);
* the voltage-envelope and thermal checks of :class:`jointlab.Physics`, which read
  every sample: the loop takes them where it takes the sample
  (:func:`~jointlab.models.physics.envelope_margin`,
  :func:`~jointlab.models.physics.thermal_step`).

* the planar chain (the 3-DOF leg) under its squat, also with held joints (the
  three-step tuning): :mod:`jointlab.sim.kernel_chain`'s field, in the same loops.

Not covered, so run on numpy: a chain under a reference other than its squat (a task,
sinusoids or chirps of several joints), a chain with noise, loads or the physics checks,
other robots, the arm's locked joints, and ETDRK4 as the integrator of a whole run.
:class:`Field` (the compiled field called from Python, MuJoCo's controller) covers the
arm only.

numba is optional (``pip install jointlab[fast]``); without it everything runs on numpy.
"""

from __future__ import annotations

import hashlib
import importlib.metadata
import importlib.util
import os
import sys
import warnings
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np

from jointlab.models import arm as _arm
from jointlab.models import chain as _chain
from jointlab.models import noise as _noise
from jointlab.models import physics as _physics
from jointlab.models import references as _references
from jointlab.models import squat as _squat
from jointlab.models import task as _task
from jointlab.models.arm import Arm
from jointlab.models.references import Chirp, Sinusoid
from jointlab.models.task import _TaskArrays
from jointlab.sim import system as _model
from jointlab.sim.system import (
    JOINT_ACCUMULATORS,
    JOINT_SIGNALS,
    MOTOR_ACCUMULATORS,
    ClosedLoop,
    StateName,
)

COMPILED = "numba"
"""The compiled backend's name in :attr:`jointlab.SimOptions.backend`."""

# columns of the packed parameter table, one row per candidate
(KP, KD, BJ, K, TKP, TKD, CUT, INERTIA, GRAVITY, OFFSET, OMEGA) = range(11)
RIGID, ELASTIC = 11, 18  # then ratio, inertia, damping, limit, coulomb, kt, resistance
# the reference: SINUSOID (generator states), TASK, or a Chirp's sweep code
# (jointlab.models.references.CHIRP_LINEAR, …) with its A, f0, f1, T; a task's pieces
# on the tape (_tape): first piece, first break, pieces, duration, periodic
(REFERENCE, AMPLITUDE, F0, F1, SWEEP_TIME) = range(25, 30)
(TASK_PIECE, TASK_BREAK, TASK_PIECES, TASK_DURATION, TASK_PERIODIC) = range(30, 35)
# the candidate's rows of the torque-sensor noise and of the load disturbance on the
# tape (−1: none)
(NOISE_ROW, LOAD_ROW) = range(35, 37)
N_PARAMS = 37
SINUSOID, TASK, SQUAT = -1.0, -2.0, -3.0
# a chain of n joints: after the arm's columns (of which it reads REFERENCE and GRAVITY),
# per-joint parameters in blocks of n columns (parameter p of joint k: CHAIN + p n + k):
# the gains (KP … CUT, 0 … 6), the rigid and the elastic drive (ratio, inertia, damping,
# limit, coulomb, kt, resistance), the links (mass, I_c, d, L, point mass in V and in T),
# whether the joint is held (ClosedLoop's locked_joints: 1, else 0); then the squat:
# shank, thigh, high, low, shift_high, shift_low, lean_high, lean_low, cycle, cycles,
# and each cycle's move
CHAIN = N_PARAMS
J_RIGID, J_ELASTIC = 7, 14
(J_MASS, J_COM_INERTIA, J_COM, J_LENGTH, J_POINT, J_KINETIC_POINT, J_HELD) = range(21, 28)
J_PARAMS = 28
S_SHAPE, S_CYCLE, S_CYCLES, S_MOVES = 0, 8, 9, 10
CHAIN_FIELD = "kernel_chain.py"
"""The chain's compiled field, a source of the kernels' cache key (:func:`_cache_dir`)."""
# the rows of the arm's rates in the lanes' field (kernel_numba.arm_core): q̇, q̈, θ̇, ω̇,
# the split's rate, the generator's two; the joint accumulators; motor 0's and motor
# 1's accumulators
SLOT_JOINT = 7
SLOT_MOTOR = SLOT_JOINT + len(JOINT_ACCUMULATORS)
N_SLOTS = SLOT_MOTOR + 2 * len(MOTOR_ACCUMULATORS)
LANES = 32
"""Candidates a compiled loop steps together, one lane each: every operation of a step
is a loop over the lanes (the integrators' updates become vector instructions)."""


def signals(n_joints: int) -> tuple[tuple[str, int], ...]:
    """The compiled field's signals for `n_joints` joints, in order: the torque and speed
    of each of 2n motor slots (the rigid drives first, then the elastic ones; a slot
    without a motor is 0), then each joint signal for every joint.  One joint:
    :data:`SIGNALS`."""
    motors = tuple(
        (name, m) for m in range(2 * n_joints) for name in ("motor_torque", "motor_speed")
    )
    return motors + tuple((name, k) for name in JOINT_SIGNALS for k in range(n_joints))


SIGNALS = signals(1)
"""The signals the arm's compiled field returns, in order: (name of the recorded series,
its column), the names of :meth:`ClosedLoop.evaluate <jointlab.sim.system.ClosedLoop.
evaluate>`'s signals: motor 0's and motor 1's torque and speed, then
:data:`~jointlab.sim.system.JOINT_SIGNALS`.  :func:`signals` gives a chain's."""

# the arm field's scratch (kernel_numba.arm_lanes): rows of LANES values, one per lane,
# at fixed places, so that its arithmetic over the lanes reads and writes one array at
# offsets the compiler knows: the parameters the arithmetic reads (the table's columns
# KP … the elastic drive's, at their own column numbers), the inputs (r, ṙ, the noise,
# its rate, the load, the arm's gravity moment), the states (q, v, θ, ω, the split, the
# generator's two; 0 where absent), the rates (N_SLOTS rows) and the signals (SIGNALS)
CORE_PARAMS = ELASTIC + 7
SCRATCH_INPUTS = CORE_PARAMS
SCRATCH_STATES = SCRATCH_INPUTS + 6
SCRATCH_RATES = SCRATCH_STATES + 7
SCRATCH_SIGNALS = SCRATCH_RATES + N_SLOTS
SCRATCH_ROWS = SCRATCH_SIGNALS + len(SIGNALS)


def _columns(columns: dict[str, tuple[int, int]] | None, n_joints: int = 1) -> np.ndarray:
    """Where each of :func:`signals` goes in the series block, from the block's layout
    ``{name: (start, width)}``; −1 for a signal the block does not keep (no record)."""
    names = signals(n_joints)
    if not columns:
        return np.full(len(names), -1, dtype=np.int64)
    known = {name for name, _ in names}
    if extra := set(columns) - known:
        raise AssertionError(f"the compiled path cannot record {sorted(extra)}")
    return np.array(
        [
            columns[name][0] + k if name in columns and k < columns[name][1] else -1
            for name, k in names
        ],
        dtype=np.int64,
    )


_ARM_ARRAYS = type(Arm.pack([Arm()]))
_SINUSOID_ARRAYS = type(Sinusoid.pack([Sinusoid()], 1))
_CHIRP_ARRAYS = type(Chirp.pack([Chirp()], 1))
_CHAIN_ARRAYS = _chain._ChainArrays
_SQUAT_ARRAYS = _squat._ProfileArrays
MAX_CYCLES = 16
"""Most squat cycles (moves) the compiled path reads from the table."""


def available() -> bool:
    """Whether the compiled backend can run here (numba is installed; not imported)."""
    return importlib.util.find_spec("numba") is not None


def coverage(system: ClosedLoop, method: str, record: bool = False) -> str | None:
    """Why the compiled path does not cover a group, or None where it does.

    Covered: the 1-DOF arm under a Sinusoid, a Chirp or a Task, with or without
    torque-sensor noise, load disturbances and the voltage-envelope and thermal checks,
    and the planar chain (the 3-DOF leg) under its squat, also with held joints (the
    three-step tuning), without those; integrated by RK4 or ETDAB4 (under an input of
    time with its ETDRK4 start, as on numpy); not the arm's locked joints.

    Parameters
    ----------
    system : ClosedLoop
        The group's closed loop.
    method : str
        The group's integrator ("rk4", "etdrk4", "etdab4").
    record : bool
        Whether time series are recorded (covered: the kernel writes them; kept in the
        signature for the callers that ask).
    """
    p = system.params
    if not available():
        return "numba is not installed (pip install jointlab[fast])"
    if method not in ("rk4", "etdab4"):
        return f"the {method} integrator is numpy only"
    if type(p.robot) is _CHAIN_ARRAYS:
        if type(p.reference) is not _SQUAT_ARRAYS:
            return (
                "a chain is compiled under its squat only (its sinusoids, chirps and tasks "
                "of several joints are numpy only)"
            )
        if max(len(q.moves) for q in p.reference.profiles) > MAX_CYCLES:
            return f"a squat of more than {MAX_CYCLES} cycles is numpy only"
    elif type(p.robot) is not _ARM_ARRAYS or p.n_joints != 1:
        return "only the 1-DOF arm and the planar chain are compiled"
    elif type(p.reference) not in (_SINUSOID_ARRAYS, _CHIRP_ARRAYS, _TaskArrays):
        return "only Sinusoid, Chirp and Task references are compiled"
    if type(p.robot) is _CHAIN_ARRAYS:
        if p.torque_noise is not None or p.load is not None:
            return "a chain's torque-sensor noise and load disturbances are numpy only"
        if p.physics.voltage_envelope or p.physics.thermal:
            return "a chain's voltage-envelope and thermal checks are numpy only"
    elif system._locked is not None:
        return "locked joints are numpy only (but a chain's)"
    return None


def _pack(system: ClosedLoop) -> np.ndarray:
    """The parameter table of a covered group, shape (batch, N_PARAMS), or (batch,
    columns) for a chain (:func:`_pack_chain`)."""
    p = system.params
    if type(p.robot) is _CHAIN_ARRAYS:
        return _pack_chain(system)
    g = system.gains
    robot: Any = p.robot  # an arm; a Sinusoid, a Chirp or a Task (coverage() checked)
    reference: Any = p.reference
    table = np.zeros((p.batch, N_PARAMS))

    def put(col, value):
        table[:, col] = np.broadcast_to(np.asarray(value, dtype=float), (p.batch, 1))[:, 0]

    for col, value in zip((KP, KD, BJ, K, TKP, TKD, CUT), g, strict=True):
        put(col, value)
    put(INERTIA, robot.inertia)
    put(GRAVITY, robot.gravity_stiffness)
    if type(reference) is _SINUSOID_ARRAYS:
        put(REFERENCE, SINUSOID)
        put(OFFSET, reference.offset)
        put(OMEGA, reference.omega)
    elif type(reference) is _TaskArrays:
        put(REFERENCE, TASK)
        first: dict[int, int] = {}  # each distinct task once on the tape
        pieces = breaks = 0
        for i, task in enumerate(reference.tasks):
            k = first.setdefault(id(task), i)
            if k == i:
                n = len(task._pieces.mid)
                table[i, TASK_PIECE], table[i, TASK_BREAK], table[i, TASK_PIECES] = (
                    pieces,
                    breaks,
                    n,
                )
                pieces, breaks = pieces + n, breaks + n + 1
            else:
                table[i, TASK_PIECE : TASK_PIECES + 1] = table[k, TASK_PIECE : TASK_PIECES + 1]
            table[i, TASK_DURATION] = task._pieces.duration
            table[i, TASK_PERIODIC] = float(task._pieces.periodic)
    else:
        put(REFERENCE, reference.sweep[:, None])
        for col, value in zip(
            (AMPLITUDE, F0, F1, SWEEP_TIME),
            (reference.amplitude, reference.f0, reference.f1, reference.sweep_time),
            strict=True,
        ):
            put(col, value)
    rows = np.arange(p.batch, dtype=float)  # each candidate's own row of the tape
    put(NOISE_ROW, -1.0 if p.torque_noise is None else rows[:, None])
    put(LOAD_ROW, -1.0 if p.load is None else rows[:, None])
    for start, terms, drive in (
        (RIGID, system.rigid, p.rigid),
        (ELASTIC, system.elastic, p.elastic),
    ):
        if terms is None or drive is None:
            put(start, 1.0)  # a harmless ratio and inertia for the absent drive
            put(start + 1, 1.0)
            put(start + 5, 1.0)
            continue
        for k, value in enumerate(terms):
            put(start + k, value)
        put(start + 5, drive.kt)
        put(start + 6, drive.resistance)
    return table


def _pack_chain(system: ClosedLoop) -> np.ndarray:
    """The parameter table of a chain under its squat: the arm's columns REFERENCE
    (SQUAT) and GRAVITY, then the per-joint blocks and the squat (see CHAIN)."""
    p = system.params
    g = system.gains
    robot: Any = p.robot
    profiles = p.reference.profiles  # type: ignore[attr-defined]
    batch, n = p.batch, p.n_joints
    squat = CHAIN + J_PARAMS * n
    table = np.zeros((batch, squat + S_MOVES + max(len(q.moves) for q in profiles)))
    table[:, REFERENCE] = SQUAT
    table[:, GRAVITY] = robot.gravity[:, 0]

    def put(param, value):
        block = table[:, CHAIN + param * n : CHAIN + (param + 1) * n]
        block[:] = np.broadcast_to(np.asarray(value, dtype=float), (batch, n))

    for param, value in enumerate(g):
        put(param, value)
    for start, terms, drive in (
        (J_RIGID, system.rigid, p.rigid),
        (J_ELASTIC, system.elastic, p.elastic),
    ):
        if terms is None or drive is None:
            for k in (0, 1, 5):  # a harmless ratio, inertia and kt for the absent drive
                put(start + k, 1.0)
            continue
        for k, value in enumerate(terms):
            put(start + k, value)
        put(start + 5, drive.kt)
        put(start + 6, drive.resistance)
    for param, value in (
        (J_MASS, robot.mass),
        (J_COM_INERTIA, robot.com_inertia),
        (J_COM, robot.com),
        (J_LENGTH, robot.length),
        (J_POINT, robot.point_mass),
        (J_KINETIC_POINT, robot.kinetic_point_mass),
        (J_HELD, 0.0 if system._locked is None else system._locked),
    ):
        put(param, value)
    for i, q in enumerate(profiles):
        shape = (q.shank, q.thigh, q.high, q.low, q.shift_high, q.shift_low)
        table[i, squat + S_SHAPE : squat + S_CYCLE] = (*shape, q.lean_high, q.lean_low)
        table[i, squat + S_CYCLE] = q.cycle
        table[i, squat + S_CYCLES] = len(q.moves)
        table[i, squat + S_MOVES : squat + S_MOVES + len(q.moves)] = q.moves
    return table


def _chain_scratch(n_joints: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """One candidate's scratch for the chain's compiled field, in place of the arm's
    tape: its signals (:func:`signals`), M (n×n), the force and q̈ (n), and the work
    rows (:func:`jointlab.models.chain.chain_work_rows`, then each joint's forces, q*
    and dq*/dt)."""
    n = n_joints
    work = _chain.chain_work_rows(n) + (len(_model.Forces._fields) + 2) * n
    return np.zeros(len(signals(n))), np.zeros((n, n)), np.zeros(n), np.zeros(work)


def _is_chain(system: ClosedLoop) -> bool:
    return type(system.params.robot) is _CHAIN_ARRAYS


def _tape(system: ClosedLoop) -> tuple[np.ndarray, ...]:
    """What the candidates' parameter rows point into: every distinct task's pieces laid
    end to end, in the order :func:`_pack` numbers them (breaks, midpoints, coefficients
    (DEGREE + 1, pieces)) of its one joint, a harmless piece where the reference is no
    task; then the torque-sensor noise and the load disturbance, each (amplitude, ω,
    φ) × (batch, components) of :class:`jointlab.models.noise.NoiseArrays` (a harmless
    row where absent)."""
    p = system.params

    def sinusoids(noise) -> np.ndarray:
        if noise is None:
            return np.zeros((3, 1, 1))
        return np.ascontiguousarray(np.stack([noise.amplitude, noise.omega, noise.phase])[:, :, 0])

    disturbances = sinusoids(p.torque_noise), sinusoids(p.load)
    reference: Any = p.reference
    if type(reference) is not _TaskArrays:
        return np.zeros(2), np.zeros(1), np.zeros((_task.DEGREE + 1, 1)), *disturbances
    unique = list({id(t): t for t in reference.tasks}.values())
    pieces = [t._pieces for t in unique]
    return (
        np.ascontiguousarray(np.concatenate([p.breaks for p in pieces])),
        np.ascontiguousarray(np.concatenate([p.mid for p in pieces])),
        np.ascontiguousarray(np.concatenate([p.coefficients[:, :, 0] for p in pieces], axis=1)),
        *disturbances,
    )


def _layout(system: ClosedLoop) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """State indices (q, v, θ, ω, split, generator) and accumulator columns (−1: absent)."""
    s = system.slices
    names = (
        StateName.Q,
        StateName.V,
        StateName.THETA,
        StateName.OMEGA,
        StateName.SPLIT,
        StateName.GENERATOR,
    )
    lay = np.array([s[n].start if s[n].stop > s[n].start else -1 for n in names], dtype=np.int64)

    def offsets(names):
        return np.array(
            [s[n].start if s[n].stop > s[n].start else -1 for n in names], dtype=np.int64
        )

    return lay, offsets(JOINT_ACCUMULATORS), offsets(MOTOR_ACCUMULATORS)


def _slots(system: ClosedLoop) -> np.ndarray:
    """The state row of each of the arm field's rate rows (:data:`N_SLOTS`; −1: absent):
    q, v, θ, ω, the split, the generator's two states, the joint accumulators
    (:data:`~jointlab.sim.system.JOINT_ACCUMULATORS`), then motor 0's and motor 1's
    (:data:`~jointlab.sim.system.MOTOR_ACCUMULATORS`, motor m at the accumulator's
    first column + m)."""
    lay, joff, moff = _layout(system)
    gen = lay[5]
    motors = [
        moff[a] + m if moff[a] >= 0 and m < system.n_motors else -1
        for m in range(2)
        for a in range(len(moff))
    ]
    slots = [*lay[:6], gen + 1 if gen >= 0 else -1, *joff, *motors]
    return np.array(slots, dtype=np.int64)


def _lanes(
    system: ClosedLoop,
    table: np.ndarray,
    lanes: int,
    etd: tuple[int, int, int] = (1, 1, 1),
    starts: bool = False,
) -> tuple:
    """Scratch of one compiled loop over blocks of `lanes` (at most :data:`LANES`)
    candidates (kernel_numba): the block's states and stages, and last its running
    peaks of the motors' |torque| and |speed| (work: 19 × n_state × lanes; each motor
    has five accumulator states, so n_state ≥ 2 motors); the arm field's scratch
    (:data:`SCRATCH_ROWS` × :data:`LANES`, flat) and its signal rows, a view of it (a
    chain has signal rows of its own); the candidates' parameters by column (``table``
    transposed), the rate rows' state rows (:func:`_slots`), the dead lanes and their
    first dead sample, and for ETDAB4 (``etd``: order, nonlinear rows, matrix width)
    the history, the lanes' step matrices and Jacobian rows, and the ETDRK4 start's
    matrices; last, a chain's one-lane state and rates."""
    if not 1 <= lanes <= LANES:
        raise AssertionError(f"a block has 1 … {LANES} lanes, not {lanes}")
    n, n_dyn = system.n_state, system.n_dynamic
    if n < 2 * system.n_motors:
        raise AssertionError(f"{n} states cannot hold the peaks of {system.n_motors} motors")
    order, r, width = etd
    chain = _is_chain(system)
    n_signals = len(signals(system.params.n_joints if chain else 1))
    start = (n_dyn, n_dyn) if starts else (1, 1)
    scratch = np.zeros((SCRATCH_ROWS, LANES))
    rows = scratch[SCRATCH_SIGNALS:]
    return (
        np.zeros((19, n, lanes)),
        scratch.reshape(-1),
        np.zeros((n_signals, lanes)) if chain else rows,
        np.ascontiguousarray(table.T),
        _slots(system),
        np.zeros(lanes, dtype=np.int64),
        np.zeros(lanes, dtype=np.int64),
        np.zeros((order * r, lanes)),
        np.zeros((order, n_dyn, width, lanes)),
        np.zeros((r, n_dyn, lanes)),
        np.zeros((start[0], 2 * start[1], lanes)),
        np.zeros((start[0], 4 * start[1], lanes)),
        np.zeros((start[0], start[1], lanes)),
        np.zeros((2, n)),
    )


def threads() -> int:
    """Threads a group runs on: the cores this process may use, or
    ``JOINTLAB_KERNEL_THREADS`` (e.g. 1 under a process pool of one worker per core)."""
    if env := os.environ.get("JOINTLAB_KERNEL_THREADS"):
        return max(1, int(env))
    return (
        len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1
    )


def _cache_dir() -> str:
    """Where numba caches the compiled kernels: a folder named by a hash of the sources
    they compile (numba itself watches only its own module, not the model's functions
    in jointlab.sim.system, jointlab.models.arm, jointlab.models.noise,
    jointlab.models.chain, jointlab.models.squat, jointlab.models.references and
    jointlab.models.task, nor the chain's field in jointlab.sim.kernel_chain), under
    ``NUMBA_CACHE_DIR`` or this package's ``__pycache__``."""
    digest = hashlib.sha256()
    _self = sys.modules[__name__]
    modules = (_model, _physics, _arm, _noise, _chain, _squat, _references, _task, _self)
    # and the chain's field, whose rate the loops of jointlab.sim.kernel_numba inline
    for path in [Path(str(m.__file__)) for m in modules] + [Path(__file__).with_name(CHAIN_FIELD)]:
        digest.update(path.read_bytes())
    digest.update(importlib.metadata.version("numba").encode())
    base = os.environ.get("NUMBA_CACHE_DIR") or str(Path(__file__).parent / "__pycache__")
    return str(Path(base) / f"jointlab-kernel-{digest.hexdigest()[:16]}")


def _import_cached(name: str, cache_dir: Callable[[], str]) -> Any:
    """Module `name` of numba functions, imported once with numba's disk cache in
    `cache_dir()` (its functions' caches are placed where they are defined)."""
    if name not in sys.modules:
        import numba

        config: Any = numba.config
        with warnings.catch_warnings():  # an unwritable cache only costs compile time
            warnings.simplefilter("ignore", numba.NumbaWarning)
            saved = config.CACHE_DIR
            config.CACHE_DIR = cache_dir()
            try:
                importlib.import_module(name)
            finally:
                config.CACHE_DIR = saved
    return sys.modules[name]


def _build() -> dict[str, Any]:
    """The compiled loops (:mod:`jointlab.sim.kernel_numba`), imported on first use with
    numba's disk cache in :func:`_cache_dir`: the first run on a machine compiles them,
    later processes load them."""
    return _import_cached("jointlab.sim.kernel_numba", _cache_dir).KERNELS


def _physics_data(system: ClosedLoop) -> tuple[np.ndarray, np.ndarray]:
    """The per-sample physics checks of a group (:class:`jointlab.Physics`): flags
    [any on, voltage envelope, four-quadrant envelope, thermal] and each candidate's
    motor data (batch, motors, 5: Kt, R, V, R_th, τ_th), motors in the collector's
    order (the rigid drive's, then the SEA's)."""
    p = system.params
    physics = p.physics
    on = physics.voltage_envelope or physics.thermal
    flags = np.array(
        [
            on,
            physics.voltage_envelope,
            physics.envelope != "symmetric",
            physics.thermal,
        ],
        dtype=np.int64,
    )
    data = np.zeros((p.batch, system.n_motors, 5))
    if not on:
        return flags, data
    drives = [d for d in (p.rigid, p.elastic) if d is not None]
    names = ("kt", "resistance", "voltage", "thermal_resistance", "thermal_time_constant")
    for c, name in enumerate(names):
        values = [getattr(d, name) for d in drives]
        if all(v is not None for v in values):
            data[:, :, c] = np.concatenate(values, axis=1)
    return flags, data


PIECE = 256
"""Most candidates one compiled call integrates (the unit an interruption waits for)."""


def run_group(
    system: ClosedLoop,
    x0: np.ndarray,
    nsub: int,
    stepper: Any,
    options: Any,
    record: tuple[np.ndarray, dict[str, tuple[int, int]], np.ndarray] | None = None,
) -> dict:
    """Integrate one covered group (see :func:`coverage`) on the compiled path.

    Parameters
    ----------
    system : ClosedLoop
        The group's closed loop.
    x0 : ndarray
        Initial states, shape (batch, n_state).
    nsub : int
        Substeps per output sample.
    stepper : ClassicalRK4 or ExponentialAdams
        The numpy stepper of the group, already set up: its step h, and for ETDAB4 its
        matrices, nonlinear rows and order, and under an input of time its ETDRK4
        starter's matrices (``half``, ``full``) and Jacobian, are what the compiled loop
        uses.
    options : SimOptions
        Timing.
    record : (block, columns, rows), optional
        Where the recorded series go: the block (chunk batch, n_samples, Σ widths) that
        the numpy collector records into too, its layout ``{name: (start, width)}``, and
        the block's row of each candidate of the group.  The kernel writes every sample
        there, in place.

    Returns
    -------
    dict
        ``steady``, ``final`` (accumulators), ``final_state``, ``peak_torque``,
        ``peak_speed`` as the numpy collector keeps them, and ``died`` (time of divergence
        [s], −1 where none).
    """
    kernels = _build()
    table = _pack(system)
    layout = _layout(system)
    chain = _is_chain(system)
    n_dyn, n_motors = system.n_dynamic, system.n_motors
    timing = (float(stepper.h), int(nsub), options.n_samples, float(options.output_step))
    extra: tuple = ()
    etd, starts = (1, 1, 1), False
    name = "rk4"
    if hasattr(stepper, "matrices"):  # ExponentialAdams
        name = "etdab4"
        width = n_dyn + stepper.order * len(stepper.rows)
        mats = np.zeros((stepper.order, x0.shape[0], n_dyn, width))
        for k, m in enumerate(stepper.matrices):
            mats[k, :, :, : m.shape[2]] = m
        # under an input of time ExponentialAdams starts with ETDRK4 steps: the matrices
        # of its starter (ExponentialRK4); none (empty) under a generated reference
        start = stepper.starter
        starts = start is not None
        empty = np.zeros((x0.shape[0], 0, 0))
        extra = (
            mats,
            np.asarray(stepper.rows, dtype=np.int64),
            np.ascontiguousarray(stepper.linear_rows),
            stepper.order,
            empty if start is None else np.ascontiguousarray(start.half),
            empty if start is None else np.ascontiguousarray(start.full),
            empty if start is None else np.ascontiguousarray(start.linear),
            starts,
        )
        etd = (stepper.order, len(stepper.rows), width)
    run = kernels[name]
    batch = x0.shape[0]
    if record is None:
        block, cols, rows = np.zeros((1, 1, 1)), _columns(None), np.zeros(0, dtype=np.int64)
    else:
        joints = system.params.n_joints if chain else 1
        block, cols, rows = (
            record[0],
            _columns(record[1], joints),
            np.asarray(record[2], np.int64),
        )
    workers = max(1, min(threads(), batch // 16))
    # pieces of at most PIECE candidates, so that Ctrl-C or SIGTERM waits for one piece
    # per thread, never for the whole queue (the pending pieces are cancelled)
    parts = np.array_split(np.arange(batch), max(workers, -(-batch // PIECE)))

    n, n_acc = x0.shape[1], x0.shape[1] - n_dyn
    flags, data = _physics_data(system)
    x_all = np.ascontiguousarray(x0, dtype=float)

    def one(part):
        x, rows_of = x_all[part], table[part]
        more = extra and (
            extra[0][:, part],
            extra[1],
            extra[2][part],
            extra[3],
            *(m[part] for m in extra[4:7]),
            extra[7],
        )
        m = len(part)
        out = (
            np.zeros((m, n_acc)),  # steady
            np.zeros((m, n_acc)),  # final
            np.zeros((m, n)),  # final_state
            np.zeros((m, n_motors)),  # peak_torque
            np.zeros((m, n_motors)),  # peak_speed
            np.full(m, -1.0),  # died
        )
        physics = (
            flags,
            np.array([float(options.output_step)]),
            data[part],
            np.full((m, n_motors), np.inf),  # envelope margin
            np.zeros((m, n_motors)),  # thermal rise
            np.zeros((m, n_motors)),  # its peak
            np.zeros((m, n_motors)),  # heat power
        )
        kept = (
            n_dyn,
            options.steady_index,
            options.n_samples - 1,
            n_motors,
            *out[:5],
            block,
            rows[part] if rows.shape[0] else rows,
            cols,
            physics,
        )
        # a chain's field gets its scratch in place of the tape
        tape = _chain_scratch(system.params.n_joints) if chain else _tape(system)
        lanes = _lanes(system, rows_of, min(LANES, m), etd, starts)
        st, locked = system.structure, bool(system.locked_link)
        run(x, rows_of, st, locked, layout, tape, *timing, *more, out[5], kept, lanes)
        return out + physics[3:]

    if len(parts) == 1:
        out = one(parts[0])
    else:  # the kernels release the GIL: one thread per core
        pool = ThreadPoolExecutor(workers)
        try:
            pieces = list(pool.map(one, parts))
        except BaseException:
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        pool.shutdown()
        out = tuple(np.concatenate(arrays) for arrays in zip(*pieces, strict=True))
    names = (
        *("steady", "final", "final_state", "peak_torque", "peak_speed", "died"),
        *("envelope_margin", "thermal_rise", "peak_rise", "heat_power"),
    )
    return dict(zip(names, out, strict=True))


def resolve(backend: str) -> str:
    """The backend a run uses: "auto" is the compiled one where installed, else numpy."""
    if backend == "auto":
        return COMPILED if available() else "numpy"
    return backend


# the compiled field called from Python (MuJoCo's controller): its own module, re-exported
from jointlab.sim.kernel_field import Field, field, field_coverage, signal_index  # noqa: E402

__all__ = [
    "COMPILED",
    "Field",
    "available",
    "coverage",
    "field",
    "field_coverage",
    "resolve",
    "signals",
    "run_group",
    "signal_index",
]
