"""Regression tests of issue 13, items 4, 5, 6 and 8 (library side): every bad input is
refused by jointlab's own error naming the field, the file, the row or the key."""

import math
from pathlib import Path

import numpy as np
import pytest

import jointlab as jl
from jointlab.components.catalog import FIELD_LIMIT
from jointlab.components.parts import MAX_NOMINAL_VOLTAGE
from jointlab.design.codesign_config import MAX_POPSIZE

MOTOR = dict(
    id="m",
    name="m",
    mass=0.15,
    rotor_inertia=1.8e-5,
    viscous_friction=1.9e-5,
    no_load_speed=586.43,
    stall_torque=1.69,
    nominal_voltage=24.0,
)
MOTOR_CSV = (
    "id,name,nominal_voltage_V,mass_kg,rotor_inertia_kgm2,viscous_friction_Nms_rad,"
    "no_load_speed_rad_s,stall_torque_Nm\n"
)
GOOD_ROW = "A,motor a,24,0.15,1.8e-5,1.9e-5,586.43,1.69\n"


def _refused(call, field, value):
    """`call` raises ParameterError naming `field` and showing `value`."""
    with pytest.raises(jl.ParameterError) as info:
        call()
    error = info.value
    assert isinstance(error, ValueError) and isinstance(error, jl.JointlabError)
    assert error.field == field
    assert str(error).startswith(f"{field} ") and repr(value) in str(error)
    return error


# --- item 8: constructors -------------------------------------------------------------------


@pytest.mark.parametrize(
    ("call", "field", "value"),
    [
        (lambda: jl.Motor(**(MOTOR | {"mass": -1})), "Motor.mass", -1),
        (
            lambda: jl.Motor(**(MOTOR | {"rotor_inertia": math.nan})),
            "Motor.rotor_inertia",
            math.nan,
        ),
        (lambda: jl.Motor(**(MOTOR | {"stall_torque": 0})), "Motor.stall_torque", 0),
        (lambda: jl.Motor(**(MOTOR | {"kt": -0.1})), "Motor.kt", -0.1),
        (lambda: jl.Motor(**(MOTOR | {"power": math.inf})), "Motor.power", math.inf),
        (
            lambda: jl.Motor(**(MOTOR | {"nominal_voltage": 1e308})),
            "Motor.nominal_voltage",
            1e308,
        ),
        (lambda: jl.Gearhead("g", "g", 0.1, 1e-6, ratio=0, efficiency=0.9), "Gearhead.ratio", 0),
        (
            lambda: jl.Gearhead("g", "g", 0.1, 1e-6, ratio=6, efficiency=2),
            "Gearhead.efficiency",
            2,
        ),
        (lambda: jl.Gearhead("g", "g", -0.1, 1e-6, 6, 0.9), "Gearhead.mass", -0.1),
        (lambda: jl.Spring("s", "s", stiffness=-5), "Spring.stiffness", -5),
        (lambda: jl.LowPassSplit(0), "LowPassSplit.cutoff_hz", 0),
        (lambda: jl.LowPassSplit(math.inf), "LowPassSplit.cutoff_hz", math.inf),
        (lambda: jl.PositionPD(math.nan, 1), "PositionPD.kp", math.nan),
        (lambda: jl.TorqueLoop(1.0, math.nan), "TorqueLoop.kd", math.nan),
        (lambda: jl.TorqueLoop(1.0, 0.01, derivative="x"), "TorqueLoop.derivative", "x"),
        (lambda: jl.Sinusoid("a", 2), "Sinusoid.amplitude", "a"),
        (lambda: jl.Sinusoid(1.0, math.inf), "Sinusoid.frequency_hz", math.inf),
        (lambda: jl.Chirp("a"), "Chirp.amplitude", "a"),
        (lambda: jl.Chirp(1.0, 0.01, math.nan), "Chirp.f1", math.nan),
        (lambda: jl.Chirp(method="cubic"), "Chirp.method", "cubic"),
        (lambda: jl.Arm(link_mass="1"), "Arm.link_mass", "1"),
        (lambda: jl.Arm(gravity=math.inf), "Arm.gravity", math.inf),
        (lambda: jl.SimOptions(method="euler"), "SimOptions.method", "euler"),
        (lambda: jl.SimOptions(duration="5"), "SimOptions.duration", "5"),
        (lambda: jl.SimOptions(record="no"), "SimOptions.record", "no"),
        (lambda: jl.SimOptions(initial_angle="start"), "SimOptions.initial_angle", "start"),
    ],
)
def test_constructors_refuse_bad_values_naming_field_and_value(call, field, value):
    _refused(call, field, value)


