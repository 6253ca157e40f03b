"""Experiment layer: the 1-DOF actuator comparison of thesis Sec. 5.2 and 5.4, and its
extensions of Sec. 7.3 (richer motor physics, noise and disturbances)."""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, Any

import numpy as np

from jointlab.components.catalog import Catalog
from jointlab.constants import ACTUATOR_KINDS, ActuatorKind, TorqueDerivative
from jointlab.models.arm import Arm
from jointlab.models.case import Case, Joint, Reference
from jointlab.models.control import PositionPD
from jointlab.models.noise import BandLimitedNoise, Disturbances
from jointlab.models.physics import Physics, illustrative_catalog
from jointlab.sim.results import SimulationResult
from jointlab.sim.simulate import SimOptions, simulate
from jointlab.tables import json_ready, nullable
from jointlab.thesis.designs import (
    CUTOFF_HZ,
    TORQUE_ALPHA,
    thesis_case,
    thesis_position_pd,
    thesis_reference,
)

if TYPE_CHECKING:
    import pandas as pd

KINDS: tuple[ActuatorKind, ...] = ACTUATOR_KINDS


def is_thesis_setting(
    arm: Arm, reference: Reference, cutoff_hz: float, saturate: bool, options: SimOptions
) -> bool:
    """True when the arm comparison runs at the settings behind Tables 5.2 and 5.3."""
    return (
        arm == Arm()
        and reference == thesis_reference()
        and cutoff_hz == CUTOFF_HZ
        and not saturate
        and (options.duration, options.steady_from) == (5.0, 0.5)
        and (options.demand, options.locked_link) == ("position", False)
    )


@dataclass(frozen=True, eq=False)
class ArmComparison:
    """What :func:`compare_arm` found: one table row and one simulation per actuator.

    Unpacks as ``table, results = compare_arm()`` (python-control's
    ``TimeResponseData`` does the same for ``t, y``).

    Attributes
    ----------
    table : DataFrame
        One row per actuator: status, mass [kg], heat, friction and total loss over the
        steady window [J], reduction against the DD [-], RMS error [rad], phase lag
        [ms], feasibility; the physics and reference columns where asked for.
    results : dict of str to SimulationResult
        The simulation of each actuator kind.
    thesis_setting : bool
        Whether the run was at the settings behind Tables 5.2 and 5.3.
    """

    table: pd.DataFrame
    results: dict[str, SimulationResult]
    thesis_setting: bool = False

    def __iter__(self) -> Iterator[Any]:
        return iter((self.table, self.results))

    def to_pandas(self) -> pd.DataFrame:
        """The comparison table (one row per actuator)."""
        return self.table

    def to_dict(self) -> dict[str, Any]:
        """JSON-ready: ``rows`` (the table's records, null for a missing value) and
        ``thesis_setting``."""
        return {
            "thesis_setting": self.thesis_setting,
            "rows": json_ready(self.table.to_dict("records")),
        }

    def plot(self, ax=None):
        """Motor torque and loss power of each actuator (see
        :func:`jointlab.plotting.plot_load_comparison`)."""
        from jointlab.plotting import plot_load_comparison

        return plot_load_comparison(self.results, ax=ax)


