"""The candidates of :func:`jointlab.design.joint.design_joint`, and when it screens.

:class:`Candidates` holds the parts each actuator type is chosen from (the thesis's
tables, or a catalogue's compatible pairs); :func:`screen_rule` says which selection is
screened, then verified (:mod:`jointlab.design.screen`), and on what sinusoid
(:func:`task_sinusoid`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.components.parts import Gearhead, Motor, Spring
from jointlab.design.screen import SCREEN_TOP
from jointlab.errors import ParameterError
from jointlab.models.references import Sinusoid
from jointlab.models.task import Task

SINE_TOLERANCE = 1e-6
"""A task is the sinusoid A sin 2πft when no sample is further than this × |A| from it
(:func:`task_sinusoid`). [-]"""


@dataclass(frozen=True)
class Candidates:
    """The parts each actuator type is chosen from.

    Parameters
    ----------
    dd_motors : tuple of Motor
        Motor-only (DD) candidates.
    qdd_motors, qdd_gearheads : tuple
        Every motor × gearhead is a QDD candidate.
    sea_motors, sea_gearheads, sea_springs : tuple
        Every motor × gearhead × spring is an SEA candidate.
    source : str
        Where they came from, for the report.
    compatible : frozenset of (str, str) or None
        The (motor id, gearhead id) pairs that fit (``Catalog.compatible`` of an MGDB
        catalogue): only these are QDD and SEA candidates; None: every motor × gearhead.
    """

    dd_motors: tuple[Motor, ...]
    qdd_motors: tuple[Motor, ...]
    qdd_gearheads: tuple[Gearhead, ...]
    sea_motors: tuple[Motor, ...]
    sea_gearheads: tuple[Gearhead, ...]
    sea_springs: tuple[Spring, ...]
    source: str = ""
    compatible: frozenset[tuple[str, str]] | None = None

    @classmethod
    def thesis(cls, catalog: Catalog | None = None) -> Candidates:
        """The thesis's candidate tables: DD Table 3.1, QDD Table 4.1, SEA Tables 4.6 × 4.4."""
        c = catalog or thesis_catalog()
        t44 = c.from_table("4.4")
        return cls(
            c.from_table("3.1").motors,
            c.from_table("4.1").motors,
            c.from_table("4.1").gearheads,
            c.from_table("4.6").motors,
            t44.gearheads,
            t44.springs,
            "thesis Tables 3.1 (DD), 4.1 (QDD), 4.6 × 4.4 (SEA)",
        )

    @classmethod
    def from_catalog(cls, catalog: Catalog, source: str = "") -> Candidates:
        """Every part for every role: each motor as DD, every compatible motor × gearhead
        as a QDD, every compatible motor × gearhead × spring as an SEA.

        The catalogue's compatibility (``Catalog.compatible``, an MGDB compatibility
        file) is kept: only its pairs are QDD and SEA candidates (see docs/design.md).
        """
        m, g, s = catalog.motors, catalog.gearheads, catalog.springs
        return cls(m, m, g, m, g, s, source, catalog.compatible)

    def qdd_pairs(self) -> list[tuple[Motor, Gearhead]]:
        """The QDD candidates: the compatible (motor, gearhead) pairs."""
        return list(Catalog(self.qdd_motors, self.qdd_gearheads, (), self.compatible).pairs())

    def sea_pairs(self) -> list[tuple[Motor, Gearhead]]:
        """The SEA's (motor, gearhead) candidates, each with every spring."""
        return list(Catalog(self.sea_motors, self.sea_gearheads, (), self.compatible).pairs())

    @property
    def simulations(self) -> dict[str, int]:
        """Closed-loop runs of each step by brute force: DD, QDD, SEA (three tests)."""
        return {
            "dd": len(self.dd_motors),
            "qdd": len(self.qdd_pairs()),
            "sea": 3 * len(self.sea_pairs()) * len(self.sea_springs),
        }

    @property
    def cases(self) -> int:
        """How many candidates the selections simulate by brute force (the SEA's three
        times)."""
        return sum(self.simulations.values())

    def check(self, max_cases: int) -> None:
        """Refuse an empty role, no compatible pair, or more than `max_cases` DD motors."""
        for name in ("dd_motors", "qdd_motors", "qdd_gearheads", "sea_motors"):
            if not getattr(self, name):
                raise ParameterError("catalog", self.source, f"has no {name.replace('_', ' ')}")
        for name in ("sea_gearheads", "sea_springs"):
            if not getattr(self, name):
                raise ParameterError("catalog", self.source, f"has no {name.replace('_', ' ')}")
        for role in ("qdd", "sea"):
            if not getattr(self, f"{role}_pairs")():
                raise ParameterError(
                    "catalog", self.source, f"has no compatible {role.upper()} motor × gearhead"
                )
        if len(self.dd_motors) > max_cases:
            raise ParameterError(
                "catalog",
                self.source,
                f"gives {len(self.dd_motors)} DD candidate simulations, over the limit of "
                f"{max_cases}; use a smaller catalogue folder (or raise max_cases)",
            )


def task_sinusoid(task: Task, tolerance: float = SINE_TOLERANCE) -> Sinusoid | None:
    """The sinusoid q* = A sin 2πft that a one-joint angle task samples, else None.

    f is the strongest harmonic of the task's period (the task must be periodic); A and
    the residual come from least squares on the samples. The task is that sinusoid when
    no sample is further than `tolerance` × |A| from it (e.g. the thesis's Eq. 3.6 as
    ``examples/task_sinusoid.csv``). [rad, Hz]
    """
    if task.kind != "angle" or task.n_joints != 1 or not task.periodic:
        return None
    t, q = np.asarray(task.time, dtype=float), np.asarray(task.values, dtype=float)[:, 0]
    n = 1024
    spectrum = np.abs(np.fft.rfft(task.value(np.arange(n) * task.duration / n)[:, 0]))
    f = (int(np.argmax(spectrum[1:])) + 1) / task.duration
    sine = np.sin(2 * math.pi * f * t)
    amplitude = float(np.dot(sine, q) / np.dot(sine, sine))
    if amplitude == 0 or np.max(np.abs(amplitude * sine - q)) > tolerance * abs(amplitude):
        return None
    return Sinusoid(amplitude, f)


def screen_rule(
    simulations: int, max_cases: int, screen_top: int | None, task: Task
) -> tuple[int | None, Sinusoid | None]:
    """Whether a selection is screened: (K, the screen's reference) or (None, None).

    The rule: a selection of more than `max_cases` closed-loop simulations by brute force
    (QDD: one per compatible pair; SEA: three per pair × spring) is screened, then the
    `screen_top` best (default :data:`SCREEN_TOP` = 64) verified in the closed loop
    (:mod:`jointlab.design.screen`); an explicit `screen_top` screens it whatever its
    size. The screen needs a sinusoidal motion: the task must be a sinusoid
    (:func:`task_sinusoid`), and that sinusoid is the screened and verified selection's
    reference; otherwise such a selection is refused.
    """
    if screen_top is None and simulations <= max_cases:
        return None, None
    sine = task_sinusoid(task)
    if sine is None:
        raise ParameterError(
            "catalog",
            task.source,
            f"needs {simulations:,} selection simulations, over the limit of {max_cases:,}, "
            "and only a sinusoidal task (q = A sin 2πft) can be screened; use a smaller "
            "catalogue folder (or raise max_cases)",
        )
    return (SCREEN_TOP if screen_top is None else screen_top), sine
