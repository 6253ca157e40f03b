"""jointlab's controllers on MuJoCo's integrator: the exported model, stepped by mj_step.

The plant is MuJoCo's (the MJCF of :func:`jointlab.interop.to_mjcf`, RK4 at a fine step);
the controller is jointlab's.  The control laws (position PD, SEA torque loop with
feed-forward, low-pass split, saturation) live only inside
:meth:`jointlab.sim.system.ClosedLoop.evaluate`, so the runner calls that method — with
MuJoCo's state written into jointlab's state vector — and reads its signals
``motor_torque`` and ``demand``.  It is evaluated with ``locked_link=True``, which skips
jointlab's own M(q) and bias (the laws read only q, q̇, θ, θ̇, the filter and the
reference); only the error-derivative SEA loop without a split needs q̈, and there the
full evaluation runs.  Where the compiled backend covers the law
(:func:`jointlab.sim.kernel.field_coverage`: the 1-DOF arm, and the leg under its
squat), the runner calls the compiled field of the same model functions instead
(:func:`jointlab.sim.kernel.field`), the same numbers (to rounding) without numpy's
dispatch on a batch of one; ``SimOptions(backend="numpy")``
keeps ``evaluate``.  There the controller is by default a native ``mjcb_control``
(:meth:`jointlab.sim.kernel.Field.native`): a C function, so that no Python runs inside
``mj_step``; it times its stages by counting them, against the pattern one probing step
finds (:func:`_stage_halves`), and the runner checks the count and MuJoCo's clock after
every output sample.  MuJoCo's state (``data.qpos``, ``data.qvel``, ``data.act``) is
gathered into jointlab's by one plan of (state entry, source, index) rows, inside the
compiled call (:meth:`jointlab.sim.kernel.Field.gather`) or in Python for ``evaluate``.

The controller is evaluated at every RK4 stage (``mjcb_control``, which MuJoCo calls
inside each stage's forward pass, with ``data.time`` at the stage), so the control is
continuous, not held over a step.  The controller's and the energy bookkeeping's own
states ride in MuJoCo's activations, integrated by the same RK4:

* the low-pass split's state: a ``filter`` actuator of time constant 1/ω_c, zero gain,
  whose control is the demand τ* (Fig. 5.3);
* the heat ∫(τ_m/K_t)² R dt and friction ∫ B ω_m² dt of each motor: ``integrator``
  actuators of zero gain whose controls are those powers (the definitions of
  :func:`jointlab.components.parts.copper_loss_power` and ``viscous_loss_power``, with
  ω_m = MuJoCo's ``actuator_velocity``, i.e. n q̇).

They exist only in the runner's copy of the model, not in the exported file.
"""

from __future__ import annotations

import contextlib
import math
import threading
import xml.etree.ElementTree as ET
from collections.abc import Iterator
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from jointlab.components.parts import copper_loss_power, viscous_loss_power
from jointlab.errors import JointlabError
from jointlab.interop.mjcf import mjcf_joints, to_mjcf
from jointlab.models.case import Case
from jointlab.models.references import Sinusoid
from jointlab.sim import kernel
from jointlab.sim.integrate import fastest_pole, linearise, substeps
from jointlab.sim.simulate import SimOptions, simulate
from jointlab.sim.system import ClosedLoop, StateName, pack

STABILITY_FACTOR = 0.5
"""Default MuJoCo step h ≤ this / ``|λ|max`` of the linearised closed loop (jointlab's RK4
uses 1.0), rounded down to a power-of-two fraction of the output step."""

SUBSTEPS_MIN = 4
"""The default MuJoCo step is also at most output step / this (a slow loop such as the DD
arm's would otherwise step once per 1-ms sample)."""


MAX_STEPS = 10_000_000
"""MuJoCo RK4 steps a run may take unless ``SimOptions.max_steps`` allows more: about
five minutes at some 30 µs a step (the appendix's five runs take 118,000 in all)."""


