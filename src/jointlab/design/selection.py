"""Parameter selection by weighted, normalised costs (thesis Ch. 4).

Every candidate is simulated in one batch per test scenario; costs are normalised by
their minimum over all candidates (Sec. 4.1.1), weighted, summed and ranked; the best
*feasible* candidate is chosen, and the infeasible ones ranked above it are reported with
the limit they break (Fig. 4.2–4.3).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from jointlab.components.actuators import QuasiDirectDrive, SeriesElastic
from jointlab.components.catalog import Catalog
from jointlab.components.parts import Gearhead, Motor, Spring
from jointlab.constants import Normalisation, Window
from jointlab.design.duty import task_options
from jointlab.errors import BudgetError, ParameterError
from jointlab.models.arm import Arm
from jointlab.models.case import Case, Joint, Reference
from jointlab.models.control import JointController, PositionPD, TorqueLoop
from jointlab.models.task import DutyCycle
from jointlab.sim.feasibility import batch_violations, within
from jointlab.sim.results import BatchResult
from jointlab.sim.simulate import CHUNK_SIZE, SimOptions, simulate
from jointlab.tables import json_ready, nullable
from jointlab.thesis.designs import SELECTION_TORQUE_ALPHA, thesis_position_pd, thesis_reference

if TYPE_CHECKING:
    import pandas as pd


QDD_WEIGHTS = (0.3, 0.2, 0.5)
"""w1..w3 of Sec. 4.1.1: reflected inertia, friction loss, heat loss."""
SEA_WEIGHTS = (0.3, 0.3, 0.3, 0.1)
"""w1..w4 of Sec. 4.2.2: torque tracking, transparency, friction, heat (SPEC-NOTES)."""

QDD_COSTS = (
    ("E1", "reflected inertia n²(J_m + J_g)", "kg·m²"),
    ("E2", "friction loss ∫(B_m + B_g) ω_m² dt", "J"),
    ("E3", "heat loss ∫(τ_m / K_t)² R dt", "J"),
)
SEA_COSTS = (
    ("E1", "torque tracking RMS(τ* − τ_e), link locked", "N·m"),
    ("E2", "transparency RMS(τ_e), zero demand, link free", "N·m"),
    ("E3", "friction loss ∫(B_m + B_g) ω_m² dt", "J"),
    ("E4", "heat loss ∫(τ_m / K_t)² R dt", "J"),
)

Progress = Callable[[float], None]


def validate_weights(weights: Sequence[float], count: int, name: str = "weights") -> np.ndarray:
    """Weights as an array, or a ValueError naming what is wrong with them."""
    w = np.asarray(list(weights), dtype=float)
    if w.ndim != 1 or w.size != count:
        raise ValueError(f"{name} needs {count} values, got {w.size}")
    if not np.isfinite(w).all():
        raise ValueError(f"{name} must be finite numbers, got {list(weights)}")
    if (w < 0).any():
        raise ValueError(f"{name} must not be negative, got {list(weights)}")
    if w.sum() == 0:
        raise ValueError(f"{name} are all zero; at least one cost must count")
    return w


def normalise(costs: np.ndarray, how: Normalisation = "min") -> np.ndarray:
    """Scale each column of `costs` (candidates × costs), over the finite entries.

    ``"min"`` gives W_i E_i with W_i = 1 / min(E_i) (Sec. 4.1.1): 1 for the best candidate.
    """
    costs = np.asarray(costs, dtype=float)
    if how == "none":
        return costs.copy()
    if how not in ("min", "max"):
        raise ValueError(f"normalisation must be 'min', 'max' or 'none', got {how!r}")
    finite = np.where(np.isfinite(costs), costs, np.nan)
    with np.errstate(all="ignore"):
        scale = np.nanmin(finite, axis=0) if how == "min" else np.nanmax(finite, axis=0)
    for column, value in enumerate(scale):
        if not (np.isfinite(value) and value > 0):
            raise ValueError(
                f"cost E{column + 1} has {how} {value:g} over the candidates; normalising by "
                f"it is undefined (use normalisation='none')"
            )
    return costs / scale


def weighted_total(scaled: np.ndarray, weights: Sequence[float]) -> np.ndarray:
    """E = Σ w_i · (scaled E_i) per candidate (Eq. 4.1, 4.2)."""
    w = validate_weights(weights, np.asarray(scaled).shape[1])
    return np.asarray(scaled) @ w


@dataclass(frozen=True)
class SelectionResult:
    """A ranked selection.

    Attributes
    ----------
    kind : {"qdd", "sea"}
    cost_names : tuple of (symbol, meaning, unit)
    weights : tuple of float
    table : pandas.DataFrame
        One row per candidate, best total first: ids, names, ratio, stiffness, mass, raw
        and scaled costs, total, feasibility and the violated limits.
    chosen : dict or None
        The best feasible row; None when no candidate is feasible.
    reason : str
        Why nothing was chosen (empty when something was).
    cases : tuple of Case
        The motion-scenario case of each candidate, in table order.
    """

    kind: str
    cost_names: tuple
    weights: tuple[float, ...]
    table: Any
    chosen: dict | None
    reason: str
    cases: tuple = field(repr=False)
    options: SimOptions = field(repr=False)
    screening: dict | None = field(default=None, repr=False)
    """With ``screen_top``: what the screen did
    (:func:`~jointlab.design.screen.screening_summary`); the table then holds the
    verified candidates only."""

    @property
    def passed_over(self) -> list[dict]:
        """Infeasible candidates ranked above the chosen one, with the limits they break."""
        table = self.table
        if self.chosen is not None:  # ranks run 1, 2, ... down the table
            table = table[table["rank"] < self.chosen["rank"]]
        return table.to_dict("records")

    def per_motor(self) -> pd.DataFrame:
        """The best candidate of each motor (Table 4.7), best total first."""
        best = self.table.sort_values("total").groupby("motor_id", sort=False).head(1)
        return best.reset_index(drop=True)

    def simulate_candidate(self, rank: int) -> Any:
        """Re-simulate the candidate of this rank (1 = best) with its time series."""
        case = self.cases[rank - 1]
        return simulate(case, replace(self.options, record=True))[0]

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``jointlab select ... --json``."""

        rows = [json_ready(r) for r in self.table.to_dict("records")]
        extra = {} if self.screening is None else {"screening": json_ready(self.screening)}
        return {
            "kind": self.kind,
            "costs": [{"name": n, "meaning": m, "unit": u} for n, m, u in self.cost_names],
            "weights": list(self.weights),
            "outcome": "chosen" if self.chosen is not None else "none_feasible",
            "reason": self.reason,
            "ranking": rows,
            "chosen": json_ready(self.chosen),
            "passed_over": [r["rank"] for r in self.passed_over],
            **extra,
        }


