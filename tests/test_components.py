import math
from pathlib import Path

import pytest

import jointlab as jl

MOTOR_HEADER = (
    "id,name,nominal_voltage_V,mass_kg,rotor_inertia_kgm2,viscous_friction_Nms_rad,"
    "no_load_speed_rad_s,stall_torque_Nm"
)
GOOD_MOTOR = "A,motor a,24,0.15,1.8e-5,1.9e-5,586.43,1.69"


def test_shipped_catalogue_covers_every_thesis_table(catalog):
    def count(items, table):
        return sum(1 for i in items if i.source.startswith(f"Table {table},"))

    assert count(catalog.motors, "3.1") == 1
    assert count(catalog.motors, "4.1") == 8 and count(catalog.gearheads, "4.1") == 8
    assert count(catalog.motors, "4.3") == 1
    assert count(catalog.gearheads, "4.4") == 11 and count(catalog.springs, "4.4") == 11
    assert count(catalog.motors, "4.6") == 8
    t46 = catalog.from_table("4.6")
    assert (len(t46.motors), len(t46.gearheads), len(t46.springs)) == (8, 11, 11)


def test_shipped_catalogue_is_read_once_and_frozen(catalog):
    # one shared object per process (the torque map asks for it hundreds of times), so
    # nothing may change it: the catalogue and its parts are frozen
    assert jl.thesis_catalog() is jl.thesis_catalog()
    with pytest.raises(AttributeError):
        catalog.motors = ()
    with pytest.raises(AttributeError):
        catalog.motors[0].stall_torque = 1.0
    assert isinstance(catalog.motors, tuple) and isinstance(catalog.springs, tuple)


def test_derived_motor_constants_follow_spec_notes(catalog):
    qdd = catalog.motor("M4.1-5")
    assert qdd.torque_constant == pytest.approx(24 / 586.43)
    assert qdd.winding_resistance == pytest.approx(qdd.torque_constant * 24 / 1.69)
    # R / Kt² = ω_nl / τ_stall (SPEC-NOTES)
    ratio = qdd.winding_resistance / qdd.torque_constant**2
    assert ratio == pytest.approx(qdd.no_load_speed / qdd.stall_torque)
    # Table 5.1 prints rounded values: Kt 0.29 / 0.04 / 0.04, R 1.28 / 0.57 / 0.94
    for mid, kt, r in (("M3.1-1", 0.29, 1.28), ("M4.1-5", 0.04, 0.57), ("M4.3-1", 0.04, 0.94)):
        m = catalog.motor(mid)
        assert m.torque_constant == pytest.approx(kt, abs=0.006)
        assert m.winding_resistance == pytest.approx(r, rel=0.025)


def test_gearbox_friction_matches_table_5_1(catalog):
    # Eq. 2.2 with the driving motor's stall torque and no-load speed
    qdd = jl.Drive(catalog.motor("M4.1-5"), catalog.gearhead("G4.1-3"))
    sea = jl.Drive(catalog.motor("M4.3-1"), catalog.gearhead("G4.4-1"))
    assert qdd.gear_friction == pytest.approx(2.88e-4, rel=0.005)
    assert sea.gear_friction == pytest.approx(2.66e-4, rel=0.005)
    assert qdd.damping == pytest.approx(1.91e-5 + qdd.gear_friction)
    assert qdd.reflected_inertia == pytest.approx(36 * (1.81e-5 + 4.9e-7))


def test_friction_from_no_load_current_eq_2_1():
    kt, current, speed = 0.04, 0.3, 600.0
    b = jl.motor_viscous_friction(kt, current, speed)
    assert b * speed == pytest.approx(kt * current)  # τ_f = Kt I_nl = B ω_nl


def test_motor_csv_with_no_load_current_derives_friction(tmp_path):
    path = tmp_path / "m.csv"
    path.write_text(
        "id,nominal_voltage_V,mass_kg,rotor_inertia_kgm2,no_load_current_A,"
        "no_load_speed_rad_s,stall_torque_Nm\nA,24,0.1,1e-5,0.2,600,1.0\n"
    )
    (motor,) = jl.load_motors(path)
    assert motor.viscous_friction == pytest.approx((24 / 600) * 0.2 / 600)


def test_thesis_design_masses(catalog):
    red = jl.thesis_actuator("redundant", catalog)
    assert red.mass == pytest.approx(0.1491 + 0.26 + 0.1151 + 0.36)
    assert red.mass <= jl.thesis_actuator("dd", catalog).mass  # the thesis's design target
    assert red.peak_joint_torque == pytest.approx(1.69 * 6 + 0.92 * 26)


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "motors.csv"
    path.write_text(text)
    return path