class MujocoRunError(JointlabError, ValueError):
    """A case or option the MuJoCo runner does not support; the message names it."""


def _mujoco():
    try:
        import mujoco
    except ImportError as error:  # pragma: no cover - the extra is part of [test]
        raise MujocoRunError(
            "the MuJoCo runner needs the 'mujoco' package: pip install 'jointlab[mujoco]'"
        ) from error
    return mujoco


@dataclass(frozen=True, eq=False)
class MujocoRun:
    """One closed-loop run on MuJoCo.

    Parameters
    ----------
    time : ndarray
        Output sample times, jointlab's grid. [s]
    q : ndarray
        Link angles at those times, shape (n_samples, n_joints). [rad]
    motor_names : tuple of str
        Motors in jointlab's order (``Case.motors``).
    heat_full, heat_steady : ndarray
        ∫(τ_m/K_t)² R dt per motor over the run and the steady window. [J]
    friction_full, friction_steady : ndarray
        ∫(B_m + B_g) ω_m² dt per motor, likewise. [J]
    timestep : float
        MuJoCo's RK4 step. [s]
    options : SimOptions
        The timing used.
    """

    time: np.ndarray
    q: np.ndarray
    motor_names: tuple[str, ...]
    heat_full: np.ndarray
    heat_steady: np.ndarray
    friction_full: np.ndarray
    friction_steady: np.ndarray
    timestep: float
    options: SimOptions


def _check(case: Case, options: SimOptions) -> None:
    if options.locked_link or options.locked_joints is not None:
        raise MujocoRunError(
            "options.locked_link / options.locked_joints: the MuJoCo runner moves every joint"
        )
    if case.disturbances is not None:
        raise MujocoRunError("case.disturbances: the MuJoCo runner takes no noise or load")
    if pack([case]).reference.n_states and not isinstance(case.reference, Sinusoid):
        raise MujocoRunError(
            f"case.reference: a {type(case.reference).__name__} with generator states "
            "that the runner cannot evaluate"
        )


def _generator(case: Case, t: np.ndarray, n_joints: int) -> np.ndarray:
    """The sinusoid's exosystem states (A sin ωt, A ω cos ωt) per joint at the times `t`
    (an array), shape (len(t), 2 n_joints) in state order (no columns for another
    reference): :meth:`Sinusoid.value` less the offset, and :meth:`Sinusoid.derivative`."""
    ref = case.reference
    t = np.asarray(t, dtype=float)
    if not isinstance(ref, Sinusoid):
        return np.zeros((t.size, 0))
    states = np.stack([ref.value(t) - ref.offset, ref.derivative(t)], axis=1)
    return np.repeat(states, n_joints, axis=1)


def _generator_at(case: Case, n_joints: int, half: float, halves: int):
    """``t -> generator states`` for the controller: read off the grid of half steps
    k · `half` (k < `halves`), computed once for the run, where t is on it (MuJoCo's RK4
    evaluates the controller at t, t + h/2 twice and t + h); else :func:`_generator` at t.
    A call of the grid's costs a fraction of the numpy calls at each time.

    MuJoCo's clock is a running sum of h, off the grid by its rounding (1.3e-13 s at
    1.6 s with h = 0.25 ms); within 1e-6 of a half step, t is on the grid, and the
    states are those at its exact time k · `half`."""
    grid = _generator(case, np.arange(halves) * half, n_joints).tolist()

    def at(t: float) -> list[float]:
        k = round(t / half)
        if 0 <= k < halves and abs(k * half - t) <= 1e-6 * half:
            return grid[k]
        return _generator(case, np.array([t]), n_joints)[0].tolist()

    return at


_CALLBACK = threading.Lock()
"""Held while a run's controller is MuJoCo's ``mjcb_control``, which is one per process."""