def _rank(kind, rows, costs, cost_names, weights, normalisation, cases, options, feasible):
    import pandas as pd

    w = validate_weights(weights, len(cost_names))
    finite = np.isfinite(costs).all(axis=1)
    if not finite.any():
        raise ValueError("every candidate diverged; nothing to rank")
    scaled = np.full_like(costs, np.nan)
    scaled[finite] = normalise(costs[finite], normalisation)
    total = np.full(len(costs), np.nan)
    total[finite] = scaled[finite] @ w
    frame = pd.DataFrame(rows)
    for j, (name, _, _) in enumerate(cost_names):
        frame[name] = costs[:, j]
    for j, (name, _, _) in enumerate(cost_names):
        frame[f"W{name[1:]}{name}"] = scaled[:, j] * w[j]
    frame["total"] = total
    frame["feasible"] = feasible
    # diverged candidates (no total) rank last; ties keep catalogue order
    order = np.lexsort((np.arange(len(frame)), np.where(finite, total, np.inf)))
    frame = frame.iloc[order].reset_index(drop=True)
    frame = nullable(frame)
    frame.insert(0, "rank", np.arange(1, len(frame) + 1))
    ok = frame[frame["feasible"]]
    chosen = ok.iloc[:1].to_dict("records")[0] if len(ok) else None
    reason = ""
    if chosen is None:
        counts: dict[str, int] = {}
        for v in frame["violated"]:
            for item in v:
                key = item.split(":")[0]
                counts[key] = counts.get(key, 0) + 1
        broken = ", ".join(f"{k} ({n} of {len(frame)})" for k, n in sorted(counts.items()))
        reason = f"no candidate is feasible; limits broken: {broken}"
    return SelectionResult(
        kind=kind,
        cost_names=tuple(cost_names),
        weights=tuple(float(x) for x in w),
        table=frame,
        chosen=chosen,
        reason=reason,
        cases=tuple(cases[i] for i in order),
        options=options,
    )


