"""Start-up cost: importing jointlab (and its CLI) leaves the heavy libraries unloaded.

Every `jointlab ...` command imports the package and the CLI's command table first.
scipy.signal (with scipy.stats), scipy.ndimage, scipy.linalg, pandas and matplotlib
took about four seconds of a command's start on the 2-core machine; each is imported
where it is used, so a command pays only for what it runs.
"""

from __future__ import annotations

import json
import subprocess
import sys

import pytest

HEAVY = (
    "pandas",
    "scipy.signal",
    "scipy.stats",
    "scipy.ndimage",
    "scipy.optimize",
    "scipy.linalg",
    "matplotlib",
    "dask",
    "mujoco",
    "numba",
)


def loaded_after(statement: str) -> list[str]:
    """The HEAVY modules a fresh interpreter holds after running `statement`."""
    probe = f"print(json.dumps([m for m in {HEAVY!r} if m in sys.modules]))"
    code = f"import json, sys\n{statement}\n{probe}"
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=300
    )
    return json.loads(done.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("statement", ["import jointlab", "import jointlab.cli"])
def test_importing_jointlab_loads_no_heavy_library(statement):
    assert loaded_after(statement) == []


def test_the_heavy_libraries_still_load_where_they_are_used():
    # the check above is not vacuous: the same probe sees them once code needs them
    got = loaded_after(
        "import numpy as np\n"
        "from jointlab.sim.metrics import moving_average\n"
        "from jointlab.design.redundant import bandwidth_3db, sea_torque_loop_tf\n"
        "from jointlab.sim.integrate import phi_functions\n"
        "from jointlab.tables import json_ready\n"
        "moving_average(np.ones(5), 3)\n"
        "phi_functions(np.zeros((1, 2, 2)))\n"
        "import pandas as pd\n"
        "assert json_ready({'a': pd.NA, 'b': float('nan')}) == {'a': None, 'b': None}\n"
        "from jointlab.thesis.designs import thesis_actuator\n"
        "from jointlab.models.control import TorqueLoop\n"
        "sea = thesis_actuator('sea')\n"
        "loop = TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, 5.1)\n"
        "assert bandwidth_3db(sea_torque_loop_tf(sea, loop)) > 0\n"
    )
    for name in ("pandas", "scipy.signal", "scipy.ndimage", "scipy.linalg", "scipy.optimize"):
        assert name in got
