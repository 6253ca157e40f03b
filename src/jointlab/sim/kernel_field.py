"""The compiled field of one candidate, called from Python (:class:`Field`).

A foreign integrator (MuJoCo's RK4, :func:`jointlab.interop.closed_loop.simulate_mujoco`)
calls it at each stage: the compiled integrators' own field (:mod:`jointlab.sim.kernel`,
:mod:`jointlab.sim.kernel_numba`) on one lane.  Re-exported by :mod:`jointlab.sim.kernel`
(``kernel.Field``, ``kernel.field``, ``kernel.field_coverage``, ``kernel.signal_index``).
"""

from __future__ import annotations

import hashlib
import math
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

from jointlab.checks import is_number
from jointlab.errors import ParameterError
from jointlab.sim.system import ClosedLoop

# jointlab.sim.kernel re-exports this module's names at its end, so this module reads
# the kernel's through the module (_kernel()), never at import: either may be imported
# first


def _kernel():
    from jointlab.sim import kernel

    return kernel


# The context of a native stage (jointlab.sim.kernel_engine): slot 0 its length, then
# each array's address and up to four dimensions, then plain ints.  (name, ndim, integer)
_F, _I = False, True
ENGINE_TAPES: dict[str, tuple[tuple[int, bool], ...]] = {
    "arm": ((1, _F), (1, _F), (2, _F), (3, _F), (3, _F)),  # kernel._tape
    "chain": ((1, _F), (2, _F), (1, _F), (1, _F)),  # kernel._chain_scratch
}
"""The field's tape (ndim, integer) for the arm and for a chain."""
_LANES = (  # kernel._lanes
    (3, _F), (1, _F), (2, _F), (2, _F), (1, _I), (1, _I), (1, _I),
    (2, _F), (4, _F), (3, _F), (3, _F), (3, _F), (3, _F), (2, _F),
)  # fmt: skip
ENGINE_ARRAYS: tuple[tuple[str, int, bool], ...] = (
    ("qpos", 1, _F),  # the engine's arrays: the sources of the gather,
    ("qvel", 1, _F),
    ("act", 1, _F),
    ("control", 1, _F),  # its controls (written)
    ("velocity", 1, _F),  # and its actuator speeds
    ("plan", 2, _I),  # (k, 3): state entry, source, index
    ("scales", 1, _F),
    ("x", 1, _F),
    ("dx", 1, _F),
    ("grid", 2, _F),  # (halves, G): the generator's states at k · half
    ("generator", 1, _I),  # (G,): their state entries
    ("motors", 2, _I),  # (motors, 5): torque, heat, friction control; speed; signal
    ("losses", 2, _F),  # (motors, 3): Kt, R, B
    ("splits", 2, _I),  # (S, 2): control, signal
    ("offsets", 1, _I),  # half steps of each call within an engine step
    ("floats", 1, _F),  # half, coulomb_speed
    ("table", 2, _F),
    ("lay", 1, _I),
    ("joff", 1, _I),
    ("moff", 1, _I),
    *((f"lanes{i}", n, integer) for i, (n, integer) in enumerate(_LANES)),
    *((f"tape{i}", n, integer) for i, (n, integer) in enumerate(ENGINE_TAPES["arm"])),
    *((f"chain{i}", n, integer) for i, (n, integer) in enumerate(ENGINE_TAPES["chain"])),
)
"""The arrays of a native stage's context, in order (name, ndim, integer): the arm's
tape is ``tape0``…, a chain's scratch ``chain0``…; the other's slots stay empty."""
ENGINE_SCALARS = (
    "calls", "overrun", "demand", "rigid", "elastic", "split", "coulomb", "error_form",
    "locked", "per_step",
)  # fmt: skip
"""The plain ints after the arrays: the calls so far, the overrun flag, the structure's
ints and bools, the locked link, the half steps per engine step."""
ENGINE_CODES = {
    name: (1 + 5 * i) * 16 + ndim * 2 + int(integer)
    for i, (name, ndim, integer) in enumerate(ENGINE_ARRAYS)
}
"""Each array's code for the compiled stage: its slot · 16 + ndim · 2 + integer."""
ENGINE_LENGTH = 1 + 5 * len(ENGINE_ARRAYS) + len(ENGINE_SCALARS)


def engine_scalar(name: str) -> int:
    """The context's slot of the plain int `name` (:data:`ENGINE_SCALARS`)."""
    return 1 + 5 * len(ENGINE_ARRAYS) + ENGINE_SCALARS.index(name)


