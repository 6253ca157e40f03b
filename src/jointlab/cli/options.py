"""Shared options of the commands, their parsers, and what they build (no physics here)."""

from __future__ import annotations

import argparse
import contextlib
import math
import multiprocessing
import sys
from collections.abc import Callable, Iterator
from concurrent.futures import Executor, ProcessPoolExecutor
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from jointlab.components.catalog import Catalog, load_catalog, thesis_catalog
from jointlab.constants import (
    ACTUATOR_KINDS,
    ENVELOPE_QUADRANTS,
    MISSING_POLICIES,
    NORMALISATIONS,
    TORQUE_DERIVATIVES,
)
from jointlab.errors import BudgetError
from jointlab.models.arm import Arm
from jointlab.models.control import PositionPD
from jointlab.models.physics import Physics, illustrative_catalog
from jointlab.models.references import Sinusoid
from jointlab.sim.budget import WORK_BUDGET
from jointlab.sim.parallel import dask_client
from jointlab.sim.simulate import CHUNK_SIZE, SimOptions
from jointlab.thesis.designs import CUTOFF_HZ, POSITION_ALPHA, TORQUE_ALPHA, thesis_position_pd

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
    p.add_argument("--duration", type=positive, default=5.0, help="simulated time [s]")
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


def motion(args: argparse.Namespace) -> tuple[Sinusoid, SimOptions]:
    """The reference and simulation options of the motion options."""
    check_window(args)
    options = SimOptions(duration=args.duration, steady_from=args.steady_from)
    nyquist = 0.5 / options.output_step
    if args.freq >= nyquist:
        raise ValueError(
            f"--freq {args.freq:g} Hz must be below {nyquist:g} Hz, half the rate of the "
            f"{options.output_step * 1e3:g}-ms output samples"
        )
    return Sinusoid(args.amplitude, args.freq), options


def add_arm_options(p: argparse.ArgumentParser) -> None:
    """The arm, its loops, the catalogue files and the physics switches."""
    d = Arm()
    add_motion_options(p)
    p.add_argument(
        "--cutoff",
        type=positive,
        default=CUTOFF_HZ,
        help="low-pass cutoff of the redundant joint [Hz]",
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
        default=POSITION_ALPHA,
        help="α of the position loop (gains by pole placement on the DD arm)",
    )
    p.add_argument(
        "--torque-alpha", type=positive, default=TORQUE_ALPHA, help="α of the SEA torque loop"
    )
    p.add_argument(
        "--torque-derivative",
        choices=TORQUE_DERIVATIVES,
        default="measured",
        help="SEA loop derivative on the measured torque or on the error",
    )
    p.add_argument("--saturate", action="store_true", help="clip motor torques at stall")
    p.add_argument("--motors", type=path, help="motor catalogue CSV (default: built-in)")
    p.add_argument("--gearheads", type=path, help="gearhead catalogue CSV")
    p.add_argument("--springs", type=path, help="spring catalogue CSV")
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


def arm_catalog(args: argparse.Namespace) -> Catalog:
    """The built-in catalogue, each part list replaced by the user's file where given."""
    if not (args.motors or args.gearheads or args.springs):
        return thesis_catalog()
    base = thesis_catalog()
    user = load_catalog(args.motors, args.gearheads, args.springs)
    given = {"motors": args.motors, "gearheads": args.gearheads, "springs": args.springs}
    check_rows(user, given)
    return Catalog(
        user.motors or base.motors, user.gearheads or base.gearheads, user.springs or base.springs
    )


def arm_setup(
    args: argparse.Namespace,
) -> tuple[Catalog, Arm, Sinusoid, PositionPD, SimOptions]:
    """Catalogue, arm, reference, position gains and options from the shared options."""
    reference, options = motion(args)
    catalog = arm_catalog(args)
    if getattr(args, "illustrative_physics", False):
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
    """The user's catalogue files (--catalog DIR and/or --motors/--gearheads/--springs)."""
    paths = {}
    if args.catalog:
        if not args.catalog.is_dir():
            raise ValueError(f"--catalog {args.catalog}: not a folder")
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
    """Catalogue, weights, motion test, window, normalisation, executor and output."""
    p.add_argument(
        "--catalog",
        type=path,
        metavar="DIR",
        help="folder with motors.csv, gearheads.csv, springs.csv",
    )
    p.add_argument("--motors", type=path, help="motor catalogue CSV")
    p.add_argument("--gearheads", type=path, help="gearhead catalogue CSV")
    p.add_argument("--springs", type=path, help="spring catalogue CSV")
    p.add_argument("--weights", default=weights, help=f"cost weights (default {weights})")
    add_motion_options(p)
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


def selection_options(args: argparse.Namespace) -> dict[str, Any]:
    """The keyword arguments of select_qdd / select_sea from the selection options."""
    reference, options = motion(args)
    return dict(
        reference=reference,
        options=options,
        window=args.window,
        normalisation=args.normalisation,
        mass_limit=args.mass_limit,
    )
