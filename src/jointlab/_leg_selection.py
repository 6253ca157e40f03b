"""Per-joint actuator selection for the squatting leg (thesis Sec. 7.3, future work 1).

Ch. 6 puts the one QDD+SEA design chosen on the 1-DOF arm on every leg joint.  Here each
joint gets its own QDD (motor × gearhead), SEA (motor × gearhead × spring) and low-pass
cutoff, chosen from the catalogue with that joint's own torque and motion:

1. **Load.**  Inverse dynamics of the leg along the squat profile q*(t) give the torque
   each joint must deliver to its link, τ_L = M(q) q̈ + h(q, q̇) + G(q).  The point masses
   at the knee and hip (the actuators) enter G and M, so joints are chosen from the hip
   down: the hip's load does not depend on any actuator mass, the knee's on the hip's, the
   ankle's on both (a mass sitting at a joint exerts no torque about that joint).
2. **Screen.**  Every QDD × SEA × cutoff at a joint is evaluated in closed form, assuming
   the leg follows q* and the SEA tracks its share exactly:

   * demand  τ* = τ_L + n_q²(J_q q̈ + B_q q̇)  (the QDD's reflected rotor and friction,
     Eq. 2.4, which the position loop must also drive);
   * split   ż = ω_c (τ* − z), z(0) = 0  (Fig. 5.3, the filter starts empty as in the
     simulation);
   * QDD     τ_q = (τ* − z) / n_q,  ω_q = n_q q̇;
   * SEA     τ_e = z, θ = n_s (q + z / k), τ_s = J_s θ̈ + B_s θ̇ + z / n_s  (Eq. 2.7);
   * losses  heat ∫(τ_m / K_t)² R dt, friction ∫B ω_m² dt per motor (SPEC-NOTES);
   * feasible: peak |τ_m| ≤ stall and |ω_m| ≤ no-load for both motors, and actuator
     mass ≤ `mass_limit`.

   Costs per candidate: E1 the QDD's reflected inertia n_q²(J_m + J_g) [kg·m²], E2
   friction [J], E3 heat [J] (Sec. 4.1.1's three costs, summed over the joint's two
   motors) and E4 actuator mass [kg]; each divided by its minimum over the joint's
   candidates, weighted and summed (Eq. 4.1); the best feasible candidate is chosen.
3. **Verify.**  The leg with the chosen actuators (their masses at knee and hip, gains
   by the same pole placement and α as the one-design leg) and the one-design leg of
   Ch. 6 are simulated together in the full closed loop; every reported loss and
   feasibility flag of a design comes from that simulation, not from the screen.
"""

from __future__ import annotations

import functools
import itertools
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from ._actuators import QuasiDirectDrive, Redundant, SeriesElastic
from ._catalog import Catalog, thesis_catalog
from ._chain import PlanarChain, leg_position_gains, thesis_leg
from ._control import JointController, LowPassSplit, TorqueLoop
from ._leg import JOINT_NAMES, LEG_ALPHAS, LEG_CUTOFFS, THESIS_TABLE_6_2, leg_case, leg_summary
from ._selection import Normalisation, normalise, validate_weights
from ._simulate import SimOptions, simulate
from ._squat import SquatProfile
from ._system import Case, Joint
from ._tables import json_ready
from ._thesis import TORQUE_ALPHA, thesis_actuator

if TYPE_CHECKING:
    import pandas as pd

    from ._results import BatchResult

