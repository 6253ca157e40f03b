"""Co-design of parts, loop α's and cutoff (issue 8, thesis Sec. 7.3 future work 2)."""

import json
import math

import numpy as np
import pandas as pd
import pytest

import jointlab as jl
from jointlab.cli import main
from jointlab.design import codesign as _codesign

# a design space of 8 designs: 2 QDD pairs × 2 SEA springs × 2 cutoffs, fixed α
TINY = dict(
    duration=1.0,
    qdd_motors=("M4.1-5",),
    qdd_gearheads=("G4.1-3", "G4.1-4"),
    sea_gearheads=("G4.4-1",),
    springs=("S4.4-5", "S4.4-10"),
    position_alpha=17.1,
    torque_alpha=5.1,
    cutoff_hz=jl.Levels((2.0, 5.0)),
)
TINY_TOML = """
family = "redundant"
[task]
duration = 1.0
[bounds]
position_alpha = 17.1
torque_alpha = 5.1
cutoff_hz = {levels = [2.0, 5.0]}
[catalog]
qdd_motors = ["M4.1-5"]
qdd_gearheads = ["G4.1-3", "G4.1-4"]
sea_gearheads = ["G4.4-1"]
springs = ["S4.4-5", "S4.4-10"]
[optimiser]
maxiter = 1
popsize = 2
weights = [[1, 0, 0], [0, 1, 0], [0, 0, 1]]
"""
OBJ = ["energy_J", "rms_error_rad", "mass_kg"]
KEY = ["qdd_gearhead_id", "spring_id", "cutoff_hz"]


def brute_force_front(points):
    keep = []
    for i, p in enumerate(points):
        if not np.isfinite(p).all():
            keep.append(False)
            continue
        dominated = False
        for j, q in enumerate(points):
            if j != i and np.isfinite(q).all():
                if all(a <= b for a, b in zip(q, p, strict=True)) and any(
                    a < b for a, b in zip(q, p, strict=True)
                ):
                    dominated = True
                    break
        keep.append(not dominated)
    return np.array(keep)


@pytest.mark.parametrize("seed", range(4))
def test_pareto_mask_matches_brute_force_with_ties_and_duplicates(seed):
    rng = np.random.default_rng(seed)
    # small integers: many ties in one objective and exact duplicate rows
    points = rng.integers(0, 5, size=(150, 3)).astype(float)
    points = np.vstack([points, points[:20], rng.random((30, 3))])
    points[rng.integers(0, len(points), 5), rng.integers(0, 3, 5)] = np.nan
    mask = jl.pareto_mask(points)
    np.testing.assert_array_equal(mask, brute_force_front(points))
    assert mask.any() and not mask.all()
    # duplicates of a front point are all on the front
    rows = {tuple(r) for r in points[mask]}
    for r in points:
        if tuple(r) in rows:
            assert jl.pareto_mask(np.vstack([points, r]))[-1]


def test_pareto_mask_edge_cases():
    assert jl.pareto_mask(np.zeros((0, 3))).shape == (0,)
    np.testing.assert_array_equal(jl.pareto_mask([[1.0, 2.0]]), [True])
    np.testing.assert_array_equal(jl.pareto_mask([[1, 1], [1, 1], [0, 2]]), [True, True, True])
    np.testing.assert_array_equal(jl.pareto_mask([[1, 1], [1, 2], [np.inf, 0]]), [1, 0, 0])
    with pytest.raises(ValueError, match="shape"):
        jl.pareto_mask(np.zeros(3))


def test_scalarise_by_hand():
    f = np.array([[2.0, 0.5, 1.0], [1.0, 1.0, 1.0]])
    scale = (2.0, 0.5, 1.0)
    cheb = jl.scalarise(f, (0.2, 0.5, 0.3), scale, "chebyshev", rho=0.1)
    # scaled rows (1, 1, 1) and (0.5, 2, 1)
    np.testing.assert_allclose(cheb, [0.5 + 0.3, 1.0 + 0.35])
    ws = jl.scalarise(f, (0.2, 0.5, 0.3), scale, "weighted_sum")
    np.testing.assert_allclose(ws, [1.0, 0.1 + 1.0 + 0.3])


def test_penalty_orders_feasible_infeasible_diverged():
    config = jl.CodesignConfig()
    rows = [
        {
            "energy_J": 1e9,
            "rms_error_rad": 1.0,
            "mass_kg": 1.0,
            "violation": 0.0,
            "feasible": True,
        },
        {
            "energy_J": 1.0,
            "rms_error_rad": 0.1,
            "mass_kg": 1.0,
            "violation": 0.5,
            "feasible": False,
        },
        {
            "energy_J": 1.0,
            "rms_error_rad": 0.1,
            "mass_kg": 1.0,
            "violation": 0.1,
            "feasible": False,
        },
        {
            "energy_J": math.nan,
            "rms_error_rad": math.nan,
            "mass_kg": 1.0,
            "violation": math.inf,
            "feasible": False,
        },
    ]
    s = _codesign._scores(rows, (1 / 3, 1 / 3, 1 / 3), config, (1.0, 1.0, 1.0))
    assert s[0] < s[2] < s[1] < s[3]


