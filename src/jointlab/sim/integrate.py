"""Batched fixed-step integrators (steppers) and the helpers that choose their steps.

Every stepper has ``step(t, x, f, signals) -> (x⁺, f⁺, signals⁺)``, f being the field at
(t, x): classical RK4, the exponential ETDRK4 and ETDAB4, and the Rosenbrock ROS2 with a
step per candidate (periodic sweeps).  Divergence is flagged by the callers, all through
:func:`escaped`.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.polynomial import polynomial as P

from jointlab.models.case import ReferenceArrays
from jointlab.sim.system import ClosedLoop

RK4_REAL_AXIS_LIMIT = 2.785
"""|λ h| at which classical RK4 loses stability on the negative real axis."""

DIVERGENCE_LIMIT = 1e8
"""A dynamic state beyond this magnitude (rad, rad/s, N·m) counts as diverged."""


def escaped(x: np.ndarray, n_dynamic: int) -> np.ndarray:
    """Candidates whose dynamic state is not finite or beyond :data:`DIVERGENCE_LIMIT`.

    One pass: NaN and inf fail the comparison too (accumulators follow the dynamic
    states).  Shape (batch,), boolean.
    """
    return ~(np.abs(x[:, :n_dynamic]) <= DIVERGENCE_LIMIT).all(axis=1)


def divergence_message(t: float) -> str:
    """The status message of a candidate flagged by :func:`escaped` at time t [s]."""
    return f"diverged at t = {t:.4g} s: state not finite or beyond {DIVERGENCE_LIMIT:g}"


def rk4_step(
    system: ClosedLoop, t: float, x: np.ndarray, h: float, k1: np.ndarray | None = None
) -> np.ndarray:
    """One classical Runge–Kutta step of size h for the whole batch (k1: f(t, x) if known)."""
    f = system.evaluate
    if k1 is None:
        k1 = f(t, x)
    k2 = f(t + 0.5 * h, x + (0.5 * h) * k1)
    k3 = f(t + 0.5 * h, x + (0.5 * h) * k2)
    k4 = f(t + h, x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)


Signals = dict[str, np.ndarray]
Step = tuple[np.ndarray, np.ndarray, Signals | None]
"""What a stepper returns: the new state, the field f there, and its signals if asked."""


def _end(
    system: ClosedLoop, t: float, x: np.ndarray, signals: bool
) -> tuple[np.ndarray, Signals | None]:
    if signals:
        f, sig = system.evaluate(t, x, signals=True)
        return f, sig
    return system.evaluate(t, x), None


class ClassicalRK4:
    """Classical RK4 behind the stepper interface: ``step(t, x, f, signals)`` with f the
    field at (t, x), reused as the first stage (the previous step's last evaluation)."""

    def __init__(self, system: ClosedLoop, h: float) -> None:
        self.system = system
        self.h = h

    def step(self, t: float, x: np.ndarray, f: np.ndarray, signals: bool = False) -> Step:
        out = rk4_step(self.system, t, x, self.h, f)
        return out, *_end(self.system, t + self.h, out, signals)


def jacobian(
    system: ClosedLoop, x: np.ndarray, t: float = 0.0, relative_step: float = 1e-7
) -> np.ndarray:
    """Finite-difference Jacobian of the dynamic states, shape (batch, n, n).

    The step is `relative_step` · max(1, |x_j|).  A wide step (1) is exact, to rounding,
    on the rows whose rate is linear in the state; the default suits the others.
    """
    n = system.n_dynamic
    f0 = system.evaluate(t, x)[:, :n]
    out = np.empty((x.shape[0], n, n))
    for j in range(n):
        eps = relative_step * np.maximum(1.0, np.abs(x[:, j]))
        xp = x.copy()
        xp[:, j] += eps
        out[:, :, j] = (system.evaluate(t, xp)[:, :n] - f0) / eps[:, None]
    return out


def linearise(system: ClosedLoop, x: np.ndarray) -> np.ndarray:
    """Jacobian of the unsaturated closed loop at state x, shape (batch, n, n).

    Saturation is switched off first: a saturated motor hides the (stiffest) loop it cuts.
    """
    free = ClosedLoop(
        system.params.unsaturated(), system.demand, system.locked_link, system.locked_joints
    )
    with np.errstate(all="ignore"):
        return jacobian(free, x)


def fastest_pole(linear: np.ndarray) -> np.ndarray:
    """Largest |λ| of a batch of Jacobians, per candidate. [1/s]"""
    with np.errstate(all="ignore"):
        fastest = np.abs(np.linalg.eigvals(linear)).max(axis=1)
    return np.where(np.isfinite(fastest), fastest, np.inf)


MAX_SUBSTEPS = 2.0**62
"""Most RK4 substeps per output interval :func:`substeps` gives (int64 holds it)."""


def substeps(fastest: np.ndarray, output_step: float, factor: float, max_step: float | None):
    """RK4 substeps per output interval: h ≤ factor / |λ|max, rounded up to a power of two.

    Powers of two let candidates of similar stiffness share one batch.  At most
    :data:`MAX_SUBSTEPS`; one where the pole is not finite.
    """
    h = np.minimum(output_step, factor / np.maximum(fastest, 1e-300))
    if max_step is not None:
        h = np.minimum(h, max_step)
    with np.errstate(divide="ignore", over="ignore", invalid="ignore"):
        n = np.ceil(output_step / h - 1e-9)
    # a finite pole too fast for int64 steps takes the most steps there are, not an
    # overflowed count (the work budget, jointlab.sim.budget, then refuses the run); a
    # non-finite linearisation takes one step, and escaped() flags it at once
    n = np.where(np.isfinite(fastest), np.minimum(n, MAX_SUBSTEPS), 1.0)
    return 2 ** np.ceil(np.log2(np.maximum(n, 1))).astype(np.int64)


ONE_THREAD_BATCH = 64
"""Batches of at least this many matrices run expm with BLAS on one thread."""


def _one_blas_thread():
    """A context with BLAS on one thread (threadpoolctl, where installed).

    scipy's batched expm calls BLAS on matrices of a few rows, one candidate at a time.
    A threaded OpenBLAS then synchronises its threads for every one of them: on a
    shared 2-core machine under load that made the ETDAB4 setup of 2000 candidates take
    14 s instead of 0.25 s.  The result is the same bit for bit.
    """
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:
        return contextlib.nullcontext()
    return threadpool_limits(1, user_api="blas")


def phi_functions(
    matrix: np.ndarray, order: int = 3, columns: np.ndarray | None = None
) -> tuple[np.ndarray, ...]:
    """e^Z, φ1(Z) B, …, φ_order(Z) B of a batch of matrices Z, shape (batch, n, n).

    φ_k(Z) = Σ_j Z^j / (j + k)!, read off one matrix exponential of the block matrix
    [[Z, B, 0, …], [0, 0, I, …], …, [0, …, 0]] (Saad 1992), which is well defined for
    singular Z.  B = I[:, columns] (all columns by default): the φ-functions are then
    needed only on those columns, and the block has n + order·len(columns) rows.
    """
    from scipy.linalg import expm  # here: scipy.linalg costs half a second of import time

    batch, n, _ = matrix.shape
    cols = np.arange(n) if columns is None else np.asarray(columns, dtype=int)
    r = len(cols)
    size = n + order * r
    block = np.zeros((batch, size, size))
    block[:, :n, :n] = matrix
    block[:, cols, n + np.arange(r)] = 1.0
    for k in range(1, order):
        rows = n + (k - 1) * r + np.arange(r)
        block[:, rows, rows + r] = 1.0
    # the thread limit costs about a millisecond per call: worth it on a big batch only
    with _one_blas_thread() if len(block) >= ONE_THREAD_BATCH else contextlib.nullcontext():
        top = expm(block)[:, :n, :]
    return (top[:, :, :n], *(top[:, :, n + k * r : n + (k + 1) * r] for k in range(order)))


NONLINEAR_TOLERANCE = 1e-12
"""A row of N = f − L x is linear when, at every probe state, N is below this times the
size of that row's terms (|f| + Σ|L x|), L being a wide-step Jacobian: rounding."""


def nonlinear_rows(system: ClosedLoop, x0: np.ndarray, linear: np.ndarray) -> np.ndarray:
    """Dynamic states whose rate has a remainder N = f − L x, over the whole batch.

    `linear` should be a wide-step Jacobian (``relative_step=1``), exact on linear rows.
    Probed at x0 and at three seeded random states around it (scale max(1, |x0|)); a
    row is linear where N is rounding noise at every probe.  Gravity, the mass matrix's
    dependence on q and constant inputs (a reference offset, the weight at q = 0) all
    show at such probes.
    """
    n = system.n_dynamic
    rng = np.random.default_rng(0)
    scale = np.maximum(1.0, np.abs(x0[:, :n]))
    keep = np.zeros(n, dtype=bool)
    probes = [system]
    reference = system.params.reference
    if reference.n_states == 0:
        # an input of time (a task) may vanish at t = 0 and so hide the rows it feeds:
        # probe it moved by a constant as well
        moved = replace(system.params, reference=_MovedReference(reference))
        probes.append(ClosedLoop(moved, system.demand, system.locked_link, system.locked_joints))
    for k in range(4):
        x = x0.copy()
        if k:
            x[:, :n] += scale * rng.uniform(-1.0, 1.0, size=scale.shape)
        for probe in probes:
            with np.errstate(all="ignore"):
                f = probe.evaluate(0.0, x, dynamics_only=True)
                lx = linear * x[:, None, :n]
                size = np.abs(f) + np.abs(lx).sum(axis=2)
                remainder = np.abs(f - lx.sum(axis=2))
            keep |= ~(remainder <= NONLINEAR_TOLERANCE * size).all(axis=0)
    return np.flatnonzero(keep)


class _MovedReference:
    """A time-based reference plus 1 (rad or N·m) in value and rate: a probe only."""

    n_states = 0

    def __init__(self, reference: ReferenceArrays) -> None:
        self.reference = reference
        self.bandwidth_hz = reference.bandwidth_hz

    def initial_states(self) -> np.ndarray:
        return self.reference.initial_states()

    def state_derivative(self, z: np.ndarray) -> np.ndarray:
        return z

    def signal(self, t: float, z: np.ndarray) -> np.ndarray:
        return self.reference.signal(t, z) + 1.0

    def rate(self, t: float, z: np.ndarray) -> np.ndarray:
        return self.reference.rate(t, z) + 1.0


def adams_weights(phis: Sequence[np.ndarray], order: int) -> list[np.ndarray]:
    """β_0 … β_{p−1} of the exponential Adams–Bashforth step of order p = `order`.

    x_{n+1} = e^{hL} x_n + h Σ_j β_j N_{n−j} integrates ẋ = L x + N exactly for L and
    for the polynomial through N_n … N_{n−p+1} (Cox & Matthews 2002; Hochbruck &
    Ostermann 2010, Sec. 2.5).  With τ = s/h, the backward-difference form has
    N(t_n + s) ≈ Σ_k c_k(τ) ∇^k N_n, c_k(τ) = τ(τ+1)…(τ+k−1)/k!, and
    ∫₀¹ e^{(1−τ)hL} τ^m dτ = m! φ_{m+1}(hL).  `phis` holds φ_1 … φ_p.
    """
    g: list[np.ndarray] = []
    for k in range(order):
        c = P.polyfromroots(-np.arange(k)) / math.factorial(k)  # c_k, lowest power first
        g.append(np.asarray(sum(c[m] * math.factorial(m) * phis[m] for m in range(k + 1))))
    return [
        np.asarray(sum((-1) ** j * math.comb(k, j) * g[k] for k in range(j, order)))
        for j in range(order)
    ]


class ExponentialRK4:
    """Cox–Matthews ETDRK4 for ẋ = L x + N(t, x), batched, fixed step h.

    L is the Jacobian of the dynamic states at the initial state: the stiff linear part
    (torque loop, spring, motor).  N = f − L x holds what is left (gravity, the
    reference input).  The linear part is integrated exactly, so the step is set by the
    accuracy of the slow remainder, not by the fastest pole.

    The scheme's internal stages are accurate only in the slow components: in a stiff,
    slaved component (the torque-loop error) a stage is off by about hλ times the true
    value, and a high loop gain multiplies that into the motor torque.  Accumulators
    (loss integrals) are therefore integrated by the trapezoidal rule on the step's end
    points, never on stage values; f at the end point is reused as the next step's
    first stage, so this costs no extra evaluation.

    Not for saturating motors: a saturated loop makes N cancel a stiff part of L, which
    an explicit treatment of N cannot follow.
    """

    def __init__(
        self, system: ClosedLoop, x0: np.ndarray, h: float, linear: np.ndarray | None = None
    ) -> None:
        self.system = system
        self.h = h
        n = system.n_dynamic
        self.n = n
        self.linear = jacobian(system, x0) if linear is None else linear
        e_half, p1_half, _, _ = phi_functions(0.5 * h * self.linear)
        e, p1, p2, p3 = phi_functions(h * self.linear)
        q_half = 0.5 * h * p1_half
        # stacked so that each stage is one batched mat-vec:
        #   a = [E½ Q][x; N(x)],  b = [E½ Q][x; N(a)],  c = [E½ Q][a; 2N(b) − N(x)]
        #   x⁺ = [E f1 2f2 f3][x; N(x); N(a) + N(b); N(c)]
        self.half = np.concatenate([e_half, q_half], axis=2)
        self.full = np.concatenate(
            [e, h * (p1 - 3 * p2 + 4 * p3), 2 * h * (p2 - 2 * p3), h * (4 * p3 - p2)], axis=2
        )

    @staticmethod
    def _stage(matrix: np.ndarray, *parts: np.ndarray) -> np.ndarray:
        return np.einsum("bij,bj->bi", matrix, np.concatenate(parts, axis=1))

    def _remainder(self, t: float, x: np.ndarray) -> np.ndarray:
        f = self.system.evaluate(t, x, dynamics_only=True)
        return f - np.einsum("bij,bj->bi", self.linear, x[:, : self.n])

    def step(self, t: float, x: np.ndarray, fu: np.ndarray, signals: bool = False) -> Step:
        """Advance the batch from t to t + h; `fu` is the field at (t, x)."""
        n, h = self.n, self.h
        xd = x[:, :n]
        nu = fu[:, :n] - np.einsum("bij,bj->bi", self.linear, xd)
        a = x.copy()
        a[:, :n] = self._stage(self.half, xd, nu)
        na = self._remainder(t + 0.5 * h, a)
        b = x.copy()
        b[:, :n] = self._stage(self.half, xd, na)
        nb = self._remainder(t + 0.5 * h, b)
        c = x.copy()
        c[:, :n] = self._stage(self.half, a[:, :n], 2 * nb - nu)
        nc = self._remainder(t + h, c)
        out = x.copy()
        out[:, :n] = self._stage(self.full, xd, nu, na + nb, nc)
        # the accumulators' rates do not depend on the accumulators: f is right at `out`
        f_out, sig = _end(self.system, t + h, out, signals)
        out[:, n:] = x[:, n:] + (0.5 * h) * (fu[:, n:] + f_out[:, n:])
        return out, f_out, sig


class ExponentialAdams:
    """Exponential Adams–Bashforth of order p for ẋ = L x + N(t, x), batched, fixed step.

    Like :class:`ExponentialRK4`, the stiff linear part L (the Jacobian at the initial
    state) is integrated exactly; the slow remainder N = f − L x is the polynomial
    through its last p values (:func:`adams_weights`).  One field evaluation per step,
    which the caller needs anyway for the recorded signals: the cost of a step is that
    evaluation and one batched mat-vec.  The first p − 1 steps use the orders 1 … p − 1,
    which share the same φ-functions; with an input of time (a reference without
    generator states) they are ETDRK4 steps instead.  Accumulators use the trapezoidal
    rule on the end points, as in ETDRK4.  Not for saturating motors (see ExponentialRK4).
    """

    def __init__(
        self,
        system: ClosedLoop,
        x0: np.ndarray,
        h: float,
        linear: np.ndarray | None = None,
        order: int = 4,
    ) -> None:
        if order < 1:
            raise ValueError(f"order must be >= 1, got {order}")
        self.system = system
        self.h = h
        self.order = order
        self.n = system.n_dynamic
        linear = jacobian(system, x0) if linear is None else linear
        # N lives on a few rows only (for the arm: the link acceleration).  The others
        # are linear: their N is dropped, so their L must be exact, which a wide
        # difference step is; the nonlinear rows keep the local linearisation.
        with np.errstate(all="ignore"):
            wide = jacobian(system, x0, relative_step=1.0)
        self.rows = nonlinear_rows(system, x0, wide)
        self.linear = wide.copy()
        self.linear[:, self.rows, :] = linear[:, self.rows, :]
        self.linear_rows = self.linear[:, self.rows, :]
        phis = phi_functions(h * self.linear, order, self.rows)
        # one stacked matrix per order: x⁺ = [E hβ0 … hβ(k−1)] [x; N_n; …; N_(n−k+1)]
        self.matrices = [
            np.concatenate([phis[0], *(h * b for b in adams_weights(phis[1:], k))], axis=2)
            for k in range(1, order + 1)
        ]
        self.history: list[np.ndarray] = []
        # An input of time (a task) sits in N: the low-order start would miss how it
        # moves over the first steps, so ETDRK4 takes them while the history fills.
        self.starter = None
        if system.params.reference.n_states == 0:
            self.starter = ExponentialRK4(system, x0, h, linear)

    def step(self, t: float, x: np.ndarray, f: np.ndarray, signals: bool = False) -> Step:
        """Advance the batch from t to t + h; `f` is the field at (t, x)."""
        n, h = self.n, self.h
        xd = x[:, :n]
        remainder = f[:, self.rows] - np.einsum("bij,bj->bi", self.linear_rows, xd)
        self.history.insert(0, remainder)
        del self.history[self.order :]
        if self.starter is not None and len(self.history) < self.order:
            return self.starter.step(t, x, f, signals)
        matrix = self.matrices[len(self.history) - 1]
        out = x.copy()
        out[:, :n] = np.einsum("bij,bj->bi", matrix, np.concatenate([xd, *self.history], axis=1))
        f_out, sig = _end(self.system, t + h, out, signals)
        out[:, n:] = x[:, n:] + (0.5 * h) * (f[:, n:] + f_out[:, n:])
        return out, f_out, sig


ROS2_GAMMA = 1.0 + 1.0 / math.sqrt(2.0)
"""γ of ROS2: L-stable, second order."""


class Rosenbrock2:
    """ROS2, the L-stable linearly implicit Rosenbrock method, batched, a step per candidate.

    With W = I − γ h J and γ = 1 + 1/√2 (Verwer et al. 1999):
    W k1 = f(x), W k2 = f(x + h k1) − 2 k1, x⁺ = x + h (3/2 k1 + 1/2 k2).  ROS2 is of
    second order for any W (a W-method), so J is the Jacobian of the dynamic states at
    the initial state and W is inverted once: exact while the loop is linear.  It is
    stable at any h, so each candidate may take its own step: `h` is a float or one step
    per candidate, shape (batch,) [s] (:func:`jointlab.sim.periodic.simulate_periods`
    takes h = 1 / (N f) from each candidate's own reference).

    The field is autonomous, ẋ = f(x): every evaluation is made at the `t` given to
    :meth:`step`, which a caller holds fixed (the candidates have no common clock).  So
    the closed loop may have no input of time: the reference runs as its generator
    (exosystem) and there are no disturbances; those are refused.  Not for saturating
    motors: a saturated loop changes J, which is formed once.  Accumulators are
    integrated by the trapezoidal rule on the step's end points, as in ETDRK4.
    """

    def __init__(
        self,
        system: ClosedLoop,
        x0: np.ndarray,
        h: float | np.ndarray,
        linear: np.ndarray | None = None,
    ) -> None:
        p = system.params
        if p.reference.n_states == 0 or p.torque_noise is not None or p.load is not None:
            raise ValueError(
                "Rosenbrock2 needs an autonomous closed loop: a generated reference "
                "(Sinusoid) and no torque-sensor noise or load disturbance"
            )
        self.system = system
        self.n = system.n_dynamic
        self.h = np.broadcast_to(np.asarray(h, dtype=float), (x0.shape[0],))
        self._h = self.h[:, None]
        if linear is None:
            with np.errstate(all="ignore"):
                linear = jacobian(system, x0)
        w = np.eye(self.n) - (ROS2_GAMMA * self.h)[:, None, None] * linear
        self.inverse = np.linalg.inv(w)

    def step(self, t: float, x: np.ndarray, f: np.ndarray, signals: bool = False) -> Step:
        """Advance every candidate by its own h; `f` is the field at x (evaluated at t)."""
        n, h = self.n, self._h
        k1 = np.einsum("bij,bj->bi", self.inverse, f[:, :n])
        x1 = x.copy()
        x1[:, :n] += h * k1
        f1 = self.system.evaluate(t, x1, dynamics_only=True)
        k2 = np.einsum("bij,bj->bi", self.inverse, f1 - 2.0 * k1)
        out = x.copy()
        out[:, :n] += h * (1.5 * k1 + 0.5 * k2)
        # the accumulators' rates do not depend on the accumulators: f is right at `out`
        f_out, sig = _end(self.system, t, out, signals)
        out[:, n:] += 0.5 * h * (f[:, n:] + f_out[:, n:])
        return out, f_out, sig
