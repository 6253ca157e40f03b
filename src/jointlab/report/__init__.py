"""The report: experiments registry, HTML and `jointlab reproduce`."""

from jointlab.report.experiments import (
    EXPERIMENTS,
    Artifacts,
    Experiment,
)
from jointlab.report.reproduce import (
    reproduce,
)

__all__ = [
    "Artifacts",
    "Experiment",
    "EXPERIMENTS",
    "reproduce",
]
