"""The leg's per-joint screen: joint loads along the squat and a cheap energy screen of
every QDD × SEA × cutoff candidate per joint (the first stage of :func:`select_leg`)."""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import TYPE_CHECKING

import numpy as np

from jointlab.components.actuators import QuasiDirectDrive, SeriesElastic
from jointlab.constants import JOINT_NAMES, EnergyModel, InertiaModel
from jointlab.models.chain import PlanarChain, leg_position_gains
from jointlab.models.squat import SquatProfile
from jointlab.sim.feasibility import within
from jointlab.thesis.leg import LEG_ALPHAS, thesis_leg

if TYPE_CHECKING:
    import pandas as pd

LEG_SELECTION_CUTOFFS = (0.5, 1.0, 2.0, 3.0, 5.0)
"""Candidate low-pass cutoffs of each joint: Ch. 6's 1 and 3 Hz, the arm's 5 Hz and
0.5, 2 Hz between. [Hz]"""


def _cutoff_set(values: Sequence[float], name: str) -> tuple[float, ...]:
    try:
        out = tuple(float(c) for c in values)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numbers [Hz], got {values!r}") from None
    if not out or not all(math.isfinite(c) and c > 0 for c in out):
        raise ValueError(f"{name} needs one or more finite cutoffs > 0 [Hz], got {list(out)}")
    return out


SCREEN_STEP = 0.005
"""Sampling step of the screen's closed-form signals. [s]"""


@dataclass(frozen=True, eq=False)
class JointLoad:
    """What one joint must deliver along the profile (inverse dynamics of the leg).

    Attributes
    ----------
    joint : str
        "ankle", "knee" or "hip".
    time : ndarray
        Sample times. [s]
    angle, velocity, acceleration, jerk : ndarray
        q*, q̇*, q̈*, q⃛* of the joint. [rad, rad/s, rad/s², rad/s³]
    torque, torque_rate : ndarray
        τ_L, the torque the actuator must apply to the link, and its rate. [N·m, N·m/s]
    joint_masses : tuple of float
        Point masses at ankle, knee, hip the load was computed with. [kg]
    """

    joint: str
    time: np.ndarray
    angle: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    torque: np.ndarray
    torque_rate: np.ndarray
    joint_masses: tuple[float, ...]


def joint_loads(
    profile: SquatProfile | None = None,
    joint_masses: Sequence[float] = (0.0, 0.0, 0.0),
    *,
    bandwidths: Sequence[float] | None = None,
    step: float = SCREEN_STEP,
    energy_model: EnergyModel = "consistent",
) -> tuple[JointLoad, ...]:
    """Each joint's torque and motion along the squat, by inverse dynamics of the leg.

    τ_L = M(q*) q̈* + h(q*, q̇*) + G(q*) of :func:`thesis_leg` with these point masses:
    what the actuators must apply to the links if the leg follows the profile exactly.

    Parameters
    ----------
    profile : SquatProfile, optional
        The motion (default: the three-speed squat, 13.5 s).
    joint_masses : sequence of 3 float
        Actuator masses at ankle (on the ground, no effect), knee and hip. [kg]
    step : float
        Sampling step. [s]
    energy_model : {"consistent", "appendix"}
        The leg's dynamics (:class:`PlanarChain`).

    Returns
    -------
    tuple of JointLoad
        Ankle, knee, hip.
    """
    profile = profile or SquatProfile()
    masses = _masses(joint_masses)
    if not (math.isfinite(step) and step > 0):
        raise ValueError(f"step must be a finite number > 0 [s], got {step!r}")
    count = int(round(profile.duration / step))
    if count < 4:
        raise ValueError(f"step {step:g} s is too long for a {profile.duration:g}-s profile")
    t = np.linspace(0.0, profile.duration, count + 1)
    if bandwidths is None:
        h = 1e-4  # central difference of the profile's rate (SquatProfile gives q and q̇)
        q, v = profile.value(t), profile.derivative(t)
        a = (profile.derivative(t + h) - profile.derivative(t - h)) / (2 * h)
        jerk = np.gradient(a, t, axis=0)
    else:
        q, v, a, jerk = _tracked(profile, t, _bandwidths(bandwidths))
    chain = replace(thesis_leg(masses), energy_model=energy_model)
    arrays = PlanarChain.pack([chain] * len(t))
    torque = np.einsum("bij,bj->bi", arrays.mass_matrix(q), a) + arrays.bias(q, v)
    torque = torque + arrays.joint_friction * v
    rate = np.gradient(torque, t, axis=0)
    return tuple(
        JointLoad(name, t, q[:, j], v[:, j], a[:, j], jerk[:, j], torque[:, j], rate[:, j], masses)
        for j, name in enumerate(JOINT_NAMES)
    )


