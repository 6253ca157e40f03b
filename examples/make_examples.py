"""Write examples/task_sinusoid.csv: the thesis reference as 1-kHz samples.

q*(t) = (π/2) sin(2π · 2 Hz · t) (thesis Eq. 3.6, ``thesis_reference()``) over the 5 s
of the 1-DOF comparison, sampled every millisecond (5001 rows including both ends).

    python examples/make_examples.py [OUT_DIR]

The tests run this and compare the output with the committed file.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

from jointlab.thesis.designs import thesis_reference

DURATION = 5.0  # [s]
RATE = 1000  # samples per second [Hz]


def write_sinusoid_task(path: Path) -> Path:
    """Write the thesis sinusoid as a task CSV (t [s], q [rad]) and return the path."""
    reference = thesis_reference()
    t = np.arange(int(DURATION * RATE) + 1) / RATE
    q = reference.value(t)
    lines = [
        "# thesis reference q = (pi/2) sin(2 pi 2 Hz t) (Eq. 3.6), 1-kHz samples over 5 s",
        "# periodic",
        "t,q",
        *(f"{ti!r},{qi!r}" for ti, qi in zip(t.tolist(), q.tolist(), strict=True)),
    ]
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def main(argv: list[str]) -> None:
    out = Path(argv[0]) if argv else Path(__file__).resolve().parent
    out.mkdir(parents=True, exist_ok=True)
    write_sinusoid_task(out / "task_sinusoid.csv")


if __name__ == "__main__":
    main(sys.argv[1:])
