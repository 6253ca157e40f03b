"""The report: experiments registry, HTML and `jointlab reproduce`.

`reproduce` itself is not re-exported here: the name is its module's,
`jointlab.report.reproduce`. Use `jointlab.reproduce` or `jointlab.report.reproduce.reproduce`.
"""

from jointlab.report.experiments import (
    EXPERIMENTS,
    Artifacts,
    Experiment,
)

__all__ = [
    "Artifacts",
    "Experiment",
    "EXPERIMENTS",
]