LEG_SELECTION_WEIGHTS = (0.3, 0.2, 0.5, 0.0)
"""w1..w4 for E1 reflected inertia, E2 friction, E3 heat (Sec. 4.1.1's QDD weights) and
E4 actuator mass (0: mass is a limit, not a cost, as in the thesis)."""
LEG_SELECTION_CUTOFFS = (0.5, 1.0, 2.0, 3.0, 5.0)
"""Candidate low-pass cutoffs of each joint: Ch. 6's 1 and 3 Hz, the arm's 5 Hz and
0.5, 2 Hz between. [Hz]"""
LEG_SELECTION_COSTS = (
    ("E1", "QDD reflected inertia n²(J_m + J_g)", "kg·m²"),
    ("E2", "friction loss ∫(B_m + B_g) ω_m² dt, QDD + SEA", "J"),
    ("E3", "heat loss ∫(τ_m / K_t)² R dt, QDD + SEA", "J"),
    ("E4", "actuator mass, QDD + SEA", "kg"),
)
LEG_MASS_LIMIT = 0.988
"""Default actuator mass limit: the DD motor's 0.988 kg (Table 3.1), the thesis's weight
target for a QDD+SEA pair (Sec. 7.2). [kg]"""
SCREEN_STEP = 0.005
"""Sampling step of the screen's closed-form signals. [s]"""
_TOP = 10  # rows of each joint's ranking in to_dict()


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
    energy_model: str = "consistent",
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
                tau_s = sea_coef[members] @ signals
                sea_square[members] = (tau_s**2) @ wts
                sea_peak[members] = np.abs(tau_s).max(axis=1)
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
    frame["qdd_torque_ok"] = frame["qdd_peak_torque_Nm"].to_numpy() <= q_stall
    frame["qdd_speed_ok"] = frame["qdd_peak_speed_rad_s"].to_numpy() <= q_no_load
    frame["sea_torque_ok"] = frame["sea_peak_torque_Nm"].to_numpy() <= s_stall
    frame["sea_speed_ok"] = frame["sea_peak_speed_rad_s"].to_numpy() <= s_no_load
    frame["mass_ok"] = True if mass_limit is None else mass <= mass_limit * (1 + 1e-12)
    flags = ["qdd_torque_ok", "qdd_speed_ok", "sea_torque_ok", "sea_speed_ok", "mass_ok"]
    frame["feasible"] = frame[flags].all(axis=1)
    return frame


def leg_bandwidths(
    joint_masses: Sequence[float],
    drives: Sequence,
    alphas: Sequence[float] = LEG_ALPHAS["redundant"],
    *,
    inertia_model: str = "appendix",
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


def _cutoff_set(values: Sequence[float], name: str) -> tuple[float, ...]:
    try:
        out = tuple(float(c) for c in values)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be numbers [Hz], got {values!r}") from None
    if not out or not all(math.isfinite(c) and c > 0 for c in out):
        raise ValueError(f"{name} needs one or more finite cutoffs > 0 [Hz], got {list(out)}")
    return out


def _joint_cutoffs(cutoffs) -> tuple[tuple[float, ...], ...]:
    """One candidate set for every joint, or three sets (ankle, knee, hip)."""
    items = list(cutoffs)
    if items and all(isinstance(c, Sequence) and not isinstance(c, str) for c in items):
        if len(items) != 3:
            raise ValueError(
                f"cutoffs needs one set for all joints or 3 sets (ankle, knee, hip), got "
                f"{len(items)} sets"
            )
        return tuple(_cutoff_set(c, f"cutoffs[{j}]") for j, c in enumerate(items))
    shared = _cutoff_set(items, "cutoffs")
    return (shared,) * 3


@dataclass(frozen=True)
class JointDesign:
    """One redundant joint: its QDD, its SEA and the cutoff of its torque split.

    Parameters
    ----------
    qdd : QuasiDirectDrive
    sea : SeriesElastic
    cutoff_hz : float
        Low-pass cutoff f_c of the split (Fig. 5.3). [Hz]
    """

    qdd: QuasiDirectDrive
    sea: SeriesElastic
    cutoff_hz: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.cutoff_hz) and self.cutoff_hz > 0):
            raise ValueError(f"JointDesign.cutoff_hz must be > 0 [Hz], got {self.cutoff_hz!r}")

    @property
    def actuator(self) -> Redundant:
        return Redundant(self.qdd, self.sea)

    @property
    def mass(self) -> float:
        """QDD + SEA mass. [kg]"""
        return self.actuator.mass

    def to_dict(self) -> dict[str, Any]:
        q, s = self.qdd, self.sea
        return {
            "qdd_motor_id": q.motor.id,
            "qdd_motor_name": q.motor.name,
            "qdd_gearhead_id": q.gearhead.id,
            "qdd_gearhead_name": q.gearhead.name,
            "qdd_ratio": q.gearhead.ratio,
            "sea_motor_id": s.motor.id,
            "sea_motor_name": s.motor.name,
            "sea_gearhead_id": s.gearhead.id,
            "sea_gearhead_name": s.gearhead.name,
            "sea_ratio": s.gearhead.ratio,
            "spring_id": s.series_spring.id,
            "stiffness_Nm_rad": s.series_spring.stiffness,
            "cutoff_Hz": self.cutoff_hz,
            "mass_kg": self.mass,
        }


