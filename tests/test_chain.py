"""The planar chain against an independent derivation (sympy, Euler–Lagrange)."""

import numpy as np
import pytest
import sympy as sp
from scipy.integrate import solve_ivp

import jointlab as jl
from jointlab.models.chain import PlanarChain
from jointlab.sim.system import ClosedLoop, pack
from jointlab.thesis.designs import thesis_joint
from jointlab.thesis.leg import thesis_leg
from jointlab.thesis.numbers import LEG_ALPHAS_SEC_3_3_1_6_1, TABLE_6_1

RNG = np.random.default_rng(7)


def _chain():
    m = RNG.uniform(0.5, 2.0, 3)
    d = RNG.uniform(0.05, 0.2, 3)
    inertia = m * d**2 + RNG.uniform(0.005, 0.03, 3)
    return PlanarChain(
        tuple(m),
        tuple(inertia),
        tuple(d),
        tuple(RNG.uniform(0.2, 0.4, 3)),
        (0.0, *RNG.uniform(0.3, 1.0, 2)),
    )


def _sympy_model(chain: PlanarChain, appendix: bool = False):
    """M, h, G of the chain by Euler–Lagrange, written out from the geometry; with
    `appendix`, Appendix A.1's energy (I about the joint plus ½ m v² for links 2..n,
    no kinetic energy for point masses)."""
    n = chain.n_joints
    q = sp.symbols(f"q1:{n + 1}")
    dq = sp.symbols(f"dq1:{n + 1}")
    phi = [sum(q[: k + 1]) for k in range(n)]
    dphi = [sum(dq[: k + 1]) for k in range(n)]
    g = chain.gravity
    kinetic, potential = 0, 0
    joint = sp.Matrix([0, 0])
    for k in range(n):
        m, d, L = chain.link_masses[k], chain.com_distances[k], chain.lengths[k]
        ic = chain.link_inertias[k] - (0 if appendix and k >= 1 else m * d**2)
        com = joint + d * sp.Matrix([sp.cos(phi[k]), sp.sin(phi[k])])
        vcom = com.jacobian(q) * sp.Matrix(dq)
        kinetic += (
            sp.Rational(1, 2) * m * (vcom.T * vcom)[0] + sp.Rational(1, 2) * ic * dphi[k] ** 2
        )
        potential += m * g * com[1]
        mp = chain.joint_masses[k]
        vj = joint.jacobian(q) * sp.Matrix(dq)
        kinetic += 0 if appendix else sp.Rational(1, 2) * mp * (vj.T * vj)[0]
        potential += mp * g * joint[1]
        joint = joint + L * sp.Matrix([sp.cos(phi[k]), sp.sin(phi[k])])
    mass = sp.hessian(kinetic, dq)
    grav = sp.Matrix([sp.diff(potential, qi) for qi in q])
    h = sp.zeros(n, 1)
    for i in range(n):
        for j in range(n):
            for k in range(n):
                christoffel = (
                    sp.diff(mass[i, j], q[k])
                    + sp.diff(mass[i, k], q[j])
                    - sp.diff(mass[j, k], q[i])
                ) / 2
                h[i] += christoffel * dq[j] * dq[k]
    args = (*q, *dq)
    return (
        sp.lambdify(args, mass, "numpy"),
        sp.lambdify(args, h, "numpy"),
        sp.lambdify(args, grav, "numpy"),
    )


@pytest.mark.parametrize("model", ["consistent", "appendix"])
def test_mass_matrix_coriolis_and_gravity_match_euler_lagrange(model):
    from dataclasses import replace

    chain = replace(_chain(), energy_model=model)
    mass_f, h_f, g_f = _sympy_model(chain, appendix=model == "appendix")
    arrays = PlanarChain.pack([chain] * 5)
    q = RNG.uniform(-np.pi, np.pi, (5, 3))
    v = RNG.uniform(-5, 5, (5, 3))
    mass = arrays.mass_matrix(q)
    bias = arrays.bias(q, v)
    for b in range(5):
        args = (*q[b], *v[b])
        np.testing.assert_allclose(
            mass[b], np.asarray(mass_f(*args), float), rtol=1e-12, atol=1e-14
        )
        expected = (np.asarray(h_f(*args), float) + np.asarray(g_f(*args), float)).ravel()
        np.testing.assert_allclose(bias[b], expected, rtol=1e-11, atol=1e-12)


