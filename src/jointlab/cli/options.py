"""Shared options of the commands, their parsers, and what they build (no physics here)."""

from __future__ import annotations

import argparse
import contextlib
import dataclasses
import math
import multiprocessing
import sys
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from jointlab.cli.design_options import DRIVE_FLAGS, THESIS_PARTS
from jointlab.components.catalog import Catalog, load_catalog, thesis_catalog
from jointlab.components.mgdb import BUILTIN, is_mgdb, load_mgdb
from jointlab.constants import (
    ACTUATOR_KINDS,
    ENVELOPE_QUADRANTS,
    MISSING_POLICIES,
    NORMALISATIONS,
    TORQUE_DERIVATIVES,
)
from jointlab.design.duty import task_options
from jointlab.errors import BudgetError
from jointlab.models.arm import Arm
from jointlab.models.case import Reference
from jointlab.models.chain import PlanarChain
from jointlab.models.control import PositionPD
from jointlab.models.design_file import (
    DesignSpec,
    design_position,
)
from jointlab.models.physics import Physics, illustrative_catalog
from jointlab.models.references import Sinusoid
from jointlab.models.robot_file import load_robot
from jointlab.models.task import DutyCycle, Task, load_task
from jointlab.sim.budget import WORK_BUDGET
from jointlab.sim.parallel import dask_client
from jointlab.sim.simulate import CHUNK_SIZE, SimOptions
from jointlab.thesis.designs import (
    CUTOFF_HZ,
    POSITION_ALPHA,
    TORQUE_ALPHA,
)

ACTUATORS = ACTUATOR_KINDS
SPEEDS = ("all", "low", "medium", "high")


# --- number and path parsers of argparse (a bad value exits 2 naming the option) ---


def positive(text: str) -> float:
    """A finite number > 0."""
    value = float(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a finite number > 0, got {text!r}")
    return value


def non_negative(text: str) -> float:
    """A finite number >= 0."""
    value = float(text)
    if not (math.isfinite(value) and value >= 0):
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text!r}")
    return value


def finite(text: str) -> float:
    """A finite number."""
    value = float(text)
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text!r}")
    return value


def count(text: str) -> int:
    """An integer >= 0."""
    value = int(text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text!r}")
    return value


def count_positive(text: str) -> int:
    """An integer >= 1."""
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be an integer >= 1, got {text!r}")
    return value


def path(text: str) -> Path:
    """A file or folder path; an empty one is refused (``Path('')`` would mean ``.``)."""
    if not text.strip():
        raise argparse.ArgumentTypeError(f"must be a path, got {text!r}")
    return Path(text)


# --- comma lists, parsed in the handlers (a bad value raises ValueError naming the option) ---


def float_list(text: str, name: str) -> list[float]:
    """'1,2.5,3': finite numbers > 0."""
    try:
        values = [float(x) for x in text.split(",")]
    except ValueError:
        raise ValueError(f"{name} must be comma-separated numbers, got {text!r}") from None
    if not all(math.isfinite(v) and v > 0 for v in values):
        raise ValueError(f"{name} must all be finite and > 0, got {text!r}")
    return values


def parse_weights(text: str) -> list[float]:
    """The cost weights of --weights."""
    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise ValueError(f"--weights must be comma-separated numbers, got {text!r}") from None


MAX_SWEEP = 100_000
"""Most values a START:STOP:STEP sweep may expand to (each is a simulated candidate)."""


def parse_alphas(text: str) -> list[float]:
    """The α's of --alphas: START:STOP:STEP or a comma list, each > 1."""
    if not text.strip():
        raise ValueError("--alphas is empty: give START:STOP:STEP or a comma list")
    try:
        if ":" in text:
            start, stop, step = (float(x) for x in text.split(":"))
            if not step > 0 or stop < start:
                raise ValueError
            size = (stop - start) / step + 1
            if not size <= MAX_SWEEP:  # NaN too
                raise BudgetError(
                    f"--alphas {text}: {size:.3g} values, over the {MAX_SWEEP:,} a sweep may "
                    "have (memory budget): use a larger STEP"
                )
            values = [round(v, 10) for v in np.arange(start, stop + step / 2, step)]
        else:
            values = [float(x) for x in text.split(",")]
    except BudgetError:
        raise
    except ValueError:
        raise ValueError(
            f"--alphas must be START:STOP:STEP or a comma list, got {text!r}"
        ) from None
    if not all(math.isfinite(v) and v > 1 for v in values):
        raise ValueError(f"--alphas must all be finite and > 1 (α = ω_cl / ω_n), got {text!r}")
    return values


