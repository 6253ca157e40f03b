"""pack() reads each shared part once and fills the arrays by indexing: the packed numbers
are those of packing every case on its own, bit for bit, and the checks refuse what they
refused, with the same messages."""

import dataclasses

import numpy as np
import pytest

import jointlab as jl
from jointlab.components.actuators import AbstractActuator, Drive
from jointlab.models.noise import BandLimitedNoise
from jointlab.sim import packing
from jointlab.sim.packing import Params, Surveyed, check_structure, drive_structure, pack
from jointlab.thesis.designs import thesis_joint
from jointlab.thesis.leg import leg_case


def _arrays(obj, prefix=""):
    """Every array of a packed batch (a dataclass tree), by its path."""
    out = {}
    if isinstance(obj, np.ndarray):
        out[prefix] = obj
    elif dataclasses.is_dataclass(obj):
        for f in dataclasses.fields(obj):
            out.update(_arrays(getattr(obj, f.name), f"{prefix}.{f.name}"))
    elif isinstance(obj, tuple):
        for i, value in enumerate(obj):
            out.update(_arrays(value, f"{prefix}[{i}]"))
    return out


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    return a.shape == b.shape and a.dtype == b.dtype and a.tobytes() == b.tobytes()


def _mixed(kind, catalog, physics=None):
    """Cases of one kind: one case three times (shared actuator and controller), then
    new actuators over other motors, gearheads and springs, some saturating."""
    base = jl.thesis_case(kind, catalog=catalog)
    joint = base.joints[0]
    a = joint.actuator
    out = [base] * 3
    for i, motor in enumerate(catalog.motors[:4]):
        gear = catalog.gearheads[i % len(catalog.gearheads)]
        spring = catalog.springs[i % len(catalog.springs)]
        if kind == "dd":
            new = jl.DirectDrive(motor)
        elif kind == "qdd":
            new = jl.QuasiDirectDrive(motor, gear)
        elif kind == "sea":
            new = jl.SeriesElastic(motor, a.gearhead, spring)
        else:
            new = jl.Redundant(jl.QuasiDirectDrive(motor, gear), a.sea)
        controller = dataclasses.replace(joint.controller, saturate=bool(i % 2))
        out.append(dataclasses.replace(base, joints=(jl.Joint(new, controller),)))
    out.append(dataclasses.replace(out[-1], joints=(jl.Joint(a, out[-1].joints[0].controller),)))
    if physics is not None:
        out = [dataclasses.replace(c, physics=physics) for c in out]
    return out


def _batches(catalog):
    sea = jl.thesis_case("sea", catalog=catalog)
    noise = BandLimitedNoise(0.01, 50.0)
    out = {kind: _mixed(kind, catalog) for kind in ("dd", "qdd", "sea", "redundant")}
    physics = jl.Physics(coulomb=True, thermal=True)
    out |= {f"{k}+physics": _mixed(k, catalog, physics) for k in ("qdd", "sea", "redundant")}
    out["leg"] = [leg_case("redundant"), leg_case("redundant", saturate=True)]
    out["noise"] = [
        dataclasses.replace(
            sea, disturbances=jl.Disturbances(seed, noise, BandLimitedNoise(0.1, 5.0, k))
        )
        for seed, k in ((0, 4), (1, 8))
    ]
    return out


@pytest.fixture(scope="module")
def batches(catalog):
    return _batches(catalog)


def test_a_batch_packs_as_its_cases_one_by_one(batches):
    for name, cases in batches.items():
        whole = _arrays(pack(cases))
        rows = [_arrays(pack([c])) for c in cases]
        for path, array in whole.items():
            if path.startswith((".robot", ".reference", ".torque_noise", ".load")):
                continue  # the robot's, reference's and noise's own packers
            for i, row in enumerate(rows):
                assert _same_bits(array[i : i + 1], row[path]), f"{name}: {path}, row {i}"


