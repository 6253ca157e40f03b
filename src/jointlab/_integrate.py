"""Fixed-step batched integration with a step chosen from the closed-loop poles."""

from __future__ import annotations

import numpy as np
from scipy.linalg import expm

from ._system import ClosedLoop

RK4_REAL_AXIS_LIMIT = 2.785
"""|λ h| at which classical RK4 loses stability on the negative real axis."""


def rk4_step(system: ClosedLoop, t: float, x: np.ndarray, h: float) -> np.ndarray:
    """One classical Runge–Kutta step of size h for the whole batch."""
    f = system.evaluate
    k1 = f(t, x)
    k2 = f(t + 0.5 * h, x + (0.5 * h) * k1)
    k3 = f(t + 0.5 * h, x + (0.5 * h) * k2)
    k4 = f(t + h, x + h * k3)
    return x + (h / 6.0) * (k1 + 2.0 * (k2 + k3) + k4)


def jacobian(system: ClosedLoop, x: np.ndarray, t: float = 0.0) -> np.ndarray:
    """Finite-difference Jacobian of the dynamic states, shape (batch, n, n)."""
    n = system.n_dynamic
    f0 = system.evaluate(t, x)[:, :n]
    out = np.empty((x.shape[0], n, n))
    for j in range(n):
        eps = 1e-7 * np.maximum(1.0, np.abs(x[:, j]))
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


def substeps(fastest: np.ndarray, output_step: float, factor: float, max_step: float | None):
    """RK4 substeps per output interval: h ≤ factor / |λ|max, rounded up to a power of two.

    Powers of two let candidates of similar stiffness share one batch.
    """
    h = np.minimum(output_step, factor / np.maximum(fastest, 1e-300))
    if max_step is not None:
        h = np.minimum(h, max_step)
    n = np.ceil(output_step / h - 1e-9).astype(np.int64)
    return 2 ** np.ceil(np.log2(np.maximum(n, 1))).astype(np.int64)


def phi_functions(matrix: np.ndarray) -> tuple[np.ndarray, ...]:
    """e^Z, φ1(Z), φ2(Z), φ3(Z) of a batch of matrices Z, shape (batch, n, n).

    φ_k(Z) = Σ_j Z^j / (j + k)!, read off one matrix exponential of the block matrix
    [[Z, I, 0, 0], [0, 0, I, 0], [0, 0, 0, I], [0, 0, 0, 0]] (Saad 1992), which is
    well defined for singular Z.
    """
    batch, n, _ = matrix.shape
    block = np.zeros((batch, 4 * n, 4 * n))
    block[:, :n, :n] = matrix
    eye = np.eye(n)
    for k in range(3):
        block[:, k * n : (k + 1) * n, (k + 1) * n : (k + 2) * n] = eye
    top = expm(block)[:, :n, :]
    return tuple(top[:, :, k * n : (k + 1) * n] for k in range(4))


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
        self._cache: tuple[float, np.ndarray, np.ndarray] | None = None

    def _field(self, t: float, x: np.ndarray) -> np.ndarray:
        cache = self._cache
        if cache is not None and cache[0] == t and cache[1] is x:
            return cache[2]
        return self.system.evaluate(t, x)

    @staticmethod
    def _stage(matrix: np.ndarray, *parts: np.ndarray) -> np.ndarray:
        return np.einsum("bij,bj->bi", matrix, np.concatenate(parts, axis=1))

    def _remainder(self, t: float, x: np.ndarray) -> np.ndarray:
        f = self.system.evaluate(t, x, dynamics_only=True)
        return f - np.einsum("bij,bj->bi", self.linear, x[:, : self.n])

    def step(self, t: float, x: np.ndarray) -> np.ndarray:
        """Advance the batch from t to t + h."""
        n, h = self.n, self.h
        xd = x[:, :n]
        fu = self._field(t, x)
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
        f_out = self.system.evaluate(t + h, out)
        out[:, n:] = x[:, n:] + (0.5 * h) * (fu[:, n:] + f_out[:, n:])
        self._cache = (t + h, out, f_out)
        return out
