"""MJCF export and the closed loop on MuJoCo against jointlab's own simulator (issue 18)."""

from __future__ import annotations

import argparse
import math
from dataclasses import replace

import numpy as np
import pytest

from jointlab.cli import export as export_cli
from jointlab.errors import ParameterError
from jointlab.interop.closed_loop import MujocoRunError, cross_check
from jointlab.interop.mjcf import ROTOR_BODY_INERTIA, MjcfExportError, mjcf_joints, to_mjcf
from jointlab.models.arm import Arm
from jointlab.models.chain import PlanarChain
from jointlab.models.physics import Physics
from jointlab.models.references import Chirp, Sinusoid
from jointlab.sim.simulate import SimOptions, simulate
from jointlab.thesis.designs import thesis_actuator, thesis_case
from jointlab.thesis.leg import leg_case, thesis_leg

mujoco = pytest.importorskip("mujoco")

KINDS = ("dd", "qdd", "sea", "redundant")


def _model(case, **options):
    return mujoco.MjModel.from_xml_string(to_mjcf(case, **options))


def _mass_matrix(model, data) -> np.ndarray:
    """MuJoCo's joint-space inertia M(q) (after mj_forward), column by column."""
    full = np.zeros((model.nv, model.nv))
    for i in range(model.nv):
        unit = np.zeros(model.nv)
        unit[i] = 1.0
        column = np.zeros(model.nv)
        mujoco.mj_mulM(model, data, column, unit)
        full[:, i] = column
    return full


def _dof(model, joint: str) -> int:
    return int(model.jnt_dofadr[model.joint(joint).id])


# --- export structure --------------------------------------------------------------------


@pytest.mark.parametrize("kind", KINDS)
def test_arm_terms_equal_jointlabs(kind):
    case = thesis_case(kind)
    actuator = case.joints[0].actuator
    model = _model(case)
    link = _dof(model, "q1")
    rigid, elastic = actuator.rigid, actuator.elastic
    if rigid is not None:
        name = "dd" if kind == "dd" else "qdd"
        assert model.dof_armature[link] == pytest.approx(rigid.ratio**2 * rigid.inertia, 1e-15)
        assert model.dof_damping[link] == pytest.approx(rigid.ratio**2 * rigid.damping, 1e-15)
        motor = model.actuator(name)
        assert motor.gear[0] == rigid.ratio
        assert tuple(motor.ctrlrange) == (-rigid.motor.stall_torque, rigid.motor.stall_torque)
        assert model.jnt_qposadr[motor.trnid[0]] == model.jnt_qposadr[model.joint("q1").id]
    else:  # a pure SEA puts nothing on the link hinge
        assert model.dof_armature[link] == 0.0 and model.dof_damping[link] == 0.0
    if elastic is not None:
        rotor = _dof(model, "sea_rotor")
        assert model.dof_armature[rotor] == pytest.approx(elastic.reflected_inertia, 1e-15)
        assert model.dof_damping[rotor] == pytest.approx(elastic.reflected_damping, 1e-15)
        assert model.actuator("sea").gear[0] == elastic.ratio
        spring = model.tendon("sea_spring").id
        assert model.tendon_stiffness[spring] == actuator.spring.stiffness
    assert model.nu == len(actuator.drives)
    assert not model.actuator_ctrllimited.any()


def test_dd_is_qdd_with_ratio_one():
    dd = mjcf_joints(Arm(), [thesis_actuator("dd")])[0]
    motor = thesis_actuator("dd").motor
    assert dd.armature == motor.rotor_inertia and dd.damping == motor.viscous_friction
    assert dd.rigid == ("dd", 1.0, motor.stall_torque)


def test_gravity_and_inertia_of_the_arm():
    """MuJoCo's M and gravity torque equal I_l + n²J and m g d cos q (Eq. 2.3, 2.4)."""
    case = thesis_case("qdd")
    arm, drive = case.robot, case.joints[0].actuator.rigid
    model = _model(case)
    data = mujoco.MjData(model)
    for q in (-1.2, 0.0, 0.4, 1.5):
        data.qpos[0] = q
        mujoco.mj_forward(model, data)
        assert data.qfrc_bias[0] == pytest.approx(
            arm.link_mass * arm.gravity * arm.com_distance * math.cos(q), rel=1e-12, abs=1e-12
        )
    full = _mass_matrix(model, data)
    assert full[0, 0] == pytest.approx(arm.link_inertia + drive.reflected_inertia, rel=1e-12)


