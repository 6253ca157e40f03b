"""Command-line interface: a thin command table over the library (no physics here)."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import json
import math
import os
import sys
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from jointlab.components.actuators import QuasiDirectDrive, SeriesElastic
from jointlab.components.catalog import Catalog, load_catalog, thesis_catalog
from jointlab.constants import (
    ACTUATOR_KINDS,
    CHIRP_METHODS,
    ENERGY_MODELS,
    ENVELOPE_QUADRANTS,
    FAMILIES,
    LEG_KINDS,
    MISSING_POLICIES,
    NORMALISATIONS,
    SQUAT_SPEEDS,
    TORQUE_DERIVATIVES,
)
from jointlab.design.selection import validate_weights
from jointlab.design.studies import compare_arm, robustness
from jointlab.errors import JointlabError
from jointlab.files import atomic_write_text
from jointlab.models.arm import Arm
from jointlab.models.references import Sinusoid
from jointlab.sim.parallel import dask_client
from jointlab.sim.simulate import CHUNK_SIZE, SimOptions, simulate
from jointlab.tables import json_ready
from jointlab.thesis.designs import (
    CUTOFF_HZ,
    POSITION_ALPHA,
    SEA_MOTOR,
    SELECTION_TORQUE_ALPHA,
    TORQUE_ALPHA,
    thesis_case,
    thesis_position_pd,
)
from jointlab.thesis.numbers import THESIS_ENERGY_4_5_S

ACTUATORS = ACTUATOR_KINDS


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


def _count(text: str) -> int:
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}")
    return value


def _count_positive(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


def _add_motion_options(p: argparse.ArgumentParser) -> None:
    """The thesis's motion test: q* = A sin 2πft over [0, duration], steady window."""
    p.add_argument("--freq", type=_non_negative, default=2.0, help="reference frequency [Hz]")
    p.add_argument("--amplitude", type=_finite, default=math.pi / 2, help="amplitude [rad]")
    p.add_argument("--duration", type=_positive, default=5.0, help="simulated time [s]")
    p.add_argument(
        "--steady-from", type=_non_negative, default=0.5, help="start of the steady window [s]"
    )


def _motion(args) -> tuple[Sinusoid, SimOptions]:
    if args.steady_from >= args.duration:
        raise ValueError(
            f"--steady-from ({args.steady_from}) must be below --duration ({args.duration})"
        )
    reference = Sinusoid(args.amplitude, args.freq)
    return reference, SimOptions(duration=args.duration, steady_from=args.steady_from)


def _add_arm_options(p: argparse.ArgumentParser) -> None:
    d = Arm()
    _add_motion_options(p)
    p.add_argument(
        "--cutoff",
        type=_positive,
        default=CUTOFF_HZ,
        help="low-pass cutoff of the redundant joint [Hz]",
    )
    p.add_argument("--load", type=_non_negative, default=0.0, help="mass at the link tip [kg]")
    p.add_argument(
        "--load-model",
        choices=("gravity", "point-mass"),
        default="gravity",
        help="the load adds its weight only (thesis reading), or weight and inertia",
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
        choices=TORQUE_DERIVATIVES,
        default="measured",
        help="SEA loop derivative on the measured torque or on the error",
    )
    p.add_argument("--saturate", action="store_true", help="clip motor torques at stall")
    p.add_argument("--motors", type=Path, help="motor catalogue CSV (default: built-in)")
    p.add_argument("--gearheads", type=Path, help="gearhead catalogue CSV")
    p.add_argument("--springs", type=Path, help="spring catalogue CSV")
    p.add_argument("--json", action="store_true", help="print one JSON object")
    _add_physics_options(p)


def _add_physics_options(p: argparse.ArgumentParser) -> None:
    """Switches of jointlab.Physics (Sec. 7.3); all off: the thesis's motor model."""
    g = p.add_argument_group("motor physics beyond the thesis (off by default)")
    g.add_argument("--coulomb", action="store_true", help="smoothed Coulomb friction")
    g.add_argument(
        "--coulomb-speed", type=_positive, default=1.0, help="ω_s of τ_c tanh(ω/ω_s) [rad/s]"
    )
    g.add_argument(
        "--voltage-envelope",
        action="store_true",
        help="feasibility by the voltage-limited speed–torque envelope",
    )
    g.add_argument("--envelope", choices=ENVELOPE_QUADRANTS, default="symmetric")
    g.add_argument("--thermal", action="store_true", help="first-order winding temperature")
    g.add_argument("--ambient", type=_finite, default=25.0, help="ambient temperature [°C]")
    g.add_argument(
        "--missing",
        choices=MISSING_POLICIES,
        default="skip",
        help="a check without catalogue data: skip it (with a note) or fail the design",
    )
    g.add_argument(
        "--illustrative-physics",
        action="store_true",
        help="fill missing Coulomb/thermal parameters with labelled illustrative values",
    )


def _physics(args):
    from jointlab.models.physics import Physics

    return Physics(
        coulomb=args.coulomb,
        coulomb_speed=args.coulomb_speed,
        voltage_envelope=args.voltage_envelope,
        envelope=args.envelope,
        thermal=args.thermal,
        ambient_temperature=args.ambient,
        missing=args.missing,
    )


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
    reference, options = _motion(args)
    catalog = _catalog(args)
    if getattr(args, "illustrative_physics", False):
        from jointlab.models.physics import illustrative_catalog

        catalog = illustrative_catalog(catalog)
    link = dict(
        link_mass=args.link_mass,
        link_inertia=args.link_inertia,
        com_distance=args.com,
        length=args.length,
    )
    arm = Arm(**link, load_mass=args.load, load_model=args.load_model.replace("-", "_"))
    # position gains: pole placement on the DD arm without the load (Sec. 3.1, Table 5.1)
    position = thesis_position_pd(Arm(**link), catalog, alpha=args.position_alpha)
    return catalog, arm, reference, position, options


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
    case = dataclasses.replace(case, physics=_physics(args))
    result = simulate(case, options)[0]
    if args.save_trajectory:
        atomic_write_text(args.save_trajectory, result.to_pandas().to_csv(index=False))
    if args.plot:
        from jointlab.plotting import save_figure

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
            "load_model": args.load_model,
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
        for note in result.notes:
            print(f"note: {note}")
    return 0 if result.status == "ok" else 1