def test_packed_drives_are_the_drives_properties(batches):
    for name, cases in batches.items():
        p = pack(cases)
        for part in ("rigid", "elastic"):
            arrays = getattr(p, part)
            if arrays is None:
                continue
            for i, case in enumerate(cases):
                for j, joint in enumerate(case.joints):
                    d = getattr(joint.actuator, part)
                    m = d.motor
                    want = {
                        "ratio": d.ratio,
                        "inertia": d.inertia,
                        "damping": d.damping,
                        "kt": m.torque_constant,
                        "resistance": m.winding_resistance,
                        "stall": m.stall_torque,
                        "no_load": m.no_load_speed,
                        "voltage": m.nominal_voltage,
                        "limit": m.stall_torque if joint.controller.saturate else np.inf,
                    }
                    for field, value in want.items():
                        got = getattr(arrays, field)[i, j]
                        assert got == value, f"{name}: {part}.{field}[{i}, {j}]"
                        assert np.float64(got).tobytes() == np.float64(value).tobytes()
            assert (p.saturate == [[j.controller.saturate for j in c.joints] for c in cases]).all()


def test_a_drive_subclass_is_read_through_its_properties(catalog):
    case = jl.thesis_case("qdd", catalog=catalog)
    act = case.joints[0].actuator

    @dataclasses.dataclass(frozen=True)
    class Stiffer(Drive):
        @property
        def damping(self) -> float:
            return 2.0 * super().damping

    class Own(AbstractActuator):
        kind = "qdd"

        @property
        def rigid(self):
            return Stiffer(act.motor, act.gearhead)

        @property
        def elastic(self):
            return None

        @property
        def spring(self):
            return None

        @property
        def drives_summary(self):
            return "own"

    own = dataclasses.replace(case, joints=(dataclasses.replace(case.joints[0], actuator=Own()),))
    p = pack([case, own])
    assert p.rigid.damping[1, 0] == 2.0 * p.rigid.damping[0, 0] == 2.0 * act.rigid.damping
    assert p.rigid.inertia[1, 0] == p.rigid.inertia[0, 0]


def test_subset_is_the_pack_of_the_subset(batches):
    for name, cases in batches.items():
        p = pack(cases)
        assert p.subset(cases, np.arange(len(cases))) is p
        index = np.arange(len(cases))[1::2]
        part = _arrays(p.subset(cases, index))
        want = _arrays(pack([cases[i] for i in index]))
        assert part.keys() == want.keys()
        for path in want:
            assert _same_bits(part[path], want[path]), f"{name}: {path}"
        assert isinstance(p.subset(cases, index), Params)


def test_results_read_the_motors_as_before(batches):
    cases = batches["redundant+physics"][:4] + batches["redundant+physics"][-1:]
    options = jl.SimOptions(duration=0.1, steady_from=0.05, record=False)
    r = jl.simulate(cases, options)
    motors = [c.motors for c in cases]
    assert r.motor_names == ("qdd", "sea")
    np.testing.assert_array_equal(
        r.stall_torque, [[d.motor.stall_torque for _, d in m] for m in motors]
    )
    np.testing.assert_array_equal(
        r.no_load_speed, [[d.motor.no_load_speed for _, d in m] for m in motors]
    )
    plain = jl.simulate([dataclasses.replace(c, physics=jl.Physics()) for c in cases], options)
    assert plain.notes == ((),) * len(cases)
    assert plain.stall_torque.dtype == np.float64


def _refused(cases, message):
    with pytest.raises(ValueError, match=message):
        check_structure(cases)
    with pytest.raises(ValueError, match=message):
        pack(cases)


