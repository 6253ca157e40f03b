"""Every finite option set of jointlab, as a ``Literal`` alias with its values.

One place for each set (scikit-rf ``constants.py``): a signature is typed with the alias,
a check or a CLI ``choices=`` reads the tuple beside it, which is the alias's
``typing.get_args``, so the two cannot drift.  This module imports nothing of jointlab.
"""

from __future__ import annotations

from typing import Literal, get_args

# --- components and designs ----------------------------------------------------------------

ActuatorKind = Literal["dd", "qdd", "sea", "redundant"]
"""Direct drive, quasi-direct drive, series-elastic, and QDD+SEA redundant (Ch. 2)."""
ACTUATOR_KINDS: tuple[ActuatorKind, ...] = get_args(ActuatorKind)

LegKind = Literal["dd", "redundant"]
"""The actuators the thesis puts on the leg's joints (Ch. 6)."""
LEG_KINDS: tuple[LegKind, ...] = get_args(LegKind)

Family = Literal["redundant", "qdd", "sea"]
"""The actuator family a co-design searches (Sec. 7.3)."""
FAMILIES: tuple[Family, ...] = get_args(Family)

JointName = Literal["ankle", "knee", "hip"]
"""The leg's joints, from the ground up (Ch. 6)."""
JOINT_NAMES: tuple[str, ...] = get_args(JointName)  # labels and keys: typed str

SquatSpeed = Literal["all", "low", "medium", "high"]
"""The three-speed squat, or one speed's cycle (Ch. 6)."""
SQUAT_SPEEDS: tuple[SquatSpeed, ...] = get_args(SquatSpeed)

# --- models ----------------------------------------------------------------------------------

LoadModel = Literal["gravity", "point_mass"]
"""A tip load adds its weight only (the thesis's reading), or weight and inertia m L²."""
LOAD_MODELS: tuple[LoadModel, ...] = get_args(LoadModel)

EnergyModel = Literal["consistent", "appendix"]
"""The leg's dynamics: physically consistent, or Appendix A's kinetic energy."""
ENERGY_MODELS: tuple[EnergyModel, ...] = get_args(EnergyModel)

InertiaModel = Literal["consistent", "appendix"]
"""The inertia the leg's pole placement uses (Appendix A reproduces Table 6.1)."""
INERTIA_MODELS: tuple[InertiaModel, ...] = get_args(InertiaModel)

Demand = Literal["position", "torque", "zero"]
"""What the joint is asked for: a trajectory, a torque, or nothing."""
DEMANDS: tuple[Demand, ...] = get_args(Demand)

TorqueDerivative = Literal["measured", "error"]
"""The SEA torque loop's derivative acts on the measured torque or on the error."""
TORQUE_DERIVATIVES: tuple[TorqueDerivative, ...] = get_args(TorqueDerivative)

EnvelopeQuadrants = Literal["symmetric", "four-quadrant"]
"""The voltage-limited speed–torque envelope in two or four quadrants (Sec. 7.3)."""
ENVELOPE_QUADRANTS: tuple[EnvelopeQuadrants, ...] = get_args(EnvelopeQuadrants)

MissingPolicy = Literal["skip", "fail"]
"""A check without catalogue data is skipped with a note, or fails the design."""
MISSING_POLICIES: tuple[MissingPolicy, ...] = get_args(MissingPolicy)

Stream = Literal["sensor", "load"]
"""Which noise stream: torque-sensor noise or load disturbance."""
STREAMS: tuple[Stream, ...] = get_args(Stream)

ChirpMethod = Literal["linear", "logarithmic"]
"""How a chirp's frequency sweeps from f0 to f1 (Sec. 5.3.1)."""
CHIRP_METHODS: tuple[ChirpMethod, ...] = get_args(ChirpMethod)

# --- simulation --------------------------------------------------------------------------------

Method = Literal["auto", "rk4", "etdrk4", "etdab4"]
"""The integrator: chosen per batch, classic RK4, or exponential time differencing."""
METHODS: tuple[Method, ...] = get_args(Method)

Backend = Literal["auto", "numpy", "numba"]
"""Where the closed loop runs: numpy, the compiled kernel (numba), or "auto" (compiled
where installed and covered, :mod:`jointlab.sim.kernel`)."""
BACKENDS: tuple[Backend, ...] = get_args(Backend)

Window = Literal["full", "steady"]
"""The whole run, or the steady window from ``steady_from`` on."""
WINDOWS: tuple[Window, ...] = get_args(Window)

# --- design ------------------------------------------------------------------------------------

Normalisation = Literal["min", "max", "none"]
"""Each cost divided by its minimum (Eq. 4.1), its maximum, or not at all."""
NORMALISATIONS: tuple[Normalisation, ...] = get_args(Normalisation)

Scalarisation = Literal["chebyshev", "weighted_sum"]
"""How a weight vector turns objectives into one number (co-design)."""
SCALARISATIONS: tuple[Scalarisation, ...] = get_args(Scalarisation)

Rule = Literal["within_best", "below", "marginal"]
"""How :func:`jointlab.propose_alpha` picks an α from a sweep."""
RULES: tuple[Rule, ...] = get_args(Rule)

BandwidthPlot = Literal["response", "sea_chirp", "cutoff_sweep", "distribution"]
"""Which figure of a bandwidth study to draw (see ``BandwidthStudy.plot``)."""
BANDWIDTH_PLOTS: tuple[BandwidthPlot, ...] = get_args(BandwidthPlot)
