"""Co-design of hardware and controller (thesis Sec. 7.3, future work 2).

The thesis chooses the actuator's parts first (Ch. 4) and tunes the controller gains and
the low-pass cutoff afterwards by hand (Sec. 3.1, 4.2.4, 5.3.1).  Here the catalogue
choice (QDD motor × gearhead, SEA motor × gearhead × spring), the position-loop α, the
SEA torque-loop α and the cutoff are chosen *together*, for three objectives on the
thesis's arm task (q* = A sin 2πft):

- energy loss: heat + friction of every motor over the steady window [J];
- tracking error: RMS position error [rad] (steady window by default);
- actuator mass [kg].

A design is feasible when it does not diverge and every motor stays within its stall
torque and no-load speed over the steady window: its
:class:`~jointlab.sim.feasibility.FeasibilityReport` (``BatchResult.feasibility``).

The optimiser is SciPy's differential evolution with integer catalogue indices, run on
several scalarisations (augmented Chebyshev or weighted sums over a set of weight
vectors).  Every population of every run is one :func:`jointlab.simulate` call: the runs
advance in lockstep and the populations of one generation are simulated together.  Every
evaluated design goes into an archive; the front is its non-dominated feasible subset.
"""

from __future__ import annotations

import itertools
import math
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from jointlab.components.actuators import QuasiDirectDrive, Redundant, SeriesElastic
from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.constants import Window
from jointlab.design.codesign_config import (
    _COMPONENTS,
    _REALS,
    CODESIGN_OBJECTIVES,
    THESIS_DESIGN,
    CodesignConfig,
    Levels,
)
from jointlab.design.pareto import dominates, pareto_mask, scalarise
from jointlab.errors import UnknownComponentError
from jointlab.models.case import Case, Joint
from jointlab.models.control import JointController, LowPassSplit, TorqueLoop
from jointlab.sim.feasibility import Check
from jointlab.sim.results import BatchResult
from jointlab.sim.simulate import simulate
from jointlab.tables import json_ready, nullable
from jointlab.thesis.designs import (
    POSITION_ALPHA,
    thesis_case,
    thesis_position_pd,
)

if TYPE_CHECKING:
    import pandas as pd


# ----------------------------------------------------------------------------- numerics


# -------------------------------------------------------------------------- design space


@dataclass(frozen=True)
class _Variable:
    name: str
    values: tuple  # component candidates, or Levels values; empty for an interval
    low: float = math.nan
    high: float = math.nan

    @property
    def free(self) -> bool:
        return len(self.values) > 1 or (not self.values and self.low < self.high)

    @property
    def integer(self) -> bool:
        return bool(self.values)


def _space(config: CodesignConfig, catalog: Catalog) -> tuple[_Variable, ...]:
    out = []
    for name in config.variables():
        if name in _COMPONENTS:
            out.append(_Variable(name, _candidates(config, catalog, name)))
            continue
        bound = getattr(config, name)
        if isinstance(bound, Levels):
            out.append(_Variable(name, bound.values))
        elif isinstance(bound, tuple):
            out.append(_Variable(name, (), bound[0], bound[1]))
        else:
            out.append(_Variable(name, (bound,)))
    return tuple(out)


def _candidates(config: CodesignConfig, catalog: Catalog, name: str) -> tuple:
    option, part, table = _COMPONENTS[name]
    chosen = getattr(config, option)
    if chosen is None or isinstance(chosen, str):
        table = chosen or table
        items = getattr(catalog.from_table(table), part)
        if not items:
            raise ValueError(f"{option}: thesis table {table!r} has no {part} in the catalogue")
        return tuple(items)
    find = {"motors": catalog.motor, "gearheads": catalog.gearhead, "springs": catalog.spring}
    try:
        return tuple(find[part](i) for i in chosen)
    except UnknownComponentError as error:
        raise UnknownComponentError(f"{option}: {error}") from None


def codesign_case(
    design: Mapping[str, Any], config: CodesignConfig | None = None, catalog: Catalog | None = None
) -> Case:
    """The simulation case of one design on the configured task.

    Parameters
    ----------
    design : mapping
        The family's variables (:data:`FAMILY_VARIABLES`): component ids, α's [-] and
        ``cutoff_hz`` [Hz].  :data:`THESIS_DESIGN` is the thesis's.
    config : CodesignConfig, optional
        Family and task (default: the redundant joint on the thesis's task).
    catalog : Catalog, optional
        Where the ids are looked up (default: the built-in catalogue).
    """
    config = config or CodesignConfig()
    catalog = catalog or thesis_catalog()
    missing = [v for v in config.variables() if v not in design]
    if missing:
        raise ValueError(f"design lacks {', '.join(missing)} (family {config.family})")
    return _build_case(config, {k: design[k] for k in config.variables()}, catalog)


