"""Fixed-step batched integration with a step chosen from the closed-loop poles."""

from __future__ import annotations

import numpy as np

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


def fastest_pole(system: ClosedLoop, x: np.ndarray) -> np.ndarray:
    """Largest |λ| of the linearised, unsaturated closed loop at state x, per candidate. [1/s]

    Saturation is switched off first: a saturated motor hides the (stiffest) loop it cuts.
    """
    free = ClosedLoop(system.params.unsaturated(), system.demand, system.locked_link)
    with np.errstate(all="ignore"):
        eig = np.linalg.eigvals(jacobian(free, x))
    fastest = np.abs(eig).max(axis=1)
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
