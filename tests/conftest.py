import pytest

import jointlab as jl


@pytest.fixture(scope="session")
def catalog():
    return jl.thesis_catalog()


@pytest.fixture(scope="session")
def thesis_results():
    """The four actuators of the 1-DOF comparison at the thesis settings, with series."""
    return {
        kind: jl.simulate(jl.thesis_case(kind))[0] for kind in ("dd", "qdd", "sea", "redundant")
    }
