"""Report appendix: the thesis's joint from the real Maxon catalogue (issue 15, docs/thesis.md).

The thesis chose its QDD, the EC 45 flat 120 W 24 V (608148) with the GP 42 C 6:1
(260551), from eight motors × eight gearheads (Table 4.1) with two limits: peak torque
within stall and speed within no-load (Sec. 4.1).  This appendix asks the same question
of the real Maxon catalogue (MGDB, :func:`~jointlab.components.mgdb.load_mgdb`), with
the real limits of :mod:`jointlab.sim.feasibility` (continuous torque k_t I_nom, gearbox
continuous and intermittent torque, speeds):

* the QDD by E1–E3 (Sec. 4.1) over every compatible Maxon (motor, gearhead) pair on the
  thesis's task (:func:`~jointlab.design.selection.select_qdd` with ``compatible``);
* the SEA by the three tests of Fig. 4.4 over every compatible pair × the thesis's 11
  springs, screened then verified (``screen_top`` = :data:`SEA_SCREEN_TOP`);
* the thesis's own QDD (parts M4.1-5 + G4.1-3) with real limits: the gearhead's from its
  MGDB row :data:`THESIS_GEARHEAD` (MM_260551 is the GP 42 C 6:1 itself), the motor's
  I_nom from a *stand-in* (608148 is not in MGDB; :func:`stand_in` picks the closest Maxon
  row by datasheet, :data:`STAND_IN`), and whether it passes the continuous ratings
  (:func:`continuous_verdict`).

Tables only; the figures are jointlab's closed loop, compared with the thesis's choice,
not with a printed thesis number, so nothing goes into ``Artifacts.comparisons``.
"""

from __future__ import annotations

import math
import time
from dataclasses import replace
from typing import Any

from jointlab.components.catalog import Catalog
from jointlab.components.parts import Motor
from jointlab.report.experiments import Artifacts

STAND_IN = "MM_397172"
"""The Maxon row standing in for the thesis's EC 45 flat 120 W 24 V (608148, not in MGDB):
EC 45 flat, 24 V, rotor inertia 1.81e-5 kg·m² (as the thesis's), 0.14 kg (thesis
0.149 kg); :func:`stand_in` finds it as the closest row by datasheet."""
THESIS_GEARHEAD = "MM_260551"
"""The GP 42 C 6:1 (260551) in MGDB: 0.26 kg, 4.9e-7 kg·m², η 0.9, max_cont_torque 3 N·m,
max_int_torque 4.5 N·m."""
THESIS_MOTOR_ID, THESIS_GEARHEAD_ID = "M4.1-5", "G4.1-3"
DATASHEET = ("rotor_inertia", "mass", "no_load_speed", "stall_torque")
"""The datasheet values :func:`stand_in` compares (with the nominal voltage, which must
match)."""
QDD_SCREEN_TOP: int | None = None
"""K of the QDD selection over Maxon: None, brute force over every compatible pair
(60,143 closed-loop runs; docs/thesis.md gives the measured time)."""
SEA_SCREEN_TOP = 64
"""K of the SEA selection over Maxon (661,573 candidates, about 2 M runs by brute force)."""
TOP_ROWS = 10
"""Rows of each ranking the appendix shows."""
CONTINUOUS_CHECKS = ("continuous_torque", "gearbox_continuous_torque")
"""The continuous ratings :func:`continuous_verdict` reads: RMS motor torque against
k_t I_nom, RMS n τ_m against the gearhead's max_cont_torque (steady window)."""


def stand_in(catalog: Catalog, motor: Motor) -> tuple[Motor, float]:
    """The catalogue motor closest to `motor` by datasheet, and its distance. [-]

    Among the motors of the same nominal voltage, the one with the smallest
    Σ |ln(x / x_ref)| over :data:`DATASHEET` (rotor inertia, mass, no-load speed, stall
    torque): 0 is the same datasheet, 0.1 about 10 % off in one value.

    Raises
    ------
    ParameterError
        When no motor of the catalogue has that nominal voltage.
    """
    from jointlab.errors import ParameterError

    same = [m for m in catalog.motors if math.isclose(m.nominal_voltage, motor.nominal_voltage)]
    if not same:
        raise ParameterError(
            "motor", motor.id, f"no catalogue motor has its {motor.nominal_voltage:g} V"
        )

    def distance(m: Motor) -> float:
        return sum(abs(math.log(getattr(m, k) / getattr(motor, k))) for k in DATASHEET)

    best = min(same, key=distance)
    return best, distance(best)


