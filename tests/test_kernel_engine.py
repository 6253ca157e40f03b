"""The compiled field as a native control callback (kernel.Field.native,
jointlab.sim.kernel_engine), without an engine: each stage run through its cached C
function equals the gathered field (kernel.Field.gather) at the stage's grid time, and
writes the controls the engine reads."""

from __future__ import annotations

import numpy as np
import pytest

from jointlab.errors import ParameterError
from jointlab.sim.system import ClosedLoop, StateName, pack
from jointlab.thesis.designs import thesis_case
from jointlab.thesis.leg import leg_case

pytest.importorskip("numba")

OFFSETS = np.array([0, 1, 1, 2])  # MuJoCo's RK4: the half steps of each stage's time


def _arguments(law: ClosedLoop, rng) -> dict:
    """A made-up engine for `law`: its state arrays, controls, speeds and their maps."""
    s = law.slices
    n_joints = law.params.n_joints
    qpos, qvel, act = (rng.normal(size=2 * n_joints + 2) for _ in range(3))
    plan = []
    for name, source in (
        (StateName.Q, 0),
        (StateName.V, 1),
        (StateName.THETA, 0),
        (StateName.OMEGA, 1),
        (StateName.SPLIT, 2),
    ):
        for k, column in enumerate(range(s[name].start, s[name].stop)):
            plan.append([column, source, k + (n_joints if name is StateName.THETA else 0)])
    generator = np.arange(s[StateName.GENERATOR].start, s[StateName.GENERATOR].stop)
    m = law.n_motors
    splits = [[3 * m + j, j] for j in range(n_joints)] if s[StateName.SPLIT].stop else []
    return {
        "sources": (qpos, qvel, act),
        "plan": np.array(plan),
        "scales": rng.uniform(0.5, 2.0, size=len(plan)),
        "control": np.zeros(3 * m + n_joints),
        "velocity": rng.normal(size=m),
        "motors": np.array([[k, m + k, 2 * m + k, k] for k in range(m)]),
        "losses": rng.uniform(0.5, 2.0, size=(m, 3)),
        "splits": np.array(splits, dtype=int).reshape(-1, 2),
        "generator": generator,
        "grid": rng.normal(size=(9, len(generator))),
        "half": 1.25e-4,
        "offsets": OFFSETS,
        "per_step": 2,
    }


@pytest.mark.parametrize(
    "law",
    [
        pytest.param(lambda kind=kind: thesis_case(kind), id=kind)
        for kind in ("dd", "qdd", "sea", "redundant")
    ]
    + [pytest.param(lambda: leg_case("redundant"), id="leg redundant")],
)
def test_native_stages_equal_the_gathered_field(law):
    """Four stages of two RK4 steps and one past the grid: the rates, the signals and
    every control (torque, (τ/Kt)² R, B ω², the split's demand) equal the gathered
    field's at the grid time, bit for bit; the count and the overrun flag say what ran;
    reset counts from zero again."""
    from jointlab.sim import kernel

    rng = np.random.default_rng(11)
    system = ClosedLoop(pack([law()]), "position", locked_link=True)
    field = kernel.field(system)
    a = _arguments(system, rng)
    native = field.native(a["sources"], a["plan"], a["scales"], **{
        k: v for k, v in a.items() if k not in ("sources", "plan", "scales")
    })  # fmt: skip
    gathered = field.gather(a["sources"], a["plan"], a["scales"])
    control, m = a["control"], system.n_motors
    for k in range(2 * len(OFFSETS)):
        native()
        index = 2 * (k // 4) + OFFSETS[k % 4]
        x = np.zeros(system.n_state)
        x[a["generator"]] = a["grid"][index]
        dx = np.zeros(system.n_state)
        signals = gathered(index * a["half"], x, dx)
        assert native.calls == k + 1 and not native.overrun
        np.testing.assert_array_equal(native.rates, dx)
        np.testing.assert_array_equal(native.signals, signals)
        for motor in range(m):
            torque = signals[field.signal_index("motor_torque", motor)]
            kt, r, b = a["losses"][motor]
            speed = a["velocity"][motor]
            assert control[motor] == torque
            assert control[m + motor] == (torque / kt) ** 2 * r
            assert control[2 * m + motor] == b * speed * speed
        for c, j in a["splits"]:
            assert control[c] == signals[field.signal_index("demand", j)]
        a["sources"][0][0] += 0.1  # the engine's arrays are read at every stage
    for _ in range(9):  # steps 2 and 3 and step 4's first stage: half steps 4…8
        native()
    assert not native.overrun
    native()  # the grid has 9 half steps (0…8): step 4's second stage is past it
    assert native.overrun and native.calls == 18
    written = control.copy()
    native()
    np.testing.assert_array_equal(control, written)  # past the grid: nothing written
    native.reset()
    assert native.calls == 0 and not native.overrun


def test_native_refuses_what_it_would_read_out_of_bounds():
    from jointlab.sim import kernel

    system = ClosedLoop(pack([thesis_case("redundant")]), "position", locked_link=True)
    field = kernel.field(system)
    good = _arguments(system, np.random.default_rng(2))

    def make(**changes):
        a = {**good, **changes}
        rest = {k: v for k, v in a.items() if k not in ("sources", "plan", "scales")}
        return field.native(a["sources"], a["plan"], a["scales"], **rest)

    frozen = good["control"].copy()
    frozen.flags.writeable = False
    for changes, message in (
        ({"sources": good["sources"][:2]}, "sources must be 3 arrays"),
        ({"control": frozen}, "control must be a writeable 1-D float64"),
        ({"velocity": good["velocity"].astype(np.float32)}, "velocity must be a 1-D float64"),
        ({"motors": good["motors"][:1]}, r"motors must be of shape \(2, 4\)"),
        ({"motors": good["motors"] + 100}, r"motors must be in 0…"),
        ({"motors": good["motors"] * 1.0}, "motors must be ints"),
        ({"losses": np.ones((2, 2))}, r"losses must be \(2, 3\)"),
        ({"splits": np.array([[0, 1]])}, r"splits \(joint\) must be in 0…0"),
        ({"generator": np.array([99, 100])}, r"generator must be in 0…"),
        ({"grid": np.ones((3, 1))}, r"grid must be \(H ≥ 1, 2\)"),
        ({"half": 0.0}, "half must be a positive number"),
        ({"half": "1e-4"}, "half must be a positive number"),
        ({"per_step": 0}, "per_step must be an int ≥ 1"),
        ({"offsets": np.array([0, -1])}, "offsets must be ≥ 1 ints ≥ 0"),
        ({"plan": np.array([[0, 0, 99]]), "scales": np.ones(1)}, r"plan\[0\] is out of range"),
    ):
        with pytest.raises(ParameterError, match=message):
            make(**changes)