def _setup(arm, reference, position, options):
    arm = arm or Arm()
    reference = reference or thesis_reference()
    position = position or thesis_position_pd()
    options = replace(options or SimOptions(), record=False)
    return arm, reference, position, options


BRUTE_FORCE_LIMIT = 200_000
"""Closed-loop simulations a selection runs without being asked (about a minute per 10⁴
on 2 cores with the compiled kernel): beyond it, screen then verify (`screen_top`) or
raise `max_simulations`.  The thesis's selections need 64 and 2,904."""


def _check_simulations(kind: str, count: int, per: int, limit: int | None) -> None:
    """Refuse a brute force of more than `limit` simulations before it starts."""
    allowed = BRUTE_FORCE_LIMIT if limit is None else limit
    if count * per > allowed:
        raise BudgetError(
            f"select {kind}: {count:,} candidates × {per} run(s) = {count * per:,} closed-loop "
            f"simulations, over the limit of {allowed:,} (hours of brute force); screen then "
            "verify with screen_top=K (--screen-top K), or allow it with max_simulations=N "
            "(--max-simulations N)"
        )


def _duty_runs(reference, options: SimOptions, duty: DutyCycle | None) -> list:
    """(reference, options, share) per run: the one reference, or each task of `duty`
    over its own length (:func:`jointlab.design.duty.task_options`)."""
    if duty is None:
        return [(reference, options, 1.0)]
    return [
        (t, task_options(t, steady_from=options.steady_from, base=options), w)
        for t, w in zip(duty.tasks, duty.weights or (), strict=True)
    ]


def ranking_arrays(batch: BatchResult, window: Window = "steady") -> dict[str, np.ndarray]:
    """The real-limit and supply-energy columns of the ranking rows, for the whole batch
    (the first motor's limits; supply energies over all motors).

    One array each: ``rms_torque_Nm`` over the steady window (the
    checks' window) and ``continuous_torque_Nm`` = k_t I_nom, NaN (JSON null) where the
    catalogue gives no I_nom or says no limit; ``supply_J`` and ``supply_no_regen_J``
    over `window`; ``supply_per_cycle_J`` (steady window) where the reference has a
    period, else NaN. [N·m], [J], shape (batch,) each
    """
    keys = [id(case.reference) for case in batch.cases]
    first: dict[int, int] = {}
    for i, key in enumerate(keys):
        first.setdefault(key, i)
    periods = {key: batch[i].period for key, i in first.items()}  # one per reference
    period = np.array([math.nan if periods[k] is None else periods[k] for k in keys], float)
    with np.errstate(divide="ignore", invalid="ignore"):
        per_cycle = batch.supply("steady").sum(axis=1) / (batch._duration("steady") / period)
    rated = batch.continuous_torque[:, 0]
    return {
        "rms_torque_Nm": batch.rms_torque("steady")[:, 0],
        "continuous_torque_Nm": np.where(np.isfinite(rated), rated, np.nan),
        "supply_J": batch.supply(window).sum(axis=1),
        "supply_no_regen_J": batch.supply_no_regen(window).sum(axis=1),
        "supply_per_cycle_J": np.where(np.isfinite(per_cycle), per_cycle, np.nan),
    }


def _limit_columns(first, mass_limit, peak_torque, peak_speed) -> dict[str, Any]:
    """The mass, peak and rated torque and speed columns of a selection's rows (the
    first motor's ratings, from the first task's batch `first`)."""
    return {
        "mass_kg": _check_values(first, "mass", mass_limit),
        "peak_torque_Nm": peak_torque,
        "stall_torque_Nm": first.stall_torque[:, 0],
        "peak_speed_rad_s": peak_speed,
        "no_load_speed_rad_s": first.no_load_speed[:, 0],
    }


