"""The one simulation core: packing, integrators, results, sweeps."""
