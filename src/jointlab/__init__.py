"""jointlab: design, size and control efficient and powerful robot joints.

Implements the thesis *Design and Control of Efficient and Powerful Robot Joints*:
component catalogues, DD / QDD / SEA / QDD+SEA actuators, pole-placement controllers,
and one batched simulator for all of them.

The top level holds what a user composes: parts and actuators, cases, `simulate`, the
design studies and `reproduce`. Each layer's full public API is its subpackage
(`jointlab.components`, `.models`, `.sim`, `.thesis`, `.design`, `.report`); the thesis's
constants and printed numbers are in `jointlab.thesis`.
"""

from jointlab.components.actuators import (
    AbstractActuator,
    Actuator,
    DirectDrive,
    Drive,
    QuasiDirectDrive,
    Redundant,
    SeriesElastic,
)
from jointlab.components.catalog import (
    Catalog,
    load_catalog,
    load_gearheads,
    load_motors,
    load_springs,
    thesis_catalog,
)
from jointlab.components.parts import (
    Gearhead,
    Motor,
    Spring,
    copper_loss_power,
    gearbox_viscous_friction,
    motor_viscous_friction,
    torque_constant,
    viscous_loss_power,
    winding_resistance,
)
from jointlab.components.synthetic import synthetic_catalog, write_catalog
from jointlab.constants import (
    ActuatorKind,
    LoadModel,
    Method,
    TorqueDerivative,
    Window,
)
from jointlab.design.codesign import CodesignResult, codesign_case, codesign_exhaustive
from jointlab.design.codesign_config import THESIS_DESIGN, CodesignConfig, Levels
from jointlab.design.leg import leg_summary, leg_trajectory, simulate_leg, tune_leg
from jointlab.design.leg_selection import JointDesign, LegSelection, per_joint_leg_case, select_leg
from jointlab.design.pareto import pareto_mask, scalarise
from jointlab.design.redundant import (
    BandwidthStudy,
    ChirpResult,
    TorqueMap,
    bandwidth_3db,
    bandwidth_study,
    chirp_tracking,
    cutoff_sweep,
    frequency_response,
    redundant_joint,
    sea_torque_loop_tf,
    torque_map,
)
from jointlab.design.selection import SelectionResult, mass_budget, select_qdd, select_sea
from jointlab.design.studies import RobustnessResult, compare_arm, physics_comparison, robustness
from jointlab.design.tuning import propose_alpha, sweep_position_alpha, sweep_torque_alpha
from jointlab.errors import (
    CatalogError,
    ConfigError,
    InfeasibleDesignError,
    JointlabError,
    ParameterError,
    TaskError,
    UnknownComponentError,
)
from jointlab.models.arm import Arm
from jointlab.models.case import Case, Joint
from jointlab.models.chain import PlanarChain, leg_position_gains
from jointlab.models.control import (
    JointController,
    LowPassSplit,
    PositionPD,
    TorqueLoop,
    position_gains,
    torque_gains,
)
from jointlab.models.noise import BandLimitedNoise, Disturbances
from jointlab.models.physics import Physics, illustrative_catalog
from jointlab.models.references import Chirp, Sinusoid
from jointlab.models.robot_file import load_robot
from jointlab.models.squat import SquatProfile
from jointlab.models.task import DutyCycle, Task, load_task
from jointlab.report.experiments import EXPERIMENTS, Experiment
from jointlab.sim.parallel import dask_client, dask_executor
from jointlab.sim.periodic import PeriodicResult, simulate_periods
from jointlab.sim.results import BatchResult, SimulationResult
from jointlab.sim.simulate import SimOptions
from jointlab.thesis.designs import thesis_actuator, thesis_case, thesis_position_pd
from jointlab.thesis.leg import thesis_leg

__version__ = "0.1.0"

from jointlab.components import load_mgdb
from jointlab.design import ArmComparison, LegSummary, LegTuning
from jointlab.design.codesign import codesign
from jointlab.errors import OutputPathError
from jointlab.interop import cross_check, to_mjcf
from jointlab.report.reproduce import reproduce
from jointlab.sim import FeasibilityReport
from jointlab.sim.simulate import simulate

__all__ = [
    "AbstractActuator",
    "Actuator",
    "ActuatorKind",
    "Arm",
    "ArmComparison",
    "BandLimitedNoise",
    "bandwidth_3db",
    "bandwidth_study",
    "BandwidthStudy",
    "BatchResult",
    "Case",
    "Catalog",
    "CatalogError",
    "Chirp",
    "chirp_tracking",
    "ChirpResult",
    "codesign",
    "codesign_case",
    "codesign_exhaustive",
    "CodesignConfig",
    "CodesignResult",
    "compare_arm",
    "ConfigError",
    "copper_loss_power",
    "cross_check",
    "cutoff_sweep",
    "dask_client",
    "dask_executor",
    "DirectDrive",
    "Disturbances",
    "Drive",
    "DutyCycle",
    "Experiment",
    "EXPERIMENTS",
    "FeasibilityReport",
    "frequency_response",
    "gearbox_viscous_friction",
    "Gearhead",
    "illustrative_catalog",
    "InfeasibleDesignError",
    "Joint",
    "JointController",
    "JointDesign",
    "JointlabError",
    "leg_position_gains",
    "leg_summary",
    "leg_trajectory",
    "LegSelection",
    "LegSummary",
    "LegTuning",
    "Levels",
    "load_catalog",
    "load_gearheads",
    "load_mgdb",
    "load_motors",
    "load_robot",
    "load_springs",
    "load_task",
    "LoadModel",
    "LowPassSplit",
    "mass_budget",
    "Method",
    "Motor",
    "motor_viscous_friction",
    "OutputPathError",
    "pareto_mask",
    "per_joint_leg_case",
    "ParameterError",
    "PeriodicResult",
    "Physics",
    "physics_comparison",
    "PlanarChain",
    "position_gains",
    "PositionPD",
    "propose_alpha",
    "QuasiDirectDrive",
    "Redundant",
    "redundant_joint",
    "reproduce",
    "robustness",
    "RobustnessResult",
    "scalarise",
    "sea_torque_loop_tf",
    "select_leg",
    "select_qdd",
    "select_sea",
    "SelectionResult",
    "SeriesElastic",
    "SimOptions",
    "simulate",
    "simulate_leg",
    "simulate_periods",
    "SimulationResult",
    "Sinusoid",
    "Spring",
    "SquatProfile",
    "sweep_position_alpha",
    "sweep_torque_alpha",
    "synthetic_catalog",
    "Task",
    "TaskError",
    "thesis_actuator",
    "thesis_case",
    "thesis_catalog",
    "THESIS_DESIGN",
    "thesis_leg",
    "thesis_position_pd",
    "to_mjcf",
    "torque_constant",
    "torque_gains",
    "torque_map",
    "TorqueDerivative",
    "TorqueLoop",
    "TorqueMap",
    "tune_leg",
    "UnknownComponentError",
    "viscous_loss_power",
    "winding_resistance",
    "Window",
    "write_catalog",
]