# --- the work budget of the commands that simulate ---


def add_budget_option(p: argparse.ArgumentParser) -> None:
    """--max-steps: the candidate-steps a simulation may take (jointlab.sim.budget)."""
    p.add_argument(
        "--max-steps",
        type=positive,
        metavar="N",
        help=f"allow N candidate-steps (substeps × candidates) per chunk; default "
        f"{WORK_BUDGET:g}: a run estimated beyond it is refused before it starts",
    )


# --- the motion test and the 1-DOF arm ---


def add_motion_options(p: argparse.ArgumentParser) -> None:
    """The thesis's motion test: q* = A sin 2πft over [0, duration], steady window."""
    p.add_argument("--freq", type=non_negative, default=2.0, help="reference frequency [Hz]")
    p.add_argument("--amplitude", type=finite, default=math.pi / 2, help="amplitude [rad]")
    p.add_argument(
        "--duration",
        type=positive,
        help="simulated time [s] (default 5, or each --task's own length)",
    )
    p.add_argument(
        "--steady-from", type=non_negative, default=0.5, help="start of the steady window [s]"
    )
    add_budget_option(p)


def check_window(args: argparse.Namespace) -> None:
    """The steady window must start before the end of the run."""
    if args.steady_from >= args.duration:
        raise ValueError(
            f"--steady-from ({args.steady_from}) must be below --duration ({args.duration})"
        )


DEFAULT_DURATION = 5.0
"""Simulated time of the thesis's motion test [s]."""


def motion(args: argparse.Namespace) -> tuple[Sinusoid, SimOptions]:
    """The reference and simulation options of the motion options."""
    if args.duration is None:
        args.duration = DEFAULT_DURATION
    check_window(args)
    options = SimOptions(duration=args.duration, steady_from=args.steady_from)
    nyquist = 0.5 / options.output_step
    if args.freq >= nyquist:
        raise ValueError(
            f"--freq {args.freq:g} Hz must be below {nyquist:g} Hz, half the rate of the "
            f"{options.output_step * 1e3:g}-ms output samples"
        )
    return Sinusoid(args.amplitude, args.freq), options


# --- tasks from data, robots from files (issue 14) ---


def add_task_options(p: argparse.ArgumentParser, robot: str | None = "arm") -> None:
    """--task FILE (repeatable), --task-weights W1,W2,... and --robot FILE (an "arm" or a
    "chain"; none where `robot` is None)."""
    g = p.add_argument_group("your own task and robot (docs/tasks.md)")
    g.add_argument(
        "--task",
        type=path,
        action="append",
        metavar="FILE",
        help="a task CSV (t and q, or q1..qn, or tau) instead of the sinusoid; repeatable: "
        "a duty cycle, its costs and energies the weighted sum",
    )
    g.add_argument(
        "--task-weights",
        metavar="W1,W2,...",
        help="one weight per --task (relative: normalised to sum 1; default equal)",
    )
    if robot is None:
        return
    g.add_argument(
        "--robot",
        dest="robot_file",
        type=path,
        metavar="FILE",
        help=f"a robot TOML ({'[arm]' if robot == 'arm' else '[[link]] per link'}) instead of "
        "the thesis's",
    )


def duty_cycle(args: argparse.Namespace) -> DutyCycle | None:
    """The tasks of --task with the weights of --task-weights (None without --task)."""
    files = getattr(args, "task", None) or []
    text = getattr(args, "task_weights", None)
    if not files:
        if text is not None:
            raise ValueError("--task-weights needs --task files (one weight per --task)")
        return None
    tasks = tuple(load_task(f) for f in files)
    weights: tuple[float, ...] | None = None
    if text is not None:
        weights = tuple(float_list(text, "--task-weights"))
        if len(weights) != len(tasks):
            raise ValueError(
                f"--task-weights has {len(weights)} weight(s) for {len(tasks)} --task file(s) "
                f"({', '.join(str(f) for f in files)}): give one weight per task"
            )
    return DutyCycle(tasks, weights)


@dataclasses.dataclass(frozen=True)
class Run:
    """One simulated run of a command: a reference, its options and its share."""

    label: str
    reference: Reference
    options: SimOptions
    weight: float = 1.0


