"""The MGDB reader: real Maxon, Faulhaber and T-motor files, derivations, bad rows."""

import csv
import dataclasses
import fnmatch
import math
from importlib import resources

import pytest

from jointlab.components import mgdb
from jointlab.components.catalog import Catalog, thesis_catalog
from jointlab.components.mgdb import load_mgdb, write_mgdb
from jointlab.components.parts import Gearhead, Motor
from jointlab.errors import CatalogError

MOTOR_HEADER = (
    "key,manufacturer,ID,type,V,k_t,R,L,mass,inertia,omega_nl,I_nl,I_nom,max_int_torque,"
    "max_int_speed,max_cont_speed,max_cont_power,coulomb_friction,viscous_friction,Rth1,Rth2"
)
GEARBOX_HEADER = (
    "key,manufacturer,ID,type,stages,ratio,mass,inertia,efficiency,direction,"
    "max_int_torque,max_cont_torque"
)
GOOD_MOTOR = "CU_A,Custom,A,BLDC,24,0.04,0.5,1e-4,0.3,1e-5,600,0.2,3,Inf,Inf,Inf,Inf,NaN,NaN,2,5"
GOOD_GEARBOX = "CU_G6,Custom,G6,planetary,1,6,0.1,1e-6,0.9,1,5,3"


@pytest.fixture(scope="module")
def maxon():
    return load_mgdb("maxon")


@pytest.fixture(scope="module")
def faulhaber():
    return load_mgdb("faulhaber")


@pytest.fixture(scope="module")
def tmotor():
    return load_mgdb("tmotor")


def _raw(name, suffix):
    """Rows of a shipped file, read with the csv module only (independent of the reader)."""
    folder = resources.files("jointlab") / "data" / "mgdb" / name
    rows = []
    for entry in sorted(folder.iterdir(), key=lambda e: e.name):
        if entry.name.endswith(suffix):
            rows += list(csv.reader(entry.read_text("utf-8-sig").splitlines()))
    return rows


def _folder(tmp_path, motors=(GOOD_MOTOR,), gearboxes=None, compatibility=None):
    (tmp_path / "cu_motors.csv").write_text("\n".join([MOTOR_HEADER, *motors]) + "\n")
    if gearboxes is not None:
        (tmp_path / "cu_gearboxes.csv").write_text("\n".join([GEARBOX_HEADER, *gearboxes]) + "\n")
    if compatibility is not None:
        (tmp_path / "cu_compatibility.csv").write_text("\n".join(compatibility) + "\n")
    return tmp_path


def _without_source(parts):
    return tuple(dataclasses.replace(p, source="") for p in parts)


# ----------------------------------------------------------------- the real files


def test_maxon_counts_match_the_issue(maxon):
    catalog, summary = maxon
    assert catalog.counts() == {
        "motors": 640,
        "gearheads": 1897,
        "springs": len(thesis_catalog().springs),
        "compatible_pairs": 60143,
    }
    assert mgdb.catalog_counts(catalog) == catalog.counts()
    assert summary.rejections == () and summary.listed_pairs == 60143
    assert len(_raw("maxon", "_compatibility.csv")) == 631  # rows of the file
    assert summary.motors_without_pairs == 640 - 631


def test_faulhaber_rejects_gearboxes_without_efficiency(faulhaber):
    catalog, summary = faulhaber
    raw = _raw("faulhaber", "_gearboxes.csv")
    no_efficiency = [r[0] for r in raw[1:] if r[8].strip() == ""]
    assert len(no_efficiency) == 31
    assert (len(catalog.motors), len(catalog.gearheads)) == (237, 644 - 31)
    # 24,646 pairs once the wildcards are expanded (SOURCE.md); those with a rejected
    # gearbox (no efficiency, so no Eq. 2.2) are not candidates
    assert summary.listed_pairs == 24646
    assert summary.by_reason() == {
        "faulhaber_gearboxes.csv efficiency: value is missing (NaN: not given)": 31
    }
    first = summary.rejections[0]
    assert (first.row, first.column) == (289, "efficiency")
    assert not any(g in no_efficiency for _, g in catalog.compatible)
    assert catalog.counts()["compatible_pairs"] == len(catalog.compatible) == 24247