def _engine_cache_dir() -> str:
    """numba's cache for :mod:`jointlab.sim.kernel_engine`: the kernel's folder
    (:func:`jointlab.sim.kernel._cache_dir`) with a digest of what the stage compiles in
    besides the model (the kernels' loops and fields, this module's context layout and
    the loss powers), since a cached caller keeps the callees it was compiled with."""
    from jointlab.components import parts

    digest = hashlib.sha256()
    here = Path(__file__).parent
    names = ("kernel_numba.py", "kernel_chain.py", "kernel_field.py", "kernel_engine.py")
    for path in [here / name for name in names] + [Path(str(parts.__file__))]:
        digest.update(path.read_bytes())
    return f"{_kernel()._cache_dir()}-engine-{digest.hexdigest()[:12]}"


def _build_engine() -> Any:
    """:mod:`jointlab.sim.kernel_engine`, imported on first use with numba's disk cache in
    :func:`_engine_cache_dir` (after the kernels, :func:`jointlab.sim.kernel._build`)."""
    kernel = _kernel()
    kernel._build()
    return kernel._import_cached("jointlab.sim.kernel_engine", _engine_cache_dir)


def field_coverage(system: ClosedLoop) -> str | None:
    """Why :class:`Field` (the compiled field called from Python, one candidate) does not
    cover `system`, or None where it does: what :func:`coverage` covers under RK4 (the
    1-DOF arm, and the planar chain under its squat)."""
    return _kernel().coverage(system, "rk4")


