"""The compiled field as a foreign engine's native control callback (numba; imported only
when it runs, by :func:`jointlab.sim.kernel_field.NativeStage`).

A C callback receives no Python objects, so everything one stage reads and writes is
described by one int64 *context* array (:data:`jointlab.sim.kernel_field.ENGINE_ARRAYS`:
each array's address and shape, then a few plain ints): the engine's arrays (its state,
its controls, its actuator speeds), the stage's plan, the candidate's parameter row, the
field's scratch and tape.  :func:`arm_stage` and :func:`chain_stage` are C functions of
that context's address (``void(void*)``), cached on disk with the kernels; each
:class:`~jointlab.sim.kernel_field.NativeStage` compiles a two-line wrapper of the
engine's signature (``void(void*, void*)``) that calls one of them with its context's
address.

One stage, the k-th call since the context was filled:

1. its time from the call count: ``(per_step · (k // L) + offsets[k % L]) · half``,
   L = len(offsets) calls per engine step (MuJoCo's RK4: 0, 1, 1, 2 half steps);
2. the generator's states of that time, read off the grid of half steps;
3. the state gathered from the engine's arrays (``x[plan[j, 0]] = scales[j] ·
   sources[plan[j, 1]][plan[j, 2]]``, as :meth:`Field.gather
   <jointlab.sim.kernel_field.Field.gather>`);
4. the field of the compiled integrators on one lane (:func:`jointlab.sim.kernel_numba.
   one_lane`);
5. into the engine's controls: each motor's torque, its copper-loss power
   (:func:`jointlab.components.parts.copper_loss_power`) and its viscous-loss power at
   the engine's actuator speed (:func:`~jointlab.components.parts.viscous_loss_power`),
   and each split's demand.

A call past the grid's end writes nothing and sets the context's ``overrun``; the caller
checks the count and the flag (:class:`~jointlab.sim.kernel_field.NativeStage`).
"""

from __future__ import annotations

from typing import Any

import numba
import numpy as np
from numba import carray, types
from numba.core import cgutils, errors
from numba.extending import intrinsic, overload, register_jitable

from jointlab.components.parts import copper_loss_power, viscous_loss_power
from jointlab.sim.kernel_field import ENGINE_CODES, ENGINE_TAPES, engine_scalar
from jointlab.sim.kernel_numba import Structure, one_lane

for fn in (copper_loss_power, viscous_loss_power):
    register_jitable(inline="always", error_model="numpy")(fn)

STAGE_OPTIONS: Any = {"cache": True, "error_model": "numpy"}
# (with numba's runtime: a function compiled without it may not return the C arrays
# it makes; the arrays here own nothing, so it counts no references of theirs)

# the arrays' codes (slot, ndim, integer), plain ints that the compiler reads as literals
QPOS, QVEL, ACT = ENGINE_CODES["qpos"], ENGINE_CODES["qvel"], ENGINE_CODES["act"]
CONTROL, VELOCITY = ENGINE_CODES["control"], ENGINE_CODES["velocity"]
PLAN, SCALES = ENGINE_CODES["plan"], ENGINE_CODES["scales"]
X, DX = ENGINE_CODES["x"], ENGINE_CODES["dx"]
GRID, GENERATOR = ENGINE_CODES["grid"], ENGINE_CODES["generator"]
MOTORS, LOSSES, SPLITS = ENGINE_CODES["motors"], ENGINE_CODES["losses"], ENGINE_CODES["splits"]
OFFSETS, FLOATS = ENGINE_CODES["offsets"], ENGINE_CODES["floats"]
TABLE, LAY, JOFF, MOFF = (ENGINE_CODES[n] for n in ("table", "lay", "joff", "moff"))
LANE = tuple(ENGINE_CODES[f"lanes{i}"] for i in range(14))
ARM_TAPE = tuple(ENGINE_CODES[f"tape{i}"] for i in range(len(ENGINE_TAPES["arm"])))
CHAIN_TAPE = tuple(ENGINE_CODES[f"chain{i}"] for i in range(len(ENGINE_TAPES["chain"])))
CALLS, OVERRUN = engine_scalar("calls"), engine_scalar("overrun")
DEMAND, RIGID, ELASTIC = engine_scalar("demand"), engine_scalar("rigid"), engine_scalar("elastic")
SPLIT, COULOMB = engine_scalar("split"), engine_scalar("coulomb")
ERROR_FORM, LOCKED, PER_STEP = (engine_scalar(n) for n in ("error_form", "locked", "per_step"))


@intrinsic
def pointer_at(typingctx, address):
    """The address (an int64) as a ``void*``."""
    sig = types.voidptr(types.int64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], cgutils.voidptr_t)

    return sig, codegen


def array_at(c, code):
    """The context's array of `code` (a literal: slot · 16 + ndim · 2 + integer), a C
    array over the memory its slot's address points at (compiled code only)."""
    raise NotImplementedError("array_at is compiled only")