def test_huge_voltage_no_longer_gives_infinite_resistance():
    # before: accepted, R = V² / (ω τ) = inf, and the heat showed n/a with status ok
    error = _refused(
        lambda: jl.Motor(**(MOTOR | {"nominal_voltage": 1e308})), "Motor.nominal_voltage", 1e308
    )
    assert f"<= {MAX_NOMINAL_VOLTAGE:g} V" in str(error)
    # a bound-respecting datasheet whose derived R overflows is refused too
    for speed, field in ((1e-301, "Motor.resistance"), (1e-305, "Motor.kt")):
        _refused(
            lambda speed=speed: jl.Motor(
                **(MOTOR | {"nominal_voltage": 1e4, "no_load_speed": speed})
            ),
            field,
            math.inf,
        )


def test_valid_values_are_kept_exactly():
    motor = jl.Motor(**MOTOR)
    assert motor.mass == 0.15 and math.isnan(motor.power)
    ideal = jl.Gearhead("ideal", "none", mass=0.0, inertia=0.0, ratio=1, efficiency=1.0)
    assert ideal.ratio == 1 and type(ideal.ratio) is int  # not converted
    assert jl.Sinusoid(np.float64(0.5), 2).amplitude == 0.5
    assert jl.PositionPD(40.0, -0.01).kd == -0.01  # a negative Kd is a legal pole placement
    assert jl.SimOptions(initial_angle="reference").initial_angle == "reference"


def test_thesis_case_refuses_negative_cutoff():
    # before: ran and reported 3.9 MJ of heat with status ok
    _refused(lambda: jl.thesis_case("redundant", cutoff_hz=-5), "cutoff_hz", -5)
    _refused(lambda: jl.thesis_case("dd", cutoff_hz=-5), "cutoff_hz", -5)  # even if unused
    _refused(lambda: jl.thesis_case("sea", derivative="x"), "derivative", "x")
    _refused(lambda: jl.thesis_actuator("bldc"), "kind", "bldc")


def test_simulate_of_a_string_names_the_argument():
    # before: AttributeError from deep inside the packing
    _refused(lambda: jl.simulate("redundant"), "cases", "redundant")
    _refused(lambda: jl.simulate([jl.thesis_case("dd"), "qdd"]), "cases[1]", "qdd")
    _refused(lambda: jl.simulate(jl.thesis_case("dd"), options=5.0), "options", 5.0)


@pytest.mark.parametrize("alpha", [0.5, 1.0, -3.0, math.nan, math.inf])
def test_alpha_at_most_one_is_refused_everywhere(catalog, alpha):
    # before: --position-alpha 0.5 gave a negative Kp and reported ok
    sea = jl.thesis_actuator("sea", catalog)
    calls = [
        lambda: jl.position_gains(0.03, 1.5, 0.0, alpha),
        lambda: jl.torque_gains(26.0, 100.0, 1e-5, 1e-5, alpha),
        lambda: jl.PositionPD.from_alpha(0.03, 1.5, 0.0, alpha),
        lambda: jl.TorqueLoop.from_alpha(sea.elastic, sea.spring.stiffness, alpha),
        lambda: jl.thesis_position_pd(alpha=alpha),
    ]
    for call in calls:
        error = _refused(call, "alpha", alpha)
        assert "> 1" in str(error)
    _refused(lambda: jl.thesis_case("sea", torque_alpha=alpha), "torque_alpha", alpha)
    motor, gear, spring = sea.motor, sea.gearhead, sea.spring
    with pytest.raises(jl.ParameterError, match="alpha"):
        jl.design.sea_cases([motor], [gear], [spring], alpha=alpha)