def continuous_verdict(result: Any) -> dict[str, Any]:
    """Whether a simulated design passes the continuous ratings (:data:`CONTINUOUS_CHECKS`).

    Parameters
    ----------
    result : SimulationResult
        One closed-loop run.

    Returns
    -------
    dict
        ``passes`` (True, False, or None where no rating is in the catalogue) and, per
        check ``name:subject``, value, limit, margin and unit (None where it did not run).
    """
    checks = {}
    verdict: bool | None = None
    for c in result.feasibility().checks:
        if c.name not in CONTINUOUS_CHECKS:
            continue
        checks[f"{c.name}:{c.subject}"] = {
            "ran": c.ran,
            "value": c.value,
            "limit": c.limit,
            "margin": c.margin,
            "unit": c.unit,
            "message": c.message,
        }
        if c.ran:
            verdict = c.passed if verdict is None else verdict and c.passed
    return {"passes": verdict, "checks": checks}


def thesis_qdd_catalog(maxon: Catalog) -> tuple[Catalog, dict[str, str]]:
    """The thesis catalogue with M4.1-5 and G4.1-3 given real limits, and their labels.

    G4.1-3 takes max_continuous_torque and max_intermittent_torque from its own MGDB row
    (:data:`THESIS_GEARHEAD`); M4.1-5 takes nominal_current from the stand-in
    (:data:`STAND_IN`; every other value stays the thesis's).
    """
    from jointlab.components.catalog import thesis_catalog

    base = thesis_catalog()
    gear_row = maxon.gearhead(THESIS_GEARHEAD)
    motor_row = maxon.motor(STAND_IN)
    motor = replace(base.motor(THESIS_MOTOR_ID), nominal_current=motor_row.nominal_current)
    gear = replace(
        base.gearhead(THESIS_GEARHEAD_ID),
        max_continuous_torque=gear_row.max_continuous_torque,
        max_intermittent_torque=gear_row.max_intermittent_torque,
    )
    catalog = replace(
        base,
        motors=tuple(motor if m.id == motor.id else m for m in base.motors),
        gearheads=tuple(gear if g.id == gear.id else g for g in base.gearheads),
    )
    labels = {
        "motor I_nom": f"{motor.nominal_current:g} A from the stand-in {STAND_IN} "
        "(608148 is not in MGDB)",
        "gearhead limits": f"max_cont {gear.max_continuous_torque:g} N·m, max_int "
        f"{gear.max_intermittent_torque:g} N·m from {THESIS_GEARHEAD} (its own MGDB row)",
    }
    return catalog, labels


def _design_row(label: str, result: Any, parts: str, source: str) -> dict[str, Any]:
    verdict = continuous_verdict(result)
    row: dict[str, Any] = {"design": label, "parts": parts, "limits from": source}
    for key, check in verdict["checks"].items():
        name = key.split(":")[0]
        row[f"{name} value"] = check["value"]
        row[f"{name} limit"] = check["limit"]
    row["passes continuous ratings"] = verdict["passes"]
    report = result.feasibility()
    row["feasible"] = report.feasible
    row["violations"] = "; ".join(report.violations)
    e = result.energy("steady")
    row["steady loss [J]"] = e["total_J"]
    return row


def thesis_joint_table(maxon: Catalog):
    """The thesis's QDD (and its MGDB stand-in pair) against the continuous ratings."""
    import pandas as pd

    from jointlab.components.actuators import QuasiDirectDrive
    from jointlab.sim.simulate import SimOptions, simulate
    from jointlab.thesis.designs import thesis_case

    catalog, labels = thesis_qdd_catalog(maxon)
    options = SimOptions()
    thesis = simulate(thesis_case("qdd", catalog=catalog), options)[0]
    pair = QuasiDirectDrive(maxon.motor(STAND_IN), maxon.gearhead(THESIS_GEARHEAD))
    case = thesis_case("qdd")
    mgdb = simulate(replace(case, joints=(replace(case.joints[0], actuator=pair),)), options)[0]
    rows = [
        _design_row(
            "thesis QDD (Table 4.2)",
            thesis,
            "M4.1-5 EC 45 flat 120 W 24 V (608148) + G4.1-3 GP 42 C 6:1 (260551)",
            "; ".join(f"{k}: {v}" for k, v in labels.items()),
        ),
        _design_row(
            "stand-in pair from MGDB",
            mgdb,
            f"{STAND_IN} EC 45 flat 24 V + {THESIS_GEARHEAD} GP 42 C 6:1",
            "every value from MGDB",
        ),
    ]
    return pd.DataFrame(rows)


