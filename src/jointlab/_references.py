"""Reference signals: joint-angle trajectories or joint-torque demands."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Sinusoid:
    """r(t) = offset + amplitude · sin(2π f t) (thesis Eq. 3.6 and 5.1).

    Parameters
    ----------
    amplitude : float
        Amplitude: [rad] for a trajectory, [N·m] for a torque demand.
    frequency_hz : float
        Frequency f. [Hz]
    offset : float
        Constant offset, in the amplitude's unit.
    """

    amplitude: float = math.pi / 2
    frequency_hz: float = 2.0
    offset: float = 0.0

    def __post_init__(self) -> None:
        if not self.frequency_hz >= 0:
            raise ValueError(f"Sinusoid.frequency_hz must be >= 0, got {self.frequency_hz!r}")

    def value(self, t):
        """r(t)."""
        return self.offset + self.amplitude * np.sin(2 * np.pi * self.frequency_hz * t)

    def derivative(self, t):
        """dr/dt."""
        w = 2 * np.pi * self.frequency_hz
        return self.amplitude * w * np.cos(w * t)

    @staticmethod
    def pack(references: Sequence[Sinusoid], n_joints: int) -> _SinusoidArrays:
        """Batch references for the core: one sinusoid per candidate, on every joint."""
        col = np.ones((1, n_joints))
        return _SinusoidArrays(
            amplitude=np.array([[r.amplitude] for r in references]) * col,
            omega=np.array([[2 * np.pi * r.frequency_hz] for r in references]) * col,
            offset=np.array([[r.offset] for r in references]) * col,
        )


@dataclass(frozen=True)
class _SinusoidArrays:
    """Batched sinusoids, also as a linear exosystem.

    The generator states z = (s, c) with s = A sin ωt, c = A ω cos ωt obey ṡ = c,
    ċ = −ω² s.  Carried in the closed-loop state, the reference becomes part of its
    linear dynamics, which an exponential integrator then treats exactly instead of as
    a frozen input.
    """

    amplitude: np.ndarray
    omega: np.ndarray
    offset: np.ndarray

    def value(self, t: float) -> np.ndarray:
        return self.offset + self.amplitude * np.sin(self.omega * t)

    def derivative(self, t: float) -> np.ndarray:
        return self.amplitude * self.omega * np.cos(self.omega * t)

    @property
    def n_states(self) -> int:
        """Generator states per candidate (2 per joint)."""
        return 2 * self.amplitude.shape[1]

    def initial_states(self) -> np.ndarray:
        """z(0) = (s, c) = (0, A ω), shape (batch, 2 n_joints)."""
        return np.concatenate([np.zeros_like(self.amplitude), self.amplitude * self.omega], 1)

    def state_derivative(self, z: np.ndarray) -> np.ndarray:
        """ż = (c, −ω² s)."""
        nj = self.amplitude.shape[1]
        return np.concatenate([z[:, nj:], -(self.omega**2) * z[:, :nj]], axis=1)

    def value_from_states(self, z: np.ndarray) -> np.ndarray:
        return self.offset + z[:, : self.amplitude.shape[1]]

    def derivative_from_states(self, z: np.ndarray) -> np.ndarray:
        return z[:, self.amplitude.shape[1] :]
