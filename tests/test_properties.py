"""Property-based tests (issue 13, item 8): every input to a constructor, a catalogue
reader or a CLI numeric option either gives a valid object with finite values, or is
refused by jointlab's own error naming the field, the file or the option.  Never another
exception type, a NaN or a silently changed input.

Settings: the ``ci`` profile (the default) runs 200 examples a property, derandomised
(the same examples every run) and without the example database; ``thorough`` runs 2000
random ones.  Pick one with ``JOINTLAB_HYPOTHESIS_PROFILE=thorough``.
"""

import argparse
import importlib
import math
import os
from dataclasses import fields

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import jointlab as jl
from jointlab.checks import is_number
from jointlab.components import catalog
from jointlab.components.parts import MAX_NOMINAL_VOLTAGE

settings.register_profile(
    "ci",
    max_examples=200,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "thorough",
    max_examples=2000,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("JOINTLAB_HYPOTHESIS_PROFILE", "ci"))

# --- strategies -----------------------------------------------------------------------------

EDGE = [0, 0.0, -0.0, 1, 1.0, -1.0, 0.5, 2.0, 1e-300, 5e-324, 1e308, -1e308, 1e4, 1e5]
ANY_NUMBER = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(10**30), max_value=10**30),
    st.sampled_from(EDGE),
)
JUNK = st.one_of(
    st.none(), st.booleans(), st.text(max_size=4), st.just([1.0]), st.just(float("nan"))
)
PLAUSIBLE = st.floats(min_value=1e-6, max_value=1e3)  # to reach valid objects often
VALUE = st.one_of(PLAUSIBLE, PLAUSIBLE, ANY_NUMBER, ANY_NUMBER, JUNK)
OPTIONAL = st.one_of(st.none(), VALUE)
NAME = st.one_of(st.text(max_size=4), st.text(max_size=4), JUNK)


def _choice(*valid):
    return st.one_of(st.sampled_from(valid), st.sampled_from(valid), st.text(max_size=6), JUNK)


def _outcome(cls, kwargs):
    """Construct; check the property; return the object or None where refused."""
    try:
        obj = cls(**kwargs)
    except jl.JointlabError as error:
        assert isinstance(error, jl.ParameterError) and isinstance(error, ValueError)
        owner, _, field = error.field.partition(".")
        assert owner == cls.__name__
        assert field.split("[")[0] in {f.name for f in fields(cls)}
        assert str(error).startswith(f"{cls.__name__}.{field} ")
        event("refused")
        return None
    event("valid")
    for f in fields(obj):
        value = getattr(obj, f.name)
        if f.name in kwargs:
            assert value is kwargs[f.name]  # never silently changed
        if is_number(value) and not (cls is jl.Motor and f.name == "power"):
            assert math.isfinite(value), f.name
    return obj


# --- constructors ---------------------------------------------------------------------------


@st.composite
def _mutated(draw, base, strategies):
    """A valid `base` with up to three fields replaced by a draw (or dropped)."""
    kwargs = dict(base)
    for name in draw(st.lists(st.sampled_from(sorted(strategies)), unique=True, max_size=3)):
        kwargs[name] = draw(strategies[name])
    return kwargs


def _kwargs(base, required, optional=None):
    """Wide random keyword sets, and valid ones with a few fields spoilt."""
    optional = optional or {}
    wide = st.fixed_dictionaries(required, optional=optional)
    return st.one_of(wide, _mutated(base, required | optional))


MOTOR_BASE = dict(
    id="m",
    name="m",
    mass=0.15,
    rotor_inertia=1.8e-5,
    viscous_friction=1.9e-5,
    no_load_speed=586.43,
    stall_torque=1.69,
    nominal_voltage=24.0,
)


