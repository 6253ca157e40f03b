"""Command-line interface: a thin command table over the library (no physics here)."""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path

from ._catalog import Catalog, load_catalog, thesis_catalog
from ._errors import JointlabError
from ._experiments import compare_arm
from ._io import atomic_write_text
from ._references import Sinusoid
from ._robots import Arm
from ._simulate import SimOptions, simulate
from ._thesis import CUTOFF_HZ, POSITION_ALPHA, TORQUE_ALPHA, thesis_case, thesis_position_pd

ACTUATORS = ("dd", "qdd", "sea", "redundant")


def _positive(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return value


def _non_negative(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return value


def _finite(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def _add_arm_options(p: argparse.ArgumentParser) -> None:
    d = Arm()
    p.add_argument("--freq", type=_non_negative, default=2.0, help="reference frequency [Hz]")
    p.add_argument("--amplitude", type=_finite, default=math.pi / 2, help="amplitude [rad]")
    p.add_argument("--duration", type=_positive, default=5.0, help="simulated time [s]")
    p.add_argument(
        "--steady-from", type=_non_negative, default=0.5, help="start of the steady window [s]"
    )
    p.add_argument(
        "--cutoff",
        type=_positive,
        default=CUTOFF_HZ,
        help="low-pass cutoff of the redundant joint [Hz]",
    )
    p.add_argument(
        "--load", type=_non_negative, default=0.0, help="point mass at the link tip [kg]"
    )
    p.add_argument("--link-mass", type=_positive, default=d.link_mass, help="[kg]")
    p.add_argument(
        "--link-inertia", type=_positive, default=d.link_inertia, help="about the joint [kg·m²]"
    )
    p.add_argument(
        "--com", type=_non_negative, default=d.com_distance, help="joint to centre of mass [m]"
    )
    p.add_argument("--length", type=_positive, default=d.length, help="link length [m]")
    p.add_argument(
        "--position-alpha",
        type=_positive,
        default=POSITION_ALPHA,
        help="α of the position loop (gains by pole placement on the DD arm)",
    )
    p.add_argument(
        "--torque-alpha", type=_positive, default=TORQUE_ALPHA, help="α of the SEA torque loop"
    )
    p.add_argument(
        "--torque-derivative",
        choices=("measured", "error"),
        default="measured",
        help="SEA loop derivative on the measured torque or on the error",
    )
    p.add_argument("--saturate", action="store_true", help="clip motor torques at stall")
    p.add_argument("--motors", type=Path, help="motor catalogue CSV (default: built-in)")
    p.add_argument("--gearheads", type=Path, help="gearhead catalogue CSV")
    p.add_argument("--springs", type=Path, help="spring catalogue CSV")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def _catalog(args):
    if not (args.motors or args.gearheads or args.springs):
        return thesis_catalog()
    base = thesis_catalog()
    user = load_catalog(args.motors, args.gearheads, args.springs)
    return Catalog(
        user.motors or base.motors, user.gearheads or base.gearheads, user.springs or base.springs
    )


def _arm_setup(args):
    """Catalogue, arm, reference, position gains and options from the shared options."""
    if args.steady_from >= args.duration:
        raise ValueError(
            f"--steady-from ({args.steady_from}) must be below --duration ({args.duration})"
        )
    catalog = _catalog(args)
    link = dict(
        link_mass=args.link_mass,
        link_inertia=args.link_inertia,
        com_distance=args.com,
        length=args.length,
    )
    arm = Arm(**link, load_mass=args.load)
    # position gains: pole placement on the DD arm without the load (Sec. 3.1, Table 5.1)
    position = thesis_position_pd(Arm(**link), catalog, alpha=args.position_alpha)
    options = SimOptions(duration=args.duration, steady_from=args.steady_from)
    return catalog, arm, Sinusoid(args.amplitude, args.freq), position, options


def _simulate_arm(args) -> int:
    catalog, arm, reference, position, options = _arm_setup(args)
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
    result = simulate(case, options)[0]
    if args.save_trajectory:
        atomic_write_text(args.save_trajectory, result.to_pandas().to_csv(index=False))
    if args.plot:
        from .plotting import save_figure

        save_figure(result.plot(), args.plot)
    summary = {
        "actuator": args.actuator,
        "settings": {
            "freq_Hz": args.freq,
            "amplitude_rad": args.amplitude,
            "duration_s": args.duration,
            "steady_from_s": args.steady_from,
            "cutoff_Hz": args.cutoff,
            "load_kg": args.load,
            "saturate": args.saturate,
            "position_kp": position.kp,
            "position_kd": position.kd,
        },
        "mass_kg": case.joints[0].actuator.mass,
        **result.to_dict(),
    }
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(_format_arm(summary))
    return 0 if result.status == "ok" else 1


def _compare_arm(args) -> int:
    catalog, arm, reference, position, options = _arm_setup(args)
    table, _ = compare_arm(
        arm=arm,
        reference=reference,
        cutoff_hz=args.cutoff,
        saturate=args.saturate,
        options=options,
        catalog=catalog,
        position=position,
        torque_alpha=args.torque_alpha,
        derivative=args.torque_derivative,
    )
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out / "arm_comparison.csv", table.to_csv(index=False))
        atomic_write_text(args.out / "arm_comparison.json", table.to_json(orient="records"))
    if args.json:
        print(table.to_json(orient="records", indent=2))
    else:
        window = f"[{args.steady_from:g}, {args.duration:g}] s"
        print(f"1-DOF arm: DD, QDD, SEA, QDD+SEA; energies over the steady window {window}")
        print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    return 0 if (table["status"] == "ok").all() else 1


def _fmt(value, spec=".4g") -> str:
    return "n/a" if value is None else format(value, spec)


def _format_arm(s: dict) -> str:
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


def _catalog_command(args) -> int:
    catalog = _catalog(args)
    if args.table:
        catalog = catalog.from_table(args.table)
    rows = {
        "motors": [
            vars(m)
            | {"torque_constant": m.torque_constant, "winding_resistance": m.winding_resistance}
            for m in catalog.motors
        ],
        "gearheads": [vars(g) for g in catalog.gearheads],
        "springs": [vars(s) for s in catalog.springs],
    }
    if args.json:
        print(json.dumps(rows, indent=2, default=lambda v: None))
        return 0
    for part, items in rows.items():
        print(f"{part} ({len(items)})")
        for item in items:
            print(f"  {item['id']:<10} {item['name']:<34} {item['source']}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``jointlab`` command."""
    parser = argparse.ArgumentParser(
        prog="jointlab",
        description="Design, size and control robot joints (DD, QDD, SEA, QDD+SEA).",
    )
    commands = parser.add_subparsers(dest="command", required=True)

    sim = commands.add_parser("simulate", help="simulate a robot with one actuator design")
    robots = sim.add_subparsers(dest="robot", required=True)
    arm = robots.add_parser("arm", help="the 1-DOF arm of thesis Ch. 5")
    arm.add_argument("--actuator", choices=ACTUATORS, required=True, help="joint actuator")
    _add_arm_options(arm)
    arm.add_argument(
        "--save-trajectory", type=Path, metavar="FILE", help="write the time series as CSV"
    )
    arm.add_argument("--plot", type=Path, metavar="FILE", help="write a PNG figure")
    arm.set_defaults(handler=_simulate_arm)

    compare = commands.add_parser("compare", help="compare DD, QDD, SEA and QDD+SEA")
    compare_robots = compare.add_subparsers(dest="robot", required=True)
    carm = compare_robots.add_parser("arm", help="Tables 5.2 and 5.3 on the 1-DOF arm")
    _add_arm_options(carm)
    carm.add_argument("--out", type=Path, metavar="DIR", help="write the table as CSV and JSON")
    carm.set_defaults(handler=_compare_arm)

    cat = commands.add_parser("catalog", help="list a component catalogue")
    cat.add_argument("--table", help="only the components of one thesis table, e.g. 4.1")
    cat.add_argument("--motors", type=Path)
    cat.add_argument("--gearheads", type=Path)
    cat.add_argument("--springs", type=Path)
    cat.add_argument("--json", action="store_true")
    cat.set_defaults(handler=_catalog_command)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``jointlab`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except (JointlabError, ValueError, FileNotFoundError) as error:
        if os.environ.get("JOINTLAB_DEBUG"):
            raise
        print(f"jointlab: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
