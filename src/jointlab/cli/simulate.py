"""``jointlab simulate arm|leg``: one actuator design on the 1-DOF arm or the 3-DOF leg."""

from __future__ import annotations

import argparse
import dataclasses
from typing import Any

from jointlab.cli.design_options import (
    check_design_flags,
    check_flag_ids,
    design_file,
    design_spec,
)
from jointlab.cli.options import (
    ACTUATORS,
    SPEEDS,
    add_arm_options,
    add_budget_option,
    add_task_options,
    arm_catalog,
    arm_robot,
    check_task,
    duty_cycle,
    float_list,
    path,
    physics,
    robot_file,
    runs,
    task_settings,
    with_illustrative,
)
from jointlab.cli.output import emit
from jointlab.constants import ENERGY_MODELS, LEG_KINDS
from jointlab.design.duty import combine_summaries
from jointlab.design.leg import leg_summary, leg_trajectory, simulate_leg
from jointlab.models.design_file import DesignSpec, design_case, design_position
from jointlab.plotting import plot_leg
from jointlab.sim.simulate import simulate
from jointlab.thesis.leg import leg_case, squat_profile
from jointlab.thesis.numbers import THESIS_TABLE_6_2


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``simulate arm`` and ``simulate leg``."""
    sim = commands.add_parser("simulate", help="simulate a robot with one actuator design")
    robots = sim.add_subparsers(dest="robot", required=True)
    arm = robots.add_parser("arm", help="the 1-DOF arm of thesis Ch. 5")
    arm.add_argument(
        "--actuator", choices=ACTUATORS, help="joint actuator (or the type of --design)"
    )
    add_arm_options(arm)
    arm.add_argument(
        "--save-trajectory", type=path, metavar="FILE", help="write the time series as CSV"
    )
    arm.add_argument("--plot", type=path, metavar="FILE", help="write a PNG figure")

    leg = robots.add_parser("leg", help="the 3-DOF squatting leg of thesis Ch. 6")
    leg.add_argument("--actuator", choices=LEG_KINDS, required=True)
    leg.add_argument(
        "--speed",
        choices=SPEEDS,
        default="all",
        help="the three-speed squat (13.5 s) or one speed's 4.5-s cycle",
    )
    leg.add_argument(
        "--cutoffs", default="1,1,3", help="low-pass cutoffs of ankle, knee, hip (redundant) [Hz]"
    )
    leg.add_argument("--saturate", action="store_true", help="clip motor torques at stall")
    leg.add_argument(
        "--model",
        choices=ENERGY_MODELS,
        default="consistent",
        help="leg dynamics: physically consistent, or Appendix A's energies",
    )
    leg.add_argument("--plot", type=path, metavar="FILE", help="write a PNG figure")
    leg.add_argument(
        "--save-trajectory",
        type=path,
        metavar="FILE",
        help="CSV: t, q1..3, dq1..3, ddq1..3, tau1..3, motor torques and speeds",
    )
    add_task_options(leg, "chain")
    add_budget_option(leg)
    leg.add_argument("--json", action="store_true")
    sim.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Run ``simulate arm`` or ``simulate leg``."""
    return run_arm(args) if args.robot == "arm" else run_leg(args)


def arm_design(args: argparse.Namespace, catalog) -> DesignSpec:
    """The design of ``simulate arm``: --actuator and/or --design, then the part flags."""
    file = design_file(args)
    if args.actuator is None and file is None:
        raise ValueError("simulate arm needs --actuator KIND or --design FILE")
    if args.actuator is not None and file is not None and file.actuator != args.actuator:
        raise ValueError(
            f"--actuator {args.actuator}, but --design {args.design} is a {file.actuator} "
            "design: leave out --actuator or make them agree"
        )
    spec = design_spec(args, args.actuator, file)
    check_design_flags(args, spec.actuator)
    check_flag_ids(args, catalog)
    return spec