@overload(array_at, jit_options={"error_model": "numpy"})
def _array_at(c, code):
    if not isinstance(code, types.IntegerLiteral):
        raise errors.TypingError("array_at: the code must be a literal int")
    value = code.literal_value
    slot, ndim, integer = value // 16, value % 16 // 2, value % 2
    dtype = np.int64 if integer else np.float64
    if ndim == 1:
        return lambda c, code: carray(pointer_at(c[slot]), (c[slot + 1],), dtype)
    if ndim == 2:
        return lambda c, code: carray(pointer_at(c[slot]), (c[slot + 1], c[slot + 2]), dtype)
    if ndim == 3:
        return lambda c, code: carray(
            pointer_at(c[slot]), (c[slot + 1], c[slot + 2], c[slot + 3]), dtype
        )
    if ndim == 4:
        return lambda c, code: carray(
            pointer_at(c[slot]), (c[slot + 1], c[slot + 2], c[slot + 3], c[slot + 4]), dtype
        )
    raise errors.TypingError(f"array_at: {ndim} dimensions")


@numba.njit(**STAGE_OPTIONS)
def stage(c, tape):
    """One stage of the context `c` with the field's tape (the arm's or a chain's)."""
    k = c[CALLS]
    c[CALLS] = k + 1
    offsets = array_at(c, OFFSETS)
    per_call = offsets.shape[0]
    index = c[PER_STEP] * (k // per_call) + offsets[k % per_call]
    grid = array_at(c, GRID)
    if index >= grid.shape[0]:
        c[OVERRUN] = 1
        return
    floats = array_at(c, FLOATS)
    t = index * floats[0]
    x, dx = array_at(c, X), array_at(c, DX)
    generator = array_at(c, GENERATOR)
    for j in range(generator.shape[0]):
        x[generator[j]] = grid[index, j]
    sources = (array_at(c, QPOS), array_at(c, QVEL), array_at(c, ACT))
    plan, scales = array_at(c, PLAN), array_at(c, SCALES)
    for j in range(plan.shape[0]):
        x[plan[j, 0]] = scales[j] * sources[plan[j, 1]][plan[j, 2]]
    st = Structure(
        c[DEMAND], c[RIGID] != 0, c[ELASTIC] != 0, c[SPLIT] != 0, c[COULOMB] != 0,
        floats[1], c[ERROR_FORM] != 0,
    )  # fmt: skip
    lanes = (
        array_at(c, LANE[0]),
        array_at(c, LANE[1]),
        array_at(c, LANE[2]),
        array_at(c, LANE[3]),
        array_at(c, LANE[4]),
        array_at(c, LANE[5]),
        array_at(c, LANE[6]),
        array_at(c, LANE[7]),
        array_at(c, LANE[8]),
        array_at(c, LANE[9]),
        array_at(c, LANE[10]),
        array_at(c, LANE[11]),
        array_at(c, LANE[12]),
        array_at(c, LANE[13]),
    )
    layout = (array_at(c, LAY), array_at(c, JOFF), array_at(c, MOFF))
    one_lane(t, x, dx, array_at(c, TABLE), st, c[LOCKED] != 0, layout, tape, lanes)
    signals = lanes[2]
    control, velocity = array_at(c, CONTROL), array_at(c, VELOCITY)
    motors, losses, splits = array_at(c, MOTORS), array_at(c, LOSSES), array_at(c, SPLITS)
    for m in range(motors.shape[0]):
        torque = signals[motors[m, 4], 0]
        control[motors[m, 0]] = torque
        control[motors[m, 1]] = copper_loss_power(torque, losses[m, 0], losses[m, 1])
        control[motors[m, 2]] = viscous_loss_power(losses[m, 2], velocity[motors[m, 3]])
    for s in range(splits.shape[0]):
        control[splits[s, 0]] = signals[splits[s, 1], 0]


@register_jitable
def _context(address):
    """The context at `address`: its slot 0 holds its length."""
    return carray(address, (carray(address, (1,), np.int64)[0],), np.int64)


@numba.cfunc(types.void(types.voidptr), **STAGE_OPTIONS)
def arm_stage(address):
    """:func:`stage` of the context at `address`, with the arm's tape."""
    c = _context(address)
    tape = (
        array_at(c, ARM_TAPE[0]),
        array_at(c, ARM_TAPE[1]),
        array_at(c, ARM_TAPE[2]),
        array_at(c, ARM_TAPE[3]),
        array_at(c, ARM_TAPE[4]),
    )
    stage(c, tape)


@numba.cfunc(types.void(types.voidptr), **STAGE_OPTIONS)
def chain_stage(address):
    """:func:`stage` of the context at `address`, with a chain's scratch for its tape."""
    c = _context(address)
    tape = (
        array_at(c, CHAIN_TAPE[0]),
        array_at(c, CHAIN_TAPE[1]),
        array_at(c, CHAIN_TAPE[2]),
        array_at(c, CHAIN_TAPE[3]),
    )
    stage(c, tape)