def _compare_arm(args) -> int:
    catalog, arm, reference, position, options = _arm_setup(args)
    comparison = compare_arm(
        arm=arm,
        reference=reference,
        cutoff_hz=args.cutoff,
        saturate=args.saturate,
        options=options,
        catalog=catalog,
        position=position,
        torque_alpha=args.torque_alpha,
        derivative=args.torque_derivative,
        physics=_physics(args),
        reference_energies=THESIS_ENERGY_4_5_S,
    )
    table = comparison.table
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out / "arm_comparison.csv", table.to_csv(index=False))
        atomic_write_text(args.out / "arm_comparison.json", table.to_json(orient="records"))
        from jointlab.plotting import save_figure

        save_figure(comparison.plot(), args.out / "arm_comparison.png")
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


@contextlib.contextmanager
def _progress(args, label: str):
    """A progress bar on stderr for sweeps over a second; none under --json or off a tty."""
    if args.json or not sys.stderr.isatty():
        yield None
        return
    from tqdm import tqdm

    with tqdm(
        total=100,
        desc=label,
        delay=1.0,
        leave=False,
        unit="%",
        bar_format="{desc}: {percentage:3.0f}%|{bar}| {elapsed}",
    ) as bar:

        def update(fraction: float) -> None:
            bar.n = round(100 * fraction, 1)
            bar.refresh()

        yield update


def _user_parts(args):
    """The user's catalogue files (--catalog DIR and/or --motors/--gearheads/--springs)."""
    paths = {}
    if args.catalog:
        if not args.catalog.is_dir():
            raise ValueError(f"--catalog {args.catalog}: not a folder")
        for part in ("motors", "gearheads", "springs"):
            if (args.catalog / f"{part}.csv").exists():
                paths[part] = args.catalog / f"{part}.csv"
    for part in ("motors", "gearheads", "springs"):
        if getattr(args, part):
            paths[part] = getattr(args, part)
    return load_catalog(paths.get("motors"), paths.get("gearheads"), paths.get("springs"))


def _add_executor_options(p: argparse.ArgumentParser, chunks: bool = True) -> None:
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", type=_count_positive, metavar="N", help="run chunks on N local processes"
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run chunks on the Dask cluster whose scheduler is at ADDRESS (tcp://host:port)",
    )
    if chunks:
        p.add_argument(
            "--chunk-size",
            type=_count_positive,
            default=CHUNK_SIZE,
            metavar="N",
            help=f"candidates simulated together at most (default {CHUNK_SIZE})",
        )


@contextlib.contextmanager
def _executor(args):
    """The executor of --workers / --scheduler (None: here, in this process)."""
    if getattr(args, "scheduler", None):
        client = dask_client(args.scheduler)
        try:
            yield client.get_executor()
        finally:
            client.close()
    elif getattr(args, "workers", None):
        from concurrent.futures import ProcessPoolExecutor

        with ProcessPoolExecutor(args.workers) as pool:
            yield pool
    else:
        yield None


def _add_selection_options(p: argparse.ArgumentParser, weights: str) -> None:
    p.add_argument(
        "--catalog",
        type=Path,
        metavar="DIR",
        help="folder with motors.csv, gearheads.csv, springs.csv",
    )
    p.add_argument("--motors", type=Path, help="motor catalogue CSV")
    p.add_argument("--gearheads", type=Path, help="gearhead catalogue CSV")
    p.add_argument("--springs", type=Path, help="spring catalogue CSV")
    p.add_argument("--weights", default=weights, help=f"cost weights (default {weights})")
    _add_motion_options(p)
    p.add_argument(
        "--window",
        choices=("steady", "full"),
        default="steady",
        help="window of the loss and RMS costs",
    )
    p.add_argument(
        "--normalisation",
        choices=NORMALISATIONS,
        default="min",
        help="divide each cost by its minimum (thesis), maximum, or not at all",
    )
    p.add_argument(
        "--mass-limit",
        type=_positive,
        metavar="KG",
        help="candidates heavier than this are infeasible [kg]",
    )
    _add_executor_options(p)
    p.add_argument("--out", type=Path, metavar="DIR", help="write tables and figures")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def _parse_weights(text: str) -> list[float]:
    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise ValueError(f"--weights must be comma-separated numbers, got {text!r}") from None


def _selection_options(args):
    reference, options = _motion(args)
    return dict(
        reference=reference,
        options=options,
        window=args.window,
        normalisation=args.normalisation,
        mass_limit=args.mass_limit,
    )


def _write_selection(args, result, figures) -> None:
    """Ranking, JSON and figures into --out; the chosen candidate's feasibility always."""
    from jointlab.plotting import plot_feasibility, save_figure

    if result.chosen is not None:
        rank = result.chosen["rank"]
        figures = [
            *figures,
            (
                "feasibility_chosen.png",
                lambda: plot_feasibility(
                    result.simulate_candidate(rank), title=f"chosen, rank {rank}"
                ),
            ),
        ]
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "ranking.csv", result.table.to_csv(index=False))
    atomic_write_text(args.out / "selection.json", json.dumps(result.to_dict(), indent=2))
    for name, make in figures:
        save_figure(make(), args.out / name)


def _print_selection(result, extra: dict) -> None:
    table = result.table
    names = [n for n, _, _ in result.cost_names]
    cols = ["rank", "motor_id", "gearhead_id"]
    cols += ["spring_id"] if "spring_id" in table else []
    cols += ["gear_ratio", "mass_kg", *names, "total", "feasible"]
    print(
        f"{result.kind.upper()} selection: {len(table)} candidates, weights "
        f"{', '.join(f'{w:g}' for w in result.weights)}"
    )
    for n, meaning, unit in result.cost_names:
        print(f"  {n}: {meaning} [{unit}]")
    print(table[cols].head(10).to_string(index=False, float_format=lambda v: f"{v:.5g}"))
    if result.chosen is None:
        print(f"\nnothing chosen: {result.reason}")
    else:
        c = result.chosen
        what = f"{c['motor_name']} + {c['gearhead_name']}"
        if "spring_name" in c:
            what += f" + {c['spring_name']}"
        print(f"\nchosen (rank {c['rank']}): {what}")
    for row in result.passed_over:
        print(
            f"  passed over rank {row['rank']} ({row['motor_id']} + {row['gearhead_id']}): "
            + "; ".join(row["violated"])
        )
    for key, value in extra.items():
        print(f"{key}: {value}")


