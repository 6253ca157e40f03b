"""Signal metrics: phase lag of a sinusoidal response, moving average for power plots."""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import uniform_filter1d


def _harmonic_phase(t: np.ndarray, y: np.ndarray, frequency_hz: float) -> float:
    """Phase φ of the fundamental, y ≈ a sin(ωt + φ) + c, by linear least squares."""
    w = 2 * math.pi * frequency_hz
    basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    (a, b, _), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return math.atan2(b, a)


def phase_lag(t, reference, response, frequency_hz: float) -> float:
    """Time by which `response` lags `reference` at the reference frequency. [s]

    Parameters
    ----------
    t : ndarray
        Sample times. [s]
    reference, response : ndarray
        Signals at those times.
    frequency_hz : float
        The reference's frequency. [Hz]
    """
    t, reference, response = (np.asarray(a, dtype=float) for a in (t, reference, response))
    if not (np.isfinite(reference).all() and np.isfinite(response).all()):
        return math.nan
    d = _harmonic_phase(t, reference, frequency_hz) - _harmonic_phase(t, response, frequency_hz)
    d = (d + math.pi) % (2 * math.pi) - math.pi
    return d / (2 * math.pi * frequency_hz)


def moving_average(signal, samples: int) -> np.ndarray:
    """Centred moving average over `samples` samples (edges use the nearest value)."""
    if samples < 1:
        raise ValueError(f"samples must be >= 1, got {samples}")
    return uniform_filter1d(np.asarray(signal, dtype=float), size=samples, mode="nearest")