def _bandwidths(values: Sequence[float]) -> tuple[float, ...]:
    w = tuple(float(x) for x in values)
    if len(w) != 3 or not all(math.isfinite(x) and x > 0 for x in w):
        raise ValueError(
            f"bandwidths needs 3 finite values > 0 (ankle, knee, hip) [rad/s], got {w}"
        )
    return w


def _tracked(profile: SquatProfile, t: np.ndarray, bandwidths: Sequence[float]):
    """q, q̇, q̈, q⃛ of q* passed through ω² / (s + ω)² per joint, from rest at q*(0)."""
    from scipy import signal

    step = float(t[1] - t[0])
    ref = profile.value(t)
    rate = profile.derivative(t)
    out = np.zeros((4, *ref.shape))
    for j, w in enumerate(bandwidths):
        x = ref[:, j] - ref[0, j]  # zero at t = 0: the filter starts at rest
        (bq, aq), (bv, av) = _double_pole(float(w), step)
        q = signal.lfilter(bq, aq, x) + ref[0, j]
        v = signal.lfilter(bv, av, x)
        a = w * w * (ref[:, j] - q) - 2 * w * v
        out[:, :, j] = q, v, a, w * w * (rate[:, j] - v) - 2 * w * a
    return out[0], out[1], out[2], out[3]


def _masses(joint_masses: Sequence[float]) -> tuple[float, float, float]:
    m = tuple(float(x) for x in joint_masses)
    if len(m) != 3 or not all(math.isfinite(x) and x >= 0 for x in m):
        raise ValueError(
            f"joint_masses needs 3 finite values >= 0 (ankle, knee, hip) [kg], got {m}"
        )
    return m[0], m[1], m[2]


def _lowpass(x: np.ndarray, step: float, cutoff_rad_s: float) -> np.ndarray:
    """ω_c / (s + ω_c) applied along the last axis of x, from an empty filter (z(0) = 0).

    Exact for an input that is linear between samples of a uniform grid (first-order
    hold): z₁ = E z₀ + (1 − E) x₀ + (x₁ − x₀)(1 − (1 − E)/(ω_c h)), E = e^(−ω_c h).
    """
    from scipy import signal

    e = math.exp(-cutoff_rad_s * step)
    b0 = 1.0 - (1.0 - e) / (cutoff_rad_s * step)
    b1 = (1.0 - e) - b0
    zi = -b0 * x[..., :1]  # transposed direct form: makes z[0] = 0
    return signal.lfilter([b0, b1], [1.0, -e], x, axis=-1, zi=zi)[0]


@functools.lru_cache(maxsize=1024)
def _double_pole(pole: float, step: float):
    """FOH discretisations of ω²/(s + ω)² and s ω²/(s + ω)² (position and rate)."""
    from scipy import signal

    w2 = pole * pole
    den = [1.0, 2 * pole, w2]
    out = []
    for num in ([w2], [w2, 0.0]):
        b, a, _ = signal.cont2discrete((num, den), step, method="foh")
        out.append((np.ravel(b), np.ravel(a)))
    return tuple(out)


def _trapezoid_weights(t: np.ndarray) -> np.ndarray:
    dt = np.diff(t)
    w = np.zeros_like(t)
    w[:-1] += dt / 2
    w[1:] += dt / 2
    return w


