"""The Maxon appendix's cheap pieces: the stand-in lookup, the real-limit parts and the
continuous-rating verdict (the full appendix runs only in ``reproduce``)."""

from dataclasses import replace

import pytest

from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.components.mgdb import load_mgdb
from jointlab.report.experiments import EXPERIMENTS
from jointlab.report.maxon_appendix import (
    STAND_IN,
    THESIS_GEARHEAD,
    continuous_verdict,
    stand_in,
    thesis_qdd_catalog,
)
from jointlab.sim.simulate import SimOptions, simulate
from jointlab.thesis.designs import thesis_case

SHORT = SimOptions(duration=1.0, steady_from=0.5)


@pytest.fixture(scope="module")
def maxon() -> Catalog:
    return load_mgdb("maxon").catalog


def test_the_stand_in_is_the_ec45_flat_24v_with_the_thesis_rotor(maxon):
    thesis = thesis_catalog().motor("M4.1-5")
    motor, distance = stand_in(maxon, thesis)
    assert motor.id == STAND_IN == "MM_397172"
    assert motor.nominal_voltage == thesis.nominal_voltage == 24.0
    assert motor.rotor_inertia == thesis.rotor_inertia == 1.81e-5
    assert motor.mass == pytest.approx(0.14) and motor.nominal_current == pytest.approx(3.21)
    assert 0 < distance < 0.5  # not the same datasheet: 608148 is not in MGDB
    # the other 24-V EC 45 flat with that rotor is heavier and has twice the stall torque
    other = maxon.motor("MM_370427")
    assert other.rotor_inertia == thesis.rotor_inertia and other.mass > 0.25


def test_stand_in_of_a_catalogue_motor_is_itself_and_a_voltage_must_match(maxon):
    motor = maxon.motor("MM_606793")
    assert stand_in(maxon, motor) == (motor, 0.0)
    with pytest.raises(ValueError, match="7 V"):
        stand_in(maxon, replace(motor, nominal_voltage=7.0, kt=None, resistance=None))


def test_the_thesis_qdd_gets_its_gearheads_real_limits_and_the_stand_ins_current(maxon):
    catalog, labels = thesis_qdd_catalog(maxon)
    motor, gear = catalog.motor("M4.1-5"), catalog.gearhead("G4.1-3")
    base = thesis_catalog()
    assert motor.nominal_current == maxon.motor(STAND_IN).nominal_current == 3.21
    assert (gear.max_continuous_torque, gear.max_intermittent_torque) == (3.0, 4.5)
    assert maxon.gearhead(THESIS_GEARHEAD).ratio == gear.ratio == 6.0
    assert motor.stall_torque == base.motor("M4.1-5").stall_torque  # the thesis's otherwise
    assert replace(motor, nominal_current=None) == base.motor("M4.1-5")
    assert STAND_IN in labels["motor I_nom"] and THESIS_GEARHEAD in labels["gearhead limits"]


def _qdd_result(current, gear_torque):
    base = thesis_catalog()
    motor = replace(base.motor("M4.1-5"), nominal_current=current)
    gear = replace(base.gearhead("G4.1-3"), max_continuous_torque=gear_torque)
    catalog = replace(
        base,
        motors=tuple(motor if m.id == motor.id else m for m in base.motors),
        gearheads=tuple(gear if g.id == gear.id else g for g in base.gearheads),
    )
    return simulate(thesis_case("qdd", catalog=catalog), SHORT)[0]


def test_continuous_verdict_reads_both_ratings():
    none = continuous_verdict(_qdd_result(None, None))
    assert none["passes"] is None  # no rating in the catalogue: no verdict
    assert not any(c["ran"] for c in none["checks"].values())
    loose = continuous_verdict(_qdd_result(100.0, 100.0))
    assert loose["passes"] is True
    rms = loose["checks"]["continuous_torque:qdd"]["value"]
    gear_rms = loose["checks"]["gearbox_continuous_torque:qdd"]["value"]
    assert gear_rms == pytest.approx(6.0 * rms)  # n × RMS motor torque
    kt = thesis_catalog().motor("M4.1-5").torque_constant
    # a motor rating just below the RMS torque fails it, the gearbox's passes
    tight = continuous_verdict(_qdd_result(0.99 * rms / kt, 100.0))
    assert tight["passes"] is False
    assert tight["checks"]["continuous_torque:qdd"]["margin"] < 0
    assert tight["checks"]["gearbox_continuous_torque:qdd"]["margin"] > 0
    gear = continuous_verdict(_qdd_result(100.0, 0.99 * gear_rms))
    assert gear["passes"] is False and gear["checks"]["continuous_torque:qdd"]["margin"] > 0


def test_the_appendix_is_registered_for_full_runs_with_its_tables_shown():
    (exp,) = [e for e in EXPERIMENTS if e.key == "maxon"]
    assert not exp.quick and exp.show_tables
    assert exp.title == "Appendix: The thesis's joint from the real Maxon catalogue"