class Field:
    """One candidate's closed-loop field on the compiled path, called from Python.

    The compiled ``lanes_rate`` of :mod:`jointlab.sim.kernel_chain` on one lane (through
    :mod:`jointlab.sim.kernel_numba`'s ``field_rate``, the arm's or a chain's by its
    tape), the very function the compiled integrators step, on one packed parameter
    row (:func:`_pack`, :func:`_layout`, and :func:`_tape` or a chain's scratch,
    :func:`_chain_scratch`): the same rates and
    signals as :meth:`ClosedLoop.evaluate <jointlab.sim.system.ClosedLoop.evaluate>` on
    that candidate (to rounding; a chain's q̈ is solved by Cholesky, numpy's by LU),
    without its numpy dispatch on a batch of one.  A foreign integrator (MuJoCo's RK4,
    :func:`jointlab.interop.closed_loop.simulate_mujoco`) calls it at each stage.

    Parameters
    ----------
    system : ClosedLoop
        A closed loop that :func:`coverage` covers (its integrator is irrelevant here).
    candidate : int
        Which row of its batch.

    Raises
    ------
    jointlab.errors.ParameterError
        Where :func:`coverage` does not cover `system` (the message says why) or
        `candidate` is outside its batch.
    """

    def __init__(self, system: ClosedLoop, candidate: int = 0):
        if reason := field_coverage(system):
            raise ParameterError("system", reason, "is not covered by the compiled path")
        if not 0 <= candidate < system.params.batch:
            batch = system.params.batch
            raise ParameterError("candidate", candidate, f"must be in 0…{batch - 1}")
        k = _kernel()
        k._build()
        compiled = sys.modules["jointlab.sim.kernel_numba"]
        self._chain = k._is_chain(system)
        self._rate = compiled.field_rate  # the arm's or the chain's, by the tape
        row = np.ascontiguousarray(k._pack(system)[candidate : candidate + 1])
        n = system.params.n_joints if self._chain else 1
        # the arm's tape, or the chain's scratch (its signals first)
        tape = k._chain_scratch(n) if self._chain else k._tape(system)
        self._lanes = k._lanes(system, row, 1)  # one lane; its signals: lanes[2][:, 0]
        # what the compiled field takes after (t, x, dx), the same at every call: the
        # parameter row, the structure's plain ints, bools and floats, the locked link,
        # the layout, the lanes' scratch and the tape's arrays one by one
        self._tail: tuple[Any, ...] = (
            row,
            *tuple(system.structure),
            bool(system.locked_link),
            *k._layout(system),
            self._lanes,
            *tape,
        )
        self.n_joints = n
        """Joints of the candidate (1 for the arm)."""
        self.signals = k.signals(n)
        """The names of the signals :meth:`__call__` returns, in order (:func:`signals`)."""
        self.n_state = system.n_state
        """Length of the state vector x."""
        self.n_motors = system.n_motors
        """Motors of the candidate (1, or 2 for QDD+SEA)."""

    def __call__(self, t: float, x: np.ndarray, dx: np.ndarray | None = None) -> tuple:
        """The field at (t, x).

        Parameters
        ----------
        t : float
            Time; read by time-based references (a chirp, a task). [s]
        x : ndarray
            The candidate's state, shape (n_state,), in the closed loop's layout
            (``system.slices``); a sinusoid's reference comes from its generator states.
        dx : ndarray, optional
            Where the rates go, float64 of shape (n_state,); a new array by default.

        Raises
        ------
        jointlab.errors.ParameterError
            Where `x` or `dx` is not of shape (n_state,).

        Returns
        -------
        dx : ndarray
            dx/dt, shape (n_state,).
        signals : list of float
            The signals of :attr:`signals` (:data:`SIGNALS` for the arm, :func:`signals`
            of n joints for a chain), in that order (:meth:`signal_index`).
        """
        x = np.ascontiguousarray(x, dtype=float)
        if dx is None:
            dx = np.zeros(self.n_state)
        for name, value in (("x", x), ("dx", dx)):  # the compiled loop reads unchecked
            if value.shape != (self.n_state,) or value.dtype != np.float64:
                shape = f"float64 of shape ({self.n_state},)"
                raise ParameterError(name, f"{value.dtype} {value.shape}", f"must be {shape}")
        self._rate(float(t), x, dx, *self._tail)
        return dx, self._lanes[2][:, 0].tolist()  # a copy, as plain floats

    def gather(
        self, sources: tuple[np.ndarray, ...], plan: np.ndarray, scales: np.ndarray
    ) -> Callable[[float, np.ndarray, np.ndarray], np.ndarray]:
        """The field with its state gathered from another engine's arrays first, in one
        compiled call: ``x[plan[j, 0]] = scales[j] * sources[plan[j, 1]][plan[j, 2]]``
        for each row j, then :meth:`__call__`'s rates and signals.

        A foreign integrator's callback (MuJoCo's, whose ``data.qpos``, ``data.qvel`` and
        ``data.act`` are such arrays: views of memory that stays in place while the
        model lives) then costs one call, not a Python copy per state and a checked
        call.  Everything is checked here, once: the returned function reads unchecked.

        Parameters
        ----------
        sources : tuple of ndarray
            1-D float64 C-contiguous arrays, read at every call.
        plan : ndarray
            int, shape (k, 3): the state entry, the source, the index in that source.
        scales : ndarray
            float, shape (k,): each gathered value's factor (e.g. a gear ratio).

        Returns
        -------
        callable
            ``stage(t, x, dx) -> signals``: x and dx float64 arrays of shape
            (n_state,), x's entries outside `plan` as the caller set them; dx the
            rates; `signals` an array of :attr:`signals`, overwritten by the next call.

        Raises
        ------
        jointlab.errors.ParameterError
            Where a source, the plan or the scales are not as above, or an index is out
            of range.
        """
        sources, plan, scales = self._gathered(sources, plan, scales)
        gathered = sys.modules["jointlab.sim.kernel_numba"].gathered_rate
        sig, tail, n = self._lanes[2][:, 0], self._tail, self.n_state

        def stage(t: float, x: np.ndarray, dx: np.ndarray) -> np.ndarray:
            if x.shape != (n,) or dx.shape != (n,):  # the compiled loop reads unchecked
                raise ParameterError("x, dx", (x.shape, dx.shape), f"must be ({n},)")
            gathered(t, sources, plan, scales, x, dx, *tail)
            return sig

        return stage

    def native(
        self,
        sources: tuple[np.ndarray, ...],
        plan: np.ndarray,
        scales: np.ndarray,
        *,
        control: np.ndarray,
        velocity: np.ndarray,
        motors: np.ndarray,
        losses: np.ndarray,
        splits: np.ndarray,
        generator: np.ndarray,
        grid: np.ndarray,
        half: float,
        offsets: np.ndarray,
        per_step: int,
    ) -> NativeStage:
        """The field as a foreign engine's native control callback
        (:class:`NativeStage`, :mod:`jointlab.sim.kernel_engine`): at each call, the
        state gathered as :meth:`gather` gathers it, the generator's states of the call's
        time read off `grid`, the field, and into `control` each motor's torque, its
        copper-loss power (τ/Kt)² R and its viscous-loss power B ω², ω the engine's speed
        of that actuator, and each split's demand.  No Python runs in a call.

        The k-th call since the stage was made (or :meth:`NativeStage.reset`) is at the
        time (`per_step` · (k // L) + `offsets`[k % L]) · `half`, L = len(`offsets`):
        the engine calls it L times per step of `per_step` half steps (MuJoCo's RK4:
        offsets 0, 1, 1, 2, per_step 2).  The caller checks the count against the
        engine's steps (:attr:`NativeStage.calls`).

        Parameters
        ----------
        sources, plan, scales
            As :meth:`gather`.
        control : ndarray
            The engine's controls: 1-D float64, C-contiguous and writeable.
        velocity : ndarray
            The engine's actuator speeds: 1-D float64, C-contiguous. [rad/s]
        motors : ndarray
            int, shape (:attr:`n_motors`, 4): per motor (the field's motor slots), the
            controls of its torque, its copper-loss power and its viscous-loss power,
            and the index of its speed in `velocity`.
        losses : ndarray
            float, shape (:attr:`n_motors`, 3): per motor Kt [N·m/A], R [Ω], B
            [N·m·s/rad].
        splits : ndarray
            int, shape (S, 2): a control and the joint whose demand τ* it takes.
        generator : ndarray
            int, shape (G,): the state entries of the reference's generator.
        grid : ndarray
            float, shape (H, G): their values at the times k · `half`, k < H; a call
            past H − 1 writes nothing and sets :attr:`NativeStage.overrun`.
        half : float
            The grid's step. [s]
        offsets : ndarray
            int, shape (L,): each call's half steps within an engine step.
        per_step : int
            Half steps per engine step.

        Returns
        -------
        NativeStage

        Raises
        ------
        jointlab.errors.ParameterError
            Where an argument is not as above or an index is out of range.
        """
        if len(sources) != 3:
            raise ParameterError("sources", len(sources), "must be 3 arrays (qpos, qvel, act)")
        sources, plan, scales = self._gathered(sources, plan, scales)
        control = _vector("control", control, writeable=True)
        velocity = _vector("velocity", velocity)
        motors = _integers("motors", motors, (self.n_motors, 4))
        losses = np.ascontiguousarray(losses, dtype=float)
        if losses.shape != (self.n_motors, 3):
            raise ParameterError("losses", losses.shape, f"must be ({self.n_motors}, 3)")
        splits = _integers("splits", splits, (-1, 2))
        generator = _integers("generator", generator, (-1,))
        grid = np.ascontiguousarray(grid, dtype=float)
        offsets = _integers("offsets", offsets, (-1,))
        if grid.ndim != 2 or grid.shape[1] != len(generator) or len(grid) < 1:
            problem = f"must be (H ≥ 1, {len(generator)})"
            raise ParameterError("grid", grid.shape, problem)
        if not (is_number(half) and math.isfinite(half) and half > 0):
            raise ParameterError("half", half, "must be a positive number of seconds")
        if not (isinstance(per_step, int | np.integer) and per_step >= 1):
            raise ParameterError("per_step", per_step, "must be an int ≥ 1")
        if len(offsets) < 1 or not (offsets >= 0).all():
            raise ParameterError("offsets", offsets.tolist(), "must be ≥ 1 ints ≥ 0")
        for name, values, bound in (
            ("motors", motors[:, :3], len(control)),
            ("motors (speed)", motors[:, 3], len(velocity)),
            ("splits (control)", splits[:, 0], len(control)),
            ("splits (joint)", splits[:, 1], self.n_joints),
            ("generator", generator, self.n_state),
        ):
            if values.size and not (0 <= values.min() and values.max() < bound):
                raise ParameterError(name, values.tolist(), f"must be in 0…{bound - 1}")
        signal = np.array([self.signal_index("motor_torque", m) for m in range(self.n_motors)])
        demand = [self.signal_index("demand", int(j)) for j in splits[:, 1]]
        row, *tail = self._tail
        structure, locked, layout = tail[:7], tail[7], tail[8:11]
        lanes, tape = tail[11], tail[12:]
        arrays: dict[str, np.ndarray] = {
            **dict(zip(("qpos", "qvel", "act"), sources, strict=True)),
            "control": control,
            "velocity": velocity,
            "plan": plan,
            "scales": scales,
            "x": np.zeros(self.n_state),
            "dx": np.zeros(self.n_state),
            "grid": grid,
            "generator": generator,
            "motors": np.ascontiguousarray(np.column_stack([motors, signal]), dtype=np.int64),
            "losses": losses,
            "splits": np.array([splits[:, 0], demand], dtype=np.int64).T.copy(),
            "offsets": offsets,
            "floats": np.array([float(half), float(structure[5])]),
            "table": row,
            **dict(zip(("lay", "joff", "moff"), layout, strict=True)),
            **{f"lanes{i}": a for i, a in enumerate(lanes)},
            **{f"{'chain' if self._chain else 'tape'}{i}": a for i, a in enumerate(tape)},
        }
        scalars = {
            "demand": int(structure[0]),
            **{n: int(bool(v)) for n, v in zip(ENGINE_SCALARS[3:7], structure[1:5], strict=True)},
            "error_form": int(bool(structure[6])),
            "locked": int(bool(locked)),
            "per_step": int(per_step),
        }
        return NativeStage(arrays, scalars, chain=self._chain)

    def _gathered(self, sources, plan, scales):
        """:meth:`gather`'s arguments, checked."""
        sources = tuple(sources)
        for k, source in enumerate(sources):
            ok = isinstance(source, np.ndarray) and source.ndim == 1
            if not (ok and source.dtype == np.float64 and source.flags.c_contiguous):
                raise ParameterError(
                    f"sources[{k}]", type(source).__name__, "must be a 1-D float64 C array"
                )
            # the compiled call indexes the tuple at run time: its arrays must be of
            # one type, which numba's aligned and writeable flags are part of
            if not source.flags.aligned or source.flags.writeable != sources[0].flags.writeable:
                problem = "must be aligned, and writeable or read-only like sources[0]"
                flags = f"aligned={source.flags.aligned}, writeable={source.flags.writeable}"
                raise ParameterError(f"sources[{k}]", flags, problem)
        plan = np.ascontiguousarray(plan, dtype=np.int64)
        scales = np.ascontiguousarray(scales, dtype=float)
        if plan.ndim != 2 or plan.shape[1] != 3 or scales.shape != (len(plan),):
            problem = "must be (k, 3) and (k,)"
            raise ParameterError("plan, scales", (plan.shape, scales.shape), problem)
        if len(plan) and not sources:
            raise ParameterError("sources", (), "must not be empty with a non-empty plan")
        for j, (entry, src, index) in enumerate(plan.tolist()):
            inside = 0 <= entry < self.n_state and 0 <= src < len(sources)
            if not (inside and 0 <= index < len(sources[src])):
                raise ParameterError(f"plan[{j}]", (entry, src, index), "is out of range")
        return sources, plan, scales

    def signal_index(self, name: str, column: int = 0) -> int:
        """Where signal `name`'s `column` (a motor slot or a joint) is in what
        :meth:`__call__` returns (:func:`signal_index` for this candidate's joints).

        Raises
        ------
        jointlab.errors.ParameterError
            Where the field does not return that signal.
        """
        return signal_index(name, column, self.n_joints)