def compare_arm(
    *,
    arm: Arm | None = None,
    reference: Reference | None = None,
    cutoff_hz: float = CUTOFF_HZ,
    saturate: bool = False,
    options: SimOptions | None = None,
    catalog: Catalog | None = None,
    kinds: tuple[ActuatorKind, ...] = KINDS,
    position: PositionPD | None = None,
    torque_alpha: float = TORQUE_ALPHA,
    derivative: TorqueDerivative = "measured",
    physics: Physics | None = None,
    reference_energies: Mapping[str, Mapping[str, float]] | None = None,
    joints: Mapping[str, Joint] | None = None,
) -> ArmComparison:
    """DD, QDD, SEA and QDD+SEA on the same arm and reference (Tables 5.2, 5.3).

    Energies are over the steady window of ``options``.  Every actuator gets the same
    position gains (``position``, default the thesis's α = 17.1 design on the DD arm).
    `physics` switches on extensions of the motor model (:class:`jointlab.Physics`); the
    table then has their columns (``coulomb_J``, ``envelope_margin_rad_s``,
    ``peak_winding_temperature_C``, ``checks_skipped``).

    Parameters
    ----------
    reference_energies : mapping, optional
        Per actuator kind, ``heat_J``, ``friction_J`` and ``total_J`` to set beside
        jointlab's (the caller passes the thesis's printed Tables 5.2 and 5.3,
        ``jointlab.thesis.numbers.THESIS_ENERGY_4_5_S``). [J]  Used only at the
        thesis's settings, with the thesis's controller and no physics extension; the
        table then holds ``thesis_*`` columns and jointlab's ``ratio_*`` to them.
    joints : mapping of str to Joint, optional
        Per actuator kind, a joint (actuator and controller) replacing the thesis's
        design of that kind, e.g. from :func:`jointlab.models.design_file.design_joint`;
        `saturate` and the loop options then apply only to the kinds not given.

    Returns
    -------
    ArmComparison
        One row per actuator, and the simulation result of each.
    """
    import pandas as pd

    arm = arm or Arm()
    reference = reference or thesis_reference()
    options = options or SimOptions()
    joints = joints or {}
    if position is None:
        position = thesis_position_pd(catalog=catalog)
    physics = physics or Physics()
    results: dict[str, SimulationResult] = {
        kind: simulate(
            Case(arm, (joints[kind],), reference, physics)
            if kind in joints
            else replace(
                thesis_case(
                    kind,
                    arm=arm,
                    reference=reference,
                    cutoff_hz=cutoff_hz,
                    saturate=saturate,
                    catalog=catalog,
                    position=position,
                    torque_alpha=torque_alpha,
                    derivative=derivative,
                ),
                physics=physics,
            ),
            options,
        )[0]
        for kind in kinds
    }
    thesis_setting = (
        not joints and is_thesis_setting(arm, reference, cutoff_hz, saturate, options)
    ) and (
        position == thesis_position_pd(catalog=catalog)
        and torque_alpha == TORQUE_ALPHA
        and derivative == "measured"
        and not physics.active
    )
    with_reference = thesis_setting and reference_energies is not None
    base = results["dd"].energy()["total_J"] if "dd" in results else math.nan
    rows = []
    for kind, res in results.items():
        e = res.energy("steady")
        row = {
            "actuator": kind,
            "status": res.status,
            "mass_kg": res.case.joints[0].actuator.mass,
            "heat_J": e["heat_J"],
            "friction_J": e["friction_J"],
            "total_J": e["total_J"],
            "supply_J": e["supply_J"],
            "supply_no_regen_J": e["supply_no_regen_J"],
            "supply_per_cycle_J": _or_nan(res.per_cycle()["supply_per_cycle_J"]),
            "reduction_vs_dd": 1.0 - e["total_J"] / base,
            "rms_error_rad": res.rms_error("full"),
            "phase_lag_ms": 1e3 * res.phase_lag,
            "feasible": bool(res.batch.feasible[0]),
        }
        if physics.active:
            row |= _physics_columns(res)
        if with_reference and reference_energies is not None:
            for key in ("heat_J", "friction_J", "total_J"):
                thesis = reference_energies[kind][key]
                row[f"thesis_{key}"] = thesis
                row[f"ratio_{key[:-2]}"] = e[key] / thesis
        rows.append(row)
    return ArmComparison(nullable(pd.DataFrame(rows)), results, thesis_setting)


def _or_nan(value: float | None) -> float:
    return math.nan if value is None else value


def _physics_columns(res: SimulationResult) -> dict[str, Any]:
    """The extension columns of one compare_arm row (worst motor of the joint)."""
    b, ph = res.batch, res.batch.physics
    out: dict[str, Any] = {}
    if ph.coulomb:
        out["coulomb_J"] = res.energy()["coulomb_J"]
    if ph.voltage_envelope and b.envelope_margin is not None:
        out["envelope_margin_rad_s"] = float(b.envelope_margin[0].min())
        out["envelope_ok"] = bool(b.envelope_ok[0].all())
    if ph.thermal and b.peak_temperature is not None:
        out["peak_winding_temperature_C"] = _hottest(b.peak_temperature[0])
        out["sustained_winding_temperature_C"] = _hottest(b.sustained_temperature[0])
        out["thermal_ok"] = bool(b.thermal_ok[0].all())
    out["checks_skipped"] = "; ".join(res.notes)
    return out


def _hottest(values: np.ndarray) -> float:
    """Largest finite value (NaN where no motor has thermal data). [°C]"""
    known = values[np.isfinite(values)]
    return float(known.max()) if known.size else math.nan


EXTENSIONS: dict[str, Physics] = {
    "coulomb": Physics(coulomb=True),
    "voltage-envelope": Physics(voltage_envelope=True),
    "thermal": Physics(thermal=True),
}
"""The physics extensions of :func:`physics_comparison`, one at a time."""