def _duty_columns(batches, shares, window: Window) -> dict[str, np.ndarray]:
    """:func:`ranking_arrays` over a duty cycle: energies as the weighted sum, the RMS
    torque as the root of the weighted mean square (the shares read as fractions of
    time), no per-cycle supply when there are several tasks."""
    cols = [ranking_arrays(b, window) for b in batches]
    if len(cols) == 1:
        return cols[0]
    mix = {key: np.zeros(len(batches[0])) for key in ("supply_J", "supply_no_regen_J")}
    for c, w in zip(cols, shares, strict=True):
        for key in mix:
            mix[key] = mix[key] + w * c[key]
    square = sum(w * c["rms_torque_Nm"] ** 2 for c, w in zip(cols, shares, strict=True))
    return {
        "rms_torque_Nm": np.sqrt(square),
        "continuous_torque_Nm": cols[0]["continuous_torque_Nm"],
        **mix,
        "supply_per_cycle_J": np.full(len(batches[0]), np.nan),
    }


def _labelled(found: list[list[str]], suffix: str) -> list[list[str]]:
    """Each case's violations with `suffix` (e.g. " (task walk.csv)") appended."""
    if not suffix:
        return found
    return [[f"{v}{suffix}" for v in vs] if vs else vs for vs in found]


def _merged(parts: Sequence[list[list[str]]]) -> list[list[str]]:
    """Per case, its violations of every part in order, each message once."""
    out = []
    for lists in zip(*parts, strict=True):
        found = list(itertools.chain.from_iterable(lists))
        out.append(list(dict.fromkeys(found)) if len(found) > 1 else found)
    return out


def _violations(batch: BatchResult, mass_limit: float | None, suffix: str = "") -> list:
    """Per case of `batch`, its report's violations (:func:`batch_violations`)."""
    found = batch_violations(batch.checks(mass_limit), batch.status, batch.message)
    return _labelled(found, suffix)


def _check_values(batch: BatchResult, name: str, mass_limit: float | None) -> np.ndarray:
    """The first subject's measured value of check `name` per case (e.g. the mass)."""
    return next(c for c in batch.checks(mass_limit) if c.name == name).value[:, 0]