def _build_case(config: CodesignConfig, design: Mapping[str, Any], catalog: Catalog) -> Case:
    d = dict(design)
    for name in ("qdd_motor", "sea_motor"):
        if isinstance(d.get(name), str):
            d[name] = catalog.motor(d[name])
    for name in ("qdd_gearhead", "sea_gearhead"):
        if isinstance(d.get(name), str):
            d[name] = catalog.gearhead(d[name])
    if isinstance(d.get("spring"), str):
        d["spring"] = catalog.spring(d["spring"])
    # position gains as in Table 5.1: pole placement on the DD arm without the load
    position = thesis_position_pd(alpha=float(d["position_alpha"]))
    torque = split = None
    if config.family == "qdd":
        actuator: Any = QuasiDirectDrive(d["qdd_motor"], d["qdd_gearhead"])
    else:
        sea = SeriesElastic(d["sea_motor"], d["sea_gearhead"], d["spring"])
        torque = TorqueLoop.from_alpha(sea.elastic, d["spring"].stiffness, d["torque_alpha"])
        actuator = sea
        if config.family == "redundant":
            actuator = Redundant(QuasiDirectDrive(d["qdd_motor"], d["qdd_gearhead"]), sea)
            split = LowPassSplit(float(d["cutoff_hz"]))
    controller = JointController(position, torque, split)
    return Case(config.arm(), (Joint(actuator, controller),), config.reference())


def _metrics(batch: BatchResult, cases: Sequence[Case], window: Window) -> list[dict[str, Any]]:
    """Objectives, feasibility and limits of each case of a batch."""
    energy = batch.total_loss("steady")
    heat = batch.heat("steady").sum(axis=1)
    friction = batch.friction("steady").sum(axis=1)
    error = batch.rms_error(window)[:, 0]
    with np.errstate(invalid="ignore"):
        torque_ratio = batch.peak_torque / batch.stall_torque
        speed_ratio = batch.peak_speed / batch.no_load_speed
    rows = []
    for i, case in enumerate(cases):
        actuator = case.joints[0].actuator
        row: dict[str, Any] = {
            "energy_J": float(energy[i]),
            "rms_error_rad": float(error[i]),
            "mass_kg": float(actuator.mass),
            "heat_J": float(heat[i]),
            "friction_J": float(friction[i]),
        }
        report = batch.feasibility(i)
        violated = []
        for m, name in enumerate(batch.motor_names):
            row[f"{name}_torque_ratio"] = float(torque_ratio[i, m])
            row[f"{name}_speed_ratio"] = float(speed_ratio[i, m])
            for check in report.failed if report.status == "ok" else ():
                if check.subject == name:
                    violated.append(_violated(check))
        ok = bool(batch.ok[i])
        if ok:
            over = np.maximum(0.0, torque_ratio[i] - 1) + np.maximum(0.0, speed_ratio[i] - 1)
            violation = float(over.sum())
        else:
            violation = math.inf
            violated.append(str(batch.message[i]))
        row["status"] = str(batch.status[i])
        row["feasible"] = report.feasible
        row["violation"] = violation
        row["violated"] = "; ".join(violated)
        rows.append(row)
    return rows


def _violated(check: Check) -> str:
    """A failed check as the archive's ``violated`` text: a peak as a multiple of its
    limit (e.g. "qdd torque 1.072 × stall"), any other check by its report message."""
    label = {"torque": "stall", "speed": "no-load"}.get(check.name)
    if label is None or check.value is None or not check.limit:
        return check.message
    return f"{check.subject} {check.name} {check.value / check.limit:.3f} × {label}"


def _design_columns(config: CodesignConfig, design: Mapping[str, Any]) -> dict[str, Any]:
    """Readable columns of a design (ids, ratios, stiffness, α's, gains, cutoff)."""
    out: dict[str, Any] = {}
    for name in config.variables():
        value = design[name]
        if name in _COMPONENTS:
            out[f"{name}_id"] = value.id
        else:
            out[name] = float(value)
    if "qdd_gearhead" in design:
        out["qdd_ratio"] = design["qdd_gearhead"].ratio
    if "sea_gearhead" in design:
        out["sea_ratio"] = design["sea_gearhead"].ratio
        out["stiffness_Nm_rad"] = design["spring"].stiffness
    return out