# --- items 3/6: results ---------------------------------------------------------------------


def test_empty_steady_window_is_refused():
    # before: reported energies of 0
    error = _refused(
        lambda: jl.SimOptions(duration=1.0, steady_from=0.9999), "SimOptions.steady_from", 0.9999
    )
    assert "empty" in str(error)
    jl.SimOptions(duration=1.0, steady_from=0.999)  # one output step is a window


def test_zero_amplitude_reference_has_no_phase_lag():
    # before: a lag of −0.106 s
    case = jl.thesis_case("dd", reference=jl.Sinusoid(0.0, 2.0))
    res = jl.simulate(case, jl.SimOptions(duration=1.0, steady_from=0.5))[0]
    assert res.status == "ok"
    assert math.isnan(res.phase_lag) and res.to_dict()["phase_lag_s"] is None
    t = np.linspace(0, 1, 1001)
    assert math.isnan(jl.sim.phase_lag(t, 0 * t, np.sin(4 * np.pi * t), 2.0))
    assert math.isnan(jl.sim.phase_lag(t, np.sin(4 * np.pi * t), 0 * t + 0.3, 2.0))


def test_diverged_run_has_no_phase_lag(catalog):
    # before: phase_lag_s 0.0
    joint = jl.Joint(jl.thesis_actuator("qdd", catalog), jl.JointController(jl.PositionPD(50, -5)))
    bad = jl.Case(jl.Arm(), (joint,), jl.thesis.thesis_reference())
    res = jl.simulate(bad, jl.SimOptions(duration=1.0, steady_from=0.5))[0]
    assert res.status == "diverged"
    assert math.isnan(res.phase_lag) and res.to_dict()["phase_lag_s"] is None


# --- item 6: catalogue readers --------------------------------------------------------------


def _csv(tmp_path: Path, text: str | bytes, name: str = "m.csv") -> Path:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8", newline="")
    return path


def _catalog_error(call, path):
    with pytest.raises(jl.CatalogError) as info:
        call()
    assert str(path) in str(info.value)
    return info.value


def test_header_only_catalogue_is_an_error(tmp_path):
    # before: an empty tuple, and the CLI fell back to the built-in catalogue
    path = _csv(tmp_path, MOTOR_CSV)
    error = _catalog_error(lambda: jl.load_motors(path), path)
    assert "no rows" in str(error)
    path = _csv(tmp_path, "id,stiffness_Nm_rad\n\n\n", "s.csv")
    _catalog_error(lambda: jl.load_springs(path), path)


def test_duplicated_column_is_named(tmp_path):
    # before: the last of the two columns won silently
    path = _csv(tmp_path, "id,stiffness_Nm_rad,stiffness_Nm_rad\nS,100,200\n", "s.csv")
    error = _catalog_error(lambda: jl.load_springs(path), path)
    assert error.column == "stiffness_Nm_rad" and "twice" in str(error)


@pytest.mark.parametrize("separator", ["\u2028", "\u2029", "\x85", "\x0b", "\x0c", "\x1e"])
def test_line_separator_in_a_name_does_not_split_the_row(tmp_path, separator):
    # before: str.splitlines cut the row in two ("row has fewer cells" / a bogus row)
    path = _csv(tmp_path, f"id,name,stiffness_Nm_rad\nS,a{separator}b,100\nT,t,200\n", "s.csv")
    springs = jl.load_springs(path)
    assert [s.id for s in springs] == ["S", "T"]
    assert springs[0].name == f"a{separator}b" and springs[0].stiffness == 100.0