def select_qdd(
    motors: Sequence[Motor],
    gearheads: Sequence[Gearhead],
    *,
    weights: Sequence[float] = QDD_WEIGHTS,
    arm: Arm | None = None,
    reference: Reference | None = None,
    position: PositionPD | None = None,
    options: SimOptions | None = None,
    window: Window = "steady",
    normalisation: Normalisation = "min",
    mass_limit: float | None = None,
    progress: Progress | None = None,
    executor: Executor | None = None,
    chunk_size: int = CHUNK_SIZE,
    compatible: frozenset[tuple[str, str]] | None = None,
    duty: DutyCycle | None = None,
    screen_top: int | None = None,
    max_simulations: int | None = None,
) -> SelectionResult:
    """Rank every motor × gearhead pair as a QDD on the arm (Sec. 4.1).

    Only the pairs in `compatible` ((motor id, gearhead id), e.g. ``catalog.compatible``
    of an MGDB catalogue) are candidates when it is given (:meth:`Catalog.pairs`).  A
    `duty` cycle of tasks replaces `reference`: each task runs over its own length
    (:func:`jointlab.design.duty.task_options`, the window of `options`), E2 and E3 are
    the weighted sums over the tasks, and a candidate is feasible on every task.

    Costs: E1 reflected inertia n²(J_m + J_g) [kg·m²], E2 friction loss [J], E3 heat
    loss [J], the losses over `window` of the thesis's motion (q* = π/2 sin 4πt, the
    position gains of Table 5.1).  Feasible: every check of the candidate's
    :class:`~jointlab.sim.feasibility.FeasibilityReport` passes (peak motor torque ≤
    stall and speed ≤ no-load over the steady window), with `mass_limit` as its mass
    budget if given; ``violated`` lists the report's violations.

    The simulations run in chunks of `chunk_size` candidates (memory is bounded by it),
    here or on `executor` (a process pool, or a Dask cluster's ``get_executor()``); the
    ranking does not depend on where they ran.

    `screen_top` K: screen every pair first (:mod:`jointlab.design.screen`) and simulate
    only the K best (plus each cost's best, its normaliser); the table then holds the
    simulated candidates, every figure from the closed loop.  None (default): all.
    `max_simulations`: the most closed-loop runs allowed (default
    :data:`BRUTE_FORCE_LIMIT`); a larger selection is refused with a ``BudgetError``
    before it starts.
    """
    if not motors or not gearheads:
        raise ValueError("select_qdd needs at least one motor and one gearhead")
    arm, reference, position, options = _setup(arm, reference, position, options)
    pairs = list(Catalog(tuple(motors), tuple(gearheads), compatible=compatible).pairs())
    if not pairs:
        raise ValueError("select_qdd: no compatible (motor, gearhead) pair among the candidates")
    screening = None
    if screen_top is not None and duty is not None:
        raise ParameterError(
            "screen_top", screen_top, "screens one periodic motion: give it without a duty cycle"
        )
    if screen_top is not None:
        kept, screening = _screened(
            "qdd", pairs, (), weights, screen_top, arm, reference, position, options, window,
            normalisation, mass_limit,
        )  # fmt: skip
        pairs = [pairs[i] for i in kept]
    _check_simulations("qdd", len(pairs), 1 if duty is None else len(duty.tasks), max_simulations)
    actuators = [QuasiDirectDrive(m, g) for m, g in pairs]
    runs = _duty_runs(reference, options, duty)
    batches, all_cases = [], []
    for k, (ref, opts, _) in enumerate(runs):
        cases = [Case(arm, (Joint(a, JointController(position)),), ref) for a in actuators]
        report = None
        if progress is not None:

            def report(f, k=k):
                progress((k + f) / len(runs))

        batches.append(simulate(cases, opts, report, chunk_size=chunk_size, executor=executor))
        all_cases.append(cases)
    cases, options = all_cases[0], runs[0][1]
    shares = [w for _, _, w in runs]
    costs = np.column_stack(
        [
            [a.rigid.reflected_inertia for a in actuators],
            sum(w * b.friction(window).sum(axis=1) for b, w in zip(batches, shares, strict=True)),
            sum(w * b.heat(window).sum(axis=1) for b, w in zip(batches, shares, strict=True)),
        ]
    )
    peak_torque = np.max([b.peak_torque[:, 0] for b in batches], axis=0)
    peak_speed = np.max([b.peak_speed[:, 0] for b in batches], axis=0)
    labels = [getattr(ref, "source", None) if len(runs) > 1 else None for ref, _, _ in runs]
    violated = _merged(
        [
            _violations(b, mass_limit, f" (task {label})" if label else "")
            for b, label in zip(batches, labels, strict=True)
        ]
    )
    feasible = np.array([not v for v in violated], dtype=bool)
    first = batches[0]
    rows = {
        "motor_id": [m.id for m, _ in pairs],
        "motor_name": [m.name for m, _ in pairs],
        "gearhead_id": [g.id for _, g in pairs],
        "gearhead_name": [g.name for _, g in pairs],
        "gear_ratio": [g.ratio for _, g in pairs],
        **_limit_columns(first, mass_limit, peak_torque, peak_speed),
        **_duty_columns(batches, shares, window),
        "violated": violated,
    }
    result = _rank("qdd", rows, costs, QDD_COSTS, weights, normalisation, cases, options, feasible)
    return result if screening is None else replace(result, screening=screening)


def _screened(
    kind, pairs, springs, weights, top, arm, reference, position, options, window,
    normalisation, mass_limit, alpha=SELECTION_TORQUE_ALPHA,
):  # fmt: skip
    """Indices of the candidates to simulate, and the screening summary (None: all)."""
    from jointlab.design import screen

    if isinstance(top, bool) or not isinstance(top, int | np.integer) or top < 1:
        raise ParameterError("screen_top", top, "must be an integer >= 1 (or None: all)")
    count = len(pairs) * (len(springs) if kind == "sea" else 1)
    if top >= count:  # nothing to leave out: brute force, exactly
        return list(range(count)), None
    common = {"arm": arm, "reference": reference, "position": position, "options": options}
    if kind == "qdd":
        found = screen.screen_qdd(pairs, window=window, mass_limit=mass_limit, **common)
    else:
        found = screen.screen_sea(
            pairs, springs, alpha=alpha, window=window, mass_limit=mass_limit, **common
        )
    kept = screen.shortlist(found, weights, top, normalisation=normalisation)
    return kept.tolist(), screen.screening_summary(found, kept, top)