@contextlib.contextmanager
def _control_callback(mujoco: Any, callback: Any) -> Iterator[None]:
    """MuJoCo's ``mjcb_control`` set to `callback` (None: no controller) for the block,
    under :data:`_CALLBACK`, and the one before put back after it."""
    with _CALLBACK:
        previous = mujoco.get_mjcb_control()
        mujoco.set_mjcb_control(callback)
        try:
            yield
        finally:
            mujoco.set_mjcb_control(previous)


def _stage_halves(mujoco: Any, model: Any, timestep: float) -> list[int] | None:
    """The half steps at which ``mj_step`` calls the controller within one step (RK4: 0,
    1, 1, 2), found by one step of a fresh ``MjData`` with a callback that records
    ``data.time``; None where a call is off the grid of half steps or the step does not
    end one step later.  The native controller counts its calls against this."""
    probe = mujoco.MjData(model)
    times: list[float] = []
    with _control_callback(mujoco, lambda m, d: times.append(float(d.time))):
        mujoco.mj_step(model, probe)
    half = timestep / 2
    halves = [round(t / half) for t in times]
    on_grid = all(abs(k * half - t) <= 1e-6 * half for k, t in zip(halves, times, strict=True))
    if not times or not on_grid or abs(probe.time - timestep) > 1e-6 * half:
        return None
    return halves


def _runner_xml(case: Case, timestep: float) -> tuple[str, list[str], list[str], list[str]]:
    """The exported MJCF plus the runner's zero-gain state actuators."""
    root = ET.fromstring(to_mjcf(case, timestep=timestep))
    actuators = root.find("actuator")
    if actuators is None:  # to_mjcf always writes one
        raise MujocoRunError("the exported model has no <actuator> section")
    names = [name for name, _ in case.motors]
    split: list[str] = []
    heat: list[str] = []
    friction: list[str] = []
    for j, joint in enumerate(case.joints):
        if joint.controller.split is not None:
            name = f"jointlab_split{j + 1}"
            split.append(name)
            tau = 1.0 / joint.controller.split.cutoff_rad_s
            ET.SubElement(
                actuators,
                "general",
                name=name,
                joint=f"q{j + 1}",
                dyntype="filter",
                dynprm=repr(tau),
                gaintype="fixed",
                gainprm="0",
                biastype="none",
                ctrllimited="false",
            )
    for motor in names:
        for kind, out in (("heat", heat), ("friction", friction)):
            name = f"jointlab_{kind}_{motor}"
            out.append(name)
            ET.SubElement(
                actuators,
                "general",
                name=name,
                joint="q1",
                dyntype="integrator",
                gaintype="fixed",
                gainprm="0",
                biastype="none",
                ctrllimited="false",
            )
    return ET.tostring(root, encoding="unicode"), split, heat, friction