def thesis_joint_design(cutoff_hz: float, catalog: Catalog | None = None) -> JointDesign:
    """The arm's redundant design of Table 5.1 at one cutoff (what Ch. 6 puts everywhere)."""
    return JointDesign(thesis_actuator("qdd", catalog), thesis_actuator("sea", catalog), cutoff_hz)


def per_joint_leg_case(
    designs: Sequence[JointDesign],
    *,
    profile: SquatProfile | None = None,
    alphas: Sequence[float] = LEG_ALPHAS["redundant"],
    torque_alpha: float = TORQUE_ALPHA,
    inertia_model: str = "appendix",
    energy_model: str = "consistent",
    saturate: bool = False,
) -> Case:
    """The leg of Ch. 6 with its own redundant actuator on each joint.

    Like :func:`leg_case`: the actuator masses sit at knee and hip (the ankle's is on the
    ground), position gains by :func:`leg_position_gains` at `alphas` on each joint's own
    QDD and the leg's own masses (Appendix A inertia, as for Table 6.1), SEA torque loops
    by pole placement at `torque_alpha` (Eq. 3.10) on each joint's SEA.

    Parameters
    ----------
    designs : sequence of 3 JointDesign
        Ankle, knee, hip.
    profile : SquatProfile, optional
    alphas : sequence of 3 float
        Position-loop α per joint (default Sec. 6.1's 7.1).
    torque_alpha : float
        SEA torque-loop α (Sec. 4.2.4).
    inertia_model, energy_model : str
        As for :func:`leg_case`.
    saturate : bool
        Clip motor torques at stall.
    """
    designs = tuple(designs)
    if len(designs) != 3 or not all(isinstance(d, JointDesign) for d in designs):
        raise ValueError(f"designs needs 3 JointDesigns (ankle, knee, hip), got {len(designs)}")
    if len(alphas) != 3:
        raise ValueError(f"alphas needs 3 values (ankle, knee, hip), got {len(alphas)}")
    masses = (0.0, designs[1].mass, designs[2].mass)
    leg = replace(thesis_leg(masses), energy_model=energy_model)
    gains = leg_position_gains(
        leg, [d.qdd.rigid for d in designs], alphas, inertia_model=inertia_model
    )
    joints = []
    for design, gain in zip(designs, gains, strict=True):
        sea = design.sea
        loop = TorqueLoop.from_alpha(sea.elastic, sea.series_spring.stiffness, torque_alpha)
        controller = JointController(gain, loop, LowPassSplit(design.cutoff_hz), saturate)
        joints.append(Joint(design.actuator, controller))
    return Case(leg, tuple(joints), profile or SquatProfile())


def _rank(screen: pd.DataFrame, weights: np.ndarray, normalisation: Normalisation):
    costs = screen[["reflected_inertia_kgm2", "friction_J", "heat_J", "mass_kg"]].to_numpy(
        dtype=float
    )
    scaled = normalise(costs, normalisation)
    frame = screen.copy()
    for j, (name, _, _) in enumerate(LEG_SELECTION_COSTS):
        frame[name] = costs[:, j]
        frame[f"W{name[1:]}{name}"] = scaled[:, j] * weights[j]
    frame["total"] = scaled @ weights
    order = np.lexsort((np.arange(len(frame)), frame["total"].to_numpy()))
    frame = frame.iloc[order].reset_index(drop=True)
    frame.insert(0, "rank", np.arange(1, len(frame) + 1))
    return frame


def _loads(profile, masses, poles, step, energy_model, tracking=True):
    return joint_loads(
        profile,
        masses,
        bandwidths=poles if tracking else None,
        step=step,
        energy_model=energy_model,
    )


def _violations(row: dict, qdd: QuasiDirectDrive, sea: SeriesElastic, limit) -> list[str]:
    out = []
    for part, drive in (("qdd", qdd.rigid), ("sea", sea.elastic)):
        m = drive.motor
        if not row[f"{part}_torque_ok"]:
            out.append(
                f"{part} torque: peak {row[f'{part}_peak_torque_Nm']:.3f} N·m > stall "
                f"{m.stall_torque:.3f} N·m"
            )
        if not row[f"{part}_speed_ok"]:
            out.append(
                f"{part} speed: peak {row[f'{part}_peak_speed_rad_s']:.1f} rad/s > no-load "
                f"{m.no_load_speed:.1f} rad/s"
            )
    if not row["mass_ok"]:
        out.append(f"mass: {row['mass_kg']:.4f} kg > limit {limit:.4f} kg")
    return out