def test_tmotor_counts(tmotor):
    catalog, summary = tmotor
    assert catalog.counts()["motors"] == 11 and catalog.counts()["gearheads"] == 2
    assert sorted(catalog.compatible) == [
        ("TM_AK_60_6", "TM_AK_60_6_GB"),
        ("TM_AK_80_6", "TM_AK_80_6_GB"),
    ]
    assert summary.rejections == () and summary.motors_without_pairs == 9


def test_only_compatible_pairs_are_candidates(maxon):
    catalog = maxon.catalog
    pairs = list(catalog.pairs())
    assert len(pairs) == len(set(pairs)) == 60143
    assert {(m.id, g.id) for m, g in pairs} == catalog.compatible
    # motor row 1, MM_597974, has no compatibility row: no candidate pair
    assert not any(m.id == "MM_597974" for m, _ in pairs)
    raw = _raw("maxon", "_compatibility.csv")[0]  # MM_606793,MM_223080,...,MM_223112
    assert raw[0] == "MM_606793" and len(raw) == 31
    assert [g.id for m, g in pairs if m.id == "MM_606793"] == raw[1:]  # gearbox file order


def test_thesis_catalogue_keeps_every_pair():
    thesis = thesis_catalog()
    assert thesis.compatible is None
    pairs = list(thesis.pairs())
    assert len(pairs) == len(thesis.motors) * len(thesis.gearheads)
    assert thesis.counts()["compatible_pairs"] == len(pairs)
    assert thesis.from_table("4.1").counts()["compatible_pairs"] == 8 * 8


def test_wildcards_match_brute_force_expansion(faulhaber):
    catalog, _ = faulhaber
    raw_gears = [r[0] for r in _raw("faulhaber", "_gearboxes.csv")[1:]]
    kept = {g.id for g in catalog.gearheads}
    brute = set()
    for row in _raw("faulhaber", "_compatibility.csv"):
        for entry in row[1:]:
            brute.update((row[0], g) for g in raw_gears if fnmatch.fnmatchcase(g, entry))
    assert len(brute) == 24646
    assert catalog.compatible == {(m, g) for m, g in brute if g in kept}


def test_partial_keys_with_inner_stars_match_fnmatch(faulhaber):
    keys = mgdb._Keys(g.id for g in faulhaber.catalog.gearheads)
    for pattern in ("FH_32A_R*", "FH_*_R3.7:1", "FH_3*GPT*", "*", "FH_2*_1R_R*", "FH_nothing*"):
        assert keys.expand(pattern) == sorted(
            k for k in keys.sorted if fnmatch.fnmatchcase(k, pattern)
        ), pattern
    assert keys.expand("FH_32A_R*") and keys.expand("FH_nothing*") == []
    assert keys.expand("FH_42GPT_R3.6:1") == ["FH_42GPT_R3.6:1"]


# ------------------------------------------------------ hand-checked datasheet rows