def _controller(law: ClosedLoop, compiled: bool, n_motors: int, sources, plan, scales):
    """The controller's law for a batch of one: ``(t, x) -> (motor torques, demand)``,
    x of shape (1, n_state), its entries of `plan` first gathered from MuJoCo's arrays
    `sources` (``x[plan[j, 0]] = scales[j] * sources[plan[j, 1]][plan[j, 2]]``). [N·m]

    The compiled field (:meth:`jointlab.sim.kernel.Field.gather`: the gather and the field
    in one compiled call) where `compiled` (the run's backend is the compiled one and
    :func:`jointlab.sim.kernel.field_coverage` covers `law`), else the same gather in
    Python and :meth:`ClosedLoop.evaluate`; the same numbers either way (to rounding).

    Parameters
    ----------
    law : ClosedLoop
        The controller's closed loop (batch of one).
    compiled : bool
        Whether the compiled field covers the law on the run's backend.
    n_motors : int
        Motors of the case.
    sources : tuple of ndarray
        MuJoCo's ``data.qpos``, ``data.qvel`` and ``data.act``.
    plan, scales : ndarray
        The gather's rows (state entry, source, index) and factors.
    """
    if compiled:
        field = kernel.field(law)
        stage = field.gather(sources, plan, scales)
        dx = np.zeros(law.n_state)
        torques = [field.signal_index("motor_torque", k) for k in range(n_motors)]
        demands = [field.signal_index("demand", j) for j in range(law.params.n_joints)]

        def fast(t: float, x: np.ndarray) -> tuple[list[float], list[float]]:
            sig = stage(t, x[0], dx)
            return [float(sig[k]) for k in torques], [float(sig[j]) for j in demands]

        return fast

    rows = list(zip(plan.tolist(), scales.tolist(), strict=True))

    def numpy(t: float, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        xs = x[0]
        for (entry, src, index), scale in rows:
            xs[entry] = scale * sources[src][index]
        _, sig = law.evaluate(t, x, signals=True)
        return sig["motor_torque"][0], sig["demand"][0]

    return numpy


def _python_callback(evaluate, x, generator, states_at, data, per_motor, splits, failure):
    """The controller as a Python ``mjcb_control``: the generator's states at
    ``data.time``, `evaluate` (:func:`_controller`), and into ``data.ctrl`` each motor's
    torque, copper-loss and viscous-loss powers and each split's demand (`splits`:
    control, joint).  An exception is kept in `failure`, raised after ``mj_step``."""
    xs = x[0]
    ctrl, speed = data.ctrl, data.actuator_velocity  # views, as the sources
    rows = [
        (int(motor), int(heat), int(friction), float(kt), float(r), float(b))
        for motor, heat, friction, kt, r, b in per_motor
    ]

    def control(m: Any, d: Any) -> None:
        try:
            t = float(d.time)
            if states_at is not None:
                for c, value in zip(generator, states_at(t), strict=True):
                    xs[c] = value
            torque, demand = evaluate(t, x)
            for k, (motor, heat, friction, kt_k, r_k, b_k) in enumerate(rows):
                ctrl[motor] = torque[k]
                ctrl[heat] = copper_loss_power(torque[k], kt_k, r_k)
                ctrl[friction] = viscous_loss_power(b_k, speed[motor])
            for a, j in splits:
                ctrl[a] = demand[j]
        except BaseException as error:  # surfaced after mj_step returns
            failure.append(error)

    return control


def _check_stage(stage: Any, per_step: int, steps: int, data: Any, timestep: float) -> None:
    """That the native controller ran `per_step` stages in each of MuJoCo's `steps` steps
    so far, within its grid, and that MuJoCo's clock is where they put it; else a
    MujocoRunError (its stage times would be wrong)."""
    clock_off = abs(float(data.time) - steps * timestep) > 1e-6 * timestep
    if stage.overrun or stage.calls != per_step * steps or clock_off:
        raise MujocoRunError(
            f"the native controller ran {stage.calls} stages in {steps} MuJoCo steps "
            f"(t = {float(data.time):.9g} s), not {per_step} per step of {timestep:g} s; "
            "run with native=False"
        )


def mujoco_timestep(case: Case, options: SimOptions, factor: float = STABILITY_FACTOR) -> float:
    """RK4 step for MuJoCo: output step / 2^k with h ≤ factor / ``|λ|max`` (jointlab's rule)
    and h ≤ output step / :data:`SUBSTEPS_MIN`.

    Parameters
    ----------
    case : Case
    options : SimOptions
    factor : float
        h ``|λ|max`` bound. [-]
    """
    system = ClosedLoop(pack([case]), options.demand)
    linear = linearise(system, system.initial_state(options.initial_angle))
    cap = options.output_step / SUBSTEPS_MIN
    if options.max_step is not None:
        cap = min(cap, options.max_step)
    n = int(substeps(fastest_pole(linear), options.output_step, factor, cap)[0])
    return options.output_step / n


def simulate_mujoco(
    case: Case,
    options: SimOptions | None = None,
    *,
    timestep: float | None = None,
    stability_factor: float = STABILITY_FACTOR,
    native: bool | None = None,
) -> MujocoRun:
    """Run `case`'s controllers on its exported MJCF with ``mujoco.mj_step`` (RK4).

    Parameters
    ----------
    case : Case
        An arm or leg case without disturbances; position, torque or zero demand.
    options : SimOptions, optional
        Duration, steady window, output step, initial angle; jointlab's defaults.  Its
        ``backend`` picks the controller's evaluation (the compiled field where covered,
        or :meth:`ClosedLoop.evaluate`; the same run either way).
    timestep : float, optional
        MuJoCo's step; it must divide the output step.  Default :func:`mujoco_timestep`.
        [s]
    stability_factor : float
        h ``|λ|max`` bound of the default step (:func:`mujoco_timestep`). [-]
    native : bool, optional
        The controller as a native ``mjcb_control`` (:meth:`jointlab.sim.kernel.Field.
        native`: no Python runs in MuJoCo's step) or a Python callback.  By default
        native where the compiled field covers the law and one probing step shows
        MuJoCo calling the controller on the grid of half steps; True requires it.

    Returns
    -------
    MujocoRun

    Raises
    ------
    MujocoRunError
        Where the case or an option is not supported, the run would take more MuJoCo
        steps than :data:`MAX_STEPS` (or ``options.max_steps``, where given), `native`
        is True and cannot be had, the run diverges, or the native controller's calls do
        not keep step with MuJoCo's (the message says how).
    """
    mujoco = _mujoco()
    options = options or SimOptions()
    _check(case, options)
    if timestep is None:
        timestep = mujoco_timestep(case, options, stability_factor)
    nsub = int(round(options.output_step / timestep))
    if not (timestep > 0 and nsub >= 1 and math.isclose(nsub * timestep, options.output_step)):
        raise MujocoRunError(
            f"timestep must divide options.output_step ({options.output_step}), got {timestep!r}"
        )
    steps = nsub * (options.n_samples - 1)
    limit = MAX_STEPS if options.max_steps is None else options.max_steps
    if steps > limit:
        raise MujocoRunError(
            f"this MuJoCo run would take {steps:.3g} RK4 steps of {timestep:.3g} s "
            f"({options.duration:g} s), over the limit of {limit:.3g} (about 30 µs each): "
            "the closed loop is that stiff, or the timestep that small. Pass a larger "
            f"timestep, or allow it with SimOptions(max_steps={steps})"
        )
    xml, split_names, heat_names, friction_names = _runner_xml(case, timestep)
    with _control_callback(mujoco, None):  # compiling runs MuJoCo's forward pass: no controller
        model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)

    params = pack([case])
    full = ClosedLoop(params, options.demand)
    error_form = params.torque_derivative == "error"
    uses_accel = error_form and params.cutoff is None and options.demand == "position"
    law = full if uses_accel else ClosedLoop(params, options.demand, locked_link=True)
    s = law.slices
    nj = case.robot.n_joints
    joints = mjcf_joints(case.robot, [j.actuator for j in case.joints])

    def joint_adr(name: str) -> tuple[int, int]:
        jid = model.joint(name).id
        return int(model.jnt_qposadr[jid]), int(model.jnt_dofadr[jid])

    link = [joint_adr(j.name) for j in joints]
    link_q = np.array([a for a, _ in link])
    link_v = np.array([b for _, b in link])
    rotors = [joint_adr(f"{j.elastic[0]}_rotor") for j in joints if j.elastic is not None]
    rotor_q = np.array([a for a, _ in rotors], dtype=int)
    rotor_v = np.array([b for _, b in rotors], dtype=int)
    rotor_ratio = np.array([j.elastic[1] for j in joints if j.elastic is not None])

    def ids(names):
        return np.array([model.actuator(n).id for n in names], dtype=int)

    motors = ids([name for name, _ in case.motors])
    split_ids = ids(split_names)
    split_act = model.actuator_actadr[split_ids] if len(split_ids) else np.zeros(0, int)
    heat_ids, friction_ids = ids(heat_names), ids(friction_names)
    heat_act, friction_act = model.actuator_actadr[heat_ids], model.actuator_actadr[friction_ids]
    drives = [d for _, d in case.motors]
    kt = np.array([d.motor.torque_constant for d in drives])
    resistance = np.array([d.motor.winding_resistance for d in drives])
    damping = np.array([d.damping for d in drives])

    x0 = full.initial_state(options.initial_angle)
    data.qpos[link_q] = x0[0, full.slices[StateName.Q]]
    if len(rotors):
        data.qpos[rotor_q] = x0[0, full.slices[StateName.THETA]] / rotor_ratio
    x = np.zeros((1, law.n_state))
    failure: list[BaseException] = []

    def cols(name: StateName) -> list[int]:
        return list(range(s[name].start, s[name].stop))

    # MuJoCo's state into jointlab's: (state entry, source, index) and a factor, from
    # the arrays data.qpos (0), data.qvel (1) and data.act (2), views of MjData's memory
    # that stay in place while `data` lives
    plan: list[tuple[int, int, int]] = []
    scales: list[float] = []
    for name, source, where, factor in (
        (StateName.Q, 0, link_q, np.ones(len(link_q))),
        (StateName.V, 1, link_v, np.ones(len(link_v))),
        (StateName.THETA, 0, rotor_q, rotor_ratio),
        (StateName.OMEGA, 1, rotor_v, rotor_ratio),
        (StateName.SPLIT, 2, split_act, np.ones(len(split_act))),
    ):
        for c, a, n in zip(cols(name), where.tolist(), factor.tolist(), strict=True):
            plan.append((c, source, a))
            scales.append(n)
    sources = (data.qpos, data.qvel, data.act)
    plan_array = np.array(plan, dtype=np.int64).reshape(-1, 3)
    scale_array = np.array(scales, dtype=float)
    generator = cols(StateName.GENERATOR)
    halves = 2 * nsub * (options.n_samples - 1) + 1
    split_joints = [j for j, joint in enumerate(case.joints) if joint.controller.split is not None]
    covered = kernel.resolve(options.backend) == kernel.COMPILED
    covered = covered and kernel.field_coverage(law) is None
    stage_halves = (
        _stage_halves(mujoco, model, timestep) if covered and native is not False else None
    )
    if native and stage_halves is None:
        why = "no compiled field covers this law" if not covered else "MuJoCo's calls are off grid"
        raise MujocoRunError(f"native=True: {why} (SimOptions.backend={options.backend!r})")
    if stage_halves is not None:
        grid = _generator(case, np.arange(halves) * (timestep / 2), nj)
        stage = kernel.field(law).native(
            sources,
            plan_array,
            scale_array,
            control=data.ctrl,
            velocity=data.actuator_velocity,
            motors=np.column_stack([motors, heat_ids, friction_ids, motors]),
            losses=np.column_stack([kt, resistance, damping]),
            splits=np.column_stack([split_ids, split_joints]).reshape(-1, 2),
            generator=np.array(generator, dtype=np.int64),
            grid=grid,
            half=timestep / 2,
            offsets=np.array(stage_halves),
            per_step=2,
        )
        callback: Any = stage.callback
    else:
        stage = None
        callback = _python_callback(
            _controller(law, covered, len(drives), sources, plan_array, scale_array),
            x,
            generator,
            _generator_at(case, nj, timestep / 2, halves) if generator else None,
            data,
            list(zip(motors, heat_ids, friction_ids, kt, resistance, damping, strict=True)),
            list(zip(split_ids.tolist(), split_joints, strict=True)),
            failure,
        )

    q = np.zeros((options.n_samples, nj))
    steady_heat = steady_friction = np.zeros(len(drives))
    # the initial forward pass without a controller (mj_forward calls any mjcb_control
    # set, and this run's only from its first step on)
    with _control_callback(mujoco, None):
        mujoco.mj_forward(model, data)
        mujoco.set_mjcb_control(callback)
        for i in range(options.n_samples):
            if i > 0:
                mujoco.mj_step(model, data, nstep=nsub)
                if failure:
                    raise failure[0]
                if stage is not None:
                    _check_stage(stage, len(stage_halves or ()), i * nsub, data, timestep)
            q[i] = data.qpos[link_q]
            if not np.isfinite(q[i]).all():
                at = f"t = {i * options.output_step:g} s"
                raise MujocoRunError(f"MuJoCo run diverged at {at}")
            if i == options.steady_index:
                steady_heat = data.act[heat_act].copy()
                steady_friction = data.act[friction_act].copy()
    heat, friction = data.act[heat_act].copy(), data.act[friction_act].copy()
    return MujocoRun(
        time=np.arange(options.n_samples) * options.output_step,
        q=q,
        motor_names=tuple(name for name, _ in case.motors),
        heat_full=heat,
        heat_steady=heat - steady_heat,
        friction_full=friction,
        friction_steady=friction - steady_friction,
        timestep=timestep,
        options=options,
    )