def test_check_structure_refuses_with_the_same_messages(catalog):
    qdd = jl.thesis_case("qdd", catalog=catalog)
    sea = jl.thesis_case("sea", catalog=catalog)
    many = [qdd] * 3
    _refused([], "cases is empty")
    _refused(many + [leg_case("dd")], r"cases\[3\]\.robot is a PlanarChain, not like cases\[0\]")
    _refused(
        many + [sea],
        r"cases\[3\] has actuator kinds \('sea',\) unlike cases\[0\] \('qdd',\); "
        "simulate one actuator kind per call",
    )
    measured = jl.thesis_case("sea", catalog=catalog, derivative="measured")
    error = jl.thesis_case("sea", catalog=catalog, derivative="error")
    _refused(
        [measured, measured, error],
        r"cases\[2\] uses another torque-loop derivative form than cases\[0\]",
    )
    chirp = dataclasses.replace(qdd, reference=jl.Chirp())
    _refused(many + [chirp], r"cases\[3\]\.reference is not of the type of cases\[0\]\.reference")
    hot = dataclasses.replace(qdd, physics=jl.Physics(thermal=True))
    _refused(many + [hot], r"cases\[3\]\.physics differs from cases\[0\]\.physics")
    loud = dataclasses.replace(sea, disturbances=jl.Disturbances(1, BandLimitedNoise(0.1, 5.0)))
    _refused(
        [sea, sea, loud],
        r"cases\[2\] has disturbance signals \(True, False\) unlike cases\[0\] "
        r"\(False, False\); simulate them in separate calls",
    )
    _refused([loud, sea], r"cases\[1\] has disturbance signals \(False, False\) unlike")
    # the first broken check of the first broken case speaks
    _refused(many + [dataclasses.replace(sea, physics=jl.Physics(thermal=True))], "kinds")
    _refused(many + [hot, chirp], r"cases\[3\]\.physics")


def test_an_actuator_without_a_structure_is_refused_where_it_first_appears(catalog):
    a = jl.thesis_actuator("redundant", catalog)
    red = jl.thesis_case("redundant", catalog=catalog)
    ungeared = jl.Redundant(jl.QuasiDirectDrive(a.qdd.motor, None), a.sea)  # type: ignore[arg-type]
    bad = dataclasses.replace(red, joints=(dataclasses.replace(red.joints[0], actuator=ungeared),))
    _refused([red, red, bad], r"Redundant has drives \('dd', 'sea'\) and spring ")
    with pytest.raises(ValueError, match="the core needs a rigid drive"):
        drive_structure(ungeared)
    springless = jl.SeriesElastic(a.sea.motor, a.sea.gearhead, None)  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"SeriesElastic has drives \('sea',\) and spring None"):
        drive_structure(springless)


def test_a_leg_mixing_drives_is_refused(catalog):
    leg = leg_case("redundant")
    dd = thesis_joint("dd", catalog=catalog)
    mixed = dataclasses.replace(leg, joints=(dd, *leg.joints[1:]))
    _refused(
        [leg, mixed],
        r"cases\[1\] mixes joints with and without a rigid or elastic drive "
        r"\('dd', 'redundant', 'redundant'\); every joint of a case needs the same drives",
    )


def test_a_surveyed_batch_packs_as_it_did_and_others_are_checked(batches, catalog, monkeypatch):
    cases = batches["redundant"]
    with Surveyed(cases) as surveyed:
        assert len(surveyed.parts) == len({id(c) for c in cases})
        with monkeypatch.context() as m:  # the parts come from the survey, not read again
            m.setattr(packing, "_actuator_parts", None)
            inside = _arrays(pack(cases[2:5]))
        # a case outside the surveyed batch is checked as ever, inside the block too
        _refused([cases[0], jl.thesis_case("dd", catalog=catalog)], r"cases\[1\] has actuator")
    outside = _arrays(pack(cases[2:5]))
    assert inside.keys() == outside.keys()
    assert all(_same_bits(inside[k], outside[k]) for k in inside)
    with pytest.raises(ValueError, match=r"cases\[3\] has actuator kinds"):
        Surveyed(cases[:3] + batches["sea"][:1])