@dataclass(frozen=True, eq=False)
class LegSelection:
    """Per-joint selection of the leg and its check in the full closed-loop simulation.

    Attributes
    ----------
    weights : tuple of float
        w1..w4 of :data:`LEG_SELECTION_COSTS`.
    cutoffs : tuple of tuple of float
        Candidate cutoffs per joint. [Hz]
    mass_limit : float or None
        [kg]
    profile : SquatProfile
    rankings : dict of str to pandas.DataFrame
        Per joint, every candidate of the screen, best total first (``rank``, component
        ids, screen losses, peaks, flags, raw and weighted costs, ``total``).
    designs : tuple of JointDesign or None
        The chosen design per joint (ankle, knee, hip); None where nothing is feasible.
    reason : str
        Why no leg was built ("" when one was).
    one_design : JointDesign
        The Ch. 6 design at the ankle (cutoffs per joint in ``one_design_cutoffs``).
    one_design_cutoffs : tuple of float
        [Hz]
    screen_one_design : dict
        Per joint, the screen's figures for the one-design leg (the honesty check).
    batch : BatchResult or None
        The simulation: case 0 the one-design leg, case 1 the per-joint leg.
    timing_s : dict
        Wall time of the screen and of the simulation. [s]
    """

    weights: tuple[float, ...]
    cutoffs: tuple[tuple[float, ...], ...]
    mass_limit: float | None
    profile: SquatProfile
    rankings: dict[str, Any] = field(repr=False)
    designs: tuple[JointDesign, ...] | None
    reason: str
    one_design: JointDesign
    one_design_cutoffs: tuple[float, ...]
    screen_one_design: dict[str, dict[str, float]] = field(repr=False)
    batch: BatchResult | None = field(repr=False)
    timing_s: dict[str, float] = field(repr=False)

    @property
    def is_thesis_profile(self) -> bool:
        """Whether the profile is the 13.5-s squat of Table 6.2."""
        return self.profile == SquatProfile()

    def summaries(self) -> dict[str, dict[str, Any]]:
        """:func:`leg_summary` of the simulated legs: ``one_design`` and ``per_joint``."""
        if self.batch is None:
            return {}
        out = {"one_design": leg_summary(self.batch, 0)}
        if len(self.batch) > 1:
            out["per_joint"] = leg_summary(self.batch, 1)
        return out

    def to_pandas(self) -> pd.DataFrame:
        """Per joint and in total: heat, friction, loss and feasibility of each design.

        Rows ``design`` = "table_6_2" (the thesis, full squat only), "one_design" and
        "per_joint" (both simulated), with the screen's prediction beside the simulated
        figures of the jointlab designs.
        """
        import pandas as pd

        rows = []
        thesis = THESIS_TABLE_6_2["redundant"]
        summaries = self.summaries()
        for j, joint in enumerate((*JOINT_NAMES, "total")):
            if self.is_thesis_profile:
                if joint == "total":
                    heat = float(sum(thesis["heat_J"]))
                    friction = float(sum(thesis["friction_J"]))
                else:
                    heat, friction = thesis["heat_J"][j], thesis["friction_J"][j]
                rows.append(
                    {
                        "joint": joint,
                        "design": "table_6_2",
                        "heat_J": heat,
                        "friction_J": friction,
                        "loss_J": heat + friction,
                        "feasible": None,
                        "screen_heat_J": None,
                        "screen_friction_J": None,
                    }
                )
            for design, s in summaries.items():
                if joint == "total":
                    e = s["energy"]
                    heat, friction, ok = e["heat_J"], e["friction_J"], s["feasible"]
                    screen = self._screen_total(design)
                else:
                    row = s["joints"][j]
                    heat, friction, ok = row["heat_J"], row["friction_J"], row["feasible"]
                    screen = self._screen(design, joint)
                rows.append(
                    {
                        "joint": joint,
                        "design": design,
                        "heat_J": heat,
                        "friction_J": friction,
                        "loss_J": heat + friction,
                        "feasible": ok,
                        "screen_heat_J": screen[0],
                        "screen_friction_J": screen[1],
                    }
                )
        return pd.DataFrame(rows)

    def _screen(self, design: str, joint: str) -> tuple[float, float]:
        if design == "one_design":
            s = self.screen_one_design[joint]
            return s["heat_J"], s["friction_J"]
        row = self.chosen_row(joint)
        return float(row["heat_J"]), float(row["friction_J"])

    def _screen_total(self, design: str) -> tuple[float, float]:
        parts = [self._screen(design, j) for j in JOINT_NAMES]
        return sum(p[0] for p in parts), sum(p[1] for p in parts)

    def chosen_row(self, joint: str) -> dict[str, Any]:
        """The chosen candidate's ranking row at this joint (the best feasible)."""
        table = self.rankings[joint]
        ok = table[table["feasible"]]
        if not len(ok):
            raise ValueError(f"no feasible candidate at the {joint}")
        return ok.iloc[0].to_dict()

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``jointlab select leg --json``."""
        import pandas as pd

        summaries = self.summaries()
        joints = []
        for j, joint in enumerate(JOINT_NAMES):
            table = self.rankings.get(joint)  # None: not screened (a joint above failed)
            if table is None:
                table = pd.DataFrame({"feasible": pd.Series([], dtype=bool)})
            ok = table[table["feasible"]]
            chosen = None
            if self.designs is not None:
                row = ok.iloc[0].to_dict()
                chosen = self.designs[j].to_dict() | {
                    "rank": int(row["rank"]),
                    "passed_over": int(row["rank"]) - 1,
                    **{n: json_ready(row[n]) for n, _, _ in LEG_SELECTION_COSTS},
                    "total": json_ready(row["total"]),
                }
            entry: dict[str, Any] = {
                "joint": joint,
                "candidates": len(table),
                "feasible_candidates": int(table["feasible"].sum()),
                "chosen": chosen,
                "screen": None if chosen is None else self._screen_dict("per_joint", joint),
                "one_design_screen": self._screen_dict("one_design", joint),
                "top": [json_ready(r) for r in table.head(_TOP).to_dict("records")],
            }
            for design, s in summaries.items():
                entry[design] = s["joints"][j]
            if self.is_thesis_profile:
                t = THESIS_TABLE_6_2["redundant"]
                entry["table_6_2"] = {"heat_J": t["heat_J"][j], "friction_J": t["friction_J"][j]}
            joints.append(entry)
        out: dict[str, Any] = {
            "costs": [{"name": n, "meaning": m, "unit": u} for n, m, u in LEG_SELECTION_COSTS],
            "weights": list(self.weights),
            "cutoff_candidates_Hz": [list(c) for c in self.cutoffs],
            "mass_limit_kg": self.mass_limit,
            "duration_s": self.profile.duration,
            "outcome": "chosen" if self.designs is not None else "none_feasible",
            "reason": self.reason,
            "one_design": self.one_design.to_dict()
            | {"cutoffs_Hz": list(self.one_design_cutoffs)},
            "joints": joints,
            "energy": {d: s["energy"] for d, s in summaries.items()},
            "feasible": {d: s["feasible"] for d, s in summaries.items()},
            "status": {d: s["status"] for d, s in summaries.items()},
            "thesis_total_J": (
                THESIS_TABLE_6_2["redundant"]["total_J"] if self.is_thesis_profile else None
            ),
            "timing_s": dict(self.timing_s),
        }
        return out

    def _screen_dict(self, design: str, joint: str) -> dict[str, float]:
        heat, friction = self._screen(design, joint)
        return {"heat_J": heat, "friction_J": friction}

    def plot(self, ax=None):
        """Per-joint loss bars (see :func:`jointlab.plotting.plot_leg_selection`)."""
        from .plotting import plot_leg_selection

        return plot_leg_selection(self, ax=ax)


def _label(frame: pd.DataFrame, qdds, seas) -> pd.DataFrame:
    """Add component ids (after the indices) to a screen table."""
    import pandas as pd

    qi, si = frame["qdd"].to_numpy(), frame["sea"].to_numpy()
    columns = {
        "qdd_motor_id": [q.motor.id for q in qdds],
        "qdd_gearhead_id": [q.gearhead.id for q in qdds],
        "qdd_ratio": [q.gearhead.ratio for q in qdds],
        "sea_motor_id": [s.motor.id for s in seas],
        "sea_gearhead_id": [s.gearhead.id for s in seas],
        "sea_ratio": [s.gearhead.ratio for s in seas],
        "spring_id": [s.series_spring.id for s in seas],
        "stiffness_Nm_rad": [s.series_spring.stiffness for s in seas],
    }
    at = 3
    for name, values in columns.items():
        index = qi if name.startswith("qdd") else si
        if isinstance(values[0], str):  # ids as categoricals: 1e5-row tables stay light
            categories, codes = np.unique(np.asarray(values), return_inverse=True)
            column: Any = pd.Categorical.from_codes(codes[index], pd.Index(categories))
        else:
            column = np.asarray(values)[index]
        frame.insert(at, name, column)
        at += 1
    return frame


def thesis_leg_candidates(
    catalog: Catalog | None = None,
) -> tuple[tuple[QuasiDirectDrive, ...], tuple[SeriesElastic, ...]]:
    """The thesis's candidate pools: QDD = Table 4.1's motors × gearheads; SEA = Table
    4.6's motors × Table 4.4's gearheads × springs."""
    c = catalog or thesis_catalog()
    t41, t44, t46 = c.from_table("4.1"), c.from_table("4.4"), c.from_table("4.6")
    qdds = tuple(QuasiDirectDrive(m, g) for m, g in itertools.product(t41.motors, t41.gearheads))
    seas = tuple(
        SeriesElastic(m, g, s)
        for m, g, s in itertools.product(t46.motors, t44.gearheads, t44.springs)
    )
    return qdds, seas


def select_leg(
    qdds: Sequence[QuasiDirectDrive] | None = None,
    seas: Sequence[SeriesElastic] | None = None,
    *,
    profile: SquatProfile | None = None,
    cutoffs: Sequence[float] | Sequence[Sequence[float]] = LEG_SELECTION_CUTOFFS,
    weights: Sequence[float] = LEG_SELECTION_WEIGHTS,
    mass_limit: float | None = LEG_MASS_LIMIT,
    normalisation: Normalisation = "min",
    screen_step: float = SCREEN_STEP,
    one_design_cutoffs: Sequence[float] = LEG_CUTOFFS,
    alphas: Sequence[float] = LEG_ALPHAS["redundant"],
    tracking: bool = True,
    simulate_legs: bool = True,
    energy_model: str = "consistent",
) -> LegSelection:
    """Choose a QDD, an SEA and a cutoff for each leg joint, then simulate the leg.

    Thesis Sec. 7.3 (future work 1).  Joints are screened from the hip down, each with
    the masses of the actuators already chosen beyond it (module docstring); per joint
    the costs E1..E4 are normalised by their minimum over that joint's candidates
    (Sec. 4.1.1), weighted and summed; the best feasible candidate is chosen.  The
    per-joint leg and the one-design leg of Ch. 6 are then simulated together over the
    same profile (:func:`simulate_leg`'s options).

    Parameters
    ----------
    qdds, seas : sequence, optional
        Candidates (default :func:`thesis_leg_candidates`: 64 QDDs, 968 SEAs).
    profile : SquatProfile, optional
        Default the 13.5-s three-speed squat of Table 6.2.
    cutoffs : sequence of float, or 3 sequences of float
        Candidate cutoffs for every joint, or per joint (ankle, knee, hip). [Hz]
    weights : sequence of 4 float
        w1..w4 (:data:`LEG_SELECTION_WEIGHTS`).
    mass_limit : float or None
        Heavier actuators are infeasible; default the DD's 0.988 kg (Sec. 7.2); None
        for no limit. [kg]
    normalisation : {"min", "max", "none"}
    screen_step : float
        Sampling step of the screen. [s]
    one_design_cutoffs : sequence of 3 float
        Cutoffs of the one-design leg (Sec. 6.3: 1, 1, 3). [Hz]
    alphas : sequence of 3 float
        Position-loop α per joint, in the screen's motion and the simulated legs.
    tracking : bool
        Screen along q* passed through each joint's position-loop pole (True, the
        default: the lag the closed loop has) or along q* itself (False).
    simulate_legs : bool
        Simulate the legs (False: screen only, ``batch`` None).
    energy_model : {"consistent", "appendix"}
        The leg's dynamics, in the screen and the simulation.
    """
    profile = profile or SquatProfile()
    if (qdds is None) != (seas is None):
        raise ValueError("give both qdds and seas, or neither (the thesis's pools)")
    if qdds is None or seas is None:
        qdds, seas = thesis_leg_candidates()
    qdds, seas = tuple(qdds), tuple(seas)
    if not qdds or not seas:
        raise ValueError("select_leg needs at least one QDD and one SEA")
    per_joint = _joint_cutoffs(cutoffs)
    w = validate_weights(weights, len(LEG_SELECTION_COSTS))
    if mass_limit is not None and not (math.isfinite(mass_limit) and mass_limit > 0):
        raise ValueError(f"mass_limit must be a finite number > 0 [kg], got {mass_limit!r}")
    alphas = tuple(float(a) for a in alphas)
    if len(alphas) != 3 or not all(math.isfinite(a) and a > 1 for a in alphas):
        raise ValueError(f"alphas needs 3 values > 1 (ankle, knee, hip), got {list(alphas)}")
    one_cut = tuple(float(c) for c in one_design_cutoffs)
    if len(one_cut) != 3:
        raise ValueError(
            f"one_design_cutoffs needs 3 values (ankle, knee, hip), got {len(one_cut)}"
        )
    start = time.perf_counter()
    one = thesis_joint_design(one_cut[0])
    rankings: dict[str, Any] = {}
    designs: list[JointDesign | None] = [None, None, None]
    reason = ""
    # joints not chosen yet are taken as the one design (this matters only for the
    # poles, i.e. the motion, of joints nearer the ground)
    masses = [0.0, one.mass, one.mass]
    drives = [one.qdd.rigid] * 3
    for j in (2, 1, 0):  # hip, knee, ankle: each load needs the masses beyond it
        joint = JOINT_NAMES[j]
        loads = []
        for qdd in qdds:  # the joint's own QDD moves its position-loop pole
            trial = [*drives[:j], qdd.rigid, *drives[j + 1 :]]
            poles = leg_bandwidths(masses, trial, alphas)
            loads.append(_loads(profile, masses, poles, screen_step, energy_model, tracking)[j])
        screen = screen_joint(loads, qdds, seas, per_joint[j], mass_limit=mass_limit)
        table = _rank(_label(screen, qdds, seas), w, normalisation)
        rankings[joint] = table
        ok = table[table["feasible"]]
        if not len(ok):
            reason = f"no feasible candidate at the {joint} ({_broken(table)})"
            break
        best = ok.iloc[0]
        design = JointDesign(
            qdds[int(best["qdd"])], seas[int(best["sea"])], float(best["cutoff_Hz"])
        )
        designs[j] = design
        masses[j] = design.mass if j > 0 else 0.0
        drives[j] = design.qdd.rigid
    one_masses = (0.0, one.mass, one.mass)
    poles = leg_bandwidths(one_masses, [one.qdd.rigid] * 3, alphas)
    loads = list(_loads(profile, one_masses, poles, screen_step, energy_model, tracking))
    screen_one = {}
    for j, joint in enumerate(JOINT_NAMES):
        s = screen_joint(loads[j], [one.qdd], [one.sea], [one_cut[j]]).iloc[0]
        screen_one[joint] = {
            "heat_J": float(s["heat_J"]),
            "friction_J": float(s["friction_J"]),
        }
    screened = time.perf_counter()
    chosen = None if any(d is None for d in designs) else tuple(d for d in designs if d)
    batch = None
    if simulate_legs:
        cases = [
            leg_case(
                "redundant",
                profile=profile,
                cutoffs=one_cut,
                alphas=alphas,
                energy_model=energy_model,
            )
        ]
        if chosen is not None:
            cases.append(
                per_joint_leg_case(
                    chosen, profile=profile, alphas=alphas, energy_model=energy_model
                )
            )
        opts = SimOptions(
            duration=profile.duration, steady_from=0.0, initial_angle="reference", record=False
        )
        batch = simulate(cases, opts)
    return LegSelection(
        weights=tuple(float(x) for x in w),
        cutoffs=per_joint,
        mass_limit=mass_limit,
        profile=profile,
        rankings=rankings,
        designs=chosen,
        reason=reason,
        one_design=one,
        one_design_cutoffs=one_cut,
        screen_one_design=screen_one,
        batch=batch,
        timing_s={
            "screen": screened - start,
            "simulate": time.perf_counter() - screened,
        },
    )


def _broken(table: pd.DataFrame) -> str:
    names = {
        "qdd_torque_ok": "QDD torque",
        "qdd_speed_ok": "QDD speed",
        "sea_torque_ok": "SEA torque",
        "sea_speed_ok": "SEA speed",
        "mass_ok": "mass",
    }
    parts = [f"{label} {int((~table[c]).sum())} of {len(table)}" for c, label in names.items()]
    return "limits broken: " + ", ".join(parts)
