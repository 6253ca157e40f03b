"""Seeded, band-limited noise and disturbances the fixed-step integrators can follow.

Noise here is a *deterministic function of time*: a sum of M sinusoids with random
phases and frequencies spread evenly (one drawn in each of M equal bins) over
(0, bandwidth], each of amplitude σ √(2/M), so its RMS is σ and its spectrum is flat up to
the bandwidth and zero above.  Why not a table of random samples with interpolation:
a linear interpolant's derivative jumps at every knot (RK4 drops to first order there and
the torque loop's derivative term would see steps), and a table sampled at the output
step would need its own anti-aliasing.  The sum of sinusoids is smooth, has an exact
derivative (the SEA loop uses the measured torque's rate), needs no storage that grows
with the duration and evaluates batched as one ``sin`` over (batch, joints, M).

The same seed gives the same numbers on every machine (NumPy's ``default_rng``); the
sensor noise and the load disturbance of one seed are drawn from independent streams.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

from jointlab.constants import Stream

_STREAMS = {"sensor": 1, "load": 2}

COMPONENTS = 64
"""Sinusoids per noise signal."""


@dataclass(frozen=True)
class BandLimitedNoise:
    """Zero-mean noise of a given RMS, flat from 0 up to `bandwidth_hz` (see the module).

    Parameters
    ----------
    rms : float
        Root-mean-square value σ, in the unit of the signal it perturbs ([N·m]). [N·m]
    bandwidth_hz : float
        Highest frequency in the noise. [Hz]
    components : int
        Number of sinusoids M.
    """

    rms: float
    bandwidth_hz: float
    components: int = COMPONENTS

    def __post_init__(self) -> None:
        if not (math.isfinite(self.rms) and self.rms >= 0):
            raise ValueError(f"BandLimitedNoise.rms must be finite and >= 0, got {self.rms!r}")
        if not (math.isfinite(self.bandwidth_hz) and self.bandwidth_hz > 0):
            raise ValueError(
                f"BandLimitedNoise.bandwidth_hz must be > 0, got {self.bandwidth_hz!r}"
            )
        if self.components < 1:
            raise ValueError(f"BandLimitedNoise.components must be >= 1, got {self.components!r}")

    def draw(self, seed: int, stream: Stream, n_joints: int):
        """Amplitudes, angular frequencies and phases, each of shape (n_joints, M)."""
        rng = np.random.default_rng([seed, _STREAMS[stream]])
        m = self.components
        bins = (np.arange(m) + rng.random((n_joints, m))) / m
        omega = 2 * np.pi * self.bandwidth_hz * bins
        phase = rng.uniform(0.0, 2 * np.pi, (n_joints, m))
        amplitude = np.full((n_joints, m), self.rms * math.sqrt(2.0 / m))
        return amplitude, omega, phase


@dataclass(frozen=True)
class Disturbances:
    """Sensor noise and load disturbances of one case, reproducible from `seed`.

    Parameters
    ----------
    seed : int
        Seed of both signals (independent streams).
    torque_noise : BandLimitedNoise or None
        Added to the SEA's measured spring torque τ_e (and its derivative to the measured
        rate τ̇_e) that the torque loop uses; the true spring torque drives the link. [N·m]
    load : BandLimitedNoise or None
        External torque on each link (added to the joint's equation of motion). [N·m]
    """

    seed: int = 0
    torque_noise: BandLimitedNoise | None = None
    load: BandLimitedNoise | None = None

    def __post_init__(self) -> None:
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise ValueError(f"Disturbances.seed must be an integer >= 0, got {self.seed!r}")

    @property
    def bandwidth_hz(self) -> float:
        """Highest frequency among the signals (0 without any). [Hz]"""
        parts = [n.bandwidth_hz for n in (self.torque_noise, self.load) if n is not None]
        return max(parts, default=0.0)


@dataclass(frozen=True)
class NoiseArrays:
    """Batched sums of sinusoids, each of shape (batch, n_joints, M)."""

    amplitude: np.ndarray
    omega: np.ndarray
    phase: np.ndarray

    @staticmethod
    def pack(
        items: list[Disturbances | None], kind: Literal["torque_noise", "load"], n_joints: int
    ) -> NoiseArrays | None:
        """The `kind` signal of every case, or None if no case has one."""
        specs = [None if d is None else getattr(d, kind) for d in items]
        if all(s is None for s in specs):
            return None
        stream: Stream = "sensor" if kind == "torque_noise" else "load"
        m = max(s.components for s in specs if s is not None)
        shape = (len(specs), n_joints, m)
        amplitude, omega, phase = np.zeros(shape), np.zeros(shape), np.zeros(shape)
        for i, (d, s) in enumerate(zip(items, specs, strict=True)):
            if s is None or d is None:
                continue
            a, w, p = s.draw(d.seed, stream, n_joints)
            k = s.components
            amplitude[i, :, :k], omega[i, :, :k], phase[i, :, :k] = a, w, p
        return NoiseArrays(amplitude, omega, phase)

    def value(self, t: float) -> np.ndarray:
        """Σ a sin(ω t + φ), shape (batch, n_joints)."""
        return noise_terms(t, self.amplitude, self.omega, self.phase).sum(axis=2)

    def rate(self, t: float) -> np.ndarray:
        """Its exact time derivative Σ a ω cos(ω t + φ), shape (batch, n_joints)."""
        return noise_rate_terms(t, self.amplitude, self.omega, self.phase).sum(axis=2)


def noise_terms(t, amplitude, omega, phase):
    """The components a sin(ω t + φ) of a sum of sinusoids, elementwise (arrays or
    scalars): :meth:`NoiseArrays.value` sums them over the last axis, the compiled kernel
    (:mod:`jointlab.sim.kernel`) in a loop. [the signal's unit]"""
    return amplitude * np.sin(omega * t + phase)


def noise_rate_terms(t, amplitude, omega, phase):
    """The components a ω cos(ω t + φ) of the sum's exact derivative, elementwise, shared
    as :func:`noise_terms` is. [the signal's unit / s]"""
    return amplitude * omega * np.cos(omega * t + phase)