def _gains(case: Case) -> dict[str, float]:
    c = case.joints[0].controller
    out = {"position_kp": c.position.kp, "position_kd": c.position.kd}
    if c.torque is not None:
        out |= {"torque_kp": c.torque.kp, "torque_kd": c.torque.kd}
    return out


class _Evaluator:
    """Decodes DE vectors, simulates the unseen designs in one batch, keeps the archive."""

    def __init__(self, config: CodesignConfig, space: tuple[_Variable, ...]) -> None:
        self.config = config
        self.space = space
        self.free = [v for v in space if v.free]
        self.cache: dict[tuple, dict[str, Any]] = {}
        self.generation = 0

    def key(self, x: np.ndarray) -> tuple:
        """The design key of one DE vector: an index per discrete variable, else a float."""
        out, free = [], iter(x)
        for v in self.space:
            if not v.free:
                out.append(0 if v.integer else v.low)
            elif v.integer:
                out.append(int(round(float(next(free)))))
            else:
                out.append(float(next(free)))
        return tuple(out)

    def vector(self, key: tuple) -> np.ndarray:
        return np.array([k for k, v in zip(key, self.space, strict=True) if v.free], float)

    def design(self, key: tuple) -> dict[str, Any]:
        return {
            v.name: (v.values[k] if v.integer else k) for k, v in zip(key, self.space, strict=True)
        }

    def evaluate(self, keys: Sequence[tuple], runs: Sequence[int]) -> list[dict[str, Any]]:
        """Rows of these designs; the unseen ones are simulated together.

        `runs` names the DE run that asked for each key (-1: exhaustive search); a new
        design is credited to the first run that asked for it.
        """
        first: dict[tuple, int] = {}
        for k, run in zip(keys, runs, strict=True):
            if k not in self.cache and k not in first:
                first[k] = run
        new = list(first)
        if new:
            designs = [self.design(k) for k in new]
            catalog = Catalog()  # components are objects already
            cases = [_build_case(self.config, d, catalog) for d in designs]
            batch = simulate(cases, self.config.options())
            metrics = _metrics(batch, cases, self.config.error_window)
            for k, d, c, m in zip(new, designs, cases, metrics, strict=True):
                self.cache[k] = {
                    "run": first[k],
                    "generation": self.generation,
                    **_design_columns(self.config, d),
                    **_gains(c),
                    **m,
                }
        return [self.cache[k] for k in keys]


def _objective_array(rows: Sequence[Mapping[str, Any]]) -> np.ndarray:
    return np.array([[r[name] for name, _, _ in CODESIGN_OBJECTIVES] for r in rows], dtype=float)


def _scores(rows, weights, config: CodesignConfig, scale) -> np.ndarray:
    """What DE minimises: a feasible design's scalarisation s ≥ 0 mapped to s / (1 + s)
    in [0, 1); an infeasible one's violation v mapped to 1 + v / (1 + v) in [1, 2); a
    diverged one 2.  Both maps are monotone, so feasible designs always beat infeasible
    ones, less violating infeasible ones beat more violating ones, and no penalty
    constant has to exceed every feasible score."""
    f = _objective_array(rows)
    score = scalarise(f, weights, scale, config.scalarisation, config.rho)
    violation = np.array([r["violation"] for r in rows], dtype=float)
    feasible = np.array([r["feasible"] for r in rows], dtype=bool)
    with np.errstate(invalid="ignore"):
        infeasible = np.where(np.isfinite(violation), 1.0 + violation / (1.0 + violation), 2.0)
        good = feasible & np.isfinite(score)
        s = np.where(good, score, 0.0)
        return np.where(good, s / (1.0 + s), infeasible)


class _Aborted(Exception):
    """Another run failed; this one stops."""