def check_task(task: Task, joints: int, torque: bool, command: str) -> None:
    """A task must have the robot's joints, and be an angle task unless `torque`."""
    if task.n_joints != joints:
        columns = "q" if joints == 1 else f"q1..q{joints}"
        raise ValueError(
            f"--task {task.source}: {task.n_joints} joint column(s) ({', '.join(task.columns)}),"
            f" but {command} needs {joints} ({columns})"
        )
    if task.kind == "torque" and not torque:
        raise ValueError(
            f"--task {task.source}: a torque task (tau columns), but {command} tracks joint "
            "angles; give t and q columns (torque tasks run on simulate arm and compare arm)"
        )


def runs(args: argparse.Namespace, command: str, torque: bool, joints: int = 1) -> list[Run]:
    """The runs of the motion options or of --task/--task-weights (one per task)."""
    duty = duty_cycle(args)
    if duty is None:
        reference, options = motion(args)
        return [Run("sinusoid", reference, options)]
    runs_ = []
    for task, weight in zip(duty.tasks, duty.weights or (), strict=True):
        check_task(task, joints, torque, command)
        try:
            options = task_options(task, steady_from=args.steady_from, duration=args.duration)
        except ValueError as error:
            raise ValueError(f"--steady-from {args.steady_from:g}: {error}") from None
        runs_.append(Run(task.source, task, options, weight))
    return runs_


def task_settings(args: argparse.Namespace, runs_: list[Run]) -> dict[str, Any]:
    """The settings keys that say which task(s), weights, robot, design and catalogue."""
    tasks = getattr(args, "task", None)
    design = getattr(args, "design", None)
    catalog = getattr(args, "catalog", None)
    return {
        "tasks": [str(t) for t in tasks] if tasks else None,
        "task_weights": [r.weight for r in runs_] if tasks else None,
        "task_durations_s": [r.options.duration for r in runs_] if tasks else None,
        "robot": str(args.robot_file) if getattr(args, "robot_file", None) else None,
        "design": str(design) if design else None,
        "catalog": str(catalog) if catalog else None,
    }


def robot_file(args: argparse.Namespace, kind: str) -> Arm | PlanarChain | None:
    """The robot of --robot (None without it); an arm or a chain as the command needs."""
    if getattr(args, "robot_file", None) is None:
        return None
    robot = load_robot(args.robot_file)
    if kind == "arm" and not isinstance(robot, Arm):
        raise ValueError(
            f"--robot {args.robot_file}: a chain ([[link]] tables); this command needs an [arm]"
        )
    if kind == "chain" and not isinstance(robot, PlanarChain):
        raise ValueError(
            f"--robot {args.robot_file}: an [arm]; this command needs a chain ([[link]] tables)"
        )
    return robot


# --- catalogues: built-in, MGDB and user CSV folders (issue 15) ---

CATALOG_HELP = (
    f"{'|'.join(BUILTIN)} (real MGDB catalogues) or DIR: an MGDB folder (*_motors.csv, "
    "*_gearboxes.csv, *_compatibility.csv) or a jointlab folder (motors.csv, gearheads.csv, "
    "springs.csv)"
)


def add_catalog_option(p: argparse.ArgumentParser) -> None:
    """--catalog NAME|DIR."""
    p.add_argument("--catalog", type=path, metavar="NAME|DIR", help=CATALOG_HELP)


def catalog_format(folder: Path) -> str:
    """Which reader a --catalog takes: "mgdb" (built-in name or ``*_motors.csv`` in the
    folder) or "csv" (jointlab's ``motors.csv``/``gearheads.csv``/``springs.csv``)."""
    if is_mgdb(folder):
        if folder.is_dir() and any(
            (folder / f"{p}.csv").exists() for p in ("motors", "gearheads")
        ):
            raise ValueError(
                f"--catalog {folder}: the folder has both MGDB files (*_motors.csv) and "
                "jointlab files (motors.csv, gearheads.csv); keep one format per folder"
            )
        return "mgdb"
    if not folder.is_dir():
        raise ValueError(
            f"--catalog {folder}: not a built-in catalogue ({', '.join(BUILTIN)}) nor a folder"
        )
    return "csv"