def physics_comparison(
    extensions: Sequence[str] | None = None,
    *,
    catalog: Catalog | None = None,
    illustrative: bool = True,
    options: SimOptions | None = None,
    kinds: tuple[ActuatorKind, ...] = KINDS,
    baseline: pd.DataFrame | None = None,
) -> pd.DataFrame:
    """Table 5.3 (:func:`compare_arm`) with each physics extension against the baseline.

    Parameters
    ----------
    extensions : sequence of str, optional
        Keys of :data:`EXTENSIONS` ("coulomb", "voltage-envelope", "thermal"); all by
        default.
    catalog : Catalog, optional
        Components; the thesis's by default.
    illustrative : bool
        Fill the parameters the thesis does not give (Coulomb friction, thermal data)
        with :func:`jointlab.illustrative_catalog`'s labelled values; without them the
        extensions are skipped with a note.
    options : SimOptions, optional
        Timing (the thesis's 1-DOF settings by default).
    kinds : tuple of str
        Actuators to compare.
    baseline : DataFrame, optional
        A ``compare_arm`` table at the same settings, to reuse (the extensions' catalogue
        values do not change the baseline's dynamics).

    Returns
    -------
    DataFrame
        One row per extension and actuator: baseline and extended total loss, their
        change, feasibility with and without the extension, the extension's own
        figure (Coulomb loss, envelope margin, peak winding temperature) and what was
        skipped.
    """
    import pandas as pd

    names = list(EXTENSIONS) if extensions is None else list(extensions)
    for name in names:
        if name not in EXTENSIONS:
            raise ValueError(f"extensions: unknown {name!r}; valid: {', '.join(EXTENSIONS)}")
    base_catalog = catalog
    if illustrative:
        from jointlab.components.catalog import thesis_catalog

        catalog = illustrative_catalog(catalog or thesis_catalog())
    if baseline is None:
        baseline = compare_arm(catalog=base_catalog, options=options, kinds=kinds).table
    base = baseline.set_index("actuator")
    rows = []
    for name in names:
        table = compare_arm(
            catalog=catalog, options=options, kinds=kinds, physics=EXTENSIONS[name]
        ).table
        for _, row in table.iterrows():
            b = base.loc[row["actuator"]]
            out = {
                "extension": name,
                "actuator": row["actuator"],
                "baseline_total_J": b["total_J"],
                "total_J": row["total_J"],
                "change_J": row["total_J"] - b["total_J"],
                "change_pct": 100 * (row["total_J"] / b["total_J"] - 1),
                "baseline_rms_error_rad": b["rms_error_rad"],
                "rms_error_rad": row["rms_error_rad"],
                "baseline_feasible": bool(b["feasible"]),
                "feasible": bool(row["feasible"]),
            }
            for key in (
                "coulomb_J",
                "envelope_margin_rad_s",
                "peak_winding_temperature_C",
                "sustained_winding_temperature_C",
            ):
                if key in row:
                    out[key] = row[key]
            out["checks_skipped"] = row["checks_skipped"]
            out["parameters"] = "illustrative" if illustrative else "catalogue"
            rows.append(out)
    return nullable(pd.DataFrame(rows))


ROBUSTNESS_KINDS: tuple[ActuatorKind, ...] = ("qdd", "sea", "redundant")