@given(
    _kwargs(
        MOTOR_BASE,
        {
            "id": NAME,
            "name": NAME,
            "mass": VALUE,
            "rotor_inertia": VALUE,
            "viscous_friction": VALUE,
            "no_load_speed": VALUE,
            "stall_torque": VALUE,
            "nominal_voltage": VALUE,
        },
        {
            "power": VALUE,
            "kt": OPTIONAL,
            "resistance": OPTIONAL,
            "source": NAME,
            "coulomb_friction": OPTIONAL,
            "thermal_resistance": OPTIONAL,
            "thermal_time_constant": OPTIONAL,
            "max_winding_temperature": OPTIONAL,
        },
    )
)
def test_motor(kwargs):
    motor = _outcome(jl.Motor, kwargs)
    if motor is not None:
        for derived in (motor.torque_constant, motor.winding_resistance):
            assert math.isfinite(derived) and derived > 0
        assert motor.nominal_voltage <= MAX_NOMINAL_VOLTAGE


MOTOR = jl.Motor(**MOTOR_BASE)


@given(
    _kwargs(
        dict(id="g", name="g", mass=0.3, inertia=1e-6, ratio=6, efficiency=0.9),
        {
            "id": NAME,
            "name": NAME,
            "mass": VALUE,
            "inertia": VALUE,
            "ratio": st.one_of(VALUE, st.floats(min_value=1, max_value=200)),
            "efficiency": st.one_of(VALUE, st.floats(min_value=0, max_value=1)),
        },
        {"source": NAME, "coulomb_friction": OPTIONAL},
    )
)
def test_gearhead(kwargs):
    gear = _outcome(jl.Gearhead, kwargs)
    if gear is not None:
        assert gear.ratio >= 1 and 0 < gear.efficiency <= 1
        assert math.isfinite(gear.viscous_friction(MOTOR))


@given(
    _kwargs(
        dict(id="s", name="s", stiffness=100.0),
        {"id": NAME, "name": NAME, "stiffness": VALUE},
        {"mass": VALUE, "source": NAME},
    )
)
def test_spring(kwargs):
    spring = _outcome(jl.Spring, kwargs)
    if spring is not None:
        assert spring.stiffness > 0 and spring.mass >= 0


@given(st.fixed_dictionaries({"kp": VALUE, "kd": VALUE}))
def test_position_pd(kwargs):
    _outcome(jl.PositionPD, kwargs)


@given(
    st.fixed_dictionaries(
        {"kp": VALUE, "kd": VALUE}, optional={"derivative": _choice("measured", "error")}
    )
)
def test_torque_loop(kwargs):
    loop = _outcome(jl.TorqueLoop, kwargs)
    if loop is not None:
        assert loop.derivative in ("measured", "error")


@given(st.fixed_dictionaries({"cutoff_hz": VALUE}))
def test_low_pass_split(kwargs):
    split = _outcome(jl.LowPassSplit, kwargs)
    if split is not None:
        assert math.isfinite(split.cutoff_rad_s) and split.cutoff_rad_s > 0


@given(
    st.fixed_dictionaries(
        {}, optional={"amplitude": VALUE, "frequency_hz": VALUE, "offset": VALUE}
    )
)
def test_sinusoid(kwargs):
    ref = _outcome(jl.Sinusoid, kwargs)
    if ref is not None:
        packed = jl.Sinusoid.pack([ref], 1)
        assert math.isfinite(packed.omega[0, 0]) and packed.omega[0, 0] >= 0
        for t in (0.0, 0.25, 1.0):
            assert math.isfinite(ref.value(t)) and math.isfinite(ref.derivative(t))


@given(
    _kwargs(
        dict(amplitude=1.0, f0=0.1, f1=20.0, sweep_time=10.0),
        {},
        {
            "amplitude": VALUE,
            "f0": VALUE,
            "f1": VALUE,
            "sweep_time": VALUE,
            "method": _choice("linear", "logarithmic"),
        },
    )
)
def test_chirp(kwargs):
    chirp = _outcome(jl.Chirp, kwargs)
    if chirp is not None:
        assert chirp.method in ("linear", "logarithmic")
        assert math.isfinite(chirp.value(0.0)) and math.isfinite(chirp.derivative(0.0))