@pytest.mark.parametrize(
    ("body", "row", "column", "words"),
    [
        (
            "A,a,24,0.15,1.8e-5,1.9e-5,586.43,1.69\nB,b,24,abc,1.8e-5,1.9e-5,586,1.6",
            2,
            "mass_kg",
            "not a number",
        ),
        ("A,a,24,0.15,1.8e-5,1.9e-5,586.43,nan", 1, "stall_torque_Nm", "finite"),
        ("A,a,24,0,1.8e-5,1.9e-5,586.43,1.69", 1, "mass_kg", "> 0"),
        ("A,a,24,0.15,-1e-5,1.9e-5,586.43,1.69", 1, "rotor_inertia_kgm2", "> 0"),
        ("A,a,24,0.15,1.8e-5,1.9e-5,586.43,", 1, "stall_torque_Nm", "missing"),
        (f"{GOOD_MOTOR}\n{GOOD_MOTOR}", 2, "id", "duplicate"),
    ],
)
def test_bad_motor_catalogue_names_file_row_and_column(tmp_path, body, row, column, words):
    path = _write(tmp_path, f"{MOTOR_HEADER}\n{body}\n")
    with pytest.raises(jl.CatalogError) as info:
        jl.load_motors(path)
    err = info.value
    assert (err.row, err.column) == (row, column)
    message = str(err)
    assert str(path) in message and f"row {row}" in message and f"'{column}'" in message
    assert words in message


def test_missing_column_is_named(tmp_path):
    header = MOTOR_HEADER.replace(",stall_torque_Nm", "")
    path = _write(tmp_path, f"{header}\nA,a,24,0.15,1.8e-5,1.9e-5,586.43\n")
    with pytest.raises(jl.CatalogError, match="'stall_torque_Nm': required column is missing"):
        jl.load_motors(path)


def test_motor_without_any_friction_source_is_rejected(tmp_path):
    header = MOTOR_HEADER.replace(",viscous_friction_Nms_rad", "")
    path = _write(tmp_path, f"{header}\nA,a,24,0.15,1.8e-5,586.43,1.69\n")
    with pytest.raises(jl.CatalogError, match="row 1.*no_load_current_A"):
        jl.load_motors(path)


@pytest.mark.parametrize("efficiency", ["0", "1.2", "-0.5"])
def test_gearhead_efficiency_outside_unit_interval(tmp_path, efficiency):
    path = tmp_path / "g.csv"
    path.write_text(
        f"id,mass_kg,inertia_kgm2,ratio,efficiency\nG,0.3,1e-6,6,0.9\nH,0.3,1e-6,6,{efficiency}\n"
    )
    with pytest.raises(jl.CatalogError, match=r"row 2, column 'efficiency': must be in \(0, 1\]"):
        jl.load_gearheads(path)


@pytest.mark.parametrize(
    ("column", "line"), [("ratio", "G,0.3,1e-6,0,0.9"), ("inertia_kgm2", "G,0.3,0,6,0.9")]
)
def test_gearhead_non_positive_values(tmp_path, column, line):
    path = tmp_path / "g.csv"
    path.write_text(f"id,mass_kg,inertia_kgm2,ratio,efficiency\n{line}\n")
    with pytest.raises(jl.CatalogError, match=f"row 1, column '{column}'"):
        jl.load_gearheads(path)


def test_spring_non_positive_stiffness(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("id,stiffness_Nm_rad\nS1,100\nS2,-3\n")
    with pytest.raises(jl.CatalogError, match="row 2, column 'stiffness_Nm_rad': must be > 0"):
        jl.load_springs(path)


def test_unknown_column_and_unreadable_file(tmp_path):
    path = tmp_path / "s.csv"
    path.write_text("id,stiffnes\nS1,100\n")
    with pytest.raises(jl.CatalogError, match="'stiffnes': unknown column"):
        jl.load_springs(path)
    with pytest.raises(jl.CatalogError, match="cannot read file"):
        jl.load_springs(tmp_path / "absent.csv")


def test_catalogue_miss_lists_valid_ids(catalog):
    with pytest.raises(jl.UnknownComponentError, match="valid ids: S4.4-1, S4.4-2"):
        catalog.spring("S9")


def test_copper_and_viscous_loss_power():
    assert jl.copper_loss_power(2.0, 0.5, 3.0) == pytest.approx(48.0)
    assert jl.viscous_loss_power(0.1, 10.0) == pytest.approx(10.0)
    assert math.isclose(jl.torque_constant(24, 600), 0.04)