def _select_qdd(args) -> int:
    from jointlab.design.selection import QDD_WEIGHTS, mass_budget, select_qdd
    from jointlab.thesis.designs import thesis_actuator

    user = _user_parts(args)
    base = thesis_catalog().from_table("4.1")
    motors, gearheads = user.motors or base.motors, user.gearheads or base.gearheads
    weights = _parse_weights(args.weights)
    validate_weights(weights, len(QDD_WEIGHTS), "--weights")
    with _progress(args, "QDD selection") as progress, _executor(args) as executor:
        result = select_qdd(
            motors,
            gearheads,
            weights=weights,
            progress=progress,
            executor=executor,
            chunk_size=args.chunk_size,
            **_selection_options(args),
        )
    extra = {}
    if result.chosen is not None:
        chosen = QuasiDirectDrive(
            next(m for m in motors if m.id == result.chosen["motor_id"]),
            next(g for g in gearheads if g.id == result.chosen["gearhead_id"]),
        )
        extra["mass_budget"] = mass_budget(
            chosen, thesis_actuator("sea"), thesis_actuator("dd").mass
        )
    if args.out:
        from jointlab.plotting import plot_cost_maps, plot_feasibility

        figures = [("cost_maps.png", lambda: plot_cost_maps(result))]
        if result.chosen is None or result.chosen["rank"] != 1:
            figures.append(
                (
                    "feasibility_rank1.png",
                    lambda: plot_feasibility(result.simulate_candidate(1), title="rank 1"),
                )
            )
        _write_selection(args, result, figures)
    if args.json:
        print(json.dumps(result.to_dict() | extra, indent=2))
    else:
        _print_selection(result, extra)
    return 0 if result.chosen is not None else 1


def _select_sea(args) -> int:
    from jointlab.design.selection import SEA_WEIGHTS, mass_budget, select_sea
    from jointlab.thesis.designs import thesis_actuator

    user = _user_parts(args)
    full = thesis_catalog()
    t44 = full.from_table("4.4")
    pool = user.motors or full.motors
    if args.motor:
        source = Catalog(pool)
        motors = tuple(source.motor(mid) for mid in args.motor)
    elif args.all_motors:
        motors = user.motors or full.from_table("4.6").motors
    else:
        motors = user.motors or (full.motor(SEA_MOTOR),)
    gearheads, springs = user.gearheads or t44.gearheads, user.springs or t44.springs
    weights = _parse_weights(args.weights)
    validate_weights(weights, len(SEA_WEIGHTS), "--weights")
    with _progress(args, "SEA selection") as progress, _executor(args) as executor:
        result = select_sea(
            motors,
            gearheads,
            springs,
            weights=weights,
            alpha=args.alpha,
            progress=progress,
            executor=executor,
            chunk_size=args.chunk_size,
            **_selection_options(args),
        )
    extra: dict[str, object] = {}
    if result.chosen is not None:
        c = result.chosen
        chosen = SeriesElastic(
            next(m for m in motors if m.id == c["motor_id"]),
            next(g for g in gearheads if g.id == c["gearhead_id"]),
            next(k for k in springs if k.id == c["spring_id"]),
        )
        extra["mass_budget"] = mass_budget(
            thesis_actuator("qdd"), chosen, thesis_actuator("dd").mass
        )
    per_motor = result.per_motor()
    if args.out:
        from jointlab.plotting import plot_cost_maps, plot_total_by_motor

        figures = [("cost_maps.png", lambda: plot_cost_maps(result))]
        if len(motors) > 1:
            figures.append(("total_by_motor.png", lambda: plot_total_by_motor(result)))
        _write_selection(args, result, figures)
        atomic_write_text(args.out / "per_motor.csv", per_motor.to_csv(index=False))
    if args.json:
        extra["per_motor"] = json_ready(per_motor.drop(columns="violated").to_dict("records"))
        print(json.dumps(result.to_dict() | extra, indent=2))
    else:
        _print_selection(result, extra)
        if len(motors) > 1:
            names = ["motor_id", "gear_ratio", "stiffness_Nm_rad", "E1", "E2", "E3", "E4", "total"]
            print("\nbest per motor (Table 4.7):")
            print(per_motor[names].to_string(index=False, float_format=lambda v: f"{v:.5g}"))
    return 0 if result.chosen is not None else 1


def _parse_leg_cutoffs(text: str):
    """'0.5,1,2' (one set for every joint) or 'A/B/C' (a set per joint: ankle/knee/hip)."""
    sets = [_float_list(part, "--cutoffs") for part in text.split("/")]
    if len(sets) == 1:
        return sets[0]
    if len(sets) != 3:
        raise ValueError(
            f"--cutoffs takes one set or 3 sets separated by '/' (ankle/knee/hip), got "
            f"{len(sets)} sets in {text!r}"
        )
    return sets


def _mass_limit(text: str) -> float | None:
    if text.strip().lower() == "none":
        return None
    value = _float_list(text, "--mass-limit")
    if len(value) != 1:
        raise ValueError(f"--mass-limit takes one number [kg] or 'none', got {text!r}")
    return value[0]


