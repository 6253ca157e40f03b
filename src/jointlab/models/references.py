"""Reference signals: joint-angle trajectories or joint-torque demands."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import get_args

import numpy as np

from jointlab import checks
from jointlab.constants import ChirpMethod
from jointlab.errors import ParameterError


def sinusoid_signal(offset, s):
    """r = offset + s from the generator state s = A sin ωt (Eq. 3.6, 5.1).

    Pure and elementwise (arrays or scalars), shared by the numpy path
    (:meth:`_SinusoidArrays.signal`) and the compiled kernel (:mod:`jointlab.sim.kernel`).
    """
    return offset + s


def sinusoid_generator_rate(s, c, omega):
    """The sinusoid generator's rate ż = (ṡ, ċ) = (c, −ω² s), elementwise.

    ``s`` = A sin ωt, ``c`` = A ω cos ωt, ``omega`` ω [rad/s].  Shared by the numpy path
    (:meth:`_SinusoidArrays.state_derivative`) and the compiled kernel.
    """
    return c, -(omega**2) * s


CHIRP_LINEAR, CHIRP_LOGARITHMIC, CHIRP_CONSTANT = 0, 1, 2
"""A chirp's sweep codes (:attr:`Chirp.sweep`): linear, logarithmic, and logarithmic at
f1 / f0 = 1 (the limit k = ln(f1 / f0) → 0: a constant frequency)."""


def chirp_phase(t, f0, f1, sweep_time, sweep):
    """A chirp's phase φ(t) = 2π ∫ f dt (Sec. 5.3.1). [rad]

    Pure and elementwise in t [s], f0, f1 [Hz] and sweep_time T [s] (arrays or scalars);
    ``sweep`` is one code (:data:`CHIRP_LINEAR`, …) for the whole call.  Shared by
    :class:`Chirp`, the numpy path (:class:`_TimeArrays`) and the compiled kernel
    (:mod:`jointlab.sim.kernel`).
    """
    if sweep == CHIRP_LINEAR:  # f = f0 + (f1 − f0) t / T
        return 2 * np.pi * (f0 * t + 0.5 * (f1 - f0) * (t * t) / sweep_time)
    if sweep == CHIRP_LOGARITHMIC:  # f = f0 (f1 / f0)^(t / T)
        k = np.log(f1 / f0)
        return 2 * np.pi * f0 * sweep_time / k * ((f1 / f0) ** (t / sweep_time) - 1)
    return 2 * np.pi * f0 * t


def chirp_frequency(t, f0, f1, sweep_time, sweep):
    """A chirp's instantaneous frequency f(t) = φ'(t) / 2π, elementwise like
    :func:`chirp_phase`. [Hz]"""
    if sweep == CHIRP_LINEAR:
        return f0 + (f1 - f0) * t / sweep_time
    return f0 * (f1 / f0) ** (t / sweep_time)


def chirp_signal(t, amplitude, f0, f1, sweep_time, sweep):
    """A chirp's value r(t) = A sin φ(t) (:func:`chirp_phase`), elementwise; A in the
    reference's unit ([rad] or [N·m])."""
    return amplitude * np.sin(chirp_phase(t, f0, f1, sweep_time, sweep))


def chirp_rate(t, amplitude, f0, f1, sweep_time, sweep):
    """A chirp's rate dr/dt = 2π A f(t) cos φ(t), elementwise like :func:`chirp_signal`."""
    frequency = chirp_frequency(t, f0, f1, sweep_time, sweep)
    return amplitude * 2 * np.pi * frequency * np.cos(chirp_phase(t, f0, f1, sweep_time, sweep))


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
        checks.finite("Sinusoid.amplitude", self.amplitude)
        checks.non_negative("Sinusoid.frequency_hz", self.frequency_hz)
        w = 2 * math.pi * self.frequency_hz
        checks.derived("Sinusoid.frequency_hz", self.frequency_hz, w, "2π f")
        checks.derived("Sinusoid.amplitude", self.amplitude, self.amplitude * w, "A · 2π f")
        checks.finite("Sinusoid.offset", self.offset)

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
        rates = sinusoid_generator_rate(z[:, :nj], z[:, nj:], self.omega)
        return np.concatenate(rates, axis=1)

    def signal(self, t, z: np.ndarray) -> np.ndarray:
        """r from the generator states (t is not needed; :func:`sinusoid_signal`)."""
        return sinusoid_signal(self.offset, z[:, : self.amplitude.shape[1]])

    def rate(self, t, z: np.ndarray) -> np.ndarray:
        """dr/dt from the generator states."""
        return z[:, self.amplitude.shape[1] :]

    @property
    def bandwidth_hz(self) -> float:
        """The highest frequency. [Hz]"""
        return float(self.omega.max() / (2 * np.pi))