def mgdb_catalog(args: argparse.Namespace) -> Catalog | None:
    """The MGDB catalogue of --catalog (with --springs), or None if it is no MGDB one."""
    folder = getattr(args, "catalog", None)
    if folder is None or catalog_format(folder) != "mgdb":
        return None
    for part in ("motors", "gearheads"):
        if getattr(args, part, None):
            raise ValueError(
                f"--{part} with --catalog {folder}: an MGDB catalogue brings its own {part} "
                "and their compatibility; give one or the other (--springs may be added)"
            )
    springs = getattr(args, "springs", None)
    catalog = load_mgdb(folder, springs=springs).catalog
    if springs is not None:
        check_rows(catalog, {"springs": springs})
    return catalog


def arm_catalog(args: argparse.Namespace) -> Catalog:
    """The catalogue in use: --catalog's, or the built-in one with each part list replaced
    by the user's file where given; an MGDB catalogue keeps its compatibility."""
    real = mgdb_catalog(args)
    if real is not None:
        return real
    if getattr(args, "catalog", None) is None and not (
        args.motors or args.gearheads or args.springs
    ):
        return thesis_catalog()
    base = thesis_catalog()
    user = user_parts(args)
    return Catalog(
        user.motors or base.motors,
        user.gearheads or base.gearheads,
        user.springs or base.springs,
        user.compatible,
    )


def with_illustrative(args: argparse.Namespace, catalog: Catalog) -> Catalog:
    """The catalogue with --illustrative-physics's values, its compatibility kept."""
    if not getattr(args, "illustrative_physics", False):
        return catalog
    return dataclasses.replace(illustrative_catalog(catalog), compatible=catalog.compatible)


# --- designs by name (issue 14, section 3; the rest in jointlab.cli.design_options) ---


def add_design_options(p: argparse.ArgumentParser) -> None:
    """--design FILE and the part flags (--motor, --qdd-motor, ...)."""
    g = p.add_argument_group("designs by name (ids from the catalogue in use)")
    g.add_argument(
        "--design",
        type=path,
        metavar="FILE",
        help="a design TOML: actuator, part ids per drive, α's, cutoff, derivative form",
    )
    for part in ("motor", "gearhead", "spring"):
        g.add_argument(f"--{part}", metavar="ID", help=f"{part} id of the (single) drive")
    for flag, (table, part) in DRIVE_FLAGS.items():
        g.add_argument(
            "--" + flag.replace("_", "-"), metavar="ID", help=f"{part} id of the {table.upper()}"
        )


def add_arm_options(p: argparse.ArgumentParser, *, design: bool = True) -> None:
    """The arm, its loops, the catalogue files and the physics switches."""
    d = Arm()
    add_motion_options(p)
    add_task_options(p, "arm")
    p.add_argument(
        "--cutoff",
        type=positive,
        help=f"low-pass cutoff of the redundant joint [Hz] (default {CUTOFF_HZ:g})",
    )
    p.add_argument("--load", type=non_negative, default=0.0, help="mass at the link tip [kg]")
    p.add_argument(
        "--load-model",
        choices=("gravity", "point-mass"),
        default="gravity",
        help="the load adds its weight only (thesis reading), or weight and inertia",
    )
    p.add_argument("--link-mass", type=positive, default=d.link_mass, help="[kg]")
    p.add_argument(
        "--link-inertia", type=positive, default=d.link_inertia, help="about the joint [kg·m²]"
    )
    p.add_argument(
        "--com", type=non_negative, default=d.com_distance, help="joint to centre of mass [m]"
    )
    p.add_argument("--length", type=positive, default=d.length, help="link length [m]")
    p.add_argument(
        "--position-alpha",
        type=positive,
        help=f"α of the position loop (gains by pole placement on the DD arm; default "
        f"{POSITION_ALPHA:g})",
    )
    p.add_argument(
        "--torque-alpha",
        type=positive,
        help=f"α of the SEA torque loop (default {TORQUE_ALPHA:g})",
    )
    p.add_argument(
        "--torque-derivative",
        choices=TORQUE_DERIVATIVES,
        help="SEA loop derivative on the measured torque (default) or on the error",
    )
    p.add_argument("--saturate", action="store_true", help="clip motor torques at stall")
    add_catalog_option(p)
    p.add_argument("--motors", type=path, help="motor catalogue CSV (default: built-in)")
    p.add_argument("--gearheads", type=path, help="gearhead catalogue CSV")
    p.add_argument("--springs", type=path, help="spring catalogue CSV")
    if design:
        add_design_options(p)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    add_physics_options(p)