@pytest.mark.parametrize("load_model", ["gravity", "point_mass"])
@pytest.mark.parametrize("load", [0.05, 3.5])
def test_arm_load_weight_and_inertia(load_model, load):
    """A tip load: its weight always, its inertia m L² only as a point mass (Sec. 5.3.1)."""
    arm = Arm(load_mass=load, load_model=load_model)
    model = _model(thesis_actuator("dd"), robot=arm)
    data = mujoco.MjData(model)
    data.qpos[0] = 0.3
    mujoco.mj_forward(model, data)
    assert data.qfrc_bias[0] == pytest.approx(arm.gravity_stiffness * math.cos(0.3), rel=1e-12)
    full = _mass_matrix(model, data)
    expected = arm.inertia + thesis_actuator("dd").rigid.reflected_inertia
    assert full[0, 0] == pytest.approx(expected, rel=1e-12)


def test_sea_spring_torque_is_k_times_deflection():
    """τ_e = k (θ/n − q) on the link, −(k/n)(θ/n − q) on the motor shaft (Eq. 2.6)."""
    case = thesis_case("sea")
    k = case.joints[0].actuator.spring.stiffness
    n = case.joints[0].actuator.elastic.ratio
    model = _model(case)
    data = mujoco.MjData(model)
    q, theta = 0.2, n * 0.23
    data.qpos[model.jnt_qposadr[model.joint("q1").id]] = q
    data.qpos[model.jnt_qposadr[model.joint("sea_rotor").id]] = theta / n
    mujoco.mj_forward(model, data)
    tau_e = k * (theta / n - q)
    assert data.qfrc_passive[_dof(model, "q1")] == pytest.approx(tau_e, rel=1e-12)
    # −τ_e on the output hinge φ = θ/n, which is −(k/n)(θ/n − q) per motor-shaft radian
    assert data.qfrc_passive[_dof(model, "sea_rotor")] == pytest.approx(-tau_e, rel=1e-12)
    full = _mass_matrix(model, data)
    rotor = _dof(model, "sea_rotor")
    drive = case.joints[0].actuator.elastic
    assert full[rotor, rotor] == pytest.approx(
        drive.reflected_inertia + ROTOR_BODY_INERTIA, rel=1e-15
    )
    assert full[rotor, _dof(model, "q1")] == 0.0  # the rotor hangs on the world


def test_saturate_sets_ctrllimited_and_clips():
    model = _model(thesis_case("redundant", saturate=True))
    assert model.actuator_ctrllimited.all()
    data = mujoco.MjData(model)
    data.ctrl[:] = [100.0, -100.0]
    mujoco.mj_forward(model, data)
    qdd, sea = thesis_actuator("qdd").rigid, thesis_actuator("sea").elastic
    assert tuple(data.actuator_force) == (qdd.motor.stall_torque, -sea.motor.stall_torque)
    link, rotor = _dof(model, "q1"), _dof(model, "sea_rotor")
    assert data.qfrc_actuator[link] == pytest.approx(qdd.ratio * qdd.motor.stall_torque)
    assert data.qfrc_actuator[rotor] == pytest.approx(-sea.ratio * sea.motor.stall_torque)
    assert _model(thesis_case("redundant"), saturate=True).actuator_ctrllimited.all()


