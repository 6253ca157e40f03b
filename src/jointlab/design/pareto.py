"""Pareto fronts and scalarisation of the co-design's three objectives."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from jointlab.constants import Scalarisation


def pareto_mask(objectives: np.ndarray) -> np.ndarray:
    """Rows of `objectives` that no other row dominates (all minimised).

    Row a dominates row b when a ≤ b in every column and a < b in at least one.  Equal
    rows do not dominate each other, so duplicates on the front are all kept.  Rows with a
    non-finite entry are never on the front.

    Parameters
    ----------
    objectives : array of shape (n, m)
        One row per design.

    Returns
    -------
    numpy.ndarray of bool, shape (n,)
    """
    f = np.asarray(objectives, dtype=float)
    if f.ndim != 2:
        raise ValueError(f"objectives must have shape (n, m), got {f.shape}")
    finite = np.isfinite(f).all(axis=1)
    mask = finite.copy()
    g = f[finite]
    index = np.flatnonzero(finite)
    block = max(1, 2**22 // max(1, g.size))
    for start in range(0, len(g), block):
        p = g[start : start + block]  # (b, m) candidates
        le = (g[None, :, :] <= p[:, None, :]).all(axis=2)  # (b, n): other <= p
        lt = (g[None, :, :] < p[:, None, :]).any(axis=2)
        mask[index[start : start + block]] = ~(le & lt).any(axis=1)
    return mask


def dominates(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Whether each row of `a` dominates `b` (all minimised); shape of a's rows."""
    a, b = np.atleast_2d(np.asarray(a, dtype=float)), np.asarray(b, dtype=float)
    return np.asarray((a <= b).all(axis=1) & (a < b).any(axis=1))


def scalarise(
    objectives: np.ndarray,
    weights: Sequence[float],
    scale: Sequence[float],
    how: Scalarisation = "chebyshev",
    rho: float = 0.01,
) -> np.ndarray:
    """One number per design from its three objectives, scaled by `scale`.

    With f̂ = f / scale (the ideal point taken as 0, every objective being ≥ 0):
    augmented Chebyshev s = max_i w_i f̂_i + ρ Σ_i f̂_i, or weighted sum s = Σ_i w_i f̂_i.
    The augmentation makes every Chebyshev minimiser Pareto-optimal rather than only
    weakly so.

    Parameters
    ----------
    objectives : array of shape (n, 3)
        Energy [J], RMS error [rad], mass [kg].
    weights : three floats
    scale : three floats
        Divisors [J, rad, kg].
    """
    f = np.asarray(objectives, dtype=float) / np.asarray(scale, dtype=float)
    w = np.asarray(weights, dtype=float)
    if how == "weighted_sum":
        return f @ w
    if how != "chebyshev":
        raise ValueError(f"scalarisation must be chebyshev or weighted_sum, got {how!r}")
    return (f * w).max(axis=1) + rho * f.sum(axis=1)