def _select_leg(args) -> int:
    from jointlab.design.leg_selection import LEG_SELECTION_WEIGHTS, select_leg
    from jointlab.thesis.leg import squat_profile
    from jointlab.thesis.numbers import THESIS_TABLE_6_2

    table_6_2 = THESIS_TABLE_6_2["redundant"]

    cutoffs = _parse_leg_cutoffs(args.cutoffs)
    weights = _parse_weights(args.weights)
    validate_weights(weights, len(LEG_SELECTION_WEIGHTS), "--weights")
    result = select_leg(
        profile=squat_profile(args.speed),
        cutoffs=cutoffs,
        weights=weights,
        mass_limit=_mass_limit(args.mass_limit),
    )
    data = result.to_dict(table_6_2) | {"speed": args.speed}
    table = result.to_pandas(table_6_2)
    if args.out:
        from jointlab.plotting import save_figure

        texts = {  # everything is computed before the first file is written
            "leg_selection.json": json.dumps(data, indent=2),
            "leg_comparison.csv": table.to_csv(index=False),
        }
        for joint, ranking in result.rankings.items():
            texts[f"ranking_{joint}.csv"] = ranking.head(200).to_csv(index=False)
        figure = result.plot(reference=table_6_2) if result.batch is not None else None
        args.out.mkdir(parents=True, exist_ok=True)
        for name, text in texts.items():
            atomic_write_text(args.out / name, text)
        if figure is not None:
            save_figure(figure, args.out / "leg_selection.png")
    ok = result.designs is not None and data["feasible"].get("per_joint", False)
    if args.json:
        print(json.dumps(data, indent=2))
        return 0 if ok else 1
    print(
        f"per-joint selection for the leg, squat speed {args.speed} "
        f"({result.profile.duration:g} s); weights {', '.join(f'{w:g}' for w in result.weights)}"
        f"; mass limit {result.mass_limit if result.mass_limit is not None else 'none'} kg"
    )
    for entry in data["joints"]:
        c = entry["chosen"]
        count = f"{entry['feasible_candidates']} of {entry['candidates']}"
        print(f"{entry['joint']}: {count} candidates feasible")
        if c is not None:
            print(
                f"  QDD {c['qdd_motor_name']} + {c['qdd_gearhead_name']}; SEA "
                f"{c['sea_motor_name']} + {c['sea_gearhead_name']} + {c['stiffness_Nm_rad']:g}"
                f" N·m/rad; cutoff {c['cutoff_Hz']:g} Hz; {c['mass_kg']:.3f} kg (rank "
                f"{c['rank']})"
            )
    if result.designs is None:
        print(f"\nnothing chosen: {result.reason}")
    print()
    print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    t = result.timing_s
    print(f"\nscreen {t['screen']:.1f} s, simulation {t['simulate']:.1f} s")
    return 0 if ok else 1


def _parse_alphas(text: str) -> list[float]:
    try:
        if ":" in text:
            start, stop, step = (float(x) for x in text.split(":"))
            if not step > 0 or stop < start:
                raise ValueError
            values = [round(v, 10) for v in np.arange(start, stop + step / 2, step)]
        else:
            values = [float(x) for x in text.split(",")]
    except ValueError:
        raise ValueError(
            f"--alphas must be START:STOP:STEP or a comma list, got {text!r}"
        ) from None
    if not all(math.isfinite(v) and v > 1 for v in values):
        raise ValueError(f"--alphas must all be finite and > 1 (α = ω_cl / ω_n), got {text!r}")
    return values


def _tune_position(args) -> int:
    from jointlab.design.tuning import POSITION_ALPHAS, propose_alpha, sweep_position_alpha

    alphas = _parse_alphas(args.alphas) if args.alphas else list(POSITION_ALPHAS)
    with _progress(args, "position α sweep") as progress:
        sweep = sweep_position_alpha(alphas, progress=progress)
    if args.rule == "lag":
        rule = f"smallest α with phase lag <= {args.bound:g} s"
        alpha = propose_alpha(sweep["alpha"], sweep["phase_lag_s"], rule="below", bound=args.bound)
    else:
        rule = f"smallest α with RMS error within {args.tolerance:.0%} of the best"
        alpha = propose_alpha(sweep["alpha"], sweep["rms_error_rad"], tolerance=args.tolerance)
    row = sweep[sweep["alpha"] == alpha].iloc[0]
    out = {
        "rule": rule,
        "proposed_alpha": alpha,
        "kp": float(row["kp"]),
        "kd": float(row["kd"]),
        "sweep": json.loads(sweep.to_json(orient="records")),
    }
    if args.out:
        from jointlab.plotting import plot_position_sweep, save_figure

        args.out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out / "position_alpha_sweep.csv", sweep.to_csv(index=False))
        save_figure(plot_position_sweep(sweep, alpha), args.out / "position_alpha_sweep.png")
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(sweep.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        print(f"\nproposed α = {alpha:g} ({rule}): Kp = {row['kp']:.2f}, Kd = {row['kd']:.3f}")
    return 0


def _tune_torque(args) -> int:
    from jointlab.design.tuning import (
        TORQUE_ALPHAS,
        propose_alpha,
        sweep_torque_alpha,
        thesis_tuning_seas,
    )

    catalog = _user_parts(args)
    full = thesis_catalog()
    merged = Catalog(
        catalog.motors or full.motors,
        catalog.gearheads or full.gearheads,
        catalog.springs or full.springs,
    )
    if args.sea:
        seas = []
        for text in args.sea:
            parts = text.split(",")
            if len(parts) != 3:
                raise ValueError(f"--sea takes MOTOR,GEARHEAD,SPRING ids, got {text!r}")
            seas.append(
                SeriesElastic(
                    merged.motor(parts[0]), merged.gearhead(parts[1]), merged.spring(parts[2])
                )
            )
    else:
        seas = thesis_tuning_seas()
    alphas = _parse_alphas(args.alphas) if args.alphas else list(TORQUE_ALPHAS)
    with _progress(args, "torque α sweep") as progress:
        sweep = sweep_torque_alpha(seas, alphas, progress=progress)
    proposals = []
    keys = ["motor_id", "gearhead_id", "spring_id"]
    for ids, part in sweep.groupby(keys, sort=False):
        if args.rule == "relative":
            rule = f"smallest α with RMS error <= {args.bound:.1%} of the RMS demand"
            alpha = propose_alpha(
                part["alpha"], part["relative_error"], rule="below", bound=args.bound
            )
        else:
            rule = f"smallest α with RMS error within {args.tolerance:.0%} of the best"
            alpha = propose_alpha(
                part["alpha"], part["rms_torque_error_Nm"], tolerance=args.tolerance
            )
        row = part[part["alpha"] == alpha].iloc[0]
        proposals.append(
            dict(zip(keys, ids, strict=True))
            | {
                "gear_ratio": float(row["gear_ratio"]),
                "stiffness_Nm_rad": float(row["stiffness_Nm_rad"]),
                "alpha": alpha,
                "kp": float(row["kp"]),
                "kd": float(row["kd"]),
                "relative_error": float(row["relative_error"]),
            }
        )
    out = {
        "rule": rule,
        "proposed": proposals,
        "sweep": json.loads(sweep.to_json(orient="records")),
    }
    if args.out:
        from jointlab.plotting import plot_torque_sweep, save_figure

        args.out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out / "torque_alpha_sweep.csv", sweep.to_csv(index=False))
        chosen = proposals[0]["alpha"] if len(proposals) == 1 else None
        save_figure(plot_torque_sweep(sweep, chosen), args.out / "torque_alpha_sweep.png")
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(f"proposed α ({rule}):")
        for p in proposals:
            print(
                f"  n = {p['gear_ratio']:g}, k = {p['stiffness_Nm_rad']:g}: α = {p['alpha']:g}"
                f" (Kp {p['kp']:.3g}, Kd {p['kd']:.3g}, error {p['relative_error']:.2%})"
            )
    return 0