@pytest.mark.parametrize("kind", ["dd", "redundant"])
def test_leg_dynamics_equal_jointlabs_chain(kind):
    """MuJoCo's M(q) − armature and bias equal the consistent chain's (point masses too)."""
    case = leg_case(kind)
    model = _model(case)
    data = mujoco.MjData(model)
    assert model.nq == (3 if kind == "dd" else 6) and model.nu == len(case.motors)
    rng = np.random.default_rng(1)
    chain = PlanarChain.pack([case.robot])
    links = [_dof(model, f"q{j + 1}") for j in range(3)]
    for _ in range(3):
        q, v = rng.uniform(-1.5, 1.5, 3), rng.uniform(-3, 3, 3)
        data.qpos[[model.jnt_qposadr[model.joint(f"q{j + 1}").id] for j in range(3)]] = q
        data.qvel[:] = 0.0
        data.qvel[links] = v
        if kind == "redundant":  # springs relaxed: no passive spring torque in the bias check
            for j in range(3):
                rotor = model.joint(f"sea{j + 1}_rotor").id
                data.qpos[model.jnt_qposadr[rotor]] = q[j]
                data.qvel[model.jnt_dofadr[rotor]] = v[j]
        mujoco.mj_forward(model, data)
        full = _mass_matrix(model, data)
        mass = full[np.ix_(links, links)] - np.diag(model.dof_armature[links])
        np.testing.assert_allclose(mass, chain.mass_matrix(q[None])[0], rtol=1e-10, atol=1e-12)
        np.testing.assert_allclose(
            data.qfrc_bias[links], chain.bias(q[None], v[None])[0], rtol=1e-10, atol=1e-10
        )


def test_export_refuses_what_it_cannot_represent():
    appendix = leg_case("dd", energy_model="appendix")
    with pytest.raises(MjcfExportError, match="energy_model"):
        to_mjcf(appendix)
    with pytest.raises(MjcfExportError, match="coulomb"):
        to_mjcf(replace(thesis_case("qdd"), physics=Physics(coulomb=True)))
    with pytest.raises(MjcfExportError, match="timestep"):
        to_mjcf(thesis_case("dd"), timestep=0.0)
    with pytest.raises(MjcfExportError, match="robot"):
        to_mjcf(thesis_case("dd"), robot=thesis_leg())


# --- the closed loop on MuJoCo -----------------------------------------------------------

ARM = SimOptions(duration=1.0, steady_from=0.5)
"""Two periods of the 2-Hz reference; the steady window is the second (one period)."""


def _assert_within_targets(row):
    assert row["heat_jointlab_J"] > 0 and row["friction_jointlab_J"] > 0
    assert row["heat_rel_diff"] < 0.01, row
    assert row["friction_rel_diff"] < 0.01, row
    assert row["rms_q_diff_rad"] < 1e-3, row


@pytest.mark.parametrize("kind", KINDS)
def test_arm_closed_loop_matches_jointlab(kind):
    row = cross_check(thesis_case(kind), ARM, stability_factor=1.0)
    _assert_within_targets(row)


def test_saturated_qdd_matches_jointlab():
    """Clipped motor torque (ctrllimited, saturate=True): the kinks limit both RK4s, so
    jointlab steps as finely as MuJoCo here (at its default 1-ms step it is ~1e-3 rad off
    the converged answer; docs/mujoco.md)."""
    case = thesis_case("qdd", saturate=True, reference=Sinusoid(math.pi / 2, 3.0))
    options = replace(ARM, max_step=2.5e-4)
    ours = simulate(case, options)
    assert ours.peak_torque[0, 0] == pytest.approx(ours.stall_torque[0, 0])  # it saturates
    row = cross_check(case, options, timestep=2.5e-4)
    _assert_within_targets(row)
    # the same step on the same equations: the two RK4s agree to round-off
    assert row["rms_q_diff_rad"] < 1e-7 and row["heat_rel_diff"] < 1e-7


def test_mismatched_design_fails_the_targets():
    """The comparison can fail: MuJoCo's QDD against jointlab's DD differs by far."""
    from jointlab.interop.closed_loop import simulate_mujoco

    run = simulate_mujoco(thesis_case("qdd"), ARM, stability_factor=1.0)
    ours = simulate(thesis_case("dd"), ARM)
    assert abs(run.heat_steady[0] / ours.heat("steady")[0, 0] - 1) > 0.01


@pytest.mark.slow
def test_dd_leg_closed_loop_matches_jointlab():
    from jointlab.thesis.leg import squat_profile

    profile = squat_profile("high", cycle=1.5)
    options = SimOptions(duration=profile.duration, steady_from=0.0, initial_angle="reference")
    _assert_within_targets(cross_check(leg_case("dd", profile=profile), options))


def test_runner_refuses_locked_links():
    with pytest.raises(MujocoRunError, match="locked_link"):
        cross_check(thesis_case("dd"), SimOptions(duration=0.1, steady_from=0.0, locked_link=True))


# --- CLI ---------------------------------------------------------------------------------