def _ranking(result, keep: tuple[str, ...], closest: bool = False):
    """The best :data:`TOP_ROWS` by total; `closest`: by fewest limits broken, then
    total (the candidates nearest to feasible when none is)."""
    table = result.table
    if closest:
        broken = table["violated"].map(len)
        table = table.assign(limits_broken=broken).sort_values(
            ["limits_broken", "total"], kind="stable"
        )
        keep = (*keep, "limits_broken")
    cols = [c for c in keep if c in table.columns]
    return table[cols].head(TOP_ROWS).reset_index(drop=True)


RANKING_COLUMNS = (
    "rank",
    "motor_id",
    "gearhead_id",
    "spring_id",
    "gear_ratio",
    "mass_kg",
    "total",
    "rms_torque_Nm",
    "continuous_torque_Nm",
    "feasible",
    "violated",
)


def maxon_appendix(quick: bool) -> Artifacts:
    """The appendix's tables: the Maxon QDD and SEA selections, the thesis's joint
    against the continuous ratings, and the measured times.

    Parameters
    ----------
    quick : bool
        Not used: the appendix is registered ``quick=False`` (it runs only in a full
        ``reproduce``).
    """
    import pandas as pd

    from jointlab.components.catalog import thesis_catalog
    from jointlab.components.mgdb import load_mgdb
    from jointlab.design.selection import select_qdd, select_sea

    times: list[dict[str, Any]] = []
    clock = time.perf_counter()
    maxon = load_mgdb("maxon").catalog
    times.append({"step": "load MGDB maxon", "seconds": time.perf_counter() - clock})
    motor, distance = stand_in(maxon, thesis_catalog().motor(THESIS_MOTOR_ID))
    clock = time.perf_counter()
    qdd = select_qdd(
        maxon.motors, maxon.gearheads, compatible=maxon.compatible, screen_top=QDD_SCREEN_TOP
    )
    times.append(
        {
            "step": f"QDD over {maxon.counts()['compatible_pairs']:,} compatible pairs "
            + ("(brute force)" if QDD_SCREEN_TOP is None else f"(screen_top {QDD_SCREEN_TOP})"),
            "seconds": time.perf_counter() - clock,
        }
    )
    clock = time.perf_counter()
    sea = select_sea(
        maxon.motors,
        maxon.gearheads,
        maxon.springs,
        pairs=list(maxon.pairs()),
        screen_top=SEA_SCREEN_TOP,
    )
    times.append(
        {
            "step": f"SEA over compatible pairs × {len(maxon.springs)} springs "
            f"(screen_top {SEA_SCREEN_TOP})",
            "seconds": time.perf_counter() - clock,
        }
    )
    clock = time.perf_counter()
    thesis = thesis_joint_table(maxon)
    times.append({"step": "thesis QDD and stand-in pair", "seconds": time.perf_counter() - clock})
    art = Artifacts()
    art.tables["appendix_maxon_qdd"] = _ranking(qdd, RANKING_COLUMNS)
    art.tables["appendix_maxon_qdd_closest"] = _ranking(qdd, RANKING_COLUMNS, closest=True)
    art.tables["appendix_maxon_sea"] = _ranking(sea, RANKING_COLUMNS)
    art.tables["appendix_maxon_outcome"] = pd.DataFrame(
        [
            {
                "selection": kind,
                "candidates simulated": len(r.table),
                "chosen": r.chosen
                and " + ".join(
                    str(r.chosen[k])
                    for k in ("motor_id", "gearhead_id", "spring_id")
                    if k in r.chosen
                ),
                "reason": r.reason,
            }
            for kind, r in (("QDD", qdd), ("SEA", sea))
        ]
    )
    art.tables["appendix_maxon_thesis_joint"] = thesis
    art.tables["appendix_maxon_stand_in"] = pd.DataFrame(
        [
            {
                "thesis motor": THESIS_MOTOR_ID,
                "stand-in": motor.id,
                "distance": distance,
                **{
                    f"{k} (thesis)": getattr(thesis_catalog().motor(THESIS_MOTOR_ID), k)
                    for k in DATASHEET
                },
                **{f"{k} (stand-in)": getattr(motor, k) for k in DATASHEET},
                "nominal_current_A": motor.nominal_current,
            }
        ]
    )
    art.tables["appendix_maxon_times"] = pd.DataFrame(times)
    return art
