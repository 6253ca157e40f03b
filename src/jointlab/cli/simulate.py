"""``jointlab simulate arm|leg``: one actuator design on the 1-DOF arm or the 3-DOF leg."""

from __future__ import annotations

import argparse
import dataclasses
from typing import Any

from jointlab.cli.options import (
    ACTUATORS,
    SPEEDS,
    add_arm_options,
    add_budget_option,
    arm_setup,
    float_list,
    path,
    physics,
)
from jointlab.cli.output import emit
from jointlab.constants import ENERGY_MODELS, LEG_KINDS
from jointlab.design.leg import leg_summary, leg_trajectory, simulate_leg
from jointlab.plotting import plot_leg
from jointlab.sim.simulate import simulate
from jointlab.thesis.designs import thesis_case
from jointlab.thesis.leg import leg_case, squat_profile
from jointlab.thesis.numbers import THESIS_TABLE_6_2


def add_parser(commands: argparse._SubParsersAction) -> None:
    """Add ``simulate arm`` and ``simulate leg``."""
    sim = commands.add_parser("simulate", help="simulate a robot with one actuator design")
    robots = sim.add_subparsers(dest="robot", required=True)
    arm = robots.add_parser("arm", help="the 1-DOF arm of thesis Ch. 5")
    arm.add_argument("--actuator", choices=ACTUATORS, required=True, help="joint actuator")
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
    add_budget_option(leg)
    leg.add_argument("--json", action="store_true")
    sim.set_defaults(handler=run)


def run(args: argparse.Namespace) -> int:
    """Run ``simulate arm`` or ``simulate leg``."""
    return run_arm(args) if args.robot == "arm" else run_leg(args)


def run_arm(args: argparse.Namespace) -> int:
    """Simulate the arm with one actuator; exit 1 if the run diverged or is infeasible."""
    catalog, arm, reference, position, options = arm_setup(args)
    case = thesis_case(
        args.actuator,
        arm=arm,
        reference=reference,
        cutoff_hz=args.cutoff,
        saturate=args.saturate,
        torque_alpha=args.torque_alpha,
        derivative=args.torque_derivative,
        position=position,
        catalog=catalog,
    )
    case = dataclasses.replace(case, physics=physics(args))
    result = simulate(case, options)[0]
    summary = {
        "actuator": args.actuator,
        "settings": {
            "freq_Hz": args.freq,
            "amplitude_rad": args.amplitude,
            "duration_s": args.duration,
            "steady_from_s": args.steady_from,
            "cutoff_Hz": args.cutoff,
            "load_kg": args.load,
            "load_model": args.load_model,
            "saturate": args.saturate,
            "position_kp": position.kp,
            "position_kd": position.kd,
        },
        "mass_kg": case.joints[0].actuator.mass,
        **result.to_dict(),
    }
    emit(
        args,
        summary,
        lambda: "\n".join([format_arm(summary), *(f"note: {n}" for n in result.notes)]),
        to_paths={"save_trajectory": result.to_pandas, "plot": result.plot},
    )
    return 0 if result.status == "ok" else 1


def _fmt(value: float | None, spec: str = ".4g") -> str:
    return "n/a" if value is None else format(value, spec)


def format_arm(s: dict[str, Any]) -> str:
    """The readable summary of ``simulate arm``."""
    st = s["settings"]
    lines = [
        f"1-DOF arm, actuator {s['actuator']} ({s['mass_kg']:.3f} kg): "
        f"{st['freq_Hz']:g} Hz, {st['amplitude_rad']:.4g} rad, {st['duration_s']:g} s, "
        f"load {st['load_kg']:g} kg",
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


def run_leg(args: argparse.Namespace) -> int:
    """Simulate the leg with DD or redundant joints; exit 1 if the run diverged."""
    cutoffs = float_list(args.cutoffs, "--cutoffs")
    if len(cutoffs) != 3:
        raise ValueError(f"--cutoffs takes 3 values (ankle, knee, hip), got {args.cutoffs!r}")
    case = leg_case(
        args.actuator,
        profile=squat_profile(args.speed),
        cutoffs=cutoffs,
        saturate=args.saturate,
        energy_model=args.model,
    )
    result = simulate_leg(case)
    summary = {
        "actuator": args.actuator,
        "speed": args.speed,
        "energy_model": args.model,
        "cutoffs_Hz": cutoffs,
        "gains": [
            {"kp": j.controller.position.kp, "kd": j.controller.position.kd} for j in case.joints
        ],
        **leg_summary(result).to_dict(),
    }
    if args.speed == "all":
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
    return 0 if result.status[0] == "ok" else 1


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