def add_physics_options(p: argparse.ArgumentParser) -> None:
    """Switches of jointlab.Physics (Sec. 7.3); all off: the thesis's motor model."""
    g = p.add_argument_group("motor physics beyond the thesis (off by default)")
    g.add_argument("--coulomb", action="store_true", help="smoothed Coulomb friction")
    g.add_argument(
        "--coulomb-speed", type=positive, default=1.0, help="ω_s of τ_c tanh(ω/ω_s) [rad/s]"
    )
    g.add_argument(
        "--voltage-envelope",
        action="store_true",
        help="feasibility by the voltage-limited speed–torque envelope",
    )
    g.add_argument("--envelope", choices=ENVELOPE_QUADRANTS, default="symmetric")
    g.add_argument("--thermal", action="store_true", help="first-order winding temperature")
    g.add_argument("--ambient", type=finite, default=25.0, help="ambient temperature [°C]")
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


def physics(args: argparse.Namespace) -> Physics:
    """The Physics of the physics switches."""
    return Physics(
        coulomb=args.coulomb,
        coulomb_speed=args.coulomb_speed,
        voltage_envelope=args.voltage_envelope,
        envelope=args.envelope,
        thermal=args.thermal,
        ambient_temperature=args.ambient,
        missing=args.missing,
    )


def arm_robot(args: argparse.Namespace) -> Arm:
    """The arm of --robot, or of the link flags (--link-mass, ..., --load)."""
    robot = robot_file(args, "arm")
    d = Arm()
    flags = {
        "--link-mass": args.link_mass != d.link_mass,
        "--link-inertia": args.link_inertia != d.link_inertia,
        "--com": args.com != d.com_distance,
        "--length": args.length != d.length,
        "--load": args.load != 0.0,
        "--load-model": args.load_model != "gravity",
    }
    if robot is not None:
        given = [flag for flag, changed in flags.items() if changed]
        if given:
            raise ValueError(
                f"--robot {args.robot_file} gives the arm; leave out {', '.join(given)} (or put "
                "them in the file)"
            )
        assert isinstance(robot, Arm)
        return robot
    link = dict(
        link_mass=args.link_mass,
        link_inertia=args.link_inertia,
        com_distance=args.com,
        length=args.length,
    )
    return Arm(**link, load_mass=args.load, load_model=args.load_model.replace("-", "_"))


# --- progress, executors and the component selection ---


@contextlib.contextmanager
def progress(args: argparse.Namespace, label: str) -> Iterator[Callable[[float], None] | None]:
    """A progress bar on stderr for sweeps over a second; none under --json or off a tty."""
    if args.json or not sys.stderr.isatty():
        yield None
        return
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


def user_parts(args: argparse.Namespace) -> Catalog:
    """The user's catalogue (--catalog NAME|DIR and/or --motors/--gearheads/--springs).

    A built-in name or a folder with ``*_motors.csv`` is read as MGDB (:func:`load_mgdb`,
    its compatibility kept); another folder as jointlab's CSV files (``motors.csv``,
    ``gearheads.csv``, ``springs.csv``; see :func:`catalog_format`).
    """
    real = mgdb_catalog(args)
    if real is not None:
        return real
    paths = {}
    if getattr(args, "catalog", None):
        catalog_format(args.catalog)
        for part in ("motors", "gearheads", "springs"):
            if (args.catalog / f"{part}.csv").exists():
                paths[part] = args.catalog / f"{part}.csv"
        if not paths:
            raise ValueError(
                f"--catalog {args.catalog}: the folder has no motors.csv, gearheads.csv "
                "or springs.csv"
            )
    for part in ("motors", "gearheads", "springs"):
        if getattr(args, part):
            paths[part] = getattr(args, part)
    user = load_catalog(paths.get("motors"), paths.get("gearheads"), paths.get("springs"))
    check_rows(user, paths)
    return user


def check_rows(catalog: Catalog, paths: dict[str, Path | None]) -> None:
    """A catalogue file the user gave must hold parts: a header-only file is an error,
    never a silent fall-back to the built-in catalogue."""
    for part, file in paths.items():
        if file is not None and not getattr(catalog, part):
            raise ValueError(f"{file}: no {part} in it (only a header?)")