def test_one_link_chain_is_the_arm():
    arm = jl.Arm()
    chain = PlanarChain((arm.link_mass,), (arm.link_inertia,), (arm.com_distance,), (arm.length,))
    q = RNG.uniform(-3, 3, (4, 1))
    v = RNG.uniform(-3, 3, (4, 1))
    a, c = jl.Arm.pack([arm] * 4), PlanarChain.pack([chain] * 4)
    np.testing.assert_allclose(c.mass_matrix(q), a.mass_matrix(q), rtol=1e-14)
    np.testing.assert_allclose(c.bias(q, v), a.bias(q, v), rtol=1e-13, atol=1e-14)
    np.testing.assert_allclose(
        c.potential_energy(q), a.potential_energy(q), rtol=1e-13, atol=1e-14
    )


@pytest.mark.slow
def test_passive_leg_conserves_energy():
    """No friction, no input: kinetic + potential energy stays put (to the tolerance)."""
    arrays = PlanarChain.pack([thesis_leg()])

    def rhs(t, x):
        q, v = x[None, :3], x[None, 3:]
        acc = np.linalg.solve(arrays.mass_matrix(q), -arrays.bias(q, v)[:, :, None])[0, :, 0]
        return np.concatenate([v[0], acc])

    def energy(x):
        q, v = x[None, :3], x[None, 3:]
        kinetic = 0.5 * np.einsum("bi,bij,bj->b", v, arrays.mass_matrix(q), v)[0]
        return kinetic + arrays.potential_energy(q)[0]

    x0 = np.array([1.2, -0.8, 0.9, 0.5, -1.0, 2.0])
    sol = solve_ivp(
        rhs, (0, 2.0), x0, method="DOP853", rtol=1e-11, atol=1e-11, t_eval=np.linspace(0, 2, 21)
    )
    energies = np.array([energy(x) for x in sol.y.T])
    swing = np.ptp([0.5 * np.dot(x[3:], x[3:]) for x in sol.y.T])
    assert swing > 1.0  # the leg really moves
    np.testing.assert_allclose(energies, energies[0], atol=1e-8)


def test_chain_validation():
    with pytest.raises(ValueError, match="lengths needs 2 values"):
        PlanarChain((1.0, 1.0), (0.03, 0.03), (0.15, 0.15), (0.3,))
    with pytest.raises(ValueError, match="parallel-axis"):
        PlanarChain((1.0,), (0.01,), (0.15,), (0.3,))