@dataclass(frozen=True)
class RobustnessResult:
    """What :func:`robustness` found: every run, and per actuator mean ± spread.

    Attributes
    ----------
    runs : DataFrame
        One row per actuator and seed (seed −1: the same actuator without noise or
        disturbance): RMS position error [rad], losses [J], SEA torque error [N·m].
    summary : DataFrame
        Per actuator: the clean figures, and the mean and sample standard deviation over
        the seeds of the RMS error and the total loss.
    settings : dict
        Seeds, noise and disturbance RMS [N·m] and bandwidths [Hz].
    """

    runs: pd.DataFrame
    summary: pd.DataFrame
    settings: dict[str, Any] = field(default_factory=dict)

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``jointlab robustness --json``."""
        return {
            "settings": self.settings,
            "summary": json_ready(self.summary.to_dict("records")),
            "runs": json_ready(self.runs.to_dict("records")),
        }


def _noise(rms: float, bandwidth_hz: float, name: str) -> BandLimitedNoise | None:
    if not (math.isfinite(rms) and rms >= 0):
        raise ValueError(f"{name} must be a finite number >= 0, got {rms!r}")
    return BandLimitedNoise(rms, bandwidth_hz) if rms > 0 else None


def robustness(
    seeds: int | Sequence[int] = 5,
    *,
    noise_rms: float = 0.05,
    noise_bandwidth_hz: float = 100.0,
    disturbance_rms: float = 0.5,
    disturbance_bandwidth_hz: float = 5.0,
    kinds: tuple[ActuatorKind, ...] = ROBUSTNESS_KINDS,
    options: SimOptions | None = None,
    catalog: Catalog | None = None,
) -> RobustnessResult:
    """The redundant joint against QDD and SEA under sensor noise and load disturbance.

    The thesis's 1-DOF designs (:func:`jointlab.thesis_case`) track the thesis's
    reference while band-limited noise (:class:`jointlab.BandLimitedNoise`) is added to
    the SEA's measured spring torque and its rate (the QDD has no torque sensor), and an
    external band-limited torque acts on the link.  Each seed gives one reproducible
    realisation; all seeds of an actuator run as one batch (with RK4).

    Parameters
    ----------
    seeds : int or sequence of int
        Number of seeds (0, 1, …) or the seeds themselves.
    noise_rms : float
        RMS of the torque-sensor noise (0: none). [N·m]
    noise_bandwidth_hz : float
        Its bandwidth. [Hz]
    disturbance_rms : float
        RMS of the load disturbance on the link (0: none). [N·m]
    disturbance_bandwidth_hz : float
        Its bandwidth. [Hz]
    kinds : tuple of str
        Actuators (default QDD, SEA, QDD+SEA).
    options : SimOptions, optional
        Timing (the thesis's 1-DOF settings by default).
    catalog : Catalog, optional
        Components (the thesis's by default).

    Returns
    -------
    RobustnessResult
    """
    import pandas as pd

    if isinstance(seeds, bool):
        raise ValueError(f"seeds must be a count or a sequence of seeds, got {seeds!r}")
    if isinstance(seeds, int):
        if seeds < 1:
            raise ValueError(f"seeds must be >= 1, got {seeds}")
        seed_list = list(range(seeds))
    else:
        seed_list = [int(s) for s in seeds]
        if not seed_list:
            raise ValueError("seeds is empty")
    sensor = _noise(noise_rms, noise_bandwidth_hz, "noise_rms")
    load = _noise(disturbance_rms, disturbance_bandwidth_hz, "disturbance_rms")
    options = replace(options or SimOptions(), record=False)
    rows = []

    def metrics(kind: str, seed: int, res: SimulationResult) -> dict[str, Any]:
        e = res.energy()
        row = {
            "actuator": kind,
            "seed": seed,
            "status": res.status,
            "rms_error_rad": res.rms_error("full"),
            "rms_error_steady_rad": res.rms_error("steady"),
            "heat_J": e["heat_J"],
            "friction_J": e["friction_J"],
            "total_J": e["total_J"],
            "rms_sea_error_Nm": math.nan,
            "feasible": bool(res.batch.feasible[res.index]),
        }
        if "sea_err2" in res.batch.integrals_full:
            row["rms_sea_error_Nm"] = float(res.batch.rms_sea_error("steady")[res.index, 0])
        return row

    for kind in kinds:
        case = thesis_case(kind, catalog=catalog)
        rows.append(metrics(kind, -1, simulate(case, options)[0]))
        cases = [
            replace(case, disturbances=Disturbances(s, torque_noise=sensor, load=load))
            for s in seed_list
        ]
        batch = simulate(cases, options)
        rows += [metrics(kind, s, batch[i]) for i, s in enumerate(seed_list)]
    runs = pd.DataFrame(rows)
    summary = []
    for kind in kinds:
        mine = runs[runs["actuator"] == kind]
        clean, noisy = mine[mine["seed"] == -1].iloc[0], mine[mine["seed"] >= 0]
        spread = len(noisy) > 1
        summary.append(
            {
                "actuator": kind,
                "clean_rms_error_rad": clean["rms_error_rad"],
                "rms_error_mean_rad": noisy["rms_error_rad"].mean(),
                "rms_error_std_rad": noisy["rms_error_rad"].std() if spread else math.nan,
                "clean_total_J": clean["total_J"],
                "total_mean_J": noisy["total_J"].mean(),
                "total_std_J": noisy["total_J"].std() if spread else math.nan,
                "rms_sea_error_mean_Nm": noisy["rms_sea_error_Nm"].mean(),
                "feasible_runs": int(noisy["feasible"].sum()),
                "runs": len(noisy),
            }
        )
    settings = {
        "seeds": seed_list,
        "noise_rms_Nm": noise_rms,
        "noise_bandwidth_Hz": noise_bandwidth_hz,
        "disturbance_rms_Nm": disturbance_rms,
        "disturbance_bandwidth_Hz": disturbance_bandwidth_hz,
        "window": "RMS error over the run; energies over the steady window",
    }
    return RobustnessResult(nullable(runs), nullable(pd.DataFrame(summary)), settings)