def test_maxon_row_by_hand(maxon):
    # maxon_motors.csv row 1: MM_597974,Maxon,597974,BLDC,30,0.136,0.28,0.000369,0.98,
    # 0.00051,217.817090648892,0.493,10.5,Inf,523.598775598299,Inf,Inf,NaN,NaN,0.848,0.867
    m = maxon.catalog.motor("MM_597974")
    assert m.torque_constant == 0.136 and m.winding_resistance == 0.28  # given
    assert m.viscous_friction == pytest.approx(0.136 * 0.493 / 217.817090648892, rel=1e-12)
    assert m.stall_torque == pytest.approx(0.136 * 30 / 0.28, rel=1e-12)
    assert set(m.derived) == {mgdb.B_FROM_NO_LOAD, mgdb.STALL_FROM_R}
    assert (m.nominal_voltage, m.mass, m.rotor_inertia, m.inductance) == (
        30,
        0.98,
        5.1e-4,
        3.69e-4,
    )
    assert (m.nominal_current, m.no_load_current) == (10.5, 0.493)
    assert m.max_intermittent_torque == math.inf and m.max_continuous_speed == math.inf
    assert m.max_intermittent_speed == 523.598775598299  # 5000 rpm
    assert m.coulomb_friction is None  # NaN: not given
    assert m.thermal_resistance_winding_housing == 0.848
    assert m.thermal_resistance_housing_ambient == 0.867
    assert m.thermal_resistance is None  # the two-node values are not lumped silently
    # SI check: Kt is close to V / ω_nl (an rpm or mNm slip would be off by 10x or more)
    assert 30 / 217.817090648892 == pytest.approx(0.136, rel=0.02)
    # maxon_gearboxes.csv row 1: MM_110308,Maxon,110308,planetary,1,4,0.002,3e-10,0.9,1,
    # 0.005,0.005
    g = maxon.catalog.gearhead("MM_110308")
    assert (g.ratio, g.mass, g.inertia, g.efficiency) == (4, 0.002, 3e-10, 0.9)
    assert (g.max_continuous_torque, g.max_intermittent_torque) == (0.005, 0.005)
    assert g.viscous_friction(m) == pytest.approx(
        (1 - 0.9) * (0.136 * 30 / 0.28) / 217.817090648892
    )


def test_faulhaber_rows_by_hand(faulhaber):
    # faulhaber_motors.csv row 5: FH_2214S006BXTH,Faulhaber,2214S006BXTH,BLDC,6.0,0.00958,
    # 2.42,0.000271,0.0289,3.3e-07,603.1857894892403,0.061,1.16,inf,1047.1975511965975,
    # 131.94689145077132,inf,,,,
    m = faulhaber.catalog.motor("FH_2214S006BXTH")
    assert m.viscous_friction == pytest.approx(0.00958 * 0.061 / 603.1857894892403, rel=1e-12)
    assert m.stall_torque == pytest.approx(0.00958 * 6.0 / 2.42, rel=1e-12)
    assert m.max_continuous_speed == 131.94689145077132 and m.nominal_current == 1.16
    assert m.coulomb_friction is None and m.thermal_resistance_winding_housing is None
    # faulhaber_motors.csv row 1: FH_3274G024BP4,...,24.0,0.0284,0.25,...,911.06186954104,
    # 0.384,6.9,inf,...,0.0029,7.830423200121251e-06,0.7,8.0 — B is given, not derived
    given = faulhaber.catalog.motor("FH_3274G024BP4")
    assert given.viscous_friction == 7.830423200121251e-06
    assert given.coulomb_friction == 0.0029
    assert given.derived == (mgdb.STALL_FROM_R,)
    assert given.stall_torque == pytest.approx(0.0284 * 24.0 / 0.25, rel=1e-12)