def test_squat_profile_inverse_kinematics():
    from jointlab.models.squat import SquatProfile

    prof = SquatProfile()
    t = np.linspace(0, prof.duration, 2701)
    q = prof.value(t)
    arrays = PlanarChain.pack([thesis_leg()] * len(t))
    _, joints = arrays.positions(q)
    hip, knee = joints[:, 2], joints[:, 1]
    np.testing.assert_allclose(hip[:, 0], 0.0, atol=1e-12)  # hip straight above the ankle
    np.testing.assert_allclose(hip[:, 1], prof.height(t), atol=1e-12)
    np.testing.assert_allclose(q.sum(axis=1), np.pi / 2, atol=1e-12)  # trunk upright
    assert (knee[:, 0] > 0).all()  # knee in front
    assert prof.height(0) == pytest.approx(0.55) and prof.height(2.25) == pytest.approx(0.35)
    np.testing.assert_allclose(
        prof.derivative(t[1:-1])[:, 0], np.gradient(q[:, 0], t)[1:-1], atol=2e-3
    )
    with pytest.raises(ValueError, match="low < high"):
        SquatProfile(high=0.7)


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["dd", "redundant"])
def test_leg_through_the_one_core_balances_energy(kind):
    """The 3-joint leg runs through the same ClosedLoop as the arm: motor work equals
    stored-energy change plus friction, to RK4 accuracy."""
    from jointlab.models.squat import SquatProfile

    gains = TABLE_6_1["dd"]  # the DD's gains, as inputs
    joints = []
    for (kp, kd), cutoff in zip(gains, (1.0, 1.0, 3.0), strict=True):
        if kind == "dd":
            joints.append(
                jl.Joint(jl.thesis_actuator("dd"), jl.JointController(jl.PositionPD(kp, kd)))
            )
        else:
            joints.append(
                thesis_joint("redundant", cutoff_hz=cutoff, position=jl.PositionPD(kp, kd))
            )
    red = jl.thesis_actuator("redundant").mass
    leg = thesis_leg((0.0, 0.988, 0.988) if kind == "dd" else (0.0, red, red))
    case = jl.Case(leg, tuple(joints), SquatProfile(moves=(0.5,), cycle=1.5))
    opts = jl.SimOptions(
        duration=1.5,
        steady_from=0.0,
        initial_angle="reference",
        method="rk4",
        max_step=2.5e-4,
        record=False,
    )
    res = jl.simulate(case, opts)
    assert res.status[0] == "ok" and res.rms_error()[0].max() < 0.1
    system = ClosedLoop(pack([case]))
    stored = (
        system.stored_energy(res.final_state)
        - system.stored_energy(system.initial_state("reference"))
    )[0]
    work = res.integral("work", "full")[0].sum()
    friction = res.friction("full")[0].sum()
    assert work == pytest.approx(stored + friction, rel=1e-6, abs=1e-6)
    assert len(res.motor_names) == (3 if kind == "dd" else 6)


@pytest.mark.parametrize(
    ("kind", "alphas", "table"),
    [
        ("dd", LEG_ALPHAS_SEC_3_3_1_6_1["dd"], TABLE_6_1["dd"]),
        ("redundant", LEG_ALPHAS_SEC_3_3_1_6_1["redundant"], TABLE_6_1["redundant"]),
    ],
)
def test_leg_gains_reproduce_table_6_1(kind, alphas, table):
    """Pole placement per joint, the joints after it fixed, the chain straight; with the
    Appendix A inertia (no kinetic energy for actuator masses) every gain of Table 6.1."""
    from jointlab.models.chain import leg_position_gains

    actuator = jl.thesis_actuator(kind)
    mass = actuator.mass
    leg = thesis_leg((0.0, mass, mass))
    gains = leg_position_gains(leg, [actuator.rigid] * 3, alphas, inertia_model="appendix")
    for pd, (kp, kd) in zip(gains, table, strict=True):
        assert pd.kp == pytest.approx(kp, rel=2e-3)
        assert pd.kd == pytest.approx(kd, rel=5e-3)
    consistent = leg_position_gains(leg, [actuator.rigid] * 3, alphas)
    assert consistent[0].kp == pytest.approx(gains[0].kp)  # same stiffness,
    assert consistent[0].kd > gains[0].kd  # more inertia: actuator masses move too


@pytest.mark.slow
def test_saved_leg_trajectory_is_the_inverse_dynamics_of_its_motion(tmp_path):
    """tau1..tau3 in the CSV equal M(q) q̈ + h(q, q̇) + G(q) of the saved q, q̇, q̈."""
    import pandas as pd

    from jointlab.design.leg import leg_trajectory, simulate_leg
    from jointlab.models.squat import SquatProfile
    from jointlab.thesis.leg import leg_case

    case = leg_case("redundant", profile=SquatProfile(moves=(0.5,), cycle=1.5))
    result = simulate_leg(case)
    path = tmp_path / "leg.csv"
    leg_trajectory(result).to_csv(path, index=False)
    frame = pd.read_csv(path)
    q = frame[["q1", "q2", "q3"]].to_numpy()
    dq = frame[["dq1", "dq2", "dq3"]].to_numpy()
    ddq = frame[["ddq1", "ddq2", "ddq3"]].to_numpy()
    tau = frame[["tau1", "tau2", "tau3"]].to_numpy()
    arrays = PlanarChain.pack([case.robot] * len(frame))
    inverse = np.einsum("bij,bj->bi", arrays.mass_matrix(q), ddq) + arrays.bias(q, dq)
    assert np.abs(tau).max() > 5.0  # the leg carries real torques
    np.testing.assert_allclose(tau, inverse, rtol=0, atol=1e-9 * np.abs(tau).max())
    assert {"qdd1_torque", "sea3_speed"} <= set(frame.columns)