def sea_cases(
    motors: Sequence[Motor],
    gearheads: Sequence[Gearhead],
    springs: Sequence[Spring],
    *,
    alpha: float = SELECTION_TORQUE_ALPHA,
    arm: Arm | None = None,
    reference: Reference | None = None,
    position: PositionPD | None = None,
    pairs: Sequence[tuple[Motor, Gearhead]] | None = None,
) -> list[Case]:
    """One motion-scenario case per motor × gearhead × spring, torque loop at α.

    `pairs`: the (motor, gearhead) candidates (e.g. ``Catalog.pairs()``); default every
    motor × gearhead.  Order: pair-major, spring-minor.
    """
    arm = arm or Arm()
    reference = reference or thesis_reference()
    position = position or thesis_position_pd()
    triples = _triples(motors, gearheads, springs, pairs)
    return [_sea_case(arm, reference, position, alpha, *t) for t in triples]


def _sea_case(arm, reference, position, alpha, motor, gearhead, spring) -> Case:
    sea = SeriesElastic(motor, gearhead, spring)
    loop = TorqueLoop.from_alpha(sea.elastic, spring.stiffness, alpha)
    return Case(arm, (Joint(sea, JointController(position, loop)),), reference)


def _triples(motors, gearheads, springs, pairs=None) -> list[tuple[Motor, Gearhead, Spring]]:
    chosen = list(itertools.product(motors, gearheads)) if pairs is None else list(pairs)
    return [(m, g, s) for m, g in chosen for s in springs]