def screen_joint(
    load: JointLoad | Sequence[JointLoad],
    qdds: Sequence[QuasiDirectDrive],
    seas: Sequence[SeriesElastic],
    cutoffs: Sequence[float] = LEG_SELECTION_CUTOFFS,
    *,
    mass_limit: float | None = None,
) -> pd.DataFrame:
    """Losses, peaks and feasibility of every QDD × SEA × cutoff at one joint (no ranking).

    The closed form of the module docstring: the joint follows its load's motion and the
    SEA tracks the low-pass share of the demand exactly.

    Parameters
    ----------
    load : JointLoad or sequence of JointLoad
        The joint's motion and link torque (:func:`joint_loads`), or one per QDD (the
        motion depends on the QDD through the position loop's pole).
    qdds, seas : sequence
        Candidate QDDs and SEAs.
    cutoffs : sequence of float
        Candidate low-pass cutoffs. [Hz]
    mass_limit : float, optional
        Heavier QDD + SEA pairs are infeasible. [kg]

    Returns
    -------
    pandas.DataFrame
        One row per candidate, in the order cutoff × QDD × SEA: indices ``qdd``, ``sea``
        into the inputs, ``cutoff_Hz``, ``mass_kg``, ``reflected_inertia_kgm2``, per motor
        ``{qdd,sea}_{heat_J,friction_J,peak_torque_Nm,peak_speed_rad_s}``, ``heat_J``,
        ``friction_J``, ``loss_J``, the flags ``{qdd,sea}_{torque,speed}_ok``, ``mass_ok``
        and ``feasible``.
    """
    import pandas as pd

    if not qdds or not seas:
        raise ValueError("screen_joint needs at least one QDD and one SEA")
    loads = [load] * len(qdds) if isinstance(load, JointLoad) else list(load)
    if len(loads) != len(qdds):
        raise ValueError(
            f"load needs one JointLoad or {len(qdds)} (one per QDD), got {len(loads)}"
        )
    cutoffs = _cutoff_set(cutoffs, "cutoffs")
    if mass_limit is not None and not (math.isfinite(mass_limit) and mass_limit > 0):
        raise ValueError(f"mass_limit must be a finite number > 0 [kg], got {mass_limit!r}")
    t = loads[0].time
    step = float(t[1] - t[0])
    wts = _trapezoid_weights(t)
    rq = [q.rigid for q in qdds]
    nq = np.array([d.ratio for d in rq])
    q_copper = [d.motor.winding_resistance / d.motor.torque_constant**2 for d in rq]

    es = [s.elastic for s in seas]
    ns = np.array([d.ratio for d in es])
    stiffness = np.array([s.series_spring.stiffness for s in seas])
    # SEA motor torque τ_s = γ z + α U + β W with U = q̈ + z̈/k, W = q̇ + ż/k = θ̇ / n_s
    # and (γ, α, β) = (1/n, n J, n B): grouped by spring, three signals per group
    groups = [np.flatnonzero(stiffness == k) for k in sorted(set(stiffness))]
    sea_coef = np.column_stack(
        [1.0 / ns, ns * np.array([d.inertia for d in es]), ns * np.array([d.damping for d in es])]
    )
    s_copper = np.array([d.motor.winding_resistance / d.motor.torque_constant**2 for d in es])
    s_damping = np.array([d.damping for d in es])
    n = len(es)
    rows = np.arange(n)
    # one τ_s buffer for every group: a new (members × samples) array per group cost
    # about as much as the product itself (fresh pages each time)
    tau_buffer = np.empty((max(len(g) for g in groups), len(t)))

    blocks = []
    for cutoff in cutoffs:
        w = 2 * math.pi * cutoff
        for i, (drive, ld) in enumerate(zip(rq, loads, strict=True)):
            v, a = ld.velocity, ld.acceleration
            # τ* = τ_L + n²J q̈ + n²B q̇ (Eq. 2.4); the split from an empty filter
            demand = ld.torque + drive.reflected_inertia * a + drive.reflected_damping * v
            demand_rate = (
                ld.torque_rate + drive.reflected_inertia * ld.jerk + drive.reflected_damping * a
            )
            z = _lowpass(demand, step, w)
            zd = w * (demand - z)
            zdd = w * (demand_rate - zd)
            tau_q = (demand - z) / nq[i]
            sea_square = np.empty(n)
            sea_peak = np.empty(n)
            speed_square = np.empty(n)
            speed_peak = np.empty(n)
            for members in groups:
                k = stiffness[members[0]]
                signals = np.vstack([z, a + zdd / k, v + zd / k])  # (3, T)
                coef = sea_coef[members]
                tau_s = np.matmul(coef, signals, out=tau_buffer[: len(members)])
                # ∫τ_s² dt = cᵀ G c with the signals' weighted Gram matrix G = S W Sᵀ
                # (3 × 3): the same trapezoid sum without squaring every member's τ_s
                gram = (signals * wts) @ signals.T
                sea_square[members] = np.einsum("mi,ij,mj->m", coef, gram, coef)
                # max |τ_s| as max(max τ_s, −min τ_s): the same numbers, no |τ_s| array
                sea_peak[members] = np.maximum(tau_s.max(axis=1), -tau_s.min(axis=1))
                speed_square[members] = (signals[2] ** 2) @ wts
                speed_peak[members] = np.abs(signals[2]).max()
            blocks.append(
                {
                    "cutoff_Hz": np.full(n, cutoff),
                    "qdd": np.full(n, i),
                    "sea": rows,
                    "qdd_heat_J": np.full(n, q_copper[i] * ((tau_q**2) @ wts)),
                    "qdd_friction_J": np.full(n, drive.damping * nq[i] ** 2 * ((v**2) @ wts)),
                    "qdd_peak_torque_Nm": np.full(n, np.abs(tau_q).max()),
                    "qdd_peak_speed_rad_s": np.full(n, nq[i] * np.abs(v).max()),
                    "sea_heat_J": s_copper * sea_square,
                    "sea_friction_J": s_damping * ns**2 * speed_square,
                    "sea_peak_torque_Nm": sea_peak,
                    "sea_peak_speed_rad_s": ns * speed_peak,
                }
            )
    frame = pd.DataFrame({key: np.concatenate([b[key] for b in blocks]) for key in blocks[0]})
    qi, si = frame["qdd"].to_numpy(), frame["sea"].to_numpy()
    mass = np.array([q.mass for q in qdds])[qi] + np.array([s.mass for s in seas])[si]
    frame.insert(3, "mass_kg", mass)
    frame.insert(4, "reflected_inertia_kgm2", np.array([d.reflected_inertia for d in rq])[qi])
    frame["heat_J"] = frame["qdd_heat_J"] + frame["sea_heat_J"]
    frame["friction_J"] = frame["qdd_friction_J"] + frame["sea_friction_J"]
    frame["loss_J"] = frame["heat_J"] + frame["friction_J"]
    q_stall = np.array([d.motor.stall_torque for d in rq])[qi]
    q_no_load = np.array([d.motor.no_load_speed for d in rq])[qi]
    s_stall = np.array([d.motor.stall_torque for d in es])[si]
    s_no_load = np.array([d.motor.no_load_speed for d in es])[si]
    # the limits of jointlab.sim.feasibility, with its one tolerance (within)
    frame["qdd_torque_ok"] = within(frame["qdd_peak_torque_Nm"].to_numpy(), q_stall)
    frame["qdd_speed_ok"] = within(frame["qdd_peak_speed_rad_s"].to_numpy(), q_no_load)
    frame["sea_torque_ok"] = within(frame["sea_peak_torque_Nm"].to_numpy(), s_stall)
    frame["sea_speed_ok"] = within(frame["sea_peak_speed_rad_s"].to_numpy(), s_no_load)
    frame["mass_ok"] = True if mass_limit is None else within(mass, mass_limit)
    flags = ["qdd_torque_ok", "qdd_speed_ok", "sea_torque_ok", "sea_speed_ok", "mass_ok"]
    frame["feasible"] = frame[flags].all(axis=1)
    return frame


def leg_bandwidths(
    joint_masses: Sequence[float],
    drives: Sequence,
    alphas: Sequence[float] = LEG_ALPHAS["redundant"],
    *,
    inertia_model: InertiaModel = "appendix",
) -> tuple[float, ...]:
    """The double pole α ω_n each joint's position loop is placed at (Eq. 3.5). [rad/s]

    From :func:`leg_position_gains` on :func:`thesis_leg` with these point masses and
    rigid drives: Kp + k = I p², Kd + d = 2 I p, so p = 2 (Kp + k) / (Kd + d) with
    k = Kp / (α² − 1).
    """
    chain = thesis_leg(_masses(joint_masses))
    gains = leg_position_gains(chain, drives, alphas, inertia_model=inertia_model)
    out = []
    for g, alpha, drive in zip(gains, alphas, drives, strict=True):
        k = g.kp / (alpha**2 - 1)
        out.append(2 * (g.kp + k) / (g.kd + drive.reflected_damping))
    return tuple(out)