def run_arm(args: argparse.Namespace) -> int:
    """Simulate the arm with one actuator; exit 1 if the run diverged or is infeasible."""
    catalog = with_illustrative(args, arm_catalog(args))
    arm = arm_robot(args)
    spec = arm_design(args, catalog)
    args.actuator = spec.actuator
    args.cutoff, args.torque_alpha = spec.cutoff_hz, spec.torque_alpha
    args.position_alpha, args.torque_derivative = spec.position_alpha, spec.torque_derivative
    todo = runs(args, "simulate arm", torque=True)
    position = design_position(spec, dataclasses.replace(arm, load_mass=0.0), catalog)
    results = []
    for run_ in todo:
        case = design_case(
            spec,
            catalog,
            robot=arm,
            reference=run_.reference,
            position=position,
            saturate=args.saturate,
            physics=physics(args),
        )
        results.append(simulate(case, run_.options)[0])
    parts = [{"mass_kg": case.joints[0].actuator.mass, **r.to_dict()} for r in results]
    if len(parts) == 1:
        combined = parts[0]
    else:
        combined = combine_summaries([r.weight for r in todo], parts)
    summary = {
        "actuator": spec.actuator,
        "settings": {
            "freq_Hz": args.freq,
            "amplitude_rad": args.amplitude,
            "duration_s": todo[0].options.duration,
            "steady_from_s": args.steady_from,
            "cutoff_Hz": spec.cutoff_hz,
            "load_kg": arm.load_mass,
            "load_model": arm.load_model.replace("_", "-"),
            "saturate": args.saturate,
            "position_kp": position.kp,
            "position_kd": position.kd,
            **task_settings(args, todo),
            "parts": {t: dict(p) for t, p in spec.parts.items()},
            "position_alpha": spec.position_alpha,
            "torque_alpha": spec.torque_alpha,
            "torque_derivative": spec.torque_derivative,
        },
        **combined,
    }
    if args.task:
        summary["tasks"] = [
            {"task": r.label, "weight": r.weight, **p} for r, p in zip(todo, parts, strict=True)
        ]
    notes = [n for r in results for n in r.notes]
    emit(
        args,
        summary,
        lambda: "\n".join([format_arm(summary), *(f"note: {n}" for n in dict.fromkeys(notes))]),
        to_paths={"save_trajectory": results[0].to_pandas, "plot": results[0].plot},
    )
    return 0 if summary["status"] == "ok" else 1


def _fmt(value: float | None, spec: str = ".4g") -> str:
    return "n/a" if value is None else format(value, spec)


def format_arm(s: dict[str, Any]) -> str:
    """The readable summary of ``simulate arm``."""
    st = s["settings"]
    motion = (
        f"{st['freq_Hz']:g} Hz, {st['amplitude_rad']:.4g} rad"
        if not st.get("tasks")
        else "task "
        + ", ".join(f"{t} ({w:.3g})" for t, w in zip(st["tasks"], st["task_weights"], strict=True))
    )
    parts = "; ".join(
        f"{table}: " + " + ".join(ids.values()) for table, ids in st.get("parts", {}).items()
    )
    lines = [
        f"1-DOF arm, actuator {s['actuator']} ({s['mass_kg']:.3f} kg; {parts}): "
        f"{motion}, {st['duration_s']:g} s, load {st['load_kg']:g} kg",
        f"status: {s['status']}" + (f" ({s['message']})" if s["message"] else ""),
        f"RMS error: {_fmt(s['rms_error_rad'])} rad (steady {_fmt(s['rms_error_steady_rad'])}),"
        f" phase lag {_fmt(None if s['phase_lag_s'] is None else 1e3 * s['phase_lag_s'])} ms",
        "",
        f"{'window':<22}{'heat [J]':>12}{'friction [J]':>14}{'total [J]':>12}",
    ]
    t0, t1 = s["energy"]["steady_window_s"]
    for key, label in (("full", f"full [0, {t1:g}] s"), ("steady", f"steady [{t0:g}, {t1:g}] s")):
        e = s["energy"][key]
        lines.append(
            f"{label:<22}{_fmt(e['heat_J'], '.2f'):>12}"
            f"{_fmt(e['friction_J'], '.2f'):>14}{_fmt(e['total_J'], '.2f'):>12}"
        )
    lines += [
        "",
        f"{'motor':<8}{'heat [J]':>10}{'friction [J]':>14}{'peak τ / stall [N·m]':>22}"
        f"{'peak ω / no-load [rad/s]':>26}  feasible",
    ]
    for m in s["motors"]:
        torque = f"{_fmt(m['peak_torque_Nm'], '.3f')} / {m['stall_torque_Nm']:.3f}"
        speed = f"{_fmt(m['peak_speed_rad_s'], '.1f')} / {m['no_load_speed_rad_s']:.1f}"
        lines.append(
            f"{m['name']:<8}{_fmt(m['heat_J'], '.2f'):>10}{_fmt(m['friction_J'], '.2f'):>14}"
            f"{torque:>22}{speed:>26}  {'yes' if m['feasible'] else 'NO'}"
        )
    return "\n".join(lines)