def test_crlf_and_quoted_cells_still_read(tmp_path):
    path = _csv(tmp_path, 'id,name,stiffness_Nm_rad\r\nS,"a, b",100\r\n', "s.csv")
    (spring,) = jl.load_springs(path)
    assert spring.name == "a, b"


def test_overlong_cell_names_file_row_and_column(tmp_path):
    # before: _csv.Error "field larger than field limit (131072)" with a traceback
    long = "x" * (FIELD_LIMIT + 1)
    path = _csv(tmp_path, f"id,name,stiffness_Nm_rad\nS,s,100\nT,{long},200\n", "s.csv")
    error = _catalog_error(lambda: jl.load_springs(path), path)
    assert (error.row, error.column) == (2, "name") and "131,072" in str(error)


def test_non_utf8_file_names_the_file(tmp_path):
    # before: UnicodeDecodeError without the file name
    path = _csv(tmp_path, b"id,name,stiffness_Nm_rad\nS,caf\xe9,100\n", "s.csv")
    error = _catalog_error(lambda: jl.load_springs(path), path)
    assert "not UTF-8" in str(error) and "line 2" in str(error)


def test_bom_is_accepted(tmp_path):
    path = _csv(tmp_path, b"\xef\xbb\xbfid,stiffness_Nm_rad\nS,100\n", "s.csv")
    assert jl.load_springs(path)[0].id == "S"


def test_constructor_refusal_in_a_catalogue_names_row_and_column(tmp_path):
    # the column check accepts 1e308 V; the Motor refuses it, reported as the CSV's cell
    path = _csv(tmp_path, MOTOR_CSV + GOOD_ROW + "B,b,1e308,0.15,1.8e-5,1.9e-5,586.43,1.69\n")
    error = _catalog_error(lambda: jl.load_motors(path), path)
    assert (error.row, error.column) == (2, "nominal_voltage_V")
    path = _csv(tmp_path, "id,mass_kg,inertia_kgm2,ratio,efficiency\nG,0.3,1e-6,0.5,0.9\n")
    error = _catalog_error(lambda: jl.load_gearheads(path), path)
    assert (error.row, error.column) == (1, "ratio")


# --- item 5/6: co-design TOML reader --------------------------------------------------------


def test_toml_accepts_a_bom(tmp_path):
    # before: "not valid TOML" (the CSV reader accepted the same BOM)
    path = tmp_path / "c.toml"
    path.write_bytes(b"\xef\xbb\xbf" + b"family = 'qdd'\n[optimiser]\npopsize = 3\n")
    config = jl.CodesignConfig.from_toml(path)
    assert (config.family, config.popsize) == ("qdd", 3)


def test_toml_non_utf8_names_the_file(tmp_path):
    # before: a bare UnicodeDecodeError
    path = tmp_path / "c.toml"
    path.write_bytes(b"family = 'qdd'\n# caf\xe9\n")
    with pytest.raises(jl.ConfigError, match="not UTF-8") as info:
        jl.CodesignConfig.from_toml(path)
    assert str(path) in str(info.value)


@pytest.mark.parametrize(("key", "value"), [("popsize", 10**20), ("maxiter", 10**20)])
def test_toml_huge_integer_is_refused_with_its_bound(tmp_path, key, value):
    # before: a traceback (OverflowError / out of memory) after the run had started
    path = tmp_path / "c.toml"
    path.write_text(f"[optimiser]\n{key} = {value}\n")
    with pytest.raises(jl.ConfigError) as info:
        jl.CodesignConfig.from_toml(path)
    assert info.value.key == f"optimiser.{key}" and "<=" in str(info.value)
    if key == "popsize":
        assert str(MAX_POPSIZE) in str(info.value)