@pytest.mark.slow
def test_simulate_leg_command_json(capsys, tmp_path):
    import json

    from jointlab.cli import main

    path, figure = tmp_path / "traj.csv", tmp_path / "leg.png"
    code = main(
        [
            "simulate",
            "leg",
            "--actuator",
            "dd",
            "--speed",
            "high",
            "--json",
            "--save-trajectory",
            str(path),
            "--plot",
            str(figure),
        ]
    )
    data = json.loads(capsys.readouterr().out)
    assert code == 0 and [j["joint"] for j in data["joints"]] == ["ankle", "knee", "hip"]
    for j in data["joints"]:
        for key in ("heat_J", "friction_J", "rms_error_rad", "feasible", "motors"):
            assert key in j
        assert j["rms_error_rad"] < 0.1
    e = data["energy"]
    assert e["total_J"] == pytest.approx(e["heat_J"] + e["friction_J"])
    assert e["heat_J"] == pytest.approx(sum(j["heat_J"] for j in data["joints"]))
    assert data["gains"][0]["kp"] == pytest.approx(TABLE_6_1["dd"][0][0], rel=2e-3)
    assert path.exists() and figure.read_bytes()[:4] == b"\x89PNG"
    assert main(["simulate", "leg", "--actuator", "redundant", "--cutoffs", "1,2"]) == 2


@pytest.mark.slow
def test_locked_joints_hold_still_and_marginal_rule():
    from jointlab.models.squat import SquatProfile
    from jointlab.thesis.leg import leg_case

    case = leg_case("dd", profile=SquatProfile(moves=(0.5,), cycle=1.5))
    opts = jl.SimOptions(
        duration=1.5, steady_from=0.0, initial_angle="reference", locked_joints=(False, True, True)
    )
    res = jl.simulate(case, opts)
    q = res.series["q"][0]
    np.testing.assert_allclose(q[:, 1:], np.broadcast_to(q[0, 1:], q[:, 1:].shape), atol=1e-12)
    assert np.ptp(q[:, 0]) > 0.3  # the ankle squats
    assert (
        jl.propose_alpha([1, 2, 3, 4], [1.0, 0.5, 0.45, 0.44], rule="marginal", tolerance=0.15)
        == 2
    )


def test_a_batch_of_chains_packs_as_its_chains_one_by_one():
    """PlanarChain.pack reads each distinct chain once (a batch may repeat one chain
    thousands of times): every array equals the rows of the chains packed alone, with
    repeats, equal but distinct objects and both energy models mixed; a chain of
    another length is still refused."""
    from dataclasses import replace

    a = thesis_leg((0.0, 0.5, 0.7))
    b = replace(thesis_leg((0.0, 0.1, 0.2)), energy_model="appendix")
    c = thesis_leg((0.0, 0.5, 0.7))  # equal to a, another object
    batch = [a, b, a, c, b, a]
    packed = PlanarChain.pack(batch)
    alone = [PlanarChain.pack([chain]) for chain in batch]
    for name in (
        "mass",
        "com_inertia",
        "com",
        "length",
        "point_mass",
        "kinetic_point_mass",
        "friction",
        "gravity",
    ):
        expected = np.concatenate([getattr(one, name) for one in alone])
        got = getattr(packed, name)
        assert got.shape == expected.shape and (got == expected).all(), name
    assert not (packed.com_inertia[0] == packed.com_inertia[1]).all()  # a ≠ b: rows differ
    two = PlanarChain(
        link_masses=(1.0, 1.0),
        link_inertias=(0.1, 0.1),
        com_distances=(0.1, 0.1),
        lengths=(0.3, 0.3),
    )
    with pytest.raises(ValueError, match="same number of links"):
        PlanarChain.pack([a, a, two])