def test_tmotor_rows_by_hand(tmotor):
    # Tmotor_AK_motors.csv row 1: TM_AK_60_6,Tmotor,AK_60_6,BLDC,24,0.068,0.067,0.262,
    # 0.000112,0.315,0.00012,0.076,0.0365,351.8,0.1,7.4,1.66,inf,inf,inf,,,,
    ak = tmotor.catalog.motor("TM_AK_60_6")
    assert ak.viscous_friction == pytest.approx(0.068 * 0.1 / 351.8, rel=1e-12)
    assert ak.stall_torque == pytest.approx(0.068 * 24 / 0.262, rel=1e-12)
    assert (ak.nominal_current, ak.max_intermittent_torque) == (7.4, 1.66)
    # Tmotor_G_motors.csv row 1: TM_G30_KV290,...,12,0.033,1.53,0.00033,0.083,0.00000242,
    # 230.3835,,inf,inf,inf,inf,inf,,,, — no I_nl: B taken as 0 and marked; I_nom inf
    g30 = tmotor.catalog.motor("TM_G30_KV290")
    assert g30.viscous_friction == 0.0 and mgdb.B_ASSUMED_ZERO in g30.derived
    assert g30.no_load_current is None and g30.nominal_current == math.inf
    # Tmotor_AK_gearboxes.csv row 1: made-up gearbox of an integrated module (ratio 6)
    gb = tmotor.catalog.gearhead("TM_AK_60_6_GB")
    assert (gb.ratio, gb.mass, gb.inertia, gb.efficiency) == (6, 0, 0, 0.98)
    assert gb.max_continuous_torque == math.inf


def test_missing_kt_and_speed_are_derived(tmp_path):
    # k_t empty: k_t = V / ω_nl = 24 / 600; then B uses the derived k_t (Eq. 2.1)
    no_kt = "CU_K,Custom,K,BLDC,24,,0.5,1e-4,0.3,1e-5,600,0.2,3,Inf,Inf,Inf,Inf,NaN,NaN,2,5"
    # omega_nl empty (as MGDB's Custom U8 row): ω_nl = V / k_t = 36 / 0.14
    no_speed = (
        "CU_S,Custom,S,BLDC,36,0.14,0.186,1.38E-04,0.24,1.20E-04,,,7.6,3.332,,,,"
        "9.10E-03,1.60E-04,0.5,4.2"
    )
    catalog, _ = load_mgdb(_folder(tmp_path, motors=(no_kt, no_speed)))
    k = catalog.motor("CU_K")
    assert k.kt == pytest.approx(24 / 600) and mgdb.KT_FROM_SPEED in k.derived
    assert k.viscous_friction == pytest.approx((24 / 600) * 0.2 / 600)
    assert k.stall_torque == pytest.approx((24 / 600) * 24 / 0.5)
    s = catalog.motor("CU_S")
    assert s.no_load_speed == pytest.approx(36 / 0.14) and mgdb.SPEED_FROM_KE in s.derived
    assert s.viscous_friction == 1.6e-4 and mgdb.B_FROM_NO_LOAD not in s.derived
    assert s.max_intermittent_speed is None  # empty: not given


# --------------------------------------------------------------------- round trip


@pytest.mark.parametrize("name", ["maxon", "faulhaber", "tmotor"])
def test_round_trip_through_mgdb_files(name, tmp_path, request):
    catalog, _ = request.getfixturevalue(name)
    write_mgdb(catalog, tmp_path, prefix=name)
    again, summary = load_mgdb(tmp_path)
    assert summary.rejections == ()
    assert _without_source(again.motors) == _without_source(catalog.motors)
    assert _without_source(again.gearheads) == _without_source(catalog.gearheads)
    assert again.compatible == catalog.compatible
    assert again.counts() == catalog.counts()


# -------------------------------------------------------------- NaN / Inf semantics


def test_nan_means_not_given_and_inf_means_no_limit(tmp_path):
    row = "CU_B,Custom,B,DC,24,0.04,0.5,NaN,0.3,1e-5,600,0.2,,inf,INF,NaN,Inf,,,NaN,"
    catalog, summary = load_mgdb(_folder(tmp_path, motors=(row,)))
    m = catalog.motor("CU_B")
    assert summary.rejections == ()
    assert m.inductance is None and m.nominal_current is None and m.max_continuous_speed is None
    assert m.max_intermittent_torque == math.inf and m.max_intermittent_speed == math.inf
    assert m.max_continuous_power == math.inf
    assert m.thermal_resistance_winding_housing is None and m.coulomb_friction is None