class _Lockstep:
    """Runs DE instances in threads; their generations are evaluated together.

    Each run's objective call blocks until every active run has submitted its population;
    the last one to arrive evaluates the union (one ``simulate`` call) for all.
    """

    def __init__(self, evaluate: Callable[[dict[int, np.ndarray]], dict[int, np.ndarray]], n):
        self._evaluate = evaluate
        self._cv = threading.Condition()
        self._active = n
        self._pending: dict[int, np.ndarray] = {}
        self._results: dict[int, np.ndarray] = {}
        self.error: BaseException | None = None

    def call(self, run: int, x: np.ndarray) -> np.ndarray:
        with self._cv:
            if self.error is not None:
                raise _Aborted
            self._pending[run] = x
            self._flush()
            while run not in self._results and self.error is None:
                self._cv.wait()
            if self.error is not None:
                raise _Aborted
            return self._results.pop(run)

    def done(self, run: int) -> None:
        with self._cv:
            self._active -= 1
            self._flush()

    def abort(self, error: BaseException) -> None:
        with self._cv:
            if self.error is None:
                self.error = error
            self._cv.notify_all()

    def _flush(self) -> None:  # the lock is held
        if self.error is not None or not self._pending or len(self._pending) < self._active:
            return
        batch = dict(sorted(self._pending.items()))
        self._pending.clear()
        try:
            self._results.update(self._evaluate(batch))
        except BaseException as error:
            self.error = error
        self._cv.notify_all()


# ------------------------------------------------------------------------------ results


