"""The compiled field of one candidate, called from Python (:class:`Field`).

A foreign integrator (MuJoCo's RK4, :func:`jointlab.interop.closed_loop.simulate_mujoco`)
calls it at each stage: the compiled integrators' own field (:mod:`jointlab.sim.kernel`,
:mod:`jointlab.sim.kernel_numba`) on one lane.  Re-exported by :mod:`jointlab.sim.kernel`
(``kernel.Field``, ``kernel.field``, ``kernel.field_coverage``, ``kernel.signal_index``).
"""

from __future__ import annotations

import sys
from collections.abc import Callable

import numpy as np

from jointlab.errors import ParameterError
from jointlab.sim.system import ClosedLoop

# jointlab.sim.kernel re-exports this module's names at its end, so this module reads
# the kernel's through the module (_kernel()), never at import: either may be imported
# first


def _kernel():
    from jointlab.sim import kernel

    return kernel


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
        self._tail = (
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
        gathered = sys.modules["jointlab.sim.kernel_numba"].gathered_rate
        sig, tail, n = self._lanes[2][:, 0], self._tail, self.n_state

        def stage(t: float, x: np.ndarray, dx: np.ndarray) -> np.ndarray:
            if x.shape != (n,) or dx.shape != (n,):  # the compiled loop reads unchecked
                raise ParameterError("x, dx", (x.shape, dx.shape), f"must be ({n},)")
            gathered(t, sources, plan, scales, x, dx, *tail)
            return sig

        return stage

    def signal_index(self, name: str, column: int = 0) -> int:
        """Where signal `name`'s `column` (a motor slot or a joint) is in what
        :meth:`__call__` returns (:func:`signal_index` for this candidate's joints).

        Raises
        ------
        jointlab.errors.ParameterError
            Where the field does not return that signal.
        """
        return signal_index(name, column, self.n_joints)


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