def _parse(argv):
    parser = argparse.ArgumentParser(prog="jointlab")
    export_cli.add_parser(parser.add_subparsers(dest="command", required=True))
    return parser.parse_args(argv)


@pytest.mark.parametrize(
    ("argv", "nu"),
    [
        (["--actuator", "sea"], 1),
        (["--actuator", "redundant", "--saturate"], 2),
        (["--actuator", "dd", "--leg"], 3),
        (["--actuator", "redundant", "--leg"], 6),
    ],
)
def test_cli_writes_a_model_mujoco_loads(tmp_path, argv, nu, capsys):
    out = tmp_path / "model.xml"
    args = _parse(["export", "mjcf", *argv, "--out", str(out)])
    assert args.handler is export_cli.run
    assert export_cli.run(args) == 0
    model = mujoco.MjModel.from_xml_path(str(out))
    assert model.nu == nu
    assert model.actuator_ctrllimited.all() == ("--saturate" in argv)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_RK4
    assert str(out) in capsys.readouterr().out


def test_cli_bad_input_exits_2_naming_the_argument(tmp_path, capsys):
    args = _parse(
        ["export", "mjcf", "--actuator", "qdd", "--leg", "--out", str(tmp_path / "a.xml")]
    )
    assert export_cli.run(args) == 2
    assert "--actuator" in capsys.readouterr().err
    args = _parse(["export", "mjcf", "--actuator", "dd", "--out", str(tmp_path / "no" / "a.xml")])
    assert export_cli.run(args) == 2
    assert "--out" in capsys.readouterr().err
    args = _parse(["export", "mjcf", "--actuator", "dd", "--out", str(tmp_path)])
    assert export_cli.run(args) == 2
    assert "--out" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # nothing written
    with pytest.raises(SystemExit) as exit_info:
        _parse(["export", "mjcf", "--actuator", "xyz", "--out", "a.xml"])
    assert exit_info.value.code == 2
    assert "--actuator" in capsys.readouterr().err


def test_a_run_that_would_take_too_many_mujoco_steps_is_refused_first():
    """A tiny MuJoCo step (or a stiff loop's) would take hours: refused before the model
    is built, naming the step count and how to allow it; SimOptions.max_steps sets the
    limit."""
    from jointlab.interop.closed_loop import simulate_mujoco

    case = thesis_case("qdd")
    with pytest.raises(MujocoRunError, match=r"5e\+08 RK4 steps of 1e-08 s.*max_steps=500000000"):
        simulate_mujoco(case, SimOptions(), timestep=1e-8)
    with pytest.raises(MujocoRunError, match=r"800 RK4 steps.*over the limit of 100"):
        simulate_mujoco(case, replace(SHORT, max_steps=100))
    run = simulate_mujoco(case, replace(SHORT, max_steps=800))  # exactly allowed
    assert run.q.shape == (SHORT.n_samples, 1)


def test_cli_check_runs_the_design_on_mujoco_before_writing(tmp_path, capsys, monkeypatch):
    """--check: the design's closed loop on MuJoCo against jointlab (the row of
    jl.cross_check, as JSON with --json); exit 0 within the targets, 1 (the file still
    written) where the check misses them, 2 with nothing written where it cannot run."""
    import json

    from jointlab.interop import closed_loop
    from jointlab.report import mujoco_appendix

    out = tmp_path / "qdd.xml"
    argv = ["export", "mjcf", "--actuator", "qdd", "--out", str(out), "--check", "--json"]
    assert export_cli.run(_parse(argv)) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["out"] == str(out) and mujoco.MjModel.from_xml_path(str(out)).nu == 1
    row = printed["check"]
    assert row["design"] == "qdd" and row["within_targets"] is True
    assert row["heat_mujoco_J"] == pytest.approx(row["heat_jointlab_J"], rel=1e-6)
    assert 0 < row["rms_q_diff_rad"] < 1e-6
    out.unlink()
    tight = {**mujoco_appendix.TARGETS, "heat_rel_diff": 1e-12}  # a target it cannot meet
    monkeypatch.setattr(mujoco_appendix, "TARGETS", tight)
    assert export_cli.run(_parse(argv[:-1])) == 1
    text = capsys.readouterr().out
    assert "MISSES the targets" in text and out.exists()
    out.unlink()

    def missing():
        raise MujocoRunError("the MuJoCo runner needs the 'mujoco' package")

    monkeypatch.setattr(closed_loop, "_mujoco", missing)
    assert export_cli.run(_parse(argv)) == 2
    assert "needs the 'mujoco' package" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []  # nothing written


