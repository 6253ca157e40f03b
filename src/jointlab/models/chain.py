"""A planar serial chain of rigid links (thesis Sec. 2.4, Appendix A): the 3-DOF leg.

Joint angles are relative (q_i turns link i against link i−1); link 1 turns against the
ground from the horizontal, so the absolute angle of link k is φ_k = q_1 + … + q_k.  Each
link has a mass, an inertia about its proximal joint, a centre-of-mass distance and a
length; point masses (the actuators) may sit at the joints.  The 1-DOF arm is the
one-link case.  Dynamics, batched over candidates:

    M(q) q̈ + h(q, q̇) + G(q) = τ,   M = Σ_k m_k J_kᵀ J_k + I_c,k J_ω,kᵀ J_ω,k (+ point masses)

with h = Σ_k m_k J_kᵀ (J̇_k q̇) — for planar chains the centripetal accelerations
−Σ_j L_j φ̇_j² e(φ_j) − d_k φ̇_k² e(φ_k) — and G = ∂V/∂q.  SPEC-NOTES: this is the
physically consistent leg (each link's inertia about its proximal joint, actuator masses
as point masses in kinetic and potential energy), not Appendix A's mixed form.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from jointlab.constants import ENERGY_MODELS, INERTIA_MODELS, EnergyModel, InertiaModel
from jointlab.models.arm import GRAVITY
from jointlab.models.batch import distinct


def chain_work_rows(n: int) -> int:
    """Scratch rows :func:`chain_kinematics` and :func:`chain_bias` use for n links."""
    return 2 * n * n + 7 * n + 4


def _rows(n):
    """Where each quantity sits in the scratch `work` (rows): cos φ, sin φ, the prefix
    sums P_x, P_y (n + 1 each), the centre-of-mass and joint Jacobians, then the bias's
    absolute rates w and centripetal prefix sums A_x, A_y."""
    cos, sin, px, py = 0, n, 2 * n, 3 * n + 1
    jc = 4 * n + 2
    jj = jc + n * (n + 1)
    w = jj + n * (n - 1)
    return cos, sin, px, py, jc, jj, w, w + n, w + 2 * n + 1


def chain_kinematics(q, length, com, work):
    """The chain's kinematics at q into `work` (Appendix A): absolute angles' cos and
    sin, the prefix sums P_m = Σ_{j<m} L_j e⊥(φ_j) and the linear Jacobians of the
    centres of mass (P_k − P_i + d_k e⊥(φ_k), i ≤ k) and of the joints (P_k − P_i, i < k).

    A pure function of plain values, indexed link by link (``q[k]``, ``length[k]``):
    each a scalar (one candidate, under numba) or a column of candidates (numpy, arrays
    of shape (links, batch)), so that :meth:`_ChainArrays.mass_matrix` and the compiled
    kernel share it.  ``work`` has :func:`chain_work_rows` rows. [rad, m]
    """
    n = len(length)
    cos, sin, px, py, jc, jj, _, _, _ = _rows(n)
    phi = q[0]
    for k in range(n):
        if k > 0:
            phi = phi + q[k]
        work[cos + k] = np.cos(phi)
        work[sin + k] = np.sin(phi)
    work[px] = 0.0 * q[0]
    work[py] = 0.0 * q[0]
    for k in range(n):  # P_{k+1} = P_k + L_k e⊥(φ_k), e⊥ = (−sin, cos)
        ax, ay = length[k] * -work[sin + k], length[k] * work[cos + k]
        work[px + k + 1] = ax if k == 0 else work[px + k] + ax
        work[py + k + 1] = ay if k == 0 else work[py + k] + ay
    for k in range(n):
        for i in range(k + 1):
            at = jc + k * (k + 1) + 2 * i
            work[at] = work[px + k] - work[px + i] + com[k] * -work[sin + k]
            work[at + 1] = work[py + k] - work[py + i] + com[k] * work[cos + k]
        for i in range(k):
            at = jj + k * (k - 1) + 2 * i
            work[at] = work[px + k] - work[px + i]
            work[at + 1] = work[py + k] - work[py + i]


def chain_mass(mass, com_inertia, kinetic_point, work, out):
    """M(q) of the chain into ``out[i, j]`` from :func:`chain_kinematics`' `work`:
    Σ_k m_k J_kᵀ J_k + I_c,k J_ω,kᵀ J_ω,k + the point masses' m J_jᵀ J_j (Appendix A).

    Elementwise per entry, like :func:`chain_kinematics` (scalars under numba, columns of
    candidates under numpy). [kg·m²]
    """
    n = len(mass)
    _, _, _, _, jc, jj, _, _, _ = _rows(n)
    for i in range(n):
        for j in range(i, n):
            total = com_inertia[j]
            for k in range(j, n):  # J_ω of link k: ones for joints 1..k
                a, b = jc + k * (k + 1) + 2 * i, jc + k * (k + 1) + 2 * j
                total = total + mass[k] * (work[a] * work[b] + work[a + 1] * work[b + 1])
                if k > j:
                    total = total + com_inertia[k]
                    a, b = jj + k * (k - 1) + 2 * i, jj + k * (k - 1) + 2 * j
                    total = total + kinetic_point[k] * (
                        work[a] * work[b] + work[a + 1] * work[b + 1]
                    )
            out[i, j] = total
            if j > i:
                out[j, i] = total


def chain_bias(mass, com, length, kinetic_point, point, gravity, v, work, out):
    """h(q, q̇) + G(q) of the chain into ``out[i]``, from :func:`chain_kinematics`' `work`.

    h = Σ_k m_k J_kᵀ a_k + the point masses' terms, a_k the accelerations at q̈ = 0
    (−Σ_{j<k} L_j φ̇_j² e(φ_j) − d_k φ̇_k² e(φ_k)); G = ∂V/∂q, V = Σ m g y over the links
    and the point masses.  Elementwise like :func:`chain_kinematics`. [N·m]
    """
    n = len(mass)
    cos, sin, _, _, jc, jj, w, ax, ay = _rows(n)
    rate = v[0]
    for k in range(n):
        if k > 0:
            rate = rate + v[k]
        work[w + k] = rate
    work[ax] = 0.0 * v[0]
    work[ay] = 0.0 * v[0]
    for k in range(n):  # the joints' accelerations: A_{k+1} = A_k − L_k φ̇_k² e(φ_k)
        s = -(length[k] * work[w + k] ** 2)
        work[ax + k + 1] = s * work[cos + k] if k == 0 else work[ax + k] + s * work[cos + k]
        work[ay + k + 1] = s * work[sin + k] if k == 0 else work[ay + k] + s * work[sin + k]
    for i in range(n):
        total = 0.0 * v[0]
        for k in range(i, n):
            c = com[k] * work[w + k] ** 2
            cx, cy = work[ax + k] - c * work[cos + k], work[ay + k] - c * work[sin + k]
            a = jc + k * (k + 1) + 2 * i
            total = total + mass[k] * (work[a] * cx + work[a + 1] * cy)
            total = total + (mass[k] * gravity) * work[a + 1]
            if k > i:
                a = jj + k * (k - 1) + 2 * i
                total = total + kinetic_point[k] * (
                    work[a] * work[ax + k] + work[a + 1] * work[ay + k]
                )
                total = total + (point[k] * gravity) * work[a + 1]
        out[i] = total


@dataclass(frozen=True)
class PlanarChain:
    """A planar serial chain, e.g. the squatting leg (ankle, knee, hip).

    Parameters
    ----------
    link_masses : tuple of float
        m_k. [kg]
    link_inertias : tuple of float
        Inertia of link k about its proximal joint. [kg·m²]
    com_distances : tuple of float
        Proximal joint to centre of mass, d_k. [m]
    lengths : tuple of float
        Joint-to-joint length L_k. [m]
    joint_masses : tuple of float
        Point mass at joint k (joint 1 sits on the ground and carries none that moves).
        [kg]
    joint_friction : tuple of float
        Viscous friction f_v at each joint. [N·m·s/rad]
    gravity : float
        [m/s²]
    energy_model : {"consistent", "appendix"}
        ``"consistent"`` (default): each link's inertia about its own joint, actuator
        masses as point masses in kinetic and potential energy.  ``"appendix"``: the
        thesis's Appendix A.1 for reproduction — links 2..n count their inertia about
        the joint *and* ½ m v² of their centre (m d² twice), and actuator masses appear in
        the potential energy only.  (A.2, the redundant leg, also drops the ½ m v² terms;
        that reads as an omission, and A.1's form is used for both.)
    """

    link_masses: tuple[float, ...]
    link_inertias: tuple[float, ...]
    com_distances: tuple[float, ...]
    lengths: tuple[float, ...]
    joint_masses: tuple[float, ...] | None = None
    joint_friction: tuple[float, ...] | None = None
    gravity: float = GRAVITY
    energy_model: EnergyModel = "consistent"

    def __post_init__(self) -> None:
        if self.energy_model not in ENERGY_MODELS:
            raise ValueError(
                f"PlanarChain.energy_model must be consistent or appendix, got "
                f"{self.energy_model!r}"
            )
        n = len(self.link_masses)
        for name in (
            "link_inertias",
            "com_distances",
            "lengths",
            "joint_masses",
            "joint_friction",
        ):
            value = getattr(self, name)
            if value is not None and len(value) != n:
                raise ValueError(f"PlanarChain.{name} needs {n} values, got {len(value)}")
        for k in range(n):
            m, inertia, d = self.link_masses[k], self.link_inertias[k], self.com_distances[k]
            if not (m > 0 and self.lengths[k] > 0 and d >= 0):
                raise ValueError(
                    f"PlanarChain link {k + 1}: need mass > 0, length > 0, com distance >= 0"
                )
            if inertia < m * d * d * (1 - 1e-12):
                raise ValueError(
                    f"PlanarChain link {k + 1}: inertia about the joint ({inertia:g}) is below "
                    f"m d² ({m * d * d:g}); it must include the parallel-axis term"
                )

    @property
    def n_joints(self) -> int:
        return len(self.link_masses)

    @staticmethod
    def pack(chains: Sequence[PlanarChain]) -> _ChainArrays:
        """Batch chains of one length for the simulation core."""
        # each distinct chain object read once: a batch often repeats one chain (the
        # leg screen packs one per sample of its squat, thousands), and a row taken
        # again is the same numbers
        unique, rows = distinct(chains)
        n = unique[0].n_joints
        if any(c.n_joints != n for c in unique):
            raise ValueError("every chain in a batch needs the same number of links")

        def col(get):
            return np.array([get(c) for c in unique], dtype=float)[rows]

        m = col(lambda c: c.link_masses)
        d = col(lambda c: c.com_distances)
        com_inertia = col(lambda c: c.link_inertias) - m * d**2
        point = col(lambda c: c.joint_masses or (0.0,) * n)
        appendix = np.array([c.energy_model == "appendix" for c in unique])[rows][:, None]
        # Appendix A.1: links 2..n rotate with I about their joint (not I_c) and
        # translate with m; actuator masses carry no kinetic energy
        later = np.arange(n)[None, :] >= 1
        com_inertia = np.where(appendix & later, com_inertia + m * d**2, com_inertia)
        return _ChainArrays(
            mass=m,
            com_inertia=com_inertia,
            com=d,
            length=col(lambda c: c.lengths),
            point_mass=point,
            kinetic_point_mass=np.where(appendix, 0.0, point),
            friction=col(lambda c: c.joint_friction or (0.0,) * n),
            gravity=col(lambda c: c.gravity)[:, None],
        )


@dataclass(frozen=True)
class _ChainArrays:
    """Batched chain parameters, each (batch, links); gravity (batch, 1)."""

    mass: np.ndarray
    com_inertia: np.ndarray
    com: np.ndarray
    length: np.ndarray
    point_mass: np.ndarray  # in the potential energy
    kinetic_point_mass: np.ndarray  # in the kinetic energy (0 under Appendix A)
    friction: np.ndarray
    gravity: np.ndarray
    # the last q's kinematics and Jacobians: M(q) and h(q, q̇) + G(q) of one evaluation
    # share them (same arithmetic, computed once); keyed by q's values, not its identity
    _memo: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def joint_friction(self) -> np.ndarray:
        return self.friction

    def _cached(self, name: str, q: np.ndarray, compute):
        memo = self._memo.get(name)
        if memo is not None and memo[0].shape == q.shape and np.array_equal(memo[0], q):
            return memo[1]
        value = compute(q)
        self._memo[name] = (np.array(q, dtype=float), value)
        return value

    def _kinematics(self, q: np.ndarray):
        """Absolute angles, unit vectors, and the prefix sums C_m = Σ_{j<m} L_j e⊥(φ_j)."""
        return self._cached("kinematics", q, self._compute_kinematics)

    def _compute_kinematics(self, q: np.ndarray):
        phi = np.cumsum(q, axis=1)
        e = np.stack([np.cos(phi), np.sin(phi)], axis=-1)  # (b, n, 2)
        e_perp = np.stack([-np.sin(phi), np.cos(phi)], axis=-1)
        a = self.length[:, :, None] * e_perp
        prefix = np.concatenate([np.zeros_like(a[:, :1]), np.cumsum(a, axis=1)], axis=1)
        return phi, e, e_perp, prefix  # prefix: (b, n + 1, 2)

    def _work(self, q: np.ndarray) -> np.ndarray:
        """:func:`chain_kinematics` at q for the batch: (rows, batch), shared by M(q) and
        the bias of one evaluation."""
        return self._cached("work", q, self._compute_work)

    def _compute_work(self, q: np.ndarray) -> np.ndarray:
        work = np.empty((chain_work_rows(q.shape[1]), q.shape[0]))
        chain_kinematics(q.T, self.length.T, self.com.T, work)
        return work

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """M(q), shape (batch, n, n) (:func:`chain_mass`)."""
        n = q.shape[1]
        out = np.empty((n, n, q.shape[0]))
        chain_mass(self.mass.T, self.com_inertia.T, self.kinetic_point_mass.T, self._work(q), out)
        return out.transpose(2, 0, 1)

    def bias(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """h(q, q̇) + G(q), shape (batch, n) (:func:`chain_bias`)."""
        work = self._work(q)  # chain_bias writes its own rows only
        out = np.empty((q.shape[1], q.shape[0]))
        chain_bias(
            self.mass.T,
            self.com.T,
            self.length.T,
            self.kinetic_point_mass.T,
            self.point_mass.T,
            self.gravity[:, 0],
            v.T,
            work,
            out,
        )
        return out.T

    def positions(self, q: np.ndarray):
        """Centres of mass and joints in the plane, (batch, n, 2) each."""
        _, e, _, _ = self._kinematics(q)
        step = self.length[:, :, None] * e
        joints = np.concatenate([np.zeros_like(step[:, :1]), np.cumsum(step, axis=1)], axis=1)
        return joints[:, :-1] + self.com[:, :, None] * e, joints

    def potential_energy(self, q: np.ndarray) -> np.ndarray:
        """Σ m g y over links and point masses, shape (batch,). [J]"""
        com, joints = self.positions(q)
        g = self.gravity[:, 0]
        return g * (
            (self.mass * com[:, :, 1]).sum(1) + (self.point_mass * joints[:, :-1, 1]).sum(1)
        )


def leg_position_gains(
    chain: PlanarChain,
    drives: Sequence,
    alphas: Sequence[float],
    *,
    inertia_model: InertiaModel = "consistent",
):
    """Decoupled per-joint PD gains by pole placement (Sec. 3.3.1, Eq. 3.12, 3.13).

    Joint i moves everything beyond it as one rigid body (the joints after it fixed),
    linearised about the straight chain hanging down, like the arm (Eq. 3.1):

    * stiffness k_i = g Σ m r over the links and point masses beyond joint i, r their
      distance from joint i along the straight chain;
    * inertia I_i: ``"consistent"`` — M_ii of the straight chain plus the joint's own
      reflected rotor inertia n²J; ``"appendix"`` — the thesis's Appendix A energy: every
      link from joint i on counts I_l + n²J, links 2 and 3 also m r² of their centre
      (Appendix A's ½ m v², which counts m d² twice), and actuator masses carry no
      kinetic energy.  The appendix form reproduces all of Table 6.1 (tested);
    * damping d_i = f_v + n²B of the joint's rigid drive (a pure SEA adds none).

    Parameters
    ----------
    chain : PlanarChain
    drives : sequence of Drive
        The drive acting rigidly on each joint (DD, or the QDD of a redundant joint).
    alphas : sequence of float
        α per joint.
    inertia_model : {"consistent", "appendix"}

    Returns
    -------
    list of PositionPD
    """
    from jointlab.models.control import PositionPD

    n = chain.n_joints
    if len(drives) != n or len(alphas) != n:
        raise ValueError(f"need {n} drives and {n} alphas")
    if inertia_model not in INERTIA_MODELS:
        raise ValueError(f"inertia_model must be consistent or appendix, got {inertia_model!r}")
    m, d, length = chain.link_masses, chain.com_distances, chain.lengths
    point = chain.joint_masses or (0.0,) * n
    friction = chain.joint_friction or (0.0,) * n
    straight = PlanarChain.pack([chain]).mass_matrix(np.zeros((1, n)))[0]
    gains = []
    for i in range(n):
        # distances from joint i along the straight chain
        start = sum(length[:i])
        moment = 0.0
        inertia = 0.0
        for k in range(i, n):
            r_com = sum(length[:k]) + d[k] - start
            moment += m[k] * r_com
            if k > i:
                r_joint = sum(length[:k]) - start
                moment += point[k] * r_joint
            if inertia_model == "appendix":
                # Appendix A: K_1 = ½ I q̇_1², but K_k = ½ I φ̇_k² + ½ m v_k² for k ≥ 2
                inertia += chain.link_inertias[k] + drives[k].reflected_inertia
                if k > 0:
                    inertia += m[k] * r_com**2
        if inertia_model == "consistent":
            inertia = straight[i, i] + drives[i].reflected_inertia
        stiffness = chain.gravity * moment
        damping = friction[i] + drives[i].reflected_damping
        gains.append(PositionPD.from_alpha(inertia, stiffness, damping, alphas[i]))
    return gains
