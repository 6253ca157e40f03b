"""Result objects: metrics of a batch, and one simulation with its time series."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, fields
from functools import cached_property
from typing import TYPE_CHECKING, Any

import numpy as np

from jointlab.constants import WINDOWS, Window
from jointlab.models.physics import Physics, physics_notes
from jointlab.sim.feasibility import (
    CheckArrays,
    DriveTable,
    FeasibilityReport,
    Limits,
    batch_checks,
    batch_feasible,
)
from jointlab.sim.metrics import moving_average, phase_lag
from jointlab.sim.system import JOINT_SIGNALS, StateName

if TYPE_CHECKING:
    import pandas as pd

    from jointlab.models.case import Case


def _window(window: str) -> str:
    if window not in WINDOWS:
        raise ValueError(f"window must be 'full' or 'steady', got {window!r}")
    return window


@dataclass(frozen=True, eq=False)
class ChunkMetrics:
    """What :func:`jointlab.sim.simulate.simulate_chunk` returns for one chunk of cases:
    the streamed metrics, in the chunk's case order (picklable, so chunks can run on
    other processes or machines; :meth:`concatenate` joins consecutive chunks).

    Attributes
    ----------
    options : SimOptions
        The options of the run.
    accumulators : dict of str to slice
        Columns of `steady` and `final` per accumulator (:class:`StateName`), non-empty
        ones only.
    status, message : ndarray of object
        "ok" or "diverged" per case, and why it diverged.
    substeps : ndarray of int
        Integrator substeps per output sample, per case.
    methods : ndarray of str
        Integrator per case ("rk4", "etdrk4", "etdab4").
    steady, final : ndarray
        The accumulator block at the start of the steady window and at the end, shape
        (cases, accumulator columns). [their units, :class:`StateName`]
    final_state : ndarray
        The whole state at the end, shape (cases, states).
    peak_torque, peak_speed : ndarray
        Largest |τ_m| [N·m] and |ω_m| [rad/s] over the steady window, (cases, motors).
    envelope_margin : ndarray or None
        Smallest speed margin to the voltage envelope over the steady window
        (``Physics(voltage_envelope=True)``), (cases, motors). [rad/s]
    peak_rise : ndarray or None
        Largest winding temperature rise above ambient over the run
        (``Physics(thermal=True)``), (cases, motors). [K]
    series : dict of str to ndarray
        Recorded signals, (cases, samples, width) each; empty unless ``record``.
    stall_torque, no_load_speed : ndarray or None
        Each motor's τ_stall [N·m] and ω_nl [rad/s] as packed, (cases, motors), in
        :attr:`Case.motors` order; None: read from the cases.
    """

    options: Any
    accumulators: dict[str, slice]
    status: np.ndarray
    message: np.ndarray
    substeps: np.ndarray
    methods: np.ndarray
    steady: np.ndarray
    final: np.ndarray
    final_state: np.ndarray
    peak_torque: np.ndarray
    peak_speed: np.ndarray
    envelope_margin: np.ndarray | None = None
    peak_rise: np.ndarray | None = None
    series: dict[str, np.ndarray] = field(default_factory=dict)
    stall_torque: np.ndarray | None = None
    no_load_speed: np.ndarray | None = None

    @staticmethod
    def concatenate(parts: Sequence[ChunkMetrics]) -> ChunkMetrics:
        """The metrics of consecutive chunks as one, in order."""
        first = parts[0]

        def joined(name: str) -> Any:
            values = [getattr(p, name) for p in parts]
            return None if values[0] is None else np.concatenate(values)

        arrays = {
            f.name: joined(f.name)
            for f in fields(ChunkMetrics)
            if f.name not in ("options", "accumulators", "series")
        }
        series = {key: np.concatenate([p.series[key] for p in parts]) for key in first.series}
        return ChunkMetrics(first.options, first.accumulators, series=series, **arrays)

    def result(self, cases: Sequence[Case]) -> BatchResult:
        """The :class:`BatchResult` of `cases` (the cases these metrics are of)."""
        return BatchResult.collect(self, cases)


@dataclass(frozen=True, eq=False)
class BatchResult:
    """Metrics of every case of a :func:`simulate` call, in the order given.

    Diverged candidates keep ``status == "diverged"`` and a ``message``; their metrics are
    NaN in arrays and missing (``<NA>`` / JSON ``null``) in tables, never silent.
    """

    cases: tuple
    options: Any
    motor_names: tuple[str, ...]
    status: np.ndarray
    message: np.ndarray
    substeps: np.ndarray
    method: np.ndarray
    integrals_full: dict[str, np.ndarray]
    integrals_steady: dict[str, np.ndarray]
    peak_torque: np.ndarray
    peak_speed: np.ndarray
    stall_torque: np.ndarray
    no_load_speed: np.ndarray
    series: dict[str, np.ndarray]
    final_state: np.ndarray
    physics: Physics = Physics()
    envelope_margin: np.ndarray | None = None
    peak_temperature: np.ndarray | None = None
    max_temperature: np.ndarray | None = None
    thermal_resistance: np.ndarray | None = None
    notes: tuple[tuple[str, ...], ...] = ()

    @classmethod
    def collect(cls, metrics: ChunkMetrics, cases: Sequence[Case]) -> BatchResult:
        """The result of `cases` from their chunk metrics (:func:`simulate_chunk`)."""
        ok = (metrics.status == "ok")[:, None]
        full, steady = {}, {}
        for name, columns in metrics.accumulators.items():
            end = metrics.final[:, columns]
            full[name] = np.where(ok, end, np.nan)
            steady[name] = np.where(ok, end - metrics.steady[:, columns], np.nan)
        physics = cases[0].physics
        # the motors of every case are read only where a per-case table needs them
        per_case = physics.coulomb or physics.thermal or metrics.stall_torque is None
        motors = [case.motors for case in cases] if per_case else [cases[0].motors]
        extra: dict[str, Any] = {"physics": physics}
        if physics.voltage_envelope and metrics.envelope_margin is not None:
            extra["envelope_margin"] = np.where(ok, metrics.envelope_margin, np.nan)
        if physics.thermal and metrics.peak_rise is not None:
            extra["peak_temperature"] = np.where(
                ok, physics.ambient_temperature + metrics.peak_rise, np.nan
            )

            def value(m):
                return np.nan if m is None else m

            extra["max_temperature"] = np.array(
                [[value(d.motor.max_winding_temperature) for _, d in m] for m in motors]
            )
            extra["thermal_resistance"] = np.array(
                [[value(d.motor.thermal_resistance) for _, d in m] for m in motors]
            )
        if per_case:
            extra["notes"] = tuple(physics_notes(physics, m) for m in motors)
        else:  # physics_notes has nothing to say without Coulomb friction or heating
            extra["notes"] = ((),) * len(cases)
        stall, no_load = metrics.stall_torque, metrics.no_load_speed
        if stall is None or no_load is None:
            stall = np.array([[d.motor.stall_torque for _, d in m] for m in motors])
            no_load = np.array([[d.motor.no_load_speed for _, d in m] for m in motors])
        return cls(
            cases=tuple(cases),
            options=metrics.options,
            motor_names=tuple(name for name, _ in motors[0]),
            status=metrics.status,
            message=metrics.message,
            substeps=np.asarray(metrics.substeps),
            method=np.asarray(metrics.methods),
            integrals_full=full,
            integrals_steady=steady,
            peak_torque=np.where(ok, metrics.peak_torque, np.nan),
            peak_speed=np.where(ok, metrics.peak_speed, np.nan),
            stall_torque=stall,
            no_load_speed=no_load,
            series=metrics.series,
            final_state=np.where(ok, metrics.final_state, np.nan),
            **extra,
        )

    def __len__(self) -> int:
        return len(self.cases)

    def __getitem__(self, index: int) -> SimulationResult:
        if not -len(self) <= index < len(self):
            raise IndexError(f"index {index} out of range for {len(self)} cases")
        return SimulationResult(self, index % len(self))

    @property
    def ok(self) -> np.ndarray:
        """True where the candidate did not diverge."""
        return self.status == "ok"

    @property
    def time(self) -> np.ndarray:
        """Output sample times. [s]"""
        o = self.options
        return np.arange(o.n_samples) * o.output_step

    def _duration(self, window: str) -> float:
        o = self.options
        start = 0.0 if _window(window) == "full" else o.steady_index * o.output_step
        return (o.n_samples - 1) * o.output_step - start

    def integral(self, name: str, window: Window = "steady") -> np.ndarray:
        """Time integral of an accumulated quantity, e.g. 'heat' per motor. Shape (batch, n)."""
        table = self.integrals_full if _window(window) == "full" else self.integrals_steady
        return table[name]

    def heat(self, window: Window = "steady") -> np.ndarray:
        """Joule heat ∫(τ_m/Kt)² R dt per motor. [J], shape (batch, n_motors)"""
        return self.integral(StateName.HEAT, window)

    def friction(self, window: Window = "steady") -> np.ndarray:
        """Motor and gearbox friction loss ∫(B_m + B_g) ω_m² dt per motor. [J]"""
        return self.integral(StateName.FRICTION, window)

    def coulomb(self, window: Window = "steady") -> np.ndarray:
        """Coulomb friction loss ∫ τ_c ω_m tanh(ω_m/ω_s) dt per motor (Physics.coulomb). [J]"""
        if StateName.COULOMB not in self.integrals_full:
            raise ValueError("this batch has no Coulomb friction: use Physics(coulomb=True)")
        return self.integral(StateName.COULOMB, window)

    def work(self, window: Window = "steady") -> np.ndarray:
        """Electromagnetic work ∫τ_m ω_m dt per motor. [J], shape (batch, n_motors)"""
        return self.integral(StateName.WORK, window)

    @cached_property
    def _memo(self) -> dict[tuple[str, str], np.ndarray]:
        """Derived per-motor arrays, computed once per batch (rows read them per case)."""
        return {}

    def _derived(self, name: str, window: str, compute: Callable[[], np.ndarray]) -> np.ndarray:
        key = (name, _window(window))
        if key not in self._memo:
            self._memo[key] = compute()
        return self._memo[key]

    def supply(self, window: Window = "steady") -> np.ndarray:
        """Electrical energy from the supply with regeneration, ∫V·I dt per motor. [J]

        With the thesis's motor (current I = τ_m/K_t, inductance neglected, V = R I +
        K_t ω_m) the power is V·I = I²R + τ_m ω_m, so the integral is exactly heat plus
        work (SPEC-NOTES); negative power counts as returned to the supply.
        """
        return self._derived("supply", window, lambda: self.heat(window) + self.work(window))

    def supply_no_regen(self, window: Window = "steady") -> np.ndarray:
        """Electrical energy from the supply without regeneration, ∫max(V·I, 0) dt per
        motor: power flowing back is lost. [J], ≥ :meth:`supply`"""
        return self.integral(StateName.SUPPLY_NO_REGEN, window)

    @cached_property
    def drives(self) -> DriveTable:
        """Motor and gearbox data of every case, per motor (:class:`DriveTable`)."""
        return DriveTable.of(self.cases)

    def rms_torque(self, window: Window = "steady") -> np.ndarray:
        """RMS motor torque per motor, from the heat: ∫τ_m² dt = heat K_t²/R (exact: R is
        constant in the dynamics). [N·m], shape (batch, n_motors)"""
        d = self.drives

        def compute() -> np.ndarray:
            return np.sqrt(self.heat(window) * d.kt**2 / d.resistance / self._duration(window))

        return self._derived("rms_torque", window, compute)

    def rms_speed(self, window: Window = "steady") -> np.ndarray:
        """RMS motor speed per motor, from the viscous friction: ∫ω_m² dt = friction/B
        (B = B_m + B_g); NaN where B = 0. [rad/s], shape (batch, n_motors)"""
        b = self.drives.damping

        def compute() -> np.ndarray:
            with np.errstate(divide="ignore", invalid="ignore"):
                square = np.where(b > 0, self.friction(window) / b, np.nan)
            return np.sqrt(square / self._duration(window))

        return self._derived("rms_speed", window, compute)

    @property
    def continuous_torque(self) -> np.ndarray:
        """Continuous torque rating k_t I_nom per motor; NaN where I_nom is not given,
        inf where the catalogue says no limit. [N·m]"""
        return self.drives.continuous_torque

    def total_loss(self, window: Window = "steady") -> np.ndarray:
        """Heat plus friction (viscous, and Coulomb if modelled) over all motors. [J]"""
        total = self.heat(window) + self.friction(window)
        if StateName.COULOMB in self.integrals_full:
            total = total + self.coulomb(window)
        return total.sum(axis=1)

    def rms_error(self, window: Window = "full") -> np.ndarray:
        """RMS position tracking error per joint. [rad], shape (batch, n_joints)"""
        return np.sqrt(self.integral(StateName.POS_ERR2, window) / self._duration(window))

    def rms_torque_error(self, window: Window = "full") -> np.ndarray:
        """RMS of demand minus delivered joint torque per joint. [N·m]"""
        return np.sqrt(self.integral(StateName.TORQUE_ERR2, window) / self._duration(window))

    def rms_sea_error(self, window: Window = "full") -> np.ndarray:
        """RMS of the SEA's demand minus its spring torque per joint. [N·m]"""
        if StateName.SEA_ERR2 not in self.integrals_full:
            raise ValueError("this batch has no series elastic drive")
        return np.sqrt(self.integral(StateName.SEA_ERR2, window) / self._duration(window))

    def checks(self, mass_budget: float | None = None) -> tuple[CheckArrays, ...]:
        """Every feasibility check over the batch (:mod:`jointlab.sim.feasibility`),
        computed once per mass budget.

        Parameters
        ----------
        mass_budget : float, optional
            Largest actuator mass per joint; None for no mass check. [kg]
        """
        limits = Limits(mass_budget)
        cache = self._check_cache
        if limits not in cache:
            cache[limits] = batch_checks(self, limits)
        return cache[limits]

    @cached_property
    def _check_cache(self) -> dict[Limits, tuple[CheckArrays, ...]]:
        return {}

    def _check(self, name: str) -> CheckArrays:
        return next(c for c in self.checks() if c.name == name)

    def feasibility(self, index: int, mass_budget: float | None = None) -> FeasibilityReport:
        """The :class:`FeasibilityReport` of case `index`: every check, its margin and
        message, and the skipped ones with their reason.

        Parameters
        ----------
        index : int
            Case of the batch.
        mass_budget : float, optional
            Largest actuator mass per joint; None for no mass check. [kg]
        """
        i = range(len(self))[index]
        return FeasibilityReport.from_arrays(
            self.checks(mass_budget), i, str(self.status[i]), str(self.message[i])
        )

    def feasible_with(self, mass_budget: float | None = None) -> np.ndarray:
        """:attr:`feasible` with a mass budget per joint's actuator. [kg]"""
        return batch_feasible(self.checks(mass_budget), self.ok)

    @property
    def torque_ok(self) -> np.ndarray:
        """Peak motor torque within stall torque over the steady window, per motor."""
        return self._check("torque").passed

    @property
    def speed_ok(self) -> np.ndarray:
        """Peak motor speed within no-load speed over the steady window, per motor (the
        comparison, also where the voltage envelope replaces it for feasibility)."""
        return self._check("speed").within

    @property
    def envelope_ok(self) -> np.ndarray:
        """Every steady-window sample inside the voltage envelope, per motor
        (``Physics(voltage_envelope=True)``)."""
        if self.envelope_margin is None:
            raise ValueError("no voltage envelope: use Physics(voltage_envelope=True)")
        return self._check("envelope").within

    @property
    def sustained_temperature(self) -> np.ndarray:
        """Winding temperature if the steady window's mean heat power went on for ever,
        T_amb + R_th P̄ (informative; feasibility uses the peak). [°C]"""
        if self.thermal_resistance is None:
            raise ValueError("no thermal model: use Physics(thermal=True)")
        mean = self.heat("steady") / self._duration("steady")
        return self.physics.ambient_temperature + self.thermal_resistance * mean

    @property
    def thermal_ok(self) -> np.ndarray:
        """Peak winding temperature within the catalogue's limit, per motor
        (``Physics(thermal=True)``); a motor without thermal data counts as within under
        ``missing="skip"`` (see :attr:`notes`) and as beyond under ``"fail"``."""
        if self.peak_temperature is None or self.max_temperature is None:
            raise ValueError("no thermal model: use Physics(thermal=True)")
        return self._check("thermal").passed

    @property
    def feasible(self) -> np.ndarray:
        """Per case: not diverged and every check of its :meth:`feasibility` report passed.

        The checks are every motor's stall torque and no-load speed (steady window);
        with ``Physics(voltage_envelope=True)`` the voltage envelope replaces the
        no-load-speed check; with ``thermal=True`` the winding temperature must stay
        within its limit too.
        """
        return batch_feasible(self.checks(), self.ok)

    def to_pandas(self) -> pd.DataFrame:
        """One row per case: status, RMS error, energies and peaks per motor."""
        import pandas as pd

        rows = [self[i].summary_row() for i in range(len(self))]
        frame = pd.DataFrame(rows)
        numeric = frame.select_dtypes("number").columns
        return frame.astype({c: "Float64" for c in numeric})