def add_executor_options(p: argparse.ArgumentParser, chunks: bool = True) -> None:
    """--workers / --scheduler (and --chunk-size): where the candidates are simulated."""
    where = p.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", type=count_positive, metavar="N", help="run chunks on N local processes"
    )
    where.add_argument(
        "--scheduler",
        metavar="ADDRESS",
        help="run chunks on the Dask cluster whose scheduler is at ADDRESS (tcp://host:port)",
    )
    if chunks:
        p.add_argument(
            "--chunk-size",
            type=count_positive,
            default=CHUNK_SIZE,
            metavar="N",
            help=f"candidates simulated together at most (default {CHUNK_SIZE})",
        )


class OnDemandPool(ProcessPoolExecutor):
    """A process pool that starts a worker only when a chunk finds none idle.

    So ``--workers 1000`` for one chunk of work starts one process, not 1000.  Workers
    come from a fork server (Python starts fork-based pools' workers all at once).
    """

    def __init__(self, workers: int) -> None:
        super().__init__(workers, mp_context=multiprocessing.get_context("forkserver"))
        self.submitted = 0

    def submit(self, fn, /, *args, **kwargs):
        self.submitted += 1
        return super().submit(fn, *args, **kwargs)


@contextlib.contextmanager
def executor(args: argparse.Namespace) -> Iterator[Executor | None]:
    """The executor of --workers / --scheduler (None: here, in this process)."""
    if getattr(args, "scheduler", None) is not None and not args.scheduler.strip():
        raise ValueError("--scheduler is empty: give the scheduler's address, tcp://host:port")
    if getattr(args, "scheduler", None):
        client = dask_client(args.scheduler)
        try:
            yield client.get_executor()
        finally:
            client.close()
    elif getattr(args, "workers", None):
        with OnDemandPool(args.workers) as pool:
            yield pool
        if pool.submitted < args.workers:
            print(
                f"jointlab: warning: --workers {args.workers}: only {pool.submitted} chunk(s) "
                f"of work, so at most {pool.submitted} process(es) were started",
                file=sys.stderr,
            )
    else:
        yield None


def add_selection_options(p: argparse.ArgumentParser, weights: str) -> None:
    """Catalogue, weights, motion test or tasks, window, normalisation, executor, output."""
    add_catalog_option(p)
    p.add_argument("--motors", type=path, help="motor catalogue CSV")
    p.add_argument("--gearheads", type=path, help="gearhead catalogue CSV")
    p.add_argument("--springs", type=path, help="spring catalogue CSV")
    p.add_argument("--weights", default=weights, help=f"cost weights (default {weights})")
    add_motion_options(p)
    add_task_options(p, "arm")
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
        type=positive,
        metavar="KG",
        help="candidates heavier than this are infeasible [kg]",
    )
    add_executor_options(p)
    p.add_argument("--out", type=path, metavar="DIR", help="write tables and figures")
    p.add_argument("--json", action="store_true", help="print one JSON object")


def thesis_gains(arm: Arm, alpha: float = POSITION_ALPHA) -> PositionPD:
    """The thesis's position gains rule on `arm`: pole placement on the DD arm with the
    thesis's DD motor (Sec. 3.1), the tip load left out (Table 5.1)."""
    spec = DesignSpec("dd", THESIS_PARTS["dd"], position_alpha=alpha)
    return design_position(spec, dataclasses.replace(arm, load_mass=0.0), thesis_catalog())


def selection_options(
    args: argparse.Namespace, command: str, duty: bool = True
) -> tuple[dict[str, Any], list[Run]]:
    """The keyword arguments of select_qdd / select_sea from the selection options, and
    the runs (the sinusoid, or one per --task); several tasks only where `duty`."""
    runs_ = runs(args, command, torque=False)
    kwargs: dict[str, Any] = dict(
        window=args.window, normalisation=args.normalisation, mass_limit=args.mass_limit
    )
    robot = robot_file(args, "arm")
    if robot is not None:
        assert isinstance(robot, Arm)
        kwargs |= {"arm": robot, "position": thesis_gains(robot)}
    if len(runs_) > 1:
        if not duty:
            raise ValueError(
                f"--task: {command} takes one task ({len(runs_)} given); a duty cycle of "
                "several runs on select qdd|sea, simulate arm and compare arm"
            )
        tasks = tuple(r.reference for r in runs_)
        kwargs |= {
            "duty": DutyCycle(tasks, tuple(r.weight for r in runs_)),  # type: ignore[arg-type]
            "options": runs_[0].options,
        }
    else:
        kwargs |= {"reference": runs_[0].reference, "options": runs_[0].options}
    return kwargs, runs_