def _relative(a: np.ndarray, b: np.ndarray) -> float:
    """Largest ``|a − b| / |b|`` over motors. [-]"""
    return float(np.max(np.abs(a - b) / np.maximum(np.abs(b), 1e-300)))


def cross_check(
    case: Case,
    options: SimOptions | None = None,
    *,
    label: str = "",
    timestep: float | None = None,
    stability_factor: float = STABILITY_FACTOR,
    native: bool | None = None,
) -> dict[str, Any]:
    """Run `case` on MuJoCo and on jointlab's :func:`simulate`; one row of figures.

    Parameters
    ----------
    case : Case
    options : SimOptions, optional
        Shared timing (jointlab's integrator choice stays its own, ``method="auto"``).
    label : str
        The row's name.
    timestep : float, optional
        MuJoCo's RK4 step. [s]
    stability_factor : float
        h ``|λ|max`` bound of the default step. [-]
    native : bool, optional
        MuJoCo's controller callback (:func:`simulate_mujoco`).

    Returns
    -------
    dict
        Steady-window heat and friction of both (summed over motors) and the largest
        relative difference per motor, the RMS and largest link-angle difference over the
        run, and the two integrators' steps.
    """
    options = replace(options or SimOptions(), record=True)
    ours = simulate(case, options)
    if ours.status[0] != "ok":
        raise MujocoRunError(f"jointlab's simulation failed: {ours.message[0]}")
    run = simulate_mujoco(
        case, options, timestep=timestep, stability_factor=stability_factor, native=native
    )
    heat, friction = ours.heat("steady")[0], ours.friction("steady")[0]
    diff = run.q - ours.series[StateName.Q][0]
    return {
        "design": label or "+".join(sorted({j.actuator.kind for j in case.joints})),
        "motors": ", ".join(run.motor_names),
        "window_s": f"{options.steady_index * options.output_step:g}–{options.duration:g}",
        "heat_jointlab_J": float(heat.sum()),
        "heat_mujoco_J": float(run.heat_steady.sum()),
        "heat_rel_diff": _relative(run.heat_steady, heat),
        "friction_jointlab_J": float(friction.sum()),
        "friction_mujoco_J": float(run.friction_steady.sum()),
        "friction_rel_diff": _relative(run.friction_steady, friction),
        "rms_q_diff_rad": float(np.sqrt(np.mean(diff**2))),
        "max_q_diff_rad": float(np.max(np.abs(diff))),
        "mujoco_step_s": run.timestep,
        "jointlab_integrator": f"{ours.method[0]}, {int(ours.substeps[0])} step(s) per sample",
    }