def test_inf_outside_a_limit_and_nan_in_a_needed_cell_are_rejected(tmp_path):
    inf_r = GOOD_MOTOR.replace("CU_A", "CU_R").replace(",0.5,", ",Inf,", 1)
    nan_mass = "CU_M,Custom,M,BLDC,24,0.04,0.5,1e-4,NaN,1e-5,600,0.2,3,Inf,Inf,Inf,Inf,NaN,NaN,2,5"
    _, summary = load_mgdb(_folder(tmp_path, motors=(GOOD_MOTOR, inf_r, nan_mass)))
    assert [(r.row, r.column) for r in summary.rejections] == [(2, "R"), (3, "mass")]
    assert "Inf is only for limits" in summary.rejections[0].detail


# ------------------------------------------------------------------------ bad rows


def test_bad_rows_are_rejected_with_file_row_and_column(tmp_path):
    motors = (
        GOOD_MOTOR,  # row 1
        GOOD_MOTOR.replace("CU_A", "CU_T").replace(",0.04,", ",abc,"),  # row 2: k_t text
        GOOD_MOTOR.replace("CU_A", "CU_N").replace(",0.3,", ",-0.3,"),  # row 3: mass < 0
        GOOD_MOTOR,  # row 4: duplicate key
        "CU_SHORT,Custom,SHORT,BLDC,24",  # row 5: too few cells
        GOOD_MOTOR.replace("CU_A", "CU/X"),  # row 6: bad key
        GOOD_MOTOR.replace("CU_A", "CU_E").replace(",0.5,", ",,", 1),  # row 7: R missing
    )
    gearboxes = (
        GOOD_GEARBOX,
        GOOD_GEARBOX.replace("CU_G6", "CU_G7").replace(",0.9,", ",1.2,"),  # efficiency > 1
        GOOD_GEARBOX.replace("CU_G6", "CU_G8").replace(",1,5,3", ",2,5,3"),  # direction 2
    )
    compatibility = ("CU_A,CU_G*,CU_NONE", "CU_MISSING,CU_G6", "CU_T,CU_G6")
    folder = _folder(tmp_path, motors, gearboxes, compatibility)
    catalog, summary = load_mgdb(folder)
    where = [(r.path.rsplit("/", 1)[-1], r.row, r.column) for r in summary.rejections]
    assert where == [
        ("cu_motors.csv", 2, "k_t"),
        ("cu_motors.csv", 3, "mass"),
        ("cu_motors.csv", 4, "key"),
        ("cu_motors.csv", 5, "*"),
        ("cu_motors.csv", 6, "key"),
        ("cu_motors.csv", 7, "R"),
        ("cu_gearboxes.csv", 2, "efficiency"),
        ("cu_gearboxes.csv", 3, "direction"),
        ("cu_compatibility.csv", 1, "gearbox 2"),
        ("cu_compatibility.csv", 2, "motor"),
    ]
    assert [m.id for m in catalog.motors] == ["CU_A"]
    assert [g.id for g in catalog.gearheads] == ["CU_G6"]
    # CU_G* also matches the rejected CU_G7, CU_G8; CU_T's row names a rejected motor
    assert catalog.compatible == {("CU_A", "CU_G6")}
    assert summary.listed_pairs == 4 and summary.compatible_pairs == 1
    error = summary.rejections[0].error()
    assert isinstance(error, CatalogError) and (error.row, error.column) == (2, "k_t")
    assert "cu_motors.csv, row 2, column 'k_t': not a number: 'abc'" in str(error)
    reasons = summary.by_reason()
    assert reasons["cu_motors.csv k_t: not a number"] == 1
    assert reasons["cu_motors.csv key: duplicate"] == 1
    assert sum(reasons.values()) == len(summary.rejections) == 10
    assert summary.to_dict()["rejected"] == 10
    assert "10 rejected" in str(summary)


