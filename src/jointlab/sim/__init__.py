"""The one simulation core: packing, integrators, results, sweeps.

`simulate` itself is not re-exported here: the name is its module's,
`jointlab.sim.simulate`. Use `jointlab.simulate` or `jointlab.sim.simulate.simulate`.
"""

from jointlab.constants import Method, Window
from jointlab.sim.feasibility import Check, FeasibilityReport, Limits
from jointlab.sim.metrics import (
    moving_average,
    phase_lag,
)
from jointlab.sim.parallel import (
    dask_client,
    dask_executor,
    map_chunks,
)
from jointlab.sim.periodic import (
    PeriodicResult,
    simulate_periods,
)
from jointlab.sim.results import BatchResult, SimulationResult
from jointlab.sim.simulate import CHUNK_SIZE, SimOptions
from jointlab.sim.system import (
    ClosedLoop,
    pack,
)

__all__ = [
    "BatchResult",
    "Check",
    "CHUNK_SIZE",
    "ClosedLoop",
    "dask_client",
    "dask_executor",
    "FeasibilityReport",
    "Limits",
    "map_chunks",
    "Method",
    "moving_average",
    "pack",
    "PeriodicResult",
    "phase_lag",
    "SimOptions",
    "simulate_periods",
    "SimulationResult",
    "Window",
]