@given(
    _kwargs(
        dict(duration=1.0, steady_from=0.5, output_step=1e-3),
        {},
        {
            "duration": VALUE,
            "steady_from": VALUE,
            "output_step": st.one_of(VALUE, st.sampled_from([1e-3, 1e-2, 0.1])),
            "demand": _choice("position", "torque", "zero"),
            "locked_link": st.one_of(st.booleans(), JUNK),
            "locked_joints": st.one_of(
                st.none(), st.lists(st.booleans(), max_size=3).map(tuple), JUNK
            ),
            "initial_angle": st.one_of(VALUE, st.just("reference")),
            "stability_factor": VALUE,
            "max_step": OPTIONAL,
            "record": st.one_of(st.booleans(), JUNK),
            "method": _choice("auto", "rk4", "etdrk4", "etdab4"),
        },
    )
)
def test_sim_options(kwargs):
    options = _outcome(jl.SimOptions, kwargs)
    if options is not None:
        assert 0 <= options.steady_index < options.n_samples - 1  # a non-empty steady window
        assert options.method in ("auto", "rk4", "etdrk4", "etdab4")
        assert options.demand in ("position", "torque", "zero")


ARM_FIELDS = (
    "link_mass",
    "link_inertia",
    "com_distance",
    "length",
    "joint_friction",
    "load_mass",
    "gravity",
)


@given(
    _kwargs(
        {},
        {},
        {name: VALUE for name in ARM_FIELDS} | {"load_model": _choice("gravity", "point_mass")},
    )
)
def test_arm(kwargs):
    arm = _outcome(jl.Arm, kwargs)
    if arm is not None:
        assert math.isfinite(arm.inertia) and arm.inertia > 0
        assert math.isfinite(arm.gravity_stiffness) and arm.gravity_stiffness >= 0


@given(VALUE, st.one_of(VALUE, st.floats(min_value=1.0, max_value=100.0)))
def test_pole_placement_alpha(stiffness, alpha):
    try:
        kp, kd = jl.position_gains(0.03, stiffness, 1e-4, alpha)
    except jl.ParameterError as error:
        assert error.field in ("alpha", "stiffness")
        return
    assert alpha > 1 and math.isfinite(kd) and kp >= 0


# --- catalogue readers ----------------------------------------------------------------------

COLUMNS = {
    "motors": (jl.load_motors, [c.name for c in catalog.MOTOR_COLUMNS]),
    "gearheads": (jl.load_gearheads, [c.name for c in catalog.GEARHEAD_COLUMNS]),
    "springs": (jl.load_springs, [c.name for c in catalog.SPRING_COLUMNS]),
}
REQUIRED = {
    kind: [c.name for c in getattr(catalog, f"{kind[:-1].upper()}_COLUMNS") if c.required]
    for kind in COLUMNS
}
SPECIAL = ["", " ", "nan", "inf", "-1", "0", "1e308", "1e-320", '"', '""', "a,b", '"a,b"']
SPECIAL += ["\u2028", "\u2029", "\x85", "\x0c", "\r", "\n", "\r\n", "\x00", "\ufeff", "é"]
CELL = st.one_of(
    PLAUSIBLE.map(repr),
    PLAUSIBLE.map(repr),
    st.floats().map(repr),
    st.sampled_from(SPECIAL),
    st.text(max_size=6),
)


GOOD_CELL = {"name": "n", "table": "4.1", "row": "1", "ratio": "6", "efficiency": "0.9"}
"""A valid cell per column (any other number column takes "1.5"; ids are P0, P1, ...)."""