# --- report appendix ---------------------------------------------------------------------


def test_appendix_without_mujoco_is_a_note(monkeypatch):
    from jointlab.report import mujoco_appendix as appendix

    monkeypatch.setattr(appendix.importlib.util, "find_spec", lambda name: None)
    table = appendix.mujoco_appendix(quick=True).tables["appendix_mujoco_cross_check"]
    assert "mujoco is not installed" in table.loc[0, "status"]


# --- the compiled controller -------------------------------------------------------------

SHORT = SimOptions(duration=0.2, steady_from=0.1)
"""A short run: enough MuJoCo stages (a few thousand) to compare the two controllers."""

COMPILED_CASES = {
    **{kind: lambda kind=kind: thesis_case(kind) for kind in KINDS},
    # the error-derivative SEA loop without a split: the full field (q̈ from M and bias)
    "sea error form": lambda: thesis_case("sea", derivative="error"),
    # a time-based reference (no generator states) and saturation
    "qdd chirp saturated": lambda: thesis_case(
        "qdd", saturate=True, reference=Chirp(amplitude=1.0, f0=0.5, f1=4.0, sweep_time=0.2)
    ),
}


def _compiled_field_calls(monkeypatch) -> list[int]:
    """Count the compiled field's calls (one entry per call): the runner's stages from
    kernel.Field.gather, and any direct call."""
    from jointlab.sim import kernel

    calls: list[int] = []
    call, gather = kernel.Field.__call__, kernel.Field.gather

    def counted(self, t, x, dx=None):
        calls.append(1)
        return call(self, t, x, dx)

    def counted_gather(self, *args):
        stage = gather(self, *args)

        def counted_stage(t, x, dx):
            calls.append(1)
            return stage(t, x, dx)

        return counted_stage

    monkeypatch.setattr(kernel.Field, "__call__", counted)
    monkeypatch.setattr(kernel.Field, "gather", counted_gather)
    return calls


def _native_stages(monkeypatch) -> list:
    """The native stages (kernel.Field.native) the runner makes, in order."""
    from jointlab.sim import kernel

    stages: list = []
    native = kernel.Field.native

    def kept(self, *args, **kwargs):
        stage = native(self, *args, **kwargs)
        stages.append(stage)
        return stage

    monkeypatch.setattr(kernel.Field, "native", kept)
    return stages


@pytest.mark.parametrize("name", sorted(COMPILED_CASES))
def test_compiled_controller_gives_the_numpy_controllers_run(name, monkeypatch):
    """The MuJoCo run with the compiled field (kernel.field) as the controller is the run
    with ClosedLoop.evaluate: called back from Python (native=False), the same link
    angles and energies bit for bit; as a native mjcb_control (the default), bit for bit
    too where the law reads no time (a sinusoid comes from its generator states), and to
    rounding under a chirp: the native stage's time is the grid's k·h/2, MuJoCo's clock a
    running sum of h (1e-13 s apart)."""
    pytest.importorskip("numba")
    from jointlab.interop.closed_loop import simulate_mujoco

    case = COMPILED_CASES[name]()
    calls = _compiled_field_calls(monkeypatch)
    stages = _native_stages(monkeypatch)
    numpy_run = simulate_mujoco(case, replace(SHORT, backend="numpy"))
    assert not calls and not stages  # the numpy controller
    python = simulate_mujoco(case, replace(SHORT, backend="numba"), native=False)
    nsub = round(SHORT.output_step / python.timestep)
    every_stage = 4 * nsub * (SHORT.n_samples - 1)  # every RK4 stage
    assert len(calls) == every_stage and not stages
    native = simulate_mujoco(case, replace(SHORT, backend="numba"))
    assert len(calls) == every_stage  # no Python stage ran
    assert len(stages) == 1 and stages[0].calls == every_stage
    for run in (python, native):
        timed = run is native and isinstance(case.reference, Chirp)
        if timed:
            np.testing.assert_allclose(run.q, numpy_run.q, rtol=0, atol=1e-11)
        else:
            np.testing.assert_array_equal(run.q, numpy_run.q)
        assert np.ptp(run.q) > 0.01  # the arm moves
        for field in ("heat_full", "heat_steady", "friction_full", "friction_steady"):
            a, b = getattr(run, field), getattr(numpy_run, field)
            assert (b > 0).all(), field
            np.testing.assert_allclose(a, b, rtol=1e-9 if timed else 1e-10, atol=0, err_msg=field)