def test_de_front_equals_exhaustive_front():
    config = jl.CodesignConfig(**TINY, maxiter=4, popsize=4)
    found = jl.codesign(config)
    exhaustive = jl.codesign_exhaustive(config)
    assert len(exhaustive.archive) == 8
    assert len(found.archive) <= 8  # repeated designs are simulated once
    assert found.evaluations > len(found.archive)
    assert len(exhaustive.front) >= 1
    a = found.front.sort_values(KEY).reset_index(drop=True)
    b = exhaustive.front.sort_values(KEY).reset_index(drop=True)
    pd.testing.assert_frame_equal(a[KEY], b[KEY])
    np.testing.assert_allclose(a[OBJ].to_numpy(float), b[OBJ].to_numpy(float), rtol=1e-9)
    # the front is the feasible non-dominated subset of the exhaustive archive
    feasible = exhaustive.archive[exhaustive.archive["feasible"]]
    assert len(b) == jl.pareto_mask(feasible[OBJ].to_numpy(float)).sum()


@pytest.mark.slow
def test_seeded_runs_are_reproducible():
    options = dict(
        family="qdd",
        duration=1.0,
        qdd_motors=("M4.1-3", "M4.1-5"),
        position_alpha=(5.0, 30.0),
        maxiter=2,
        popsize=3,
        weights=((1, 0, 0), (0, 1, 1)),
    )
    one = jl.codesign(seed=7, **options)
    two = jl.codesign(seed=7, **options)
    other = jl.codesign(seed=8, **options)
    pd.testing.assert_frame_equal(one.archive, two.archive)
    pd.testing.assert_frame_equal(one.front, two.front)
    assert len(one.archive) > 10
    assert not one.archive["position_alpha"].equals(other.archive["position_alpha"])
    # every archived design respects its bounds and catalogue
    assert one.archive["position_alpha"].between(5.0, 30.0).all()
    assert set(one.archive["qdd_motor_id"]) <= {"M4.1-3", "M4.1-5"}


@pytest.mark.slow
def test_thesis_design_is_the_thesis_case_and_its_energies():
    assert jl.codesign_case(jl.THESIS_DESIGN) == jl.thesis_case("redundant")
    config = jl.CodesignConfig(
        **(TINY | {"duration": 5.0}), maxiter=0, popsize=1, weights=((1, 1, 1),)
    )
    result = jl.codesign(config)
    direct = jl.simulate(jl.thesis_case("redundant"), jl.SimOptions(record=False))
    t = result.thesis
    assert t["energy_J"] == pytest.approx(direct.total_loss("steady")[0], rel=1e-12)
    assert t["heat_J"] == pytest.approx(direct.heat("steady")[0].sum(), rel=1e-12)
    assert t["friction_J"] == pytest.approx(direct.friction("steady")[0].sum(), rel=1e-12)
    assert t["rms_error_rad"] == pytest.approx(direct.rms_error("steady")[0, 0], rel=1e-12)
    assert t["mass_kg"] == jl.thesis_actuator("redundant").mass
    assert t["feasible"] == bool(direct.feasible[0])
    assert result.scale == (t["energy_J"], t["rms_error_rad"], t["mass_kg"])
    # "dominates_thesis" is the definition, checked row by row
    for row in result.front.to_dict("records"):
        better = [row[k] <= t[k] for k in OBJ]
        strictly = [row[k] < t[k] for k in OBJ]
        assert row["dominates_thesis"] == (all(better) and any(strictly))
    assert ("none of" in result.dominance) == result.dominating.empty


def test_failure_in_a_generation_stops_every_run(monkeypatch):
    calls = []
    real = _codesign.simulate

    def flaky(cases, options=None):
        calls.append(1)
        if len(calls) > 1:  # the thesis design passes, the first population fails
            raise RuntimeError("boom")
        return real(cases, options)

    monkeypatch.setattr(_codesign, "simulate", flaky)
    with pytest.raises(RuntimeError, match="boom"):
        jl.codesign(**TINY, maxiter=1, popsize=2)


