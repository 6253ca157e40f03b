"""The squat profile of Fig. 3.5 (missing from the thesis; defined here, SPEC-NOTES).

Per cycle the hip rests at `high`, moves down to `low`, rests, and rises again.  Moves use
the minimum-jerk blend s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ (zero speed and acceleration at both ends).
Three cycles of 4.5 s at three speeds (moves of 1.5, 1.0 and 0.5 s) make the 13.5 s of
Table 6.2.  Joint angles follow by inverse kinematics, the knee in front of the
shank–thigh line.

By default the hip moves straight down over the ankle and the trunk stays upright.  The
squat's progress p = (high − y) / (high − low) (0 standing, 1 at the bottom) can also
carry the hip forward or back (`shift_high` → `shift_low`) and lean the trunk
(`lean_high` → `lean_low`), both linearly in p: the free parameters of the fitted profile
(docs/thesis.md, "The squat profile, fitted").
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

DIFFERENCE_STEP = 1e-6
"""Step of the central difference that gives the profile's rate. [s]"""


def minimum_jerk(x):
    """The minimum-jerk blend s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ of τ clipped to [0, 1],
    elementwise (arrays or scalars, numpy or numba). [-]"""
    x = np.minimum(np.maximum(x, 0.0), 1.0)
    return x**3 * (10 - 15 * x + 6 * x**2)