def leg_runs(args: argparse.Namespace, command: str) -> list[tuple[str, Any, float]]:
    """(label, profile, weight) of ``--speed`` or of each --task (columns q1..q3)."""
    duty = duty_cycle(args)
    if duty is None:
        return [(f"squat {args.speed}", squat_profile(args.speed), 1.0)]
    for task in duty.tasks:
        check_task(task, 3, False, command)
    return [(t.source, t, w) for t, w in zip(duty.tasks, duty.weights or (), strict=True)]


def leg_robot(args: argparse.Namespace, case: Any) -> Any:
    """`case` on the chain of --robot (three links; the thesis's gains kept)."""
    chain = robot_file(args, "chain")
    if chain is None:
        return case
    if chain.n_joints != 3:
        raise ValueError(
            f"--robot {args.robot_file}: {chain.n_joints} link(s); the leg needs 3 "
            "(ankle, knee, hip)"
        )
    return dataclasses.replace(case, robot=chain)


def run_leg(args: argparse.Namespace) -> int:
    """Simulate the leg with DD or redundant joints; exit 1 if the run diverged."""
    cutoffs = float_list(args.cutoffs, "--cutoffs")
    if len(cutoffs) != 3:
        raise ValueError(f"--cutoffs takes 3 values (ankle, knee, hip), got {args.cutoffs!r}")
    todo = leg_runs(args, "simulate leg")
    cases, results = [], []
    for _, profile, _ in todo:
        case = leg_case(
            args.actuator,
            profile=profile,
            cutoffs=cutoffs,
            saturate=args.saturate,
            energy_model=args.model,
        )
        case = leg_robot(args, case)
        cases.append(case)
        results.append(simulate_leg(case))
    case, result = cases[0], results[0]
    parts = [leg_summary(r).to_dict() for r in results]
    if len(parts) == 1:
        combined = parts[0]
    else:
        combined = combine_summaries([w for _, _, w in todo], parts)
    summary = {
        "actuator": args.actuator,
        "speed": args.speed,
        "energy_model": args.model,
        "cutoffs_Hz": cutoffs,
        "gains": [
            {"kp": j.controller.position.kp, "kd": j.controller.position.kd} for j in case.joints
        ],
        **combined,
    }
    if args.task or args.robot_file:
        summary["settings"] = task_settings(args, [])
        if args.task:
            summary["settings"]["task_weights"] = [w for _, _, w in todo]
            summary["settings"]["task_durations_s"] = [p.duration for _, p, _ in todo]
            summary["tasks"] = [
                {"task": label, "weight": w, **p}
                for (label, _, w), p in zip(todo, parts, strict=True)
            ]
    elif args.speed == "all":
        summary["thesis_total_J"] = THESIS_TABLE_6_2[args.actuator]["total_J"]
    emit(
        args,
        summary,
        lambda: format_leg(summary),
        to_paths={
            "save_trajectory": lambda: leg_trajectory(result),
            "plot": lambda: plot_leg(result[0]),
        },
    )
    return 0 if all(r.status[0] == "ok" for r in results) else 1


def format_leg(s: dict[str, Any]) -> str:
    """The readable summary of ``simulate leg``."""
    lines = [
        f"3-DOF leg, {s['actuator']} joints, squat speed {s['speed']}, "
        f"{s['duration_s']:g} s: status {s['status']}",
        f"{'joint':<7}{'heat [J]':>12}{'friction [J]':>14}{'RMS error [rad]':>17}  feasible",
    ]
    for j in s["joints"]:
        lines.append(
            f"{j['joint']:<7}{j['heat_J']:>12.2f}{j['friction_J']:>14.4f}"
            f"{j['rms_error_rad']:>17.4f}  {'yes' if j['feasible'] else 'NO'}"
        )
    e = s["energy"]
    lines.append(
        f"total: heat {e['heat_J']:.2f} J, friction {e['friction_J']:.3f} J, "
        f"loss {e['total_J']:.2f} J"
    )
    return "\n".join(lines)