def test_config_validation_names_the_argument():
    with pytest.raises(ValueError, match="position_alpha"):
        jl.CodesignConfig(position_alpha=(0.5, 3.0))
    with pytest.raises(ValueError, match="family"):
        jl.CodesignConfig(family="dd")
    with pytest.raises(ValueError, match="weights"):
        jl.CodesignConfig(weights=((0, 0, 0),))
    with pytest.raises(ValueError, match="steady_from"):
        jl.CodesignConfig(duration=0.4)
    with pytest.raises(jl.UnknownComponentError, match="springs: .*valid ids"):
        jl.codesign(springs=("S9",), maxiter=0)
    with pytest.raises(ValueError, match="nothing to optimise"):
        fixed = {"cutoff_hz": 5.0, "springs": ("S4.4-5",), "qdd_gearheads": ("G4.1-3",)}
        jl.codesign(**(TINY | fixed))


def test_toml_round_trip(tmp_path):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY_TOML)
    config = jl.CodesignConfig.from_toml(path, seed=4)
    assert config == jl.CodesignConfig(
        **TINY, maxiter=1, popsize=2, seed=4, weights=((1, 0, 0), (0, 1, 0), (0, 0, 1))
    )


@pytest.mark.parametrize(
    ("text", "key"),
    [
        ("[task]\nfreq = 2\n", "task.freq"),
        ("[optimiser]\nmaxiter = 'ten'\n", "optimiser.maxiter"),
        ("[bounds]\ncutoff_hz = [5, 1]\n", "bounds.cutoff_hz"),
        ("[bounds]\ncutoff_hz = {values = [1, 2]}\n", "bounds.cutoff_hz"),
        ("[catalog]\nsprings = [1, 2]\n", "catalog.springs"),
        ("[solver]\nmaxiter = 3\n", "solver"),
        ("family = 'dd'\n", "family"),
    ],
)
def test_toml_bad_input_names_file_and_key(tmp_path, capsys, text, key):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(jl.ConfigError) as error:
        jl.CodesignConfig.from_toml(path)
    assert error.value.key == key and str(path) in str(error.value)
    assert main(["codesign", "--config", str(path)]) == 2
    err = capsys.readouterr().err
    assert str(path) in err and f"'{key}'" in err


def test_toml_syntax_error_names_the_file(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("[task\n")
    with pytest.raises(jl.ConfigError, match="broken.toml: not valid TOML"):
        jl.CodesignConfig.from_toml(path)


def test_cli_json_schema(tmp_path, capsys):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY_TOML)
    code = main(["codesign", "--config", str(path), "--seed", "1", "--json"])
    out = capsys.readouterr().out
    data = json.loads(out)
    assert code == 0
    assert set(data) == {
        "family",
        "task",
        "variables",
        "bounds",
        "optimiser",
        "objectives",
        "scale",
        "evaluations",
        "designs_simulated",
        "feasible_designs",
        "runtime_s",
        "runs",
        "thesis",
        "front",
        "dominating_thesis",
        "dominance",
    }
    assert data["family"] == "redundant" and data["optimiser"]["seed"] == 1
    assert [o["name"] for o in data["objectives"]] == OBJ
    assert data["bounds"]["cutoff_hz"] == {"levels": [2.0, 5.0]}
    assert len(data["runs"]) == 3 and data["front"]
    for row in [data["thesis"], *data["front"]]:
        for key in ["qdd_motor_id", "spring_id", "cutoff_hz", *OBJ, "feasible", "status"]:
            assert key in row
        assert isinstance(row["energy_J"], float) and isinstance(row["feasible"], bool)
    assert all(isinstance(r["dominates_thesis"], bool) for r in data["front"])
    assert len(data["dominating_thesis"]) == sum(r["dominates_thesis"] for r in data["front"])


@pytest.mark.slow
def test_cli_out_writes_tables_and_figures(tmp_path, capsys):
    path = tmp_path / "tiny.toml"
    path.write_text(TINY_TOML)
    out = tmp_path / "run"
    plot = tmp_path / "front.png"
    code = main(["codesign", "--config", str(path), "--out", str(out), "--plot", str(plot)])
    text = capsys.readouterr().out
    assert code == 0 and "front (" in text and "thesis design" in text
    names = {p.name for p in out.iterdir()}
    assert names == {"front.csv", "archive.csv", "codesign.json", "front.png"}
    assert plot.stat().st_size > 0
    front, archive = pd.read_csv(out / "front.csv"), pd.read_csv(out / "archive.csv")
    assert {*OBJ, "feasible", "dominates_thesis"} <= set(front.columns)
    assert len(front) <= len(archive)
    # a bad --plot folder fails before anything is written
    missing = tmp_path / "none" / "f.png"
    assert (
        main(
            [
                "codesign",
                "--config",
                str(path),
                "--out",
                str(tmp_path / "x"),
                "--plot",
                str(missing),
            ]
        )
        == 2
    )
    assert not (tmp_path / "x").exists()