@dataclass(frozen=True)
class Chirp:
    """A swept sine r(t) = A sin φ(t) from f0 to f1 over `sweep_time` (Sec. 5.3.1, Fig. 5.4).

    Linear: f(t) = f0 + (f1 − f0) t / T.  Logarithmic: f(t) = f0 (f1 / f0)^(t / T).  The
    value equals ``A * scipy.signal.chirp(t, f0, T, f1, method, phi=-90)``.

    Parameters
    ----------
    amplitude : float
        A, [N·m] as a torque demand, [rad] as a trajectory.
    f0, f1 : float
        Start and end frequency. [Hz]
    sweep_time : float
        T, the time to go from f0 to f1. [s]
    method : {"linear", "logarithmic"}
    """

    amplitude: float = 1.0
    f0: float = 0.01
    f1: float = 100.0
    sweep_time: float = 100.0
    method: ChirpMethod = "linear"

    def __post_init__(self) -> None:
        checks.finite("Chirp.amplitude", self.amplitude)
        for name in ("f0", "f1", "sweep_time"):
            checks.positive(f"Chirp.{name}", getattr(self, name))
        for name in ("f0", "f1"):
            w = 2 * math.pi * getattr(self, name)
            checks.derived(f"Chirp.{name}", getattr(self, name), w, "2π f")
            checks.derived("Chirp.amplitude", self.amplitude, self.amplitude * w, "A · 2π f")
        checks.choice("Chirp.method", self.method, get_args(ChirpMethod))
        if self.method == "logarithmic":
            ratio = self.f1 / self.f0
            if not (math.isfinite(ratio) and ratio > 0):
                raise ParameterError("Chirp.f1", self.f1, "over f0 must be a finite ratio > 0")

    @property
    def sweep(self) -> int:
        """The sweep's code for :func:`chirp_signal`: :data:`CHIRP_LINEAR`,
        :data:`CHIRP_LOGARITHMIC`, or :data:`CHIRP_CONSTANT` (logarithmic at f1 / f0 = 1)."""
        if self.method == "linear":
            return CHIRP_LINEAR
        if np.log(self.f1 / self.f0) == 0:
            return CHIRP_CONSTANT
        return CHIRP_LOGARITHMIC

    def frequency(self, t):
        """Instantaneous frequency f(t) = φ'(t) / 2π. [Hz]"""
        return chirp_frequency(np.asarray(t), self.f0, self.f1, self.sweep_time, self.sweep)

    def phase(self, t):
        """φ(t) = 2π ∫ f dt. [rad]"""
        return chirp_phase(np.asarray(t), self.f0, self.f1, self.sweep_time, self.sweep)

    def value(self, t):
        """r(t) = A sin φ(t)."""
        return chirp_signal(
            np.asarray(t), self.amplitude, self.f0, self.f1, self.sweep_time, self.sweep
        )

    def derivative(self, t):
        """dr/dt = 2π A f(t) cos φ(t)."""
        return chirp_rate(
            np.asarray(t), self.amplitude, self.f0, self.f1, self.sweep_time, self.sweep
        )

    @staticmethod
    def pack(references, n_joints: int) -> _TimeArrays:
        """Batch chirps for the core: one per candidate, on every joint."""
        references = tuple(references)

        def column(values) -> np.ndarray:
            return np.array(values, dtype=float)[:, None]

        sweep = np.array([r.sweep for r in references], dtype=np.int64)
        return _TimeArrays(
            references,
            n_joints,
            amplitude=column([r.amplitude for r in references]),
            f0=column([r.f0 for r in references]),
            f1=column([r.f1 for r in references]),
            sweep_time=column([r.sweep_time for r in references]),
            sweep=sweep,
            groups=tuple((int(c), np.flatnonzero(sweep == c)) for c in np.unique(sweep)),
        )


@dataclass(frozen=True)
class _TimeArrays:
    """Batched chirps, evaluated from time (no generator states): columns (batch, 1) of
    each chirp's parameters, and the candidates of each sweep code (``groups``), each
    evaluated at once by :func:`chirp_signal` and :func:`chirp_rate`."""

    references: tuple
    n_joints: int
    amplitude: np.ndarray
    f0: np.ndarray
    f1: np.ndarray
    sweep_time: np.ndarray
    sweep: np.ndarray
    groups: tuple[tuple[int, np.ndarray], ...]

    n_states = 0

    def initial_states(self) -> np.ndarray:
        return np.zeros((len(self.references), 0))

    def state_derivative(self, z: np.ndarray) -> np.ndarray:
        return z

    def _evaluate(self, fn, t) -> np.ndarray:
        """fn(t, A, f0, f1, T, sweep) on every candidate, as a (batch, n_joints) array."""
        terms = (self.amplitude, self.f0, self.f1, self.sweep_time)
        if len(self.groups) == 1:
            column = fn(t, *terms, self.groups[0][0])
        else:  # mixed sweeps: one call per sweep code
            column = np.empty((len(self.references), 1))
            for sweep, index in self.groups:
                column[index] = fn(t, *(a[index] for a in terms), sweep)
        return column * np.ones((1, self.n_joints))

    def signal(self, t, z: np.ndarray) -> np.ndarray:
        return self._evaluate(chirp_signal, t)

    def rate(self, t, z: np.ndarray) -> np.ndarray:
        return self._evaluate(chirp_rate, t)

    @property
    def bandwidth_hz(self) -> float:
        """The highest frequency any chirp reaches. [Hz]"""
        return float(max(max(r.f0, r.f1) for r in self.references))