def test_a_native_controller_out_of_step_with_mujoco_is_an_error(monkeypatch):
    """The native controller times its stages by counting them: where MuJoCo calls it
    other than the probing step said (here a probe claims 3 calls per step), the run
    stops with an error that says so, not a run at the wrong times; native=True where no
    compiled field covers the law is refused."""
    pytest.importorskip("numba")
    from jointlab.interop import closed_loop
    from jointlab.interop.closed_loop import simulate_mujoco

    case = thesis_case("qdd")
    assert closed_loop._stage_halves(mujoco, _model(case, timestep=2.5e-4), 2.5e-4) == [0, 1, 1, 2]
    monkeypatch.setattr(closed_loop, "_stage_halves", lambda mujoco, model, h: [0, 1, 2])
    with pytest.raises(MujocoRunError, match=r"ran 16 stages in 4 MuJoCo steps.*not 3 per step"):
        simulate_mujoco(case, replace(SHORT, backend="numba"), native=True)
    monkeypatch.setattr(closed_loop, "_stage_halves", lambda mujoco, model, h: None)
    with pytest.raises(MujocoRunError, match="native=True: MuJoCo's calls are off grid"):
        simulate_mujoco(case, replace(SHORT, backend="numba"), native=True)
    with pytest.raises(MujocoRunError, match="native=True: no compiled field covers"):
        simulate_mujoco(case, replace(SHORT, backend="numpy"), native=True)
    assert mujoco.get_mjcb_control() is None  # every run put the callback back


def test_compiled_field_equals_evaluate_on_the_arm_and_the_leg():
    """kernel.field gives ClosedLoop.evaluate's rates and signals: the arm's four
    actuators, and the DD and redundant leg under its squat (every joint's signals, in
    kernel.signals(3) order), with and without the link's dynamics; a chain under a
    Task is still refused."""
    pytest.importorskip("numba")
    import jointlab as jl
    from jointlab.sim import kernel
    from jointlab.sim.system import ClosedLoop, pack

    rng = np.random.default_rng(3)
    for kind in KINDS:
        law = ClosedLoop(pack([thesis_case(kind)]), "position", locked_link=True)
        field = kernel.field(law)
        x = rng.normal(size=(1, law.n_state))
        dx, signals = field(0.3, x[0])
        ref_dx, ref = law.evaluate(0.3, x, signals=True)
        np.testing.assert_allclose(dx, ref_dx[0], rtol=1e-12, atol=1e-12)
        for k in range(law.n_motors):
            torque = signals[kernel.signal_index("motor_torque", k)]
            assert torque == pytest.approx(ref["motor_torque"][0, k], rel=1e-12)
        assert signals[kernel.signal_index("demand")] == pytest.approx(ref["demand"][0, 0])
    for kind in ("dd", "redundant"):
        for locked in (True, False):  # the runner's law, and the full field (q̈ from M)
            law = ClosedLoop(pack([leg_case(kind)]), "position", locked_link=locked)
            field = kernel.field(law)
            assert field.signals == kernel.signals(3)
            for t in (0.1, 0.9, 2.6):  # across the squat's moves
                x = rng.normal(size=(1, law.n_state))
                dx, signals = field(t, x[0])
                assert len(signals) == len(kernel.signals(3))
                ref_dx, ref = law.evaluate(t, x, signals=True)
                np.testing.assert_allclose(dx, ref_dx[0], rtol=1e-12, atol=1e-12)
                assert law.n_motors == (6 if kind == "redundant" else 3)
                compared = 0
                for name, value in ref.items():  # every signal evaluate returns
                    assert value.shape == (1, law.n_motors if name.startswith("motor") else 3)
                    for column in range(value.shape[1]):
                        at = field.signal_index(name, column)
                        assert at == kernel.signal_index(name, column, 3)
                        got = signals[at]
                        assert got == pytest.approx(value[0, column], rel=1e-12, abs=1e-12), (
                            kind,
                            locked,
                            name,
                            column,
                        )
                        compared += 1
                assert compared == 3 * (len(ref) - 2) + 2 * law.n_motors
    with pytest.raises(ParameterError, match="is not a signal of the compiled field"):
        kernel.signal_index("motor_torque", 2)
    with pytest.raises(ParameterError, match=r"compiled field \(signals\(3\)\)"):
        kernel.signal_index("demand", 3, n_joints=3)
    with pytest.raises(ParameterError, match="x must be float64 of shape"):
        field(0.0, np.zeros(law.n_state + 1))
    t = np.linspace(0.0, 1.0, 11)
    task = jl.Task(t, leg_case("dd").reference.value(t))
    on_a_task = ClosedLoop(pack([leg_case("dd", profile=task)]), "position", locked_link=True)
    assert "squat only" in kernel.field_coverage(on_a_task)
    with pytest.raises(ParameterError, match="system is not covered.*squat only"):
        kernel.field(on_a_task)
    with pytest.raises(ParameterError, match="candidate must be in 0…0"):
        kernel.field(ClosedLoop(pack([thesis_case("dd")]), "position"), candidate=1)