def squat_cycle(t, cycle, cycles):
    """The cycle the squat is in at time t, 0 … cycles − 1 (held at the ends), as a
    float; elementwise. [s]"""
    return np.minimum(np.maximum(t // cycle, 0.0), cycles - 1.0)


def squat_height(t, index, move, cycle, high, low):
    """Hip height y(t) in cycle `index` (:func:`squat_cycle`) whose moves last `move`:
    rest at `high`, move down to `low`, rest, rise; after the last cycle it stays at
    `high`.  Elementwise (arrays or scalars, numpy or numba). [m]"""
    local = np.minimum(t - index * cycle, cycle)
    rest = 0.5 * (cycle - 2 * move)
    down = minimum_jerk((local - rest) / move)
    up = minimum_jerk((local - 2 * rest - move) / move)
    return high - (high - low) * (down - up)


def squat_angles(y, shank, thigh, high, low, shift_high, shift_low, lean_high, lean_low):
    """Joint angles (q1 ankle from horizontal, q2 knee, q3 hip) for hip height y, by
    inverse kinematics, the knee in front of the shank–thigh line.  Elementwise in y
    (arrays or scalars, numpy or numba); the profile's parameters are scalars. [rad]"""
    l1, l2 = shank, thigh
    p = (high - y) / (high - low)  # the squat's progress
    lean = lean_high + (lean_low - lean_high) * p
    if shift_high == 0.0 and shift_low == 0.0:  # the hip over the ankle
        ky = (y**2 + l1**2 - l2**2) / (2 * y)
        kx = np.sqrt(l1**2 - ky**2)
        q1 = np.arctan2(ky, kx)
        thigh_angle = np.arctan2(y - ky, -kx)
    else:
        x = shift_high + (shift_low - shift_high) * p
        r2 = x**2 + y**2
        # shank angle: direction to the hip less the triangle's angle at the ankle
        q1 = np.arctan2(y, x) - np.arccos((l1**2 + r2 - l2**2) / (2 * l1 * np.sqrt(r2)))
        thigh_angle = np.arctan2(y - l1 * np.sin(q1), x - l1 * np.cos(q1))
    return q1, thigh_angle - q1, math.pi / 2 - lean - thigh_angle


@dataclass(frozen=True)
class SquatProfile:
    """Hip height over time and the joint angles (ankle, knee, hip) that realise it.

    Parameters
    ----------
    shank, thigh : float
        Link lengths L1, L2. [m]
    high, low : float
        Hip height above the ankle when standing and at the bottom. [m]
    cycle : float
        Length of one rest–descend–rest–rise cycle. [s]
    moves : tuple of float
        Duration of the descent (and of the rise) in each cycle, one cycle per entry. [s]
    shift_high, shift_low : float
        Horizontal position of the hip ahead of the ankle (negative: behind it), standing
        and at the bottom; linear in the squat's progress in between. [m]
    lean_high, lean_low : float
        Forward lean of the trunk from vertical, standing and at the bottom; linear in
        the squat's progress in between. [rad]
    """

    shank: float = 0.3
    thigh: float = 0.3
    high: float = 0.55
    low: float = 0.35
    cycle: float = 4.5
    moves: tuple[float, ...] = (1.5, 1.0, 0.5)
    shift_high: float = 0.0
    shift_low: float = 0.0
    lean_high: float = 0.0
    lean_low: float = 0.0

    def __post_init__(self) -> None:
        reach = self.shank + self.thigh
        if not (abs(self.shank - self.thigh) < self.low < self.high < reach):
            raise ValueError(
                f"SquatProfile needs |L1 - L2| < low < high < L1 + L2 = {reach:g} m, got "
                f"low={self.low:g}, high={self.high:g}"
            )
        for name in ("shift_high", "shift_low", "lean_high", "lean_low"):
            if not math.isfinite(getattr(self, name)):
                raise ValueError(f"SquatProfile.{name} must be finite, got {getattr(self, name)}")
        for name in ("lean_high", "lean_low"):
            if abs(getattr(self, name)) >= math.pi / 2:
                raise ValueError(f"SquatProfile.{name} must be under 90° [rad]")
        # the hip's distance from the ankle along the path (x, y both linear in progress)
        p = np.linspace(0.0, 1.0, 101)
        x = self.shift_high + (self.shift_low - self.shift_high) * p
        y = self.high - (self.high - self.low) * p
        r = np.hypot(x, y)
        if not (np.all(r > abs(self.shank - self.thigh)) and np.all(r < reach)):
            raise ValueError(
                f"SquatProfile: the hip leaves the leg's reach ({abs(self.shank - self.thigh):g}"
                f" to {reach:g} m from the ankle) with shift_high={self.shift_high:g}, "
                f"shift_low={self.shift_low:g} m"
            )
        for move in self.moves:
            if not 0 < 2 * move < self.cycle:
                raise ValueError(f"each move must be > 0 and under cycle / 2, got {move:g} s")

    @property
    def duration(self) -> float:
        """Total length of the profile. [s]"""
        return self.cycle * len(self.moves)

    def height(self, t) -> np.ndarray:
        """Hip height y(t); after the last cycle it stays at `high` (:func:`squat_height`). [m]"""
        t = np.asarray(t, dtype=float)
        index = squat_cycle(t, self.cycle, len(self.moves)).astype(int)
        move = np.asarray(self.moves)[index]
        return squat_height(t, index, move, self.cycle, self.high, self.low)

    def progress(self, height) -> np.ndarray:
        """How far down the squat is, (high − y) / (high − low): 0 standing, 1 at the bottom."""
        return (self.high - np.asarray(height, dtype=float)) / (self.high - self.low)

    def angles(self, height) -> np.ndarray:
        """Joint angles (q1 ankle from horizontal, q2 knee, q3 hip) for a hip height
        (:func:`squat_angles`). [rad]"""
        q = squat_angles(
            np.asarray(height, dtype=float),
            self.shank,
            self.thigh,
            self.high,
            self.low,
            self.shift_high,
            self.shift_low,
            self.lean_high,
            self.lean_low,
        )
        return np.stack(q, axis=-1)

    def value(self, t) -> np.ndarray:
        """q*(t), shape (..., 3). [rad]"""
        return self.angles(self.height(t))

    def derivative(self, t, dt: float = DIFFERENCE_STEP) -> np.ndarray:
        """dq*/dt by a central difference. [rad/s]"""
        return (self.value(np.asarray(t) + dt) - self.value(np.asarray(t) - dt)) / (2 * dt)

    def value_and_derivative(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(q*(t), dq*/dt) at one time, in one evaluation of the three times t, t ± dt:
        the same numbers as :meth:`value` and :meth:`derivative`. [rad, rad/s]"""
        dt = DIFFERENCE_STEP
        rows = self.value(np.array([t, t + dt, t - dt], dtype=float))
        return rows[0], (rows[1] - rows[2]) / (2 * dt)

    @staticmethod
    def pack(profiles: Sequence[SquatProfile], n_joints: int) -> _ProfileArrays:
        if n_joints != 3:
            raise ValueError(f"a SquatProfile drives 3 joints, the robot has {n_joints}")
        return _ProfileArrays(tuple(profiles))


@dataclass(frozen=True)
class _ProfileArrays:
    """Batched squat profiles, evaluated from time (no generator states)."""

    profiles: tuple[SquatProfile, ...]
    # signal(t) and rate(t) of one evaluation share one profile evaluation
    _last: dict = field(default_factory=dict, repr=False, compare=False)

    n_states = 0

    def _at(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """(value, rate), each (batch, 3); the last time's result is reused."""
        last = self._last.get("at")
        if last is not None and last[0] == t:
            return last[1]
        first = self.profiles[0]
        if all(p == first for p in self.profiles):
            pair = first.value_and_derivative(t)
            shape = (len(self.profiles), 3)
            out = (np.broadcast_to(pair[0], shape), np.broadcast_to(pair[1], shape))
        else:
            pairs = [p.value_and_derivative(t) for p in self.profiles]
            out = (np.stack([v for v, _ in pairs]), np.stack([r for _, r in pairs]))
        self._last["at"] = (t, out)
        return out

    def _each(self, which: int, t: float) -> np.ndarray:
        return self._at(float(t))[which].copy()

    def initial_states(self) -> np.ndarray:
        return np.zeros((len(self.profiles), 0))

    def state_derivative(self, z: np.ndarray) -> np.ndarray:
        return z

    def signal(self, t: float, z: np.ndarray) -> np.ndarray:
        return self._each(0, t)

    def rate(self, t: float, z: np.ndarray) -> np.ndarray:
        return self._each(1, t)

    @property
    def bandwidth_hz(self) -> float:
        """2 / (shortest move) [Hz]: a minimum-jerk move of length T has almost all of its
        spectrum below 1.5 / T."""
        return 2.0 / min(min(p.moves) for p in self.profiles)