def _vector(name: str, value: Any, writeable: bool = False) -> np.ndarray:
    """`value` if it is a 1-D float64 C array (and writeable where asked), else a
    ParameterError: a native stage reads and writes it in place."""
    ok = isinstance(value, np.ndarray) and value.ndim == 1 and value.dtype == np.float64
    if not (ok and value.flags.c_contiguous and (value.flags.writeable or not writeable)):
        what = "a writeable 1-D float64 C array" if writeable else "a 1-D float64 C array"
        raise ParameterError(name, type(value).__name__, f"must be {what}")
    return value


def _integers(name: str, value: Any, shape: tuple[int, ...]) -> np.ndarray:
    """`value` as a C array of int64 of `shape` (−1: any length), else a ParameterError."""
    array = np.asarray(value)
    if array.size == 0:
        array = array.astype(np.int64).reshape([0 if n < 0 else n for n in shape])
    if array.dtype.kind not in "iu" or array.ndim != len(shape):
        raise ParameterError(name, f"{array.dtype} {array.shape}", f"must be ints of {shape}")
    if any(n >= 0 and m != n for m, n in zip(array.shape, shape, strict=True)):
        raise ParameterError(name, array.shape, f"must be of shape {shape} (−1: any)")
    return np.ascontiguousarray(array, dtype=np.int64)