def _num(value: float) -> float | None:
    value = float(value)
    return value if math.isfinite(value) else None


@dataclass(frozen=True, eq=False)
class SimulationResult:
    """One case of a batch: metrics, time series and plots."""

    batch: BatchResult
    index: int

    @property
    def case(self):
        return self.batch.cases[self.index]

    @property
    def status(self) -> str:
        return str(self.batch.status[self.index])

    @property
    def message(self) -> str:
        return str(self.batch.message[self.index])

    def rms_error(self, window: Window = "full") -> float:
        """RMS position error of the first joint. [rad]"""
        return float(self.batch.rms_error(window)[self.index, 0])

    @property
    def phase_lag(self) -> float:
        """Delay of the link angle behind the reference over the steady window. [s]

        NaN without recorded series, a non-sinusoidal reference, a non-position demand,
        a diverged run, or a signal without a fundamental (:func:`phase_lag`).
        """
        from jointlab.models.references import Sinusoid

        b = self.batch
        ref = self.case.reference
        if not isinstance(ref, Sinusoid) or ref.frequency_hz <= 0 or self.status == "diverged":
            return math.nan
        if not b.series or b.options.demand != "position":
            return math.nan
        start = b.options.steady_index
        t = b.time[start:]
        return phase_lag(
            t,
            b.series["reference"][self.index, start:, 0],
            b.series["q"][self.index, start:, 0],
            ref.frequency_hz,
        )

    def energy(self, window: Window = "steady") -> dict[str, float]:
        """Heat, friction and total loss, and the supply energy with and without
        regeneration, over all motors. [J]"""
        b, i = self.batch, self.index
        heat = float(b.heat(window)[i].sum())
        friction = float(b.friction(window)[i].sum())
        supply = {
            "supply_J": float(b.supply(window)[i].sum()),
            "supply_no_regen_J": float(b.supply_no_regen(window)[i].sum()),
        }
        if StateName.COULOMB not in b.integrals_full:
            return {"heat_J": heat, "friction_J": friction, "total_J": heat + friction, **supply}
        coulomb = float(b.coulomb(window)[i].sum())
        return {
            "heat_J": heat,
            "friction_J": friction,
            "coulomb_J": coulomb,
            "total_J": heat + friction + coulomb,
            **supply,
        }

    @property
    def period(self) -> float | None:
        """Period of the reference where one is known: 1/f of a sinusoid, the length of
        a periodic task; None otherwise. [s]"""
        from jointlab.models.references import Sinusoid
        from jointlab.models.task import Task

        ref = self.case.reference
        if isinstance(ref, Sinusoid) and ref.frequency_hz > 0:
            return 1.0 / ref.frequency_hz
        if isinstance(ref, Task) and ref.periodic:
            return float(ref.duration)
        return None

    def per_cycle(self) -> dict[str, float | None]:
        """Supply energy per cycle of a periodic reference: the steady window's energy
        times period / window length (the mean over its cycles); None without a period.
        [J]"""
        period = self.period
        e = self.energy("steady")
        cycles = None if period is None else self.batch._duration("steady") / period
        return {
            "period_s": period,
            "supply_per_cycle_J": None if cycles is None else _num(e["supply_J"] / cycles),
            "supply_no_regen_per_cycle_J": None
            if cycles is None
            else _num(e["supply_no_regen_J"] / cycles),
        }

    @property
    def notes(self) -> tuple[str, ...]:
        """What a switched-on physics extension could not check for this case."""
        return self.batch.notes[self.index] if self.batch.notes else ()

    def feasibility(self, mass_budget: float | None = None) -> FeasibilityReport:
        """Every limit check of this case (:meth:`BatchResult.feasibility`).

        Parameters
        ----------
        mass_budget : float, optional
            Largest actuator mass per joint; None for no mass check. [kg]
        """
        return self.batch.feasibility(self.index, mass_budget)

    @property
    def feasible(self) -> bool:
        """Not diverged and every check of :meth:`feasibility` passed."""
        return self.feasibility().feasible

    def motors(self) -> list[dict[str, Any]]:
        """Per motor: losses (steady and full), peaks over the steady window, limits."""
        b, i = self.batch, self.index
        report = self.feasibility()
        out = []
        for m, name in enumerate(b.motor_names):
            out.append(
                {
                    "name": name,
                    "heat_J": _num(b.heat("steady")[i, m]),
                    "friction_J": _num(b.friction("steady")[i, m]),
                    "heat_full_J": _num(b.heat("full")[i, m]),
                    "friction_full_J": _num(b.friction("full")[i, m]),
                    "supply_J": _num(b.supply("steady")[i, m]),
                    "supply_no_regen_J": _num(b.supply_no_regen("steady")[i, m]),
                    "supply_full_J": _num(b.supply("full")[i, m]),
                    "supply_no_regen_full_J": _num(b.supply_no_regen("full")[i, m]),
                    "rms_torque_Nm": _num(b.rms_torque("steady")[i, m]),
                    "continuous_torque_Nm": _num(b.continuous_torque[i, m]),
                    "rms_speed_rad_s": _num(b.rms_speed("steady")[i, m]),
                    "peak_torque_Nm": _num(b.peak_torque[i, m]),
                    "stall_torque_Nm": float(b.stall_torque[i, m]),
                    "peak_speed_rad_s": _num(b.peak_speed[i, m]),
                    "no_load_speed_rad_s": float(b.no_load_speed[i, m]),
                    "feasible": report.subject_feasible(name),
                }
            )
            row = out[-1]
            ph = b.physics
            if ph.coulomb:
                row["coulomb_J"] = _num(b.coulomb("steady")[i, m])
            if ph.voltage_envelope and b.envelope_margin is not None:
                row["envelope_margin_rad_s"] = _num(b.envelope_margin[i, m])
                row["envelope_ok"] = report.check("envelope", name).passed
            if ph.thermal and b.peak_temperature is not None and b.max_temperature is not None:
                row["peak_winding_temperature_C"] = _num(b.peak_temperature[i, m])
                row["sustained_winding_temperature_C"] = _num(b.sustained_temperature[i, m])
                row["max_winding_temperature_C"] = _num(b.max_temperature[i, m])
                row["thermal_ok"] = report.check("thermal", name).passed
        return out

    def to_dict(self) -> dict[str, Any]:
        """The JSON object of ``jointlab simulate arm --json`` (schema in the README)."""
        b, o = self.batch, self.batch.options

        def energies(window):
            return {k: _num(v) for k, v in self.energy(window).items()}

        return {
            "status": self.status,
            "message": self.message,
            "rms_error_rad": _num(self.rms_error("full")),
            "rms_error_steady_rad": _num(self.rms_error("steady")),
            "phase_lag_s": _num(self.phase_lag),
            "energy": {
                "full": energies("full"),
                "steady": energies("steady"),
                "steady_window_s": [o.steady_index * o.output_step, o.duration],
                **self.per_cycle(),
            },
            "motors": self.motors(),
            "feasible": self.feasible,
            "integrator": str(b.method[self.index]),
            "substeps_per_sample": int(b.substeps[self.index]),
            **self._physics_dict(),
        }

    def _physics_dict(self) -> dict[str, Any]:
        """The "physics" block of :meth:`to_dict`, only when an extension is on."""
        ph = self.batch.physics
        if not ph.active:
            return {}
        return {
            "physics": {
                "coulomb": ph.coulomb,
                "coulomb_speed_rad_s": ph.coulomb_speed,
                "voltage_envelope": ph.voltage_envelope,
                "envelope": ph.envelope,
                "thermal": ph.thermal,
                "ambient_temperature_C": ph.ambient_temperature,
                "missing": ph.missing,
                "skipped": list(self.notes),
            }
        }

    def summary_row(self) -> dict[str, Any]:
        """Flat dict of the main metrics (one row of :meth:`BatchResult.to_pandas`)."""
        row: dict[str, Any] = {"status": self.status, "message": self.message}
        row["rms_error_rad"] = self.rms_error("full")
        row["rms_error_steady_rad"] = self.rms_error("steady")
        for window in WINDOWS:
            for k, v in self.energy(window).items():
                row[f"{k[:-2]}_{window}_J"] = v
        extra = (
            "coulomb_J",
            "envelope_margin_rad_s",
            "peak_winding_temperature_C",
            "sustained_winding_temperature_C",
        )
        per_cycle = self.per_cycle()["supply_per_cycle_J"]
        if per_cycle is not None:  # a metric, not a blank: only where a period is known
            row["supply_per_cycle_J"] = per_cycle
        base = (
            "heat_J",
            "friction_J",
            "supply_J",
            "supply_no_regen_J",
            "rms_torque_Nm",
            "peak_torque_Nm",
            "peak_speed_rad_s",
        )
        for m in self.motors():
            for key in (*base, *extra):
                if key in m:
                    row[f"{m['name']}_{key}"] = m[key]
            row[f"{m['name']}_feasible"] = m["feasible"]
        row["feasible"] = self.feasible
        if self.batch.physics.active:
            row["checks_skipped"] = "; ".join(self.notes)
        return row

    def _series(self) -> dict[str, np.ndarray]:
        b = self.batch
        if not b.series:
            raise ValueError("no time series: simulate with SimOptions(record=True)")
        return {k: v[self.index] for k, v in b.series.items()}

    def to_pandas(self) -> pd.DataFrame:
        """Time series: t, q, dq, ddq, reference, demand, joint torque, motor torques/speeds."""
        import pandas as pd

        s = self._series()
        nj = s["q"].shape[1]
        columns: dict[str, np.ndarray] = {"t": self.batch.time}

        def joint_name(base, j):
            return base if nj == 1 else f"{base}{j + 1}"

        for key in JOINT_SIGNALS:
            if key in s:
                for j in range(nj):
                    columns[joint_name(key, j)] = s[key][:, j]
        for m, name in enumerate(self.batch.motor_names):
            columns[f"{name}_torque"] = s["motor_torque"][:, m]
            columns[f"{name}_speed"] = s["motor_speed"][:, m]
        return pd.DataFrame(columns)

    def power(self, window_s: float | None = None) -> pd.DataFrame:
        """Heat and friction power per motor over time, optionally moving-averaged. [W]

        Parameters
        ----------
        window_s : float, optional
            Moving-average window for plotting (the thesis's "2 Hz-sized window" is
            ambiguous; SPEC-NOTES). Energies never use it. [s]
        """
        import pandas as pd

        s = self._series()
        columns: dict[str, np.ndarray] = {"t": self.batch.time}
        for m, (name, drive) in enumerate(self.case.motors):
            tau, w = s["motor_torque"][:, m], s["motor_speed"][:, m]
            heat = (tau / drive.motor.torque_constant) ** 2 * drive.motor.winding_resistance
            friction = drive.damping * w**2
            if window_s:
                n = max(1, int(round(window_s / self.batch.options.output_step)))
                heat, friction = moving_average(heat, n), moving_average(friction, n)
            columns[f"{name}_heat_W"] = heat
            columns[f"{name}_friction_W"] = friction
        return pd.DataFrame(columns)

    def plot(self, ax=None):
        """Tracking, torques and power; see :func:`jointlab.plotting.plot_simulation`."""
        from jointlab.plotting import plot_simulation

        return plot_simulation(self, ax=ax)
