"""Packing a batch of cases into the arrays the closed loop integrates (:func:`pack`).

A batch shares one structure (:func:`check_structure`); its joints' parameters become
arrays of shape (batch, n_joints).  A sweep's candidates share controllers, motors and
gearheads, so each distinct part is read once and the arrays are filled by indexing:
the per-candidate work is a few dictionary look-ups, not a property call per field.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from contextvars import ContextVar, Token
from dataclasses import dataclass, field, fields, replace
from typing import Any, TypeVar

import numpy as np

from jointlab.components.actuators import AbstractActuator, Drive
from jointlab.components.parts import Spring, gearbox_viscous_friction
from jointlab.models.batch import distinct
from jointlab.models.case import Case, ReferenceArrays, RobotArrays
from jointlab.models.noise import NoiseArrays
from jointlab.models.physics import Physics, drive_coulomb

_T = TypeVar("_T")


def _col(values) -> np.ndarray:
    return np.asarray(values, dtype=float)


def _drive_columns(drives: Sequence[Drive]) -> tuple[np.ndarray, ...]:
    """Drive.ratio, .inertia, .damping and the motor's Kt, R, τ_stall, ω_nl and V of each
    drive, flat: each motor and gearhead read once, combined elementwise as Drive's
    properties combine them (the same floating-point operations, so the same numbers)."""
    motors, m = distinct([d.motor for d in drives])
    gears, g = distinct([d.gearhead for d in drives])
    motor = _col(
        [
            (
                x.rotor_inertia,
                x.viscous_friction,
                x.torque_constant,
                x.winding_resistance,
                x.stall_torque,
                x.no_load_speed,
                x.nominal_voltage,
            )
            for x in motors
        ]
    )[m].T
    # no gearhead: ratio 1, no inertia and no friction (Drive.ratio, .inertia, .gear_friction)
    gear = _col(
        [(1.0, 0.0, 1.0) if x is None else (x.ratio, x.inertia, x.efficiency) for x in gears]
    )
    geared = np.array([x is not None for x in gears])[g]
    rotor, viscous, kt, resistance, stall, no_load, voltage = motor
    ratio, gear_inertia, efficiency = gear[g].T
    friction = np.where(geared, gearbox_viscous_friction(efficiency, stall, no_load), 0.0)
    return ratio, rotor + gear_inertia, viscous + friction, kt, resistance, stall, no_load, voltage


@dataclass(frozen=True)
class _DriveArrays:
    """Batched drive parameters at the motor shaft, each of shape (batch, n_joints)."""

    ratio: np.ndarray
    inertia: np.ndarray
    damping: np.ndarray
    kt: np.ndarray
    resistance: np.ndarray
    stall: np.ndarray
    no_load: np.ndarray
    limit: np.ndarray  # clip bound of the motor torque: stall if saturating, else inf
    voltage: np.ndarray  # nominal voltage [V]
    coulomb: np.ndarray | None = None  # τ_c of motor + gearhead [N·m] (Physics.coulomb)
    # first-order winding model (Physics.thermal); NaN where the catalogue gives none
    thermal_resistance: np.ndarray | None = None
    thermal_time_constant: np.ndarray | None = None
    max_temperature: np.ndarray | None = None

    @staticmethod
    def pack(
        drives: Sequence[Drive], saturate: np.ndarray, physics: Physics | None = None
    ) -> _DriveArrays:
        """The drives of a batch, one per joint in row order of `saturate` (batch, n_joints)."""
        shape = saturate.shape

        def get(f):
            return _col([f(d) for d in drives]).reshape(shape)

        def optional(f):
            return get(lambda d: math.nan if f(d) is None else f(d))

        physics = physics or Physics()
        if all(type(d) is Drive for d in drives):
            columns = [c.reshape(shape) for c in _drive_columns(drives)]
        else:  # a Drive subclass may compute its properties otherwise: read them
            columns = [
                get(lambda d: d.ratio),
                get(lambda d: d.inertia),
                get(lambda d: d.damping),
                get(lambda d: d.motor.torque_constant),
                get(lambda d: d.motor.winding_resistance),
                get(lambda d: d.motor.stall_torque),
                get(lambda d: d.motor.no_load_speed),
                get(lambda d: d.motor.nominal_voltage),
            ]
        ratio, inertia, damping, kt, resistance, stall, no_load, voltage = columns
        thermal = {}
        if physics.thermal:
            thermal = dict(
                thermal_resistance=optional(lambda d: d.motor.thermal_resistance),
                thermal_time_constant=optional(lambda d: d.motor.thermal_time_constant),
                max_temperature=optional(lambda d: d.motor.max_winding_temperature),
            )
        return _DriveArrays(
            ratio=ratio,
            inertia=inertia,
            damping=damping,
            kt=kt,
            resistance=resistance,
            stall=stall,
            no_load=no_load,
            limit=np.where(saturate, stall, np.inf),
            voltage=voltage,
            coulomb=get(lambda d: drive_coulomb(d) or 0.0) if physics.coulomb else None,
            **thermal,
        )

    def take(self, index: np.ndarray) -> _DriveArrays:
        """The rows `index` of the batch."""
        return _DriveArrays(
            **{f.name: _take(getattr(self, f.name), index) for f in fields(_DriveArrays)}
        )


def _take(values: np.ndarray | None, index: np.ndarray) -> Any:
    return None if values is None else values[index]


@dataclass(frozen=True)
class Params:
    """A packed batch: the arrays the core integrates.  Built by :func:`pack`."""

    robot: RobotArrays
    reference: ReferenceArrays
    kp: np.ndarray
    kd: np.ndarray
    rigid: _DriveArrays | None
    elastic: _DriveArrays | None
    stiffness: np.ndarray | None
    torque_kp: np.ndarray | None
    torque_kd: np.ndarray | None
    torque_derivative: str
    cutoff: np.ndarray | None  # ω_c [rad/s]
    physics: Physics = field(default_factory=Physics)
    torque_noise: NoiseArrays | None = None  # on the SEA's measured τ_e and τ̇_e [N·m]
    load: NoiseArrays | None = None  # external torque on the links [N·m]
    saturate: np.ndarray | None = None  # (batch, n_joints): controller.saturate

    @property
    def batch(self) -> int:
        return self.kp.shape[0]

    @property
    def n_joints(self) -> int:
        return self.kp.shape[1]

    def unsaturated(self) -> Params:
        """The same batch with motor saturation switched off."""

        def free(d):
            return None if d is None else replace(d, limit=np.full_like(d.limit, np.inf))

        return replace(self, rigid=free(self.rigid), elastic=free(self.elastic))

    def subset(self, cases: Sequence[Case], index: np.ndarray) -> Params:
        """The rows `index` of this batch, which was packed from `cases`: the same numbers
        as ``pack([cases[i] for i in index])``.

        The joints' arrays are sliced; the robot, reference and disturbances are packed
        again from the subset's cases (their arrays are the robot's and reference's own).
        All rows in order give this batch itself.
        """
        index = np.asarray(index, dtype=np.intp)
        if len(index) == self.batch and (index == np.arange(self.batch)).all():
            return self
        part = [cases[i] for i in index]
        first, nj = part[0], self.n_joints
        disturbances = [c.disturbances for c in part]
        elastic = self.elastic is not None
        return replace(
            self,
            robot=type(first.robot).pack([c.robot for c in part]),  # type: ignore[misc]
            reference=type(first.reference).pack(
                [c.reference for c in part],  # type: ignore[misc]
                nj,
            ),
            kp=self.kp[index],
            kd=self.kd[index],
            rigid=None if self.rigid is None else self.rigid.take(index),
            elastic=None if self.elastic is None else self.elastic.take(index),
            stiffness=_take(self.stiffness, index),
            torque_kp=_take(self.torque_kp, index),
            torque_kd=_take(self.torque_kd, index),
            cutoff=_take(self.cutoff, index),
            torque_noise=NoiseArrays.pack(disturbances, "torque_noise", nj) if elastic else None,
            load=NoiseArrays.pack(disturbances, "load", nj),
            saturate=_take(self.saturate, index),
        )


_STRUCTURES = {("dd",): "dd", ("qdd",): "qdd", ("sea",): "sea", ("qdd", "sea"): "redundant"}
_DEFAULT_DRIVES = vars(AbstractActuator)["drives"]

_Parts = tuple[str, Drive | None, Drive | None, Spring | None]
"""What the core reads of an actuator: its :func:`drive_structure`, rigid and elastic
drives and spring."""


def _actuator_parts(actuator: AbstractActuator) -> _Parts:
    """:func:`drive_structure` and the parts the core packs, each property read once."""
    rigid, elastic, spring = actuator.rigid, actuator.elastic, actuator.spring
    if getattr(type(actuator), "drives", None) is _DEFAULT_DRIVES:
        # AbstractActuator.drives names them from these two: no need to build it
        names: tuple[str, ...] = (
            () if rigid is None else ("dd" if rigid.gearhead is None else "qdd",)
        )
        if elastic is not None:
            names += ("sea",)
    else:
        names = tuple(name for name, _ in actuator.drives)
    structure = _STRUCTURES.get(names)
    if structure is None or (elastic is None) != (spring is None):
        raise ValueError(
            f"{type(actuator).__name__} has drives {names} and spring {spring!r}; "
            "the core needs a rigid drive, an elastic drive with its spring, or both"
        )
    return structure, rigid, elastic, spring


def drive_structure(actuator: AbstractActuator) -> str:
    """The actuator kind its drives make: "dd" (a rigid drive without gearhead), "qdd"
    (a geared rigid drive), "sea" (an elastic drive), "redundant" (both).

    Read from the parts the core packs (``rigid``, ``elastic``), not from a label.
    """
    return _actuator_parts(actuator)[0]


def check_structure(cases: Sequence[Case]) -> None:
    """Raise ValueError, naming the case, unless all cases share one structure: robot
    type, actuator structure (the drives of each joint, :func:`drive_structure`),
    torque-loop derivative form, reference type, physics and which disturbance signals
    are present (their seeds and sizes may differ)."""
    _survey(cases)


def _survey(cases: Sequence[Case]) -> list[tuple[_Parts, ...]]:
    """:func:`check_structure`, and each case's joints' parts (:func:`_actuator_parts`).

    One pass; an actuator or controller shared by many cases is read once.  The checks
    and their order are those of the one-case-at-a-time reading: the first case that
    breaks one raises, with the same message.
    """
    if not cases:
        raise ValueError("cases is empty")
    known = _SURVEYED.get()
    if known is not None and all(id(c) in known for c in cases):
        return [known[id(c)] for c in cases]  # part of a batch that passed them
    parts: dict[int, _Parts] = {}
    forms: dict[int, frozenset[str]] = {}

    def joint_parts(case: Case, i: int) -> tuple[tuple[_Parts, ...], tuple[str, ...]]:
        rows = []
        for j in case.joints:
            got = parts.get(id(j.actuator))
            if got is None:
                got = parts[id(j.actuator)] = _actuator_parts(j.actuator)
            rows.append(got)
        if len(rows) == 1:
            return (rows[0],), (rows[0][0],)
        kinds = tuple(r[0] for r in rows)
        # the core packs the drives of joint 0's structure for every joint
        if len({(r[1] is not None, r[2] is not None) for r in rows}) > 1:
            raise ValueError(
                f"cases[{i}] mixes joints with and without a rigid or elastic drive {kinds!r}; "
                "every joint of a case needs the same drives"
            )
        return tuple(rows), kinds

    def derivative_forms(case: Case) -> frozenset[str]:
        out: frozenset[str] = frozenset()
        for j in case.joints:
            c = j.controller
            got = forms.get(id(c))
            if got is None:
                got = forms[id(c)] = frozenset((c.torque.derivative,) if c.torque else ())
            out = got if not out else out | got
        return out

    first = cases[0]
    kinds = joint_parts(first, 0)[1]
    derivative = derivative_forms(first)
    robot, reference, physics = type(first.robot), type(first.reference), first.physics
    signals = _signals(first)
    out = []
    for i, case in enumerate(cases):
        if type(case.robot) is not robot:
            raise ValueError(
                f"cases[{i}].robot is a {type(case.robot).__name__}, not like cases[0]"
            )
        rows, found = joint_parts(case, i)
        if found != kinds:
            raise ValueError(
                f"cases[{i}] has actuator kinds {found!r} unlike cases[0] {kinds!r}; "
                "simulate one actuator kind per call"
            )
        if derivative_forms(case) != derivative:
            raise ValueError(f"cases[{i}] uses another torque-loop derivative form than cases[0]")
        if type(case.reference) is not reference:
            raise ValueError(f"cases[{i}].reference is not of the type of cases[0].reference")
        if case.physics is not physics and case.physics != physics:
            raise ValueError(f"cases[{i}].physics differs from cases[0].physics")
        if (got := _signals(case)) != signals:
            raise ValueError(
                f"cases[{i}] has disturbance signals {got} unlike cases[0] "
                f"{signals}; simulate them in separate calls"
            )
        out.append(rows)
    return out


_SURVEYED: ContextVar[dict[int, tuple[_Parts, ...]] | None] = ContextVar(
    "jointlab_surveyed", default=None
)


class Surveyed:
    """Cases that passed :func:`check_structure`, with each one's parts; inside
    ``with``, :func:`pack` of any of these cases reads them from here, not again.

    :func:`jointlab.simulate` checks the whole batch once, then packs each chunk and
    group: a subset of a batch that passed passes too.  The cases are held, so their ids
    name them while the block runs; other cases are checked as ever.
    """

    def __init__(self, cases: Sequence[Case]) -> None:
        self.cases = list(cases)
        self.parts = {id(c): r for c, r in zip(self.cases, _survey(self.cases), strict=True)}
        self._tokens: list[Token] = []

    def __enter__(self) -> Surveyed:
        self._tokens.append(_SURVEYED.set(self.parts))
        return self

    def __exit__(self, *exc: object) -> None:
        _SURVEYED.reset(self._tokens.pop())


def _signals(case: Case) -> tuple[bool, bool]:
    d = case.disturbances
    return (d is not None and d.torque_noise is not None, d is not None and d.load is not None)


def pack(cases: Sequence[Case]) -> Params:
    """Pack cases of one structure (same actuator kind, robot type and loop form)."""
    rows = _survey(cases)
    first = cases[0]
    nj = first.robot.n_joints
    shape = (len(cases), nj)
    parts = [p for row in rows for p in row]  # per joint, row-major over (batch, n_joints)
    controllers, code = distinct([j.controller for case in cases for j in case.joints])

    def table(get) -> np.ndarray:  # a controller's value for each joint
        return _col([get(c) for c in controllers])[code].reshape(shape)

    saturate = table(lambda c: c.saturate).astype(bool)
    physics = first.physics
    has_rigid = rows[0][0][1] is not None
    has_elastic = rows[0][0][2] is not None
    rigid = elastic = None
    stiffness = torque_kp = torque_kd = cutoff = None
    if has_rigid:
        rigid = _DriveArrays.pack([_present(p[1]) for p in parts], saturate, physics)
    if has_elastic:  # Joint guarantees a spring and a torque loop (and a split if both)
        elastic = _DriveArrays.pack([_present(p[2]) for p in parts], saturate, physics)
        stiffness = _col([_present(p[3]).stiffness for p in parts]).reshape(shape)
        torque_kp = table(lambda c: _present(c.torque).kp)
        torque_kd = table(lambda c: _present(c.torque).kd)
    if has_rigid and has_elastic:
        cutoff = table(lambda c: _present(c.split).cutoff_rad_s)
    derivative = {j.controller.torque.derivative for j in first.joints if j.controller.torque}
    disturbances = [c.disturbances for c in cases]
    references: list = [c.reference for c in cases]  # all of one type (checked above)
    robots: list = [c.robot for c in cases]
    return Params(
        robot=type(first.robot).pack(robots),
        reference=type(first.reference).pack(references, nj),
        kp=table(lambda c: c.position.kp),
        kd=table(lambda c: c.position.kd),
        rigid=rigid,
        elastic=elastic,
        stiffness=stiffness,
        torque_kp=torque_kp,
        torque_kd=torque_kd,
        torque_derivative=derivative.pop() if derivative else "measured",
        cutoff=cutoff,
        physics=physics,
        torque_noise=NoiseArrays.pack(disturbances, "torque_noise", nj) if has_elastic else None,
        load=NoiseArrays.pack(disturbances, "load", nj),
        saturate=saturate,
    )


def _present(value: _T | None) -> _T:
    """A part that Joint's checks guarantee (narrows the type)."""
    if value is None:
        raise ValueError("a joint lacks a part its actuator kind needs")
    return value
