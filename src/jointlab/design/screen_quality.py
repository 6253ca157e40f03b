"""How good the screen is: screened against brute-forced rankings (issue 16).

Used by the benchmark's ``maxon-sea`` workload and its docs (docs/screen.md).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from jointlab.components.parts import Gearhead, Motor, Spring
from jointlab.design.screen import (
    SCREEN_TOP,
    best_feasible,
    rank_screen,
    screen_qdd,
    screen_sea,
)
from jointlab.errors import ParameterError


def screen_quality(
    kind: str,
    pairs: Sequence[tuple[Motor, Gearhead]],
    springs: Sequence[Spring] = (),
    *,
    tops: Sequence[int] = (1, 4, 16, SCREEN_TOP),
    weights: Sequence[float] | None = None,
    **select: Any,
) -> dict[str, Any]:
    """How good the screen is on these candidates, against full brute force.

    For ``"qdd"`` the candidates are every motor × gearhead of `pairs` (what
    ``select_qdd`` brute-forces); for ``"sea"`` `pairs` × `springs`.  Screens and
    brute-forces the same candidates (``select_qdd`` or ``select_sea`` with
    `select`'s options) and compares: where the brute-force winner (the best feasible
    closed-loop total) stands among the screen's estimated-feasible candidates, whether
    it is within each of `tops`, and the Spearman rank correlation (scipy.stats.spearmanr)
    of screened and closed-loop totals, and of each cost, over the candidates both give
    finite values for.

    Returns
    -------
    dict
        ``candidates``, ``has_winner`` (something is feasible in the closed loop),
        ``winner_screen_rank`` (1-based; None: not estimated feasible, or no winner),
        ``in_top`` {K: bool}, ``spearman`` (totals),
        ``spearman_costs`` (per cost), ``winner_proven_infeasible`` (must be False).
        No candidates (no pairs, or a SEA without springs): ``candidates`` 0 and no
        winner, nothing simulated.
    """
    from scipy.stats import spearmanr

    from jointlab.design import selection as sel

    if kind not in ("qdd", "sea"):
        raise ParameterError("kind", kind, "must be 'qdd' or 'sea'")
    pairs = list(pairs)
    costs = sel.QDD_COSTS if kind == "qdd" else sel.SEA_COSTS
    if not pairs or (kind == "sea" and not springs):  # e.g. every pair proven infeasible
        return {
            "candidates": 0,
            "has_winner": False,
            "winner_screen_rank": None,
            "in_top": {int(k): False for k in tops},
            "spearman": None,
            "spearman_costs": [None] * len(costs),
            "winner_proven_infeasible": False,
        }
    setup = sel._setup(
        select.get("arm"), select.get("reference"), select.get("position"), select.get("options")
    )
    arm, reference, position, options = setup
    window = select.get("window", "steady")
    normalisation = select.get("normalisation", "min")
    common = {"arm": arm, "reference": reference, "position": position, "options": options}
    if kind == "qdd":
        w = sel.QDD_WEIGHTS if weights is None else weights
        motors = list(dict.fromkeys(m for m, _ in pairs))
        gears = list(dict.fromkeys(g for _, g in pairs))
        pairs = list(itertools.product(motors, gears))  # what select_qdd brute-forces
        found = screen_qdd(pairs, window=window, mass_limit=select.get("mass_limit"), **common)
        brute = sel.select_qdd(motors, gears, weights=w, **select)
        own: dict[tuple, int] = {(m.id, g.id): i for i, (m, g) in enumerate(pairs)}
        keys: list[tuple] = list(
            zip(brute.table["motor_id"], brute.table["gearhead_id"], strict=True)
        )
        rows = [own[k] for k in keys]
    else:
        w = sel.SEA_WEIGHTS if weights is None else weights
        alpha = select.get("alpha", sel.SELECTION_TORQUE_ALPHA)
        found = screen_sea(
            pairs, springs, alpha=alpha, window=window, mass_limit=select.get("mass_limit"),
            **common,
        )  # fmt: skip
        brute = sel.select_sea((), (), springs, pairs=pairs, weights=w, **select)
        own = {
            (m.id, g.id, s.id): i
            for i, ((m, g), s) in enumerate(itertools.product(pairs, springs))
        }
        keys = list(
            zip(brute.table["motor_id"], brute.table["gearhead_id"], brute.table["spring_id"],
                strict=True)
        )  # fmt: skip
        rows = [own[k] for k in keys]
    table = brute.table
    _, total = rank_screen(found.costs, w, normalisation)
    closed = table["total"].to_numpy(dtype=float)
    ok = np.isfinite(closed) & np.isfinite(total[rows])
    rho = float(spearmanr(total[rows][ok], closed[ok]).statistic) if ok.sum() > 2 else None
    per_cost = []
    for j, (name, _, _) in enumerate(costs):
        x, y = found.costs[rows, j], table[name].to_numpy(dtype=float)
        fine = np.isfinite(x) & np.isfinite(y)
        value = spearmanr(x[fine], y[fine]).statistic if fine.sum() > 2 else None
        per_cost.append(None if value is None or not np.isfinite(value) else float(value))
    feasible = table["feasible"].to_numpy(dtype=bool)
    winner_rank = None
    proven = False
    if feasible.any():
        winner = rows[int(np.flatnonzero(feasible)[0])]
        proven = bool(found.proven_infeasible[winner])
        ranked = best_feasible(total, found.estimated_feasible, len(found))
        where = np.flatnonzero(ranked == winner)
        winner_rank = int(where[0]) + 1 if len(where) else None
    return {
        "candidates": len(found),
        "has_winner": bool(feasible.any()),
        "winner_screen_rank": winner_rank,
        "in_top": {int(k): winner_rank is not None and winner_rank <= k for k in tops},
        "spearman": None if rho is None or not math.isfinite(rho) else rho,
        "spearman_costs": per_cost,
        "winner_proven_infeasible": proven,
    }