def test_an_unreadable_file_or_an_empty_result_is_an_error(tmp_path):
    bad_header = tmp_path / "bad"
    bad_header.mkdir()
    (bad_header / "x_motors.csv").write_text(MOTOR_HEADER + ",colour\n" + GOOD_MOTOR + ",red\n")
    with pytest.raises(CatalogError, match="column 'colour': unknown column"):
        load_mgdb(bad_header)
    missing = tmp_path / "missing"
    missing.mkdir()
    (missing / "x_motors.csv").write_text(MOTOR_HEADER.replace(",R,", ",") + "\n")
    with pytest.raises(CatalogError, match="column 'R': required column is missing"):
        load_mgdb(missing)
    empty = tmp_path / "empty"
    empty.mkdir()
    (empty / "x_motors.csv").write_text(
        MOTOR_HEADER + "\n" + GOOD_MOTOR.replace(",24,", ",-24,") + "\n"
    )
    with pytest.raises(CatalogError, match="no motor left"):
        load_mgdb(empty)
    with pytest.raises(CatalogError, match="no \\*_motors.csv"):
        load_mgdb(tmp_path)
    with pytest.raises(CatalogError, match="maxon, faulhaber, tmotor"):
        load_mgdb("maxxon")
    unpaired = tmp_path / "unpaired"
    unpaired.mkdir()
    _folder(unpaired, gearboxes=(GOOD_GEARBOX,), compatibility=("CU_A,CU_OTHER",))
    with pytest.raises(CatalogError, match="no compatible"):
        load_mgdb(unpaired)


def test_mgdb_sources_are_told_from_jointlab_folders(tmp_path):
    assert mgdb.is_mgdb("maxon") and mgdb.is_mgdb("TMotor")
    assert not mgdb.is_mgdb(tmp_path) and not mgdb.is_mgdb(tmp_path / "absent")
    (tmp_path / "motors.csv").write_text("id\n")  # jointlab's own catalogue layout
    assert not mgdb.is_mgdb(tmp_path)
    assert mgdb.is_mgdb(_folder(tmp_path))


def test_without_compatibility_every_pair_fits_and_springs_can_be_given(tmp_path):
    folder = _folder(tmp_path, gearboxes=(GOOD_GEARBOX,))
    springs = tmp_path / "springs.csv"
    springs.write_text("id,stiffness_Nm_rad\nK1,300\nK2,900\n")
    catalog, summary = load_mgdb(folder, springs=springs)
    assert catalog.compatible is None and summary.listed_pairs is None
    assert catalog.counts() == {"motors": 1, "gearheads": 1, "springs": 2, "compatible_pairs": 1}
    assert [s.stiffness for s in catalog.springs] == [300, 900]


def test_new_part_fields_are_validated_and_default_to_none():
    base = dict(
        id="X",
        name="x",
        mass=0.3,
        rotor_inertia=1e-5,
        viscous_friction=1e-6,
        no_load_speed=600,
        stall_torque=1,
        nominal_voltage=24,
    )
    plain = Motor(**base)
    assert plain.nominal_current is None and plain.derived == ()
    assert Motor(**base, nominal_current=math.inf).nominal_current == math.inf
    with pytest.raises(CatalogError, match="'nominal_current': must be > 0"):
        Motor(**base, nominal_current=-1.0)
    with pytest.raises(CatalogError, match="'inductance': must be finite"):
        Motor(**base, inductance=math.inf)
    with pytest.raises(CatalogError, match="'thermal_resistance_housing_ambient'"):
        Motor(**base, thermal_resistance_housing_ambient=float("nan"))
    gear = dict(id="G", name="g", mass=0.1, inertia=1e-6, ratio=6, efficiency=0.9)
    assert Gearhead(**gear).max_continuous_torque is None
    with pytest.raises(CatalogError, match="'max_intermittent_torque'"):
        Gearhead(**gear, max_intermittent_torque=0.0)
    assert Catalog().counts() == {"motors": 0, "gearheads": 0, "springs": 0, "compatible_pairs": 0}