@st.composite
def _csv_text(draw, kind):
    known = COLUMNS[kind][1]
    if draw(st.booleans()):  # near-valid: valid rows over every required column, then spoilt
        extra = draw(st.lists(st.sampled_from(known), unique=True, max_size=4))
        always = ["viscous_friction_Nms_rad"] if kind == "motors" else []
        header = draw(st.permutations(list(dict.fromkeys(REQUIRED[kind] + always + extra))))
        n = draw(st.integers(min_value=0, max_value=3))
        rows = [
            [f"P{i}" if c == "id" else GOOD_CELL.get(c, "1.5") for c in header] for i in range(n)
        ]
        for _ in range(draw(st.integers(min_value=0, max_value=2)) if rows else 0):
            i = draw(st.integers(min_value=0, max_value=len(rows) - 1))
            j = draw(st.integers(min_value=0, max_value=len(header) - 1))
            rows[i][j] = draw(CELL)
    else:
        header = draw(st.lists(st.sampled_from([*known, "bogus", ""]), max_size=6))
        rows = draw(
            st.lists(st.lists(CELL, min_size=0, max_size=len(header) + 1), min_size=0, max_size=4)
        )
    ending = draw(st.sampled_from(["\n", "\r\n"]))
    bom = draw(st.sampled_from(["", "\ufeff"]))
    return bom + ending.join(",".join(cells) for cells in [header, *rows]) + ending


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    return tmp_path_factory.mktemp("catalogues")


def _check_catalogue(load, path):
    try:
        parts = load(path)
    except jl.JointlabError as error:
        assert isinstance(error, jl.CatalogError) and isinstance(error, ValueError)
        assert str(error).startswith(str(path))
        event("refused")
        return
    event("loaded")
    assert parts, "a catalogue without rows is an error"
    assert len({p.id for p in parts}) == len(parts) and all(p.id for p in parts)
    for part in parts:
        for f in fields(part):
            value = getattr(part, f.name)
            if is_number(value) and f.name != "power":
                assert math.isfinite(value), f.name


@pytest.mark.parametrize("kind", sorted(COLUMNS))
@given(data=st.data())
def test_catalogue_reader_text(folder, kind, data):
    path = folder / f"{kind}.csv"
    path.write_bytes(data.draw(_csv_text(kind)).encode("utf-8", "surrogatepass"))
    _check_catalogue(COLUMNS[kind][0], path)


@given(
    st.one_of(
        st.binary(max_size=64),
        st.binary(max_size=8).map(lambda b: b"T," + b),
        st.sampled_from([b"", b"T,200\n", b"T,2e2\r\n\n", b"T,200\xff", b"\xef\xbb\xbf"]),
    )
)
def test_catalogue_reader_bytes(folder, raw):
    path = folder / "raw.csv"
    path.write_bytes(b"id,stiffness_Nm_rad\nS,100\n" + raw)
    _check_catalogue(jl.load_springs, path)


# --- the CLI's numeric options --------------------------------------------------------------


def _cli_parser(name):
    """A CLI option parser by name, wherever the CLI keeps it now (None if gone)."""
    for module in ("jointlab.cli", "jointlab.cli.options"):
        try:
            found = getattr(importlib.import_module(module), name, None) or getattr(
                importlib.import_module(module), name.lstrip("_"), None
            )
        except ImportError:
            continue
        if found is not None:
            return found
    return None


VALID = {
    "_positive": lambda v: isinstance(v, float) and math.isfinite(v) and v > 0,
    "_non_negative": lambda v: isinstance(v, float) and math.isfinite(v) and v >= 0,
    "_finite": lambda v: isinstance(v, float) and math.isfinite(v),
    "_count": lambda v: isinstance(v, int) and v >= 0,
    "_count_positive": lambda v: isinstance(v, int) and v >= 1,
}
CLI_TEXT = st.one_of(
    st.text(max_size=12),
    st.floats().map(str),
    st.integers(min_value=-(10**40), max_value=10**40).map(str),
    st.sampled_from(["nan", "-inf", "1e308", "1e309", "-0", "0x10", "1_000", " 5 ", "", "٣"]),
)


@pytest.mark.parametrize(
    "name",
    [
        pytest.param(n, marks=pytest.mark.skipif(_cli_parser(n) is None, reason="not found"))
        for n in sorted(VALID)
    ],
)
@given(text=CLI_TEXT)
def test_cli_numeric_option(name, text):
    parse = _cli_parser(name)
    parser = argparse.ArgumentParser(exit_on_error=False)
    parser.add_argument("--x", type=parse)
    try:
        value = parser.parse_args([f"--x={text}"]).x
    except argparse.ArgumentError as error:  # the CLI reports it, exit 2, naming --x
        assert "--x" in str(error)
        return
    assert VALID[name](value), value