def test_gathered_field_reads_its_sources_and_refuses_a_bad_plan():
    """kernel.Field.gather: the state gathered from other arrays (scaled) and the field
    in one call give __call__'s rates and signals on that state; the entries outside
    the plan keep the caller's values; a plan or source that could read out of bounds
    is refused where the stage is made."""
    pytest.importorskip("numba")
    from jointlab.sim import kernel
    from jointlab.sim.system import ClosedLoop, StateName, pack

    rng = np.random.default_rng(7)
    law = ClosedLoop(pack([thesis_case("redundant")]), "position", locked_link=True)
    field = kernel.field(law)
    s = law.slices
    q, v, theta = s[StateName.Q].start, s[StateName.V].start, s[StateName.THETA].start
    qpos, qvel = rng.normal(size=3), rng.normal(size=2)
    plan = np.array([[q, 0, 2], [v, 1, 0], [theta, 0, 1]])
    scales = np.array([1.0, 1.0, 7.5])
    stage = field.gather((qpos, qvel), plan, scales)
    x = rng.normal(size=law.n_state)
    expected = x.copy()
    expected[[q, v, theta]] = qpos[2], qvel[0], 7.5 * qpos[1]
    dx = np.zeros(law.n_state)
    signals = stage(0.4, x, dx).tolist()  # (the stage's array is the scratch's: copied)
    np.testing.assert_array_equal(x, expected)  # gathered; the rest as the caller set
    ref_dx, ref_signals = field(0.4, expected)
    np.testing.assert_array_equal(dx, ref_dx)
    assert signals == ref_signals
    qpos[2] = 0.25  # the sources are read at every call
    stage(0.4, x, dx)
    assert x[q] == 0.25
    with pytest.raises(ParameterError, match=r"plan\[1\] is out of range"):
        field.gather((qpos, qvel), np.array([[q, 0, 2], [v, 1, 2]]), np.ones(2))
    with pytest.raises(ParameterError, match=r"plan\[0\] is out of range"):
        field.gather((qpos,), np.array([[law.n_state, 0, 0]]), np.ones(1))
    with pytest.raises(ParameterError, match=r"plan\[0\] is out of range"):
        field.gather((qpos,), np.array([[q, 1, 0]]), np.ones(1))
    with pytest.raises(ParameterError, match=r"sources\[0\] must be a 1-D float64"):
        field.gather((qpos.astype(np.float32),), np.array([[q, 0, 0]]), np.ones(1))
    frozen = qvel.copy()
    frozen.flags.writeable = False
    with pytest.raises(ParameterError, match=r"sources\[1\] must be aligned.*writeable=False"):
        field.gather((qpos, frozen), np.array([[q, 0, 0]]), np.ones(1))
    qpos.flags.writeable = False  # read-only sources alike are fine: they are only read
    got = field.gather((qpos, frozen), plan, scales)(0.4, x, dx).tolist()
    assert x[q] == 0.25 and x[v] == frozen[0]
    assert got == field(0.4, x.copy())[1]  # __call__ returns a copy: compared by value
    qpos.flags.writeable = True
    with pytest.raises(ParameterError, match=r"plan, scales must be \(k, 3\)"):
        field.gather((qpos,), np.array([[q, 0]]), np.ones(1))
    with pytest.raises(ParameterError, match=r"x, dx must be \(\d+,\)"):
        stage(0.0, np.zeros(law.n_state + 1), dx)