@dataclass(frozen=True)
class CodesignResult:
    """The outcome of :func:`codesign`.

    Attributes
    ----------
    config : CodesignConfig
    front : pandas.DataFrame
        The non-dominated feasible designs, lowest energy first: design variables,
        component ids, gains, objectives (``energy_J``, ``rms_error_rad``, ``mass_kg``),
        heat and friction, peak/limit ratios per motor, ``feasible``, and
        ``dominates_thesis``.
    archive : pandas.DataFrame
        Every distinct design evaluated, in the order first evaluated (``run``,
        ``generation``), with the same columns; missing values of diverged designs are
        ``<NA>``.
    thesis : dict
        The thesis's design (:data:`THESIS_DESIGN`) on the same task: the same columns.
    scale : tuple of float
        The objective scales of the scalarisations. [J, rad, kg]
    runs : tuple of dict
        Per weight vector: weights, generations, evaluations, DE message, best row.
    evaluations : int
        Objective evaluations requested by DE (with repeats).
    runtime_s : float
        Wall time. [s]
    """

    config: CodesignConfig
    front: Any
    archive: Any
    thesis: dict[str, Any]
    scale: tuple[float, float, float]
    runs: tuple[dict[str, Any], ...] = field(repr=False)
    evaluations: int = 0
    runtime_s: float = math.nan

    @property
    def dominating(self) -> pd.DataFrame:
        """Front designs that dominate the thesis design (empty when none does)."""
        return self.front[self.front["dominates_thesis"]].reset_index(drop=True)

    @property
    def dominance(self) -> str:
        """One sentence: whether any front design dominates the thesis design."""
        n = int(self.front["dominates_thesis"].sum()) if len(self.front) else 0
        t = self.thesis
        what = (
            f"the thesis design ({t['energy_J']:.4g} J, {t['rms_error_rad']:.4g} rad, "
            f"{t['mass_kg']:.4g} kg, {'feasible' if t['feasible'] else 'infeasible'})"
        )
        if n == 0:
            return f"none of the {len(self.front)} front designs dominates {what}"
        return f"{n} of the {len(self.front)} front designs dominate {what}"

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``jointlab codesign --json`` (schema in the README)."""
        c = self.config

        def bound(b):
            if isinstance(b, Levels):
                return {"levels": list(b.values)}
            return list(b) if isinstance(b, tuple) else b

        return {
            "family": c.family,
            "task": {
                "frequency_Hz": c.frequency_hz,
                "amplitude_rad": c.amplitude,
                "load_kg": c.load_mass,
                "load_model": c.load_model,
                "duration_s": c.duration,
                "steady_from_s": c.steady_from,
                "error_window": c.error_window,
            },
            "variables": list(c.variables()),
            "bounds": {n: bound(getattr(c, n)) for n in c.variables() if n in _REALS},
            "optimiser": {
                "method": "scipy.optimize.differential_evolution",
                "maxiter": c.maxiter,
                "popsize": c.popsize,
                "seed": c.seed,
                "scalarisation": c.scalarisation,
                "rho": c.rho,
                "weights": [list(w) for w in c.weights],
            },
            "objectives": [
                {"name": n, "meaning": m, "unit": u} for n, m, u in CODESIGN_OBJECTIVES
            ],
            "scale": list(self.scale),
            "evaluations": self.evaluations,
            "designs_simulated": len(self.archive),
            "feasible_designs": int(self.archive["feasible"].sum()),
            "runtime_s": self.runtime_s,
            "runs": [json_ready(r) for r in self.runs],
            "thesis": json_ready(self.thesis),
            "front": [json_ready(r) for r in self.front.to_dict("records")],
            "dominating_thesis": [json_ready(r) for r in self.dominating.to_dict("records")],
            "dominance": self.dominance,
        }

    def plot(self, ax=None):
        """The front; see :func:`jointlab.plotting.plot_codesign_front`."""
        from jointlab.plotting import plot_codesign_front

        return plot_codesign_front(self, ax=ax)


def _frame(rows: Sequence[Mapping[str, Any]]) -> pd.DataFrame:
    import pandas as pd

    frame = pd.DataFrame(list(rows))
    numeric = [c for c in frame.columns if frame[c].dtype.kind == "f"]
    frame[numeric] = frame[numeric].where(np.isfinite(frame[numeric]))
    return nullable(frame)


def _front(archive: pd.DataFrame, thesis: Mapping[str, Any]) -> pd.DataFrame:
    names = [n for n, _, _ in CODESIGN_OBJECTIVES]
    feasible = archive["feasible"].to_numpy(bool)
    f = archive[names].to_numpy(float, na_value=np.nan)
    mask = np.zeros(len(archive), bool)
    mask[feasible] = pareto_mask(f[feasible])
    front = archive[mask].copy()
    t = np.array([thesis[n] for n in names], dtype=float)
    front["dominates_thesis"] = dominates(f[mask], t) if mask.any() else np.zeros(0, bool)
    order = np.lexsort((front["mass_kg"].to_numpy(float), front["energy_J"].to_numpy(float)))
    return front.iloc[order].reset_index(drop=True)


def _evaluate_thesis(config: CodesignConfig) -> dict[str, Any]:
    case = thesis_case(
        config.family,
        arm=config.arm(),
        reference=config.reference(),
        position=thesis_position_pd(alpha=POSITION_ALPHA),
    )
    batch = simulate(case, config.options())
    catalog = thesis_catalog()
    design = {n: THESIS_DESIGN[n] for n in config.variables()}
    objects = dict(design)
    for name in config.variables():
        if name in _COMPONENTS:
            part = _COMPONENTS[name][1]
            objects[name] = {
                "motors": catalog.motor,
                "gearheads": catalog.gearhead,
                "springs": catalog.spring,
            }[part](design[name])
    return {
        **_design_columns(config, objects),
        **_gains(case),
        **_metrics(batch, [case], config.error_window)[0],
    }


def _resolve(config, catalog, options):
    if config is None:
        config = CodesignConfig(**options)
    elif options:
        config = replace(config, **options)
    return config, catalog or thesis_catalog()


def _scale(config: CodesignConfig, thesis: Mapping[str, Any]) -> tuple[float, float, float]:
    if config.scale is not None:
        return config.scale
    values = tuple(float(thesis[n]) for n, _, _ in CODESIGN_OBJECTIVES)
    if not all(math.isfinite(v) and v > 0 for v in values):
        raise ValueError(
            f"the thesis design's objectives {values} cannot scale the scalarisation on "
            "this task; give scale=(energy_J, rms_error_rad, mass_kg)"
        )
    return (values[0], values[1], values[2])


def codesign(
    config: CodesignConfig | None = None,
    *,
    catalog: Catalog | None = None,
    progress: Callable[[float], None] | None = None,
    **options: Any,
) -> CodesignResult:
    """Co-design catalogue parts, loop α's and cutoff for the arm task (Sec. 7.3).

    One differential-evolution run (``scipy.optimize.differential_evolution``, integer
    catalogue indices, ``vectorized=True``, ``updating="deferred"``, no polish, seeded)
    per weight vector of ``config.weights``, minimising the scalarised objectives
    (:func:`scalarise`, scaled by the thesis design's objectives unless
    ``config.scale``), infeasible designs ranked after every feasible one by their
    violation (see ``_scores``).  The runs advance in lockstep: one generation of all of
    them is one :func:`simulate` call over the designs not evaluated before.  The front
    is the non-dominated feasible subset of every design evaluated (:func:`pareto_mask`).

    Parameters
    ----------
    config : CodesignConfig, optional
        Task, design space and budget; keyword `options` build or override it.
    catalog : Catalog, optional
        Where component ids and tables are looked up (default: built-in).
    progress : callable, optional
        Called with the fraction of generations done, in [0, 1].

    Returns
    -------
    CodesignResult
    """
    from scipy.optimize import differential_evolution

    start = time.perf_counter()
    config, catalog = _resolve(config, catalog, options)
    space = _space(config, catalog)
    evaluator = _Evaluator(config, space)
    if not evaluator.free:
        raise ValueError("every design variable is fixed; there is nothing to optimise")
    thesis = _evaluate_thesis(config)
    scale = _scale(config, thesis)
    total = config.maxiter + 1
    counts = [0] * len(config.weights)  # designs each run asked for

    def evaluate_all(populations: dict[int, np.ndarray]) -> dict[int, np.ndarray]:
        keys = {run: [evaluator.key(col) for col in x.T] for run, x in populations.items()}
        for run, ks in keys.items():
            counts[run] += len(ks)
        evaluator.evaluate(
            [k for ks in keys.values() for k in ks],
            [run for run, ks in keys.items() for _ in ks],
        )
        out = {}
        for run, ks in keys.items():
            rows = [evaluator.cache[k] for k in ks]
            out[run] = _scores(rows, config.weights[run], config, scale)
        evaluator.generation += 1
        if progress is not None:
            progress(min(1.0, evaluator.generation / total))
        return out

    lockstep = _Lockstep(evaluate_all, len(config.weights))
    bounds = [(0, len(v.values) - 1) if v.integer else (v.low, v.high) for v in evaluator.free]
    integrality = np.array([v.integer for v in evaluator.free])
    results: dict[int, Any] = {}

    def run_one(run: int) -> None:
        try:
            results[run] = differential_evolution(
                lambda x: lockstep.call(run, x),
                bounds,
                maxiter=config.maxiter,
                popsize=config.popsize,
                rng=np.random.default_rng((config.seed, run)),
                polish=False,
                updating="deferred",
                vectorized=True,
                integrality=integrality,
            )
        except _Aborted:
            pass
        except BaseException as error:
            lockstep.abort(error)
        finally:
            lockstep.done(run)

    threads = [
        threading.Thread(target=run_one, args=(k,), daemon=True, name=f"codesign-run-{k}")
        for k in range(len(config.weights))
    ]
    for t in threads:
        t.start()
    try:
        for t in threads:
            while t.is_alive():
                t.join(0.2)
    except BaseException as error:  # e.g. KeyboardInterrupt: stop every run
        lockstep.abort(error)
        raise
    if lockstep.error is not None:
        raise lockstep.error
    if progress is not None:
        progress(1.0)
    runs: list[dict[str, Any]] = []
    for k, weights in enumerate(config.weights):
        res = results[k]
        best = evaluator.cache[evaluator.key(np.atleast_1d(res.x))]
        runs.append(
            {
                "weights": list(weights),
                "generations": int(res.nit),
                "evaluations": counts[k],
                "message": str(res.message),
                "best_score": float(res.fun),
                "best": {k2: v for k2, v in best.items() if k2 not in ("run", "generation")},
            }
        )
    archive = _frame(list(evaluator.cache.values()))
    return CodesignResult(
        config=config,
        front=_front(archive, thesis),
        archive=archive,
        thesis=thesis,
        scale=scale,
        runs=tuple(runs),
        evaluations=sum(r["evaluations"] for r in runs),
        runtime_s=time.perf_counter() - start,
    )


def codesign_exhaustive(
    config: CodesignConfig | None = None, *, catalog: Catalog | None = None, **options: Any
) -> CodesignResult:
    """Every design of a discrete design space, in one batch, and its front.

    Every real variable must be fixed or :class:`Levels`.  This is the brute-force
    reference for :func:`codesign` on small spaces; ``runs`` is empty.
    """
    start = time.perf_counter()
    config, catalog = _resolve(config, catalog, options)
    space = _space(config, catalog)
    interval = [v.name for v in space if not v.integer and v.free]
    if interval:
        raise ValueError(f"exhaustive search needs discrete variables; {interval} are intervals")
    evaluator = _Evaluator(config, space)
    thesis = _evaluate_thesis(config)
    keys = list(
        itertools.product(*(range(len(v.values)) if v.integer else (v.low,) for v in space))
    )
    rows = evaluator.evaluate(keys, [-1] * len(keys))
    archive = _frame(rows)
    return CodesignResult(
        config=config,
        front=_front(archive, thesis),
        archive=archive,
        thesis=thesis,
        scale=_scale(config, thesis),
        runs=(),
        evaluations=len(keys),
        runtime_s=time.perf_counter() - start,
    )