def _float_list(text: str, name: str) -> list[float]:
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        raise ValueError(f"{name} must be comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(v) and v > 0 for v in values):
        raise ValueError(f"{name} must all be finite and > 0, got {text!r}")
    return values


def _bandwidth(args) -> int:
    from jointlab.design.redundant import bandwidth_study
    from jointlab.models.references import Chirp

    cutoffs = _float_list(args.cutoffs, "--cutoffs")
    with _progress(args, "SEA chirp and cutoff sweep") as progress:
        study = bandwidth_study(
            args.torque_alpha,
            Chirp(1.0, args.f0, args.f1, args.sweep_time, args.chirp),
            cutoffs,
            progress=progress,
        )
    bw, response, single, sweep = study.bandwidth_hz, study.response, study.single, study.sweep
    out = study.to_dict()
    if args.out:
        from jointlab.plotting import save_figure

        args.out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out / "frequency_response.csv", response.to_csv(index=False))
        atomic_write_text(args.out / "sea_chirp_error.csv", single.table.to_csv(index=False))
        atomic_write_text(
            args.out / "cutoff_sweep.csv",
            "cutoff_Hz,rms_error_per_amplitude\n"
            + "".join(f"{c},{e}\n" for c, e in zip(cutoffs, sweep.rms_error, strict=True)),
        )
        save_figure(study.plot("response"), args.out / "frequency_response.png")
        save_figure(study.plot("sea_chirp"), args.out / "sea_chirp.png")
        save_figure(study.plot("cutoff_sweep"), args.out / "cutoff_sweep.png")
        save_figure(study.plot("distribution"), args.out / "redundant_chirp.png")
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(
            f"SEA torque loop at α = {args.torque_alpha:g}: -3 dB bandwidth {bw:.1f} Hz "
            "(analytic, link locked)"
        )
        print(response.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        print(
            f"\nchirp {args.f0:g}-{args.f1:g} Hz over {args.sweep_time:g} s: SEA alone "
            f"RMS error {single.rms_error[0]:.2%} of the amplitude"
        )
        for c, e in zip(cutoffs, sweep.rms_error, strict=True):
            print(f"  redundant, cutoff {c:g} Hz: RMS error {e:.2%}")
    return 0


def _map(args) -> int:
    from jointlab.design.redundant import MAP_LEVELS, torque_map

    if args.fmin >= args.fmax or args.amin >= args.amax:
        raise ValueError("need --fmin < --fmax and --amin < --amax")
    freqs = np.geomspace(args.fmin, args.fmax, args.freqs)
    amps = np.linspace(args.amin, args.amax, args.amplitudes)
    cutoffs = _float_list(args.cutoffs, "--cutoffs")
    with _progress(args, "torque map") as progress, _executor(args) as executor:
        result = torque_map(
            freqs,
            amps,
            cutoffs,
            saturate=not args.no_saturate,
            alpha=args.torque_alpha,
            executor=executor,
            progress=progress,
        )
    recommendation = None
    if args.band:
        band = _float_list(args.band, "--band")
        amplitude = (
            _float_list(args.amplitude, "--amplitude")
            if args.amplitude
            else [args.amin, args.amax]
        )
        if len(band) != 2 or len(amplitude) not in (1, 2):
            raise ValueError("--band takes LOW,HIGH [Hz]; --amplitude takes A or LOW,HIGH")
        wanted: float | tuple[float, float] = (
            amplitude[0] if len(amplitude) == 1 else (amplitude[0], amplitude[1])
        )
        recommendation = result.recommend((band[0], band[1]), wanted)
    out = result.to_dict(MAP_LEVELS) | {"recommendation": recommendation}
    if args.out:
        from jointlab.plotting import save_figure

        args.out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out / "torque_map.csv", result.to_pandas().to_csv(index=False))
        atomic_write_text(args.out / "torque_map.json", json.dumps(out))
        save_figure(result.plot(MAP_LEVELS), args.out / "torque_map.png")
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(
            f"torque-tracking map: {len(freqs)} frequencies × {len(amps)} amplitudes × "
            f"{len(cutoffs)} cutoffs, saturation {'off' if args.no_saturate else 'on'}"
        )
        for i, c in enumerate(cutoffs):
            print(
                f"  cutoff {c:g} Hz: {result.area_below(0.05)[i]:.0%} of the grid below 5 %,"
                f" {result.area_below(0.11)[i]:.0%} below 11 %"
            )
        if recommendation:
            print(
                f"recommended cutoff for {args.band} Hz: {recommendation['cutoff_Hz']:g} Hz "
                f"(mean error {recommendation['mean_error']:.2%}, "
                f"max {recommendation['max_error']:.2%})"
            )
    return 0


def _codesign(args) -> int:
    from jointlab.design.codesign import codesign
    from jointlab.design.codesign_config import CodesignConfig

    if args.plot and not args.plot.parent.is_dir():
        raise FileNotFoundError(f"--plot {args.plot}: folder does not exist")
    overrides = {
        key: getattr(args, key)
        for key in ("family", "maxiter", "popsize", "seed")
        if getattr(args, key) is not None
    }
    if args.config:
        config = CodesignConfig.from_toml(args.config, **overrides)
    else:
        config = CodesignConfig(**overrides)
    with _progress(args, f"co-design ({config.family})") as progress:
        result = codesign(config, progress=progress)
    summary = result.to_dict()
    if args.out or args.plot:
        from jointlab.plotting import plot_codesign_front, save_figure

        targets = [args.out / "front.png"] if args.out else []
        targets += [args.plot] if args.plot else []
        figures = [plot_codesign_front(result) for _ in targets]  # drawn before any write
        if args.out:
            args.out.mkdir(parents=True, exist_ok=True)
            atomic_write_text(args.out / "front.csv", result.front.to_csv(index=False))
            atomic_write_text(args.out / "archive.csv", result.archive.to_csv(index=False))
            atomic_write_text(args.out / "codesign.json", json.dumps(summary, indent=2))
        for figure, path in zip(figures, targets, strict=True):
            save_figure(figure, path)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        _print_codesign(result)
    return 0 if len(result.front) else 1