class NativeStage:
    """A compiled field as a native control callback (:meth:`Field.native`).

    :attr:`callback` is a C function ``void(void*, void*)`` (a ctypes function, for
    instance for ``mujoco.set_mjcb_control``) that ignores its two arguments and runs one
    stage of :mod:`jointlab.sim.kernel_engine` on this object's context: an int64 array
    of the addresses and shapes of the arrays it reads and writes, which this object
    keeps alive.  Each stage compiles its own two-line wrapper, which holds its
    context's address (a fraction of a second); the stage it calls is cached on disk
    with the kernels.

    Parameters
    ----------
    arrays : dict of str to ndarray
        Every array of :data:`ENGINE_ARRAYS` but the other tape's, as laid out there.
    scalars : dict of str to int
        The plain ints of :data:`ENGINE_SCALARS` but the count and the flag.
    chain : bool
        A chain's field (its scratch for a tape), not the arm's.
    """

    def __init__(self, arrays: dict[str, np.ndarray], scalars: dict[str, int], chain: bool):
        import numba
        from numba import types

        engine = _build_engine()
        context = np.zeros(ENGINE_LENGTH, dtype=np.int64)
        context[0] = ENGINE_LENGTH
        for name, value in arrays.items():
            code = ENGINE_CODES[name]
            slot, ndim, integer = code // 16, code % 16 // 2, bool(code % 2)
            dtype = np.int64 if integer else np.float64
            if not (value.dtype == dtype and value.ndim == ndim and value.flags.c_contiguous):
                what = f"{value.dtype} {value.shape}"
                raise AssertionError(f"{name}: {what} is not a {ndim}-D {dtype.__name__} C array")
            context[slot] = value.ctypes.data
            context[slot + 1 : slot + 1 + ndim] = value.shape
        for name, number in scalars.items():
            context[engine_scalar(name)] = number
        self._alive = arrays  # the context holds their addresses
        self._context = context
        self._stage = (engine.chain_stage if chain else engine.arm_stage).ctypes
        stage, address, pointer_at = self._stage, int(context.ctypes.data), engine.pointer_at

        @numba.cfunc(types.void(types.voidptr, types.voidptr))
        def callback(model, data):  # pragma: no cover - compiled
            stage(pointer_at(address))

        self._callback = callback
        self.callback = callback.ctypes
        """The C function ``void(void*, void*)`` of one stage."""
        self.signals = arrays["lanes2"][:, 0]
        """The last stage's signals (:meth:`Field.signal_index`): a view, overwritten by
        the next stage."""
        self.rates = arrays["dx"]
        """The last stage's rates: a view, overwritten by the next stage."""

    @property
    def calls(self) -> int:
        """Stages run since the stage was made or :meth:`reset`."""
        return int(self._context[engine_scalar("calls")])

    @property
    def overrun(self) -> bool:
        """Whether a call came past the grid's end (and wrote nothing)."""
        return bool(self._context[engine_scalar("overrun")])

    def reset(self) -> None:
        """Count the calls from zero again, and clear :attr:`overrun`."""
        self._context[engine_scalar("calls")] = 0
        self._context[engine_scalar("overrun")] = 0

    def __call__(self) -> None:
        """Run the next stage from Python (through the cached C function)."""
        self._stage(self._context.ctypes.data)


def field(system: ClosedLoop, candidate: int = 0) -> Field:
    """The compiled field of one candidate of `system` (:class:`Field`)."""
    return Field(system, candidate)


def signal_index(name: str, column: int = 0, n_joints: int = 1) -> int:
    """Where signal `name`'s `column` is in the field's signals: :data:`SIGNALS` (the
    arm's), or :func:`signals` of `n_joints` (a chain's; its motor columns are the motor
    slots, which are ``ClosedLoop.evaluate``'s motor columns: the rigid drives, then the
    elastic ones).

    Parameters
    ----------
    name : str
        The signal (``ClosedLoop.evaluate``'s name).
    column : int
        Its column: the motor (slot) or the joint.
    n_joints : int
        Joints of the field's robot.

    Raises
    ------
    jointlab.errors.ParameterError
        Where the compiled field does not return that signal.
    """
    try:
        return _kernel().signals(n_joints).index((name, column))
    except ValueError:
        what = "SIGNALS" if n_joints == 1 else f"signals({n_joints})"
        problem = f"is not a signal of the compiled field ({what})"
        raise ParameterError("name, column", (name, column), problem) from None