def select_sea(
    motors: Sequence[Motor],
    gearheads: Sequence[Gearhead],
    springs: Sequence[Spring],
    *,
    weights: Sequence[float] = SEA_WEIGHTS,
    alpha: float = SELECTION_TORQUE_ALPHA,
    arm: Arm | None = None,
    reference: Reference | None = None,
    position: PositionPD | None = None,
    options: SimOptions | None = None,
    window: Window = "steady",
    normalisation: Normalisation = "min",
    mass_limit: float | None = None,
    progress: Progress | None = None,
    executor: Executor | None = None,
    chunk_size: int = CHUNK_SIZE,
    pairs: Sequence[tuple[Motor, Gearhead]] | None = None,
    screen_top: int | None = None,
    max_simulations: int | None = None,
    duty: DutyCycle | None = None,
) -> SelectionResult:
    """Rank every motor × gearhead × spring as an SEA on the arm (Sec. 4.2, Fig. 4.4).

    Three scenarios per candidate, each one batch: (1) torque tracking with the link
    locked, demand from the position PD (τ* = Kp q*); (2) transparency, zero demand, link
    free; (3) the normal motion, for losses and feasibility.  Costs E1, E2 are RMS over
    `window`, E3 friction and E4 heat over `window`.  All candidates, over every motor,
    are normalised jointly (SPEC-NOTES).  `executor` and `chunk_size` as in
    :func:`select_qdd`.  `pairs`: the (motor, gearhead) candidates instead of every
    motor × gearhead (e.g. a real catalogue's compatible ``Catalog.pairs()``).
    `screen_top` and `max_simulations` as in :func:`select_qdd` (the screen covers all
    three tests; each candidate is three simulations per task).  A `duty` cycle of tasks
    replaces `reference`, as in :func:`select_qdd`: the three tests run on each task over
    its own length, the costs are the weighted sums, and a candidate is feasible on every
    task.
    """
    if pairs is not None:
        pairs = list(pairs)
        if not pairs:
            raise ValueError("select_sea needs at least one (motor, gearhead) pair")
    elif not motors or not gearheads:
        raise ValueError("select_sea needs at least one motor, gearhead and spring")
    if not springs:
        raise ValueError("select_sea needs at least one motor, gearhead and spring")
    arm, reference, position, options = _setup(arm, reference, position, options)
    triples = _triples(motors, gearheads, springs, pairs)
    screening = None
    if screen_top is not None and duty is not None:
        raise ParameterError(
            "screen_top", screen_top, "screens one periodic motion: give it without a duty cycle"
        )
    if screen_top is not None:
        candidates = list(itertools.product(motors, gearheads)) if pairs is None else pairs
        kept, screening = _screened(
            "sea", candidates, springs, weights, screen_top, arm, reference, position,
            options, window, normalisation, mass_limit, alpha,
        )  # fmt: skip
        triples = [triples[i] for i in kept]
    runs = _duty_runs(reference, options, duty)
    _check_simulations("sea", len(triples), 3 * len(runs), max_simulations)
    total = 3 * len(runs)
    tests: list[tuple[BatchResult, BatchResult, BatchResult]] = []
    for r, (ref, opts, _) in enumerate(runs):
        cases = [_sea_case(arm, ref, position, alpha, *t) for t in triples]
        scenarios = [  # the three tests of Fig. 4.4 on this run
            replace(opts, demand="position", locked_link=True),
            replace(opts, demand="zero", locked_link=False),
            opts,
        ]
        results = []
        for k, scenario in enumerate(scenarios):
            report = None
            if progress is not None:

                def report(f, k=k + 3 * r):
                    progress((k + f) / total)

            results.append(
                simulate(cases, scenario, report, chunk_size=chunk_size, executor=executor)
            )
        tests.append((results[0], results[1], results[2]))
        if r == 0:
            first_cases = cases
    shares = [w for _, _, w in runs]
    costs = sum(
        w
        * np.column_stack(
            [
                tracking.rms_torque_error(window)[:, 0],
                transparency.rms_torque_error(window)[:, 0],
                motion.friction(window).sum(axis=1),
                motion.heat(window).sum(axis=1),
            ]
        )
        for (tracking, transparency, motion), w in zip(tests, shares, strict=True)
    )
    motions = [t[2] for t in tests]
    peak_torque = np.max([b.peak_torque[:, 0] for b in motions], axis=0)
    peak_speed = np.max([b.peak_speed[:, 0] for b in motions], axis=0)
    parts = []
    for (tracking, transparency, motion), (ref, _, _) in zip(tests, runs, strict=True):
        label = f" (task {getattr(ref, 'source', '')})" if len(runs) > 1 else ""
        for batch, test in ((tracking, "tracking"), (transparency, "transparency")):
            part: list[list[str]] = [[] for _ in triples]
            for i in np.flatnonzero(~batch.ok):
                part[i] = [f"diverged in the {test} test{label}: {batch.message[i]}"]
            parts.append(part)
        parts.append(_violations(motion, mass_limit, label))
    violated = _merged(parts)
    feasible = np.array([not v for v in violated], dtype=bool)
    first = motions[0]
    rows = {  # the order of the cases
        "motor_id": [m.id for m, _, _ in triples],
        "motor_name": [m.name for m, _, _ in triples],
        "gearhead_id": [g.id for _, g, _ in triples],
        "gearhead_name": [g.name for _, g, _ in triples],
        "spring_id": [k.id for _, _, k in triples],
        "spring_name": [k.name for _, _, k in triples],
        "gear_ratio": [g.ratio for _, g, _ in triples],
        "stiffness_Nm_rad": [k.stiffness for _, _, k in triples],
        **_limit_columns(first, mass_limit, peak_torque, peak_speed),
        **_duty_columns(motions, shares, window),
        "violated": violated,
    }
    cases, options = first_cases, runs[0][1]
    result = _rank("sea", rows, costs, SEA_COSTS, weights, normalisation, cases, options, feasible)
    return result if screening is None else replace(result, screening=screening)


def mass_budget(qdd, sea, limit: float) -> dict[str, float | bool]:
    """Masses of a QDD + SEA pair against a limit, e.g. the DD's 0.988 kg (Sec. 2.1, 7.2)."""
    pair = qdd.mass + sea.mass
    return {
        "qdd_kg": qdd.mass,
        "sea_kg": sea.mass,
        "pair_kg": pair,
        "limit_kg": limit,
        "margin_kg": limit - pair,
        "within": bool(within(pair, limit)),
    }