def _print_codesign(result) -> None:
    c = result.config
    print(
        f"co-design of the {c.family} joint: {result.evaluations} evaluations, "
        f"{len(result.archive)} designs simulated ({int(result.archive['feasible'].sum())} "
        f"feasible), {len(c.weights)} DE runs, {result.runtime_s:.1f} s"
    )
    print(
        f"task: {c.frequency_hz:g} Hz, {c.amplitude:.4g} rad, load {c.load_mass:g} kg, "
        f"{c.duration:g} s (steady from {c.steady_from:g} s)"
    )
    columns = [
        *(f"{v}_id" if f"{v}_id" in result.front else v for v in c.variables()),
        "energy_J",
        "rms_error_rad",
        "mass_kg",
        "dominates_thesis",
    ]
    thesis = {k: result.thesis.get(k) for k in columns if k != "dominates_thesis"}
    print(
        "thesis design: "
        + ", ".join(
            f"{k} {v:.4g}" if isinstance(v, float) else f"{k} {v}" for k, v in thesis.items()
        )
    )
    print(f"front ({len(result.front)} designs, lowest energy first):")
    if len(result.front):
        print(result.front[columns].to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    print(result.dominance)


def _simulate_leg(args) -> int:
    from jointlab.design.leg import leg_summary, leg_trajectory, simulate_leg
    from jointlab.thesis.leg import leg_case, squat_profile
    from jointlab.thesis.numbers import THESIS_TABLE_6_2

    cutoffs = _float_list(args.cutoffs, "--cutoffs")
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
    if args.save_trajectory:
        atomic_write_text(args.save_trajectory, leg_trajectory(result).to_csv(index=False))
    if args.plot:
        from jointlab.plotting import plot_leg, save_figure

        save_figure(plot_leg(result[0]), args.plot)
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
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(
            f"3-DOF leg, {args.actuator} joints, squat speed {args.speed}, "
            f"{summary['duration_s']:g} s: status {summary['status']}"
        )
        print(f"{'joint':<7}{'heat [J]':>12}{'friction [J]':>14}{'RMS error [rad]':>17}  feasible")
        for j in summary["joints"]:
            print(
                f"{j['joint']:<7}{j['heat_J']:>12.2f}{j['friction_J']:>14.4f}"
                f"{j['rms_error_rad']:>17.4f}  {'yes' if j['feasible'] else 'NO'}"
            )
        e = summary["energy"]
        print(
            f"total: heat {e['heat_J']:.2f} J, friction {e['friction_J']:.3f} J, "
            f"loss {e['total_J']:.2f} J"
        )
    return 0 if result.status[0] == "ok" else 1


def _tune_leg(args) -> int:
    from jointlab.design.leg import LEG_TUNING_ALPHAS, tune_leg
    from jointlab.thesis.leg import LEG_ALPHAS, squat_profile

    alphas = _parse_alphas(args.alphas) if args.alphas else list(LEG_TUNING_ALPHAS)
    with _progress(args, "leg α sweeps") as progress:
        out = tune_leg(
            args.actuator,
            alphas,
            profile=squat_profile(args.speed),
            tolerance=args.tolerance,
            progress=progress,
        )
    rule = f"smallest α after which the next improves the RMS error by < {args.tolerance:.0%}"
    tuning = out.to_dict()
    data = {
        "actuator": args.actuator,
        "rule": rule,
        "alphas": tuning["alphas"],
        "thesis_alphas": list(LEG_ALPHAS[args.actuator]),
        "gains": tuning["gains"],
        "sweeps": tuning["sweeps"],
    }
    if args.json:
        print(json.dumps(data, indent=2))
    else:
        for name, sweep in zip(
            ("ankle (knee, hip held)", "knee (hip held)", "hip"), out.sweeps, strict=True
        ):
            print(f"{name}:")
            print(sweep.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        print(f"chosen α {list(out.alphas)} (thesis {list(LEG_ALPHAS[args.actuator])}); {rule}")
        for g in out.gains:
            print(f"  {g['joint']}: Kp {g['kp']:.2f}, Kd {g['kd']:.3f}")
    return 0


def _robustness(args) -> int:
    if args.steady_from >= args.duration:
        raise ValueError(
            f"--steady-from ({args.steady_from}) must be below --duration ({args.duration})"
        )
    result = robustness(
        args.seeds,
        noise_rms=args.noise_rms,
        noise_bandwidth_hz=args.noise_bandwidth,
        disturbance_rms=args.disturbance_rms,
        disturbance_bandwidth_hz=args.disturbance_bandwidth,
        options=SimOptions(duration=args.duration, steady_from=args.steady_from),
    )
    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        atomic_write_text(args.out / "robustness_runs.csv", result.runs.to_csv(index=False))
        atomic_write_text(args.out / "robustness_summary.csv", result.summary.to_csv(index=False))
        atomic_write_text(
            args.out / "robustness.json", json.dumps(result.to_dict(), indent=2, default=str)
        )
    if args.json:
        print(json.dumps(result.to_dict(), indent=2, default=str))
    else:
        st = result.settings
        print(
            f"{len(st['seeds'])} seeds; torque-sensor noise {st['noise_rms_Nm']:g} N·m RMS "
            f"up to {st['noise_bandwidth_Hz']:g} Hz; load disturbance "
            f"{st['disturbance_rms_Nm']:g} N·m RMS up to {st['disturbance_bandwidth_Hz']:g} Hz"
        )
        print(result.summary.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
    return 0 if (result.runs["status"] == "ok").all() else 1


def _reproduce(args) -> int:
    from jointlab.report.reproduce import reproduce

    def log(line: str) -> None:
        if not args.json:
            print(line, file=sys.stderr, flush=True)

    summary = reproduce(args.out, only=args.only, quick=args.quick, force=args.force, log=log)
    if args.json:
        print(json.dumps(summary, indent=2))
    else:
        print(f"report: {summary['out']}/index.html")
        print(summary["summary"])
        for key, seconds in summary["experiments"].items():
            print(f"  {key:<16} {seconds:6.1f} s")
    return 0


def _catalog_command(args) -> int:
    if args.synthetic:
        from jointlab.components.synthetic import synthetic_catalog, write_catalog

        counts = _float_list(args.synthetic, "--synthetic")
        if len(counts) != 3 or any(c != int(c) or c < 1 for c in counts):
            raise ValueError("--synthetic takes MOTORS,GEARHEADS,SPRINGS, positive integers")
        if args.out is None:
            raise ValueError("--synthetic needs --out DIR for the CSV files")
        args.out.mkdir(parents=True, exist_ok=True)
        made = synthetic_catalog(*(int(c) for c in counts), seed=args.seed)
        for path in write_catalog(made, args.out):
            print(path)
        return 0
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

    leg = robots.add_parser("leg", help="the 3-DOF squatting leg of thesis Ch. 6")
    leg.add_argument("--actuator", choices=LEG_KINDS, required=True)
    leg.add_argument(
        "--speed",
        choices=SQUAT_SPEEDS,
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
    leg.add_argument("--plot", type=Path, metavar="FILE", help="write a PNG figure")
    leg.add_argument(
        "--save-trajectory",
        type=Path,
        metavar="FILE",
        help="CSV: t, q1..3, dq1..3, ddq1..3, tau1..3, motor torques and speeds",
    )
    leg.add_argument("--json", action="store_true")
    leg.set_defaults(handler=_simulate_leg)

    compare = commands.add_parser("compare", help="compare DD, QDD, SEA and QDD+SEA")
    compare_robots = compare.add_subparsers(dest="robot", required=True)
    carm = compare_robots.add_parser("arm", help="Tables 5.2 and 5.3 on the 1-DOF arm")
    _add_arm_options(carm)
    carm.add_argument("--out", type=Path, metavar="DIR", help="write the table as CSV and JSON")
    carm.set_defaults(handler=_compare_arm)

    select = commands.add_parser("select", help="choose components by weighted costs (Ch. 4)")
    kinds = select.add_subparsers(dest="kind", required=True)
    qdd = kinds.add_parser("qdd", help="motor × gearhead for the QDD (Sec. 4.1)")
    _add_selection_options(qdd, "0.3,0.2,0.5")
    qdd.set_defaults(handler=_select_qdd)
    sea = kinds.add_parser("sea", help="gearhead × spring (× motor) for the SEA (Sec. 4.2)")
    _add_selection_options(sea, "0.3,0.3,0.3,0.1")
    sea.add_argument(
        "--motor",
        action="append",
        metavar="ID",
        help="SEA motor id (repeatable; default Table 4.3's)",
    )
    sea.add_argument(
        "--all-motors", action="store_true", help="every motor (Table 4.6, or all of --motors)"
    )
    sea.add_argument(
        "--alpha",
        type=_positive,
        default=SELECTION_TORQUE_ALPHA,
        help="α of the torque loop during selection",
    )
    sea.set_defaults(handler=_select_sea)
    sleg = kinds.add_parser(
        "leg", help="QDD, SEA and cutoff per joint of the 3-DOF leg (Sec. 7.3, future work)"
    )
    sleg.add_argument(
        "--speed",
        choices=SQUAT_SPEEDS,
        default="all",
        help="the three-speed squat (13.5 s) or one speed's 4.5-s cycle",
    )
    sleg.add_argument(
        "--cutoffs",
        default="0.5,1,2,3,5",
        help="candidate cutoffs [Hz] for every joint, or ankle/knee/hip sets like 1/1/3",
    )
    sleg.add_argument(
        "--weights",
        default="0.3,0.2,0.5,0",
        help="weights of E1 reflected inertia, E2 friction, E3 heat, E4 mass",
    )
    sleg.add_argument(
        "--mass-limit",
        default="0.988",
        metavar="KG|none",
        help="heavier QDD+SEA actuators are infeasible (default the DD's 0.988 kg)",
    )
    sleg.add_argument("--out", type=Path, metavar="DIR", help="write tables and a figure")
    sleg.add_argument("--json", action="store_true", help="print one JSON object")
    sleg.set_defaults(handler=_select_leg)

    tune = commands.add_parser("tune", help="α sweeps for gain tuning (Sec. 3.1, 3.2)")
    loops = tune.add_subparsers(dest="loop", required=True)
    pos = loops.add_parser("position", help="position loop of the DD arm (Fig. 3.2)")
    pos.add_argument("--alphas", help="START:STOP:STEP or a comma list (default 1.1:49.1:1)")
    pos.add_argument(
        "--rule",
        choices=("lag", "within"),
        default="lag",
        help="propose by phase lag below --bound, or error within --tolerance",
    )
    pos.add_argument("--bound", type=_positive, default=0.020, help="phase-lag bound [s]")
    pos.add_argument(
        "--tolerance", type=_non_negative, default=0.05, help="relative slack over the best error"
    )
    pos.add_argument("--out", type=Path, metavar="DIR")
    pos.add_argument("--json", action="store_true")
    pos.set_defaults(handler=_tune_position)
    tleg = loops.add_parser("leg", help="three-step per-joint tuning of the leg (Fig. 3.6, 6.1)")
    tleg.add_argument("--actuator", choices=LEG_KINDS, required=True)
    tleg.add_argument("--speed", choices=SQUAT_SPEEDS, default="all")
    tleg.add_argument("--alphas", help="START:STOP:STEP or a comma list (default 1.1:10.1:1)")
    tleg.add_argument(
        "--tolerance",
        type=_positive,
        default=0.15,
        help="stop where the next α improves the error by less than this",
    )
    tleg.add_argument("--json", action="store_true")
    tleg.set_defaults(handler=_tune_leg)
    tq = loops.add_parser("torque", help="SEA torque loop, link locked (Fig. 3.4, 4.7)")
    tq.add_argument(
        "--sea",
        action="append",
        metavar="MOTOR,GEARHEAD,SPRING",
        help="an SEA by ids (repeatable; default: Table 4.4 min/median/max pairs)",
    )
    tq.add_argument("--alphas", help="START:STOP:STEP or a comma list (default 1.1:149.1:2)")
    tq.add_argument(
        "--rule",
        choices=("relative", "within"),
        default="relative",
        help="propose by error below --bound × RMS demand, or within --tolerance",
    )
    tq.add_argument("--bound", type=_positive, default=0.02, help="relative RMS error bound [-]")
    tq.add_argument("--tolerance", type=_non_negative, default=0.05)
    tq.add_argument("--catalog", type=Path, metavar="DIR")
    tq.add_argument("--motors", type=Path)
    tq.add_argument("--gearheads", type=Path)
    tq.add_argument("--springs", type=Path)
    tq.add_argument("--out", type=Path, metavar="DIR")
    tq.add_argument("--json", action="store_true")
    tq.set_defaults(handler=_tune_torque)

    bw = commands.add_parser("bandwidth", help="SEA torque bandwidth and cutoff (Sec. 5.3.1)")
    bw.add_argument("--torque-alpha", type=_positive, default=TORQUE_ALPHA)
    bw.add_argument("--f0", type=_positive, default=0.01, help="chirp start [Hz]")
    bw.add_argument("--f1", type=_positive, default=100.0, help="chirp end [Hz]")
    bw.add_argument("--sweep-time", type=_positive, default=100.0, help="chirp length [s]")
    bw.add_argument("--chirp", choices=CHIRP_METHODS, default="linear")
    bw.add_argument(
        "--cutoffs",
        default="0.5,1,2,3,5,8,12,20",
        help="cutoffs of the redundant joint's chirp test [Hz]",
    )
    bw.add_argument("--out", type=Path, metavar="DIR")
    bw.add_argument("--json", action="store_true")
    bw.set_defaults(handler=_bandwidth)

    tmap = commands.add_parser(
        "map", help="torque-tracking map of the redundant joint (Fig. 5.12)"
    )
    tmap.add_argument("--freqs", type=int, default=17, help="log-spaced input frequencies")
    tmap.add_argument("--fmin", type=_positive, default=0.01, help="[Hz]")
    tmap.add_argument("--fmax", type=_positive, default=100.0, help="[Hz]")
    tmap.add_argument("--amplitudes", type=int, default=18, help="linearly spaced amplitudes")
    tmap.add_argument("--amin", type=_positive, default=1.0, help="[N·m]")
    tmap.add_argument("--amax", type=_positive, default=35.0, help="[N·m]")
    tmap.add_argument("--cutoffs", default="1,2,3,5,6,8", help="low-pass cutoffs [Hz]")
    tmap.add_argument("--torque-alpha", type=_positive, default=TORQUE_ALPHA)
    tmap.add_argument("--no-saturate", action="store_true", help="let the motors exceed stall")
    tmap.add_argument(
        "--band",
        metavar="LOW,HIGH",
        help="expected input band [Hz]: recommend the cutoff with the smallest mean error there",
    )
    tmap.add_argument(
        "--amplitude",
        metavar="A|LOW,HIGH",
        help="expected amplitude [N·m] (default: the whole amplitude range)",
    )
    tmap.add_argument("--out", type=Path, metavar="DIR")
    _add_executor_options(tmap, chunks=False)
    tmap.add_argument("--json", action="store_true")
    tmap.set_defaults(handler=_map)

    cod = commands.add_parser(
        "codesign", help="choose parts, loop α's and cutoff together (Sec. 7.3)"
    )
    cod.add_argument("--config", type=Path, metavar="FILE.toml", help="task, bounds, budget")
    cod.add_argument("--family", choices=FAMILIES, help="actuator family")
    cod.add_argument("--maxiter", type=_count, help="DE generations per weight vector")
    cod.add_argument("--popsize", type=_count_positive, help="DE population multiplier")
    cod.add_argument("--seed", type=_count, help="random seed")
    cod.add_argument("--out", type=Path, metavar="DIR", help="front.csv, archive.csv, PNG")
    cod.add_argument("--plot", type=Path, metavar="FILE", help="write the front as PNG")
    cod.add_argument("--json", action="store_true", help="print one JSON object")
    cod.set_defaults(handler=_codesign)

    rob = commands.add_parser(
        "robustness", help="QDD, SEA, QDD+SEA under sensor noise and load disturbance (7.3)"
    )
    rob.add_argument("--seeds", type=_count_positive, default=5, help="seeds 0..N-1")
    rob.add_argument(
        "--noise-rms", type=_non_negative, default=0.05, help="SEA torque-sensor noise [N·m]"
    )
    rob.add_argument("--noise-bandwidth", type=_positive, default=100.0, help="[Hz]")
    rob.add_argument(
        "--disturbance-rms", type=_non_negative, default=0.5, help="load torque on the link [N·m]"
    )
    rob.add_argument("--disturbance-bandwidth", type=_positive, default=5.0, help="[Hz]")
    rob.add_argument("--duration", type=_positive, default=5.0, help="simulated time [s]")
    rob.add_argument(
        "--steady-from", type=_non_negative, default=0.5, help="start of the steady window [s]"
    )
    rob.add_argument("--out", type=Path, metavar="DIR", help="runs and summary as CSV, JSON")
    rob.add_argument("--json", action="store_true", help="print one JSON object")
    rob.set_defaults(handler=_robustness)

    rep = commands.add_parser("reproduce", help="the thesis's experiments as a report")
    rep.add_argument("--out", type=Path, default=Path("jointlab-report"), metavar="DIR")
    rep.add_argument("--only", nargs="+", metavar="CHAPTER", help="chapters (3-6) or keys")
    rep.add_argument("--quick", action="store_true", help="smaller sweeps, for CI")
    rep.add_argument("--force", action="store_true", help="replace a DIR that is no report")
    rep.add_argument("--json", action="store_true")
    rep.set_defaults(handler=_reproduce)

    cat = commands.add_parser("catalog", help="list a component catalogue")
    cat.add_argument("--table", help="only the components of one thesis table, e.g. 4.1")
    cat.add_argument("--motors", type=Path)
    cat.add_argument("--gearheads", type=Path)
    cat.add_argument("--springs", type=Path)
    cat.add_argument("--json", action="store_true")
    cat.add_argument(
        "--synthetic",
        metavar="M,G,S",
        help="write a seeded synthetic catalogue of M motors, G gearheads, S springs to --out",
    )
    cat.add_argument("--seed", type=int, default=0, help="seed of --synthetic")
    cat.add_argument("--out", type=Path, metavar="DIR", help="folder for --synthetic's CSVs")
    cat.set_defaults(handler=_catalog_command)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``jointlab`` console script."""
    args = build_parser().parse_args(argv)
    try:
        return args.handler(args)
    except (JointlabError, ValueError, FileNotFoundError, FileExistsError) as error:
        if os.environ.get("JOINTLAB_DEBUG"):
            raise
        print(f"jointlab: error: {error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