def test_compiled_controller_gives_the_numpy_controllers_leg_run(monkeypatch):
    """The leg's MuJoCo run with the compiled field as the controller is the run with
    ClosedLoop.evaluate, to the rounding of the chain's Cholesky solve (q̈ in the signals
    is not read by the controller, so in practice to the last bits)."""
    pytest.importorskip("numba")
    from jointlab.interop.closed_loop import simulate_mujoco

    case = leg_case("redundant")  # the split and the SEA loop of every joint
    options = SimOptions(duration=0.05, steady_from=0.02, initial_angle="reference")
    calls = _compiled_field_calls(monkeypatch)
    stages = _native_stages(monkeypatch)
    numpy_run = simulate_mujoco(case, replace(options, backend="numpy"))
    assert not calls
    compiled = simulate_mujoco(case, replace(options, backend="numba"), native=False)
    nsub = round(options.output_step / compiled.timestep)
    assert len(calls) == 4 * nsub * (options.n_samples - 1)  # every RK4 stage
    native = simulate_mujoco(case, replace(options, backend="numba"))  # the squat reads t
    assert len(stages) == 1 and stages[0].calls == len(calls)
    for run in (compiled, native):
        assert run.q.shape == (options.n_samples, 3)
        np.testing.assert_allclose(run.q, numpy_run.q, rtol=0, atol=1e-12)
        assert np.ptp(run.q, axis=0).min() > 1e-4  # every joint moves
        for field in ("heat_full", "heat_steady", "friction_full", "friction_steady"):
            a, b = getattr(run, field), getattr(numpy_run, field)
            assert len(a) == 6 and (b > 0).all(), field
            np.testing.assert_allclose(a, b, rtol=1e-10, atol=0, err_msg=field)


def test_the_generator_states_are_read_off_the_half_step_grid():
    from jointlab.interop.closed_loop import _generator_at

    case = thesis_case("qdd")
    ref = case.reference
    half = 1.25e-4
    at = _generator_at(case, 1, half, 101)
    for t in (0.0, 37 * half, 37 * half + 1e-13, 100 * half):  # on the grid (MuJoCo's clock)
        k = round(t / half)
        expected = [ref.value(k * half) - ref.offset, ref.derivative(k * half)]
        # the exact grid time's (MuJoCo's clock is 1e-13 s off it: 2e-12 in the value)
        assert at(t) == pytest.approx(expected, rel=1e-15, abs=0)
    for t in (37.5 * half, 101 * half, -half):  # off it, or past its end: at t itself
        assert at(t) == pytest.approx([ref.value(t) - ref.offset, ref.derivative(t)], rel=1e-15)
    assert at(37.5 * half) != at(37 * half)


def test_runs_in_two_threads_take_turns_with_the_one_callback():
    """MuJoCo has one mjcb_control per process: two threads' runs (native and Python
    callbacks) hold it in turn and give the serial runs, instead of stepping each
    other's controller."""
    from concurrent.futures import ThreadPoolExecutor

    from jointlab.interop.closed_loop import simulate_mujoco

    cases = {"qdd": thesis_case("qdd"), "sea": thesis_case("sea")}
    runs = {
        "qdd": lambda: simulate_mujoco(cases["qdd"], SHORT),
        "sea": lambda: simulate_mujoco(cases["sea"], replace(SHORT, backend="numpy")),
    }
    serial = {name: run() for name, run in runs.items()}
    with ThreadPoolExecutor(2) as pool:
        futures = {name: pool.submit(run) for name, run in runs.items()}
        together = {name: future.result() for name, future in futures.items()}
    for name in runs:
        np.testing.assert_array_equal(together[name].q, serial[name].q)
        np.testing.assert_array_equal(together[name].heat_full, serial[name].heat_full)
    assert mujoco.get_mjcb_control() is None
