"""Signal metrics: phase lag of a sinusoidal response, moving average for power plots."""

from __future__ import annotations

import math

import numpy as np

RELATIVE_AMPLITUDE = 1e-9
"""A fundamental below this fraction of the signal's largest magnitude counts as absent:
the signal has no phase to compare (a zero-amplitude reference, a flat response)."""


def _harmonic(t: np.ndarray, y: np.ndarray, frequency_hz: float) -> tuple[float, float]:
    """Amplitude and phase φ of the fundamental, y ≈ a sin(ωt + φ) + c, by least squares."""
    w = 2 * math.pi * frequency_hz
    basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    (a, b, _), *_ = np.linalg.lstsq(basis, y, rcond=None)
    return math.hypot(a, b), math.atan2(b, a)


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

    Returns
    -------
    float
        The lag in (−T/2, T/2]; NaN (``null`` in every table and JSON) where it is not
        defined: a non-finite signal, a frequency that is not > 0, fewer than three
        samples, or a signal without a fundamental (see :data:`RELATIVE_AMPLITUDE`).
    """
    t, reference, response = (np.asarray(a, dtype=float) for a in (t, reference, response))
    if not (np.isfinite(reference).all() and np.isfinite(response).all()):
        return math.nan
    if not (math.isfinite(frequency_hz) and frequency_hz > 0) or t.size < 3:
        return math.nan
    phases = []
    for y in (reference, response):
        amplitude, phase = _harmonic(t, y, frequency_hz)
        if not amplitude > RELATIVE_AMPLITUDE * float(np.abs(y).max()):
            return math.nan
        phases.append(phase)
    d = phases[0] - phases[1]
    d = (d + math.pi) % (2 * math.pi) - math.pi
    return d / (2 * math.pi * frequency_hz)


def moving_average(signal, samples: int) -> np.ndarray:
    """Centred moving average over `samples` samples (edges use the nearest value)."""
    if samples < 1:
        raise ValueError(f"samples must be >= 1, got {samples}")
    from scipy.ndimage import uniform_filter1d  # imported here: a second of import time

    return uniform_filter1d(np.asarray(signal, dtype=float), size=samples, mode="nearest")
