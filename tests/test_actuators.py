"""Actuators are abstract or final, and their kind is the class's, never an argument."""

import dataclasses

import pytest

import jointlab as jl
from jointlab.components.actuators import AbstractActuator, Drive
from jointlab.sim.system import check_structure, drive_structure

FINAL = (jl.DirectDrive, jl.QuasiDirectDrive, jl.SeriesElastic, jl.Redundant)


@pytest.fixture(scope="module")
def actuators(catalog):
    return {kind: jl.thesis_actuator(kind, catalog) for kind in ("dd", "qdd", "sea", "redundant")}


def test_kind_cannot_be_forged(actuators):
    dd = actuators["dd"]
    with pytest.raises(TypeError, match="kind"):
        jl.DirectDrive(dd.motor, kind="sea")
    with pytest.raises(TypeError, match="kind"):
        jl.QuasiDirectDrive(dd.motor, actuators["qdd"].gearhead, kind="dd")
    assert "kind" not in {f.name for cls in FINAL for f in dataclasses.fields(cls)}
    with pytest.raises(dataclasses.FrozenInstanceError):
        dd.kind = "sea"  # type: ignore[misc]


def test_kind_is_the_structure(actuators):
    for kind, actuator in actuators.items():
        assert actuator.kind == kind == drive_structure(actuator)
    assert actuators["dd"].rigid.gearhead is None
    assert actuators["sea"].rigid is None and actuators["qdd"].elastic is None
    assert actuators["qdd"].spring is None and actuators["sea"].spring is not None


def test_base_is_abstract_and_every_final_class_states_all_three():
    assert AbstractActuator.__abstractmethods__ >= {"rigid", "elastic", "spring"}
    with pytest.raises(TypeError):
        AbstractActuator()  # type: ignore[abstract]
    for cls in FINAL:
        for name in ("rigid", "elastic", "spring", "drives_summary"):
            assert name in vars(cls), f"{cls.__name__} does not state {name}"
        assert cls.kind in ("dd", "qdd", "sea", "redundant")

    class NoSpring(AbstractActuator):
        kind = "dd"

        @property
        def rigid(self):
            return None

        @property
        def elastic(self):
            return None

        @property
        def drives_summary(self):
            return ""

    with pytest.raises(TypeError, match="spring"):
        NoSpring()  # type: ignore[abstract]


def test_check_structure_reads_the_drives_not_the_label(actuators, catalog):
    sea = actuators["sea"]

    @dataclasses.dataclass(frozen=True)
    class Mislabelled(AbstractActuator):
        """An elastic drive that calls itself a direct drive."""

        kind = "dd"

        @property
        def rigid(self):
            return None

        @property
        def elastic(self):
            return Drive(sea.motor, sea.gearhead)

        @property
        def spring(self):
            return sea.series_spring

        @property
        def drives_summary(self):
            return "mislabelled"

    sea_case = jl.thesis_case("sea", catalog=catalog)
    liar = dataclasses.replace(
        sea_case, joints=(dataclasses.replace(sea_case.joints[0], actuator=Mislabelled()),)
    )
    check_structure([sea_case, liar])  # structurally an SEA: batches with SEAs
    dd_case = jl.thesis_case("dd", catalog=catalog)
    with pytest.raises(ValueError, match=r"cases\[1\] has actuator kinds \('sea',\)"):
        check_structure([dd_case, liar])
    assert jl.simulate([sea_case, liar], jl.SimOptions(duration=0.2, steady_from=0.1)).ok.all()
