"""The public surface: the curated top level, the subpackages' exports and the names the
README's and docs' Python examples use."""

import ast
import importlib
import inspect
import pkgutil
import re
from pathlib import Path

import pytest

import jointlab as jl

ROOT = Path(__file__).resolve().parents[1]
LAYERS = ("components", "models", "sim", "thesis", "design", "interop", "report")
EXAMPLE_FILES = ("README.md", "docs/codesign.md", "docs/concepts.md", "docs/thesis.md")


def _python_blocks(path: Path) -> list[str]:
    return re.findall(r"```python\n(.*?)```", path.read_text(encoding="utf-8"), re.S)


def _example_names(source: str) -> tuple[set[str], set[tuple[str, str]]]:
    """`jl.NAME` attributes, and `from MODULE import NAME` pairs, of one example."""
    tree = ast.parse(source)
    aliases = {
        alias.asname or alias.name
        for node in ast.walk(tree)
        if isinstance(node, ast.Import)
        for alias in node.names
        if alias.name == "jointlab"
    }
    attributes = {
        node.attr
        for node in ast.walk(tree)
        if isinstance(node, ast.Attribute)
        and isinstance(node.value, ast.Name)
        and node.value.id in aliases
    }
    imported = {
        (node.module, alias.name)
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom) and (node.module or "").startswith("jointlab")
        for alias in node.names
    }
    return attributes, imported


def test_readme_has_python_examples_that_use_the_top_level():
    attributes, _ = _example_names("\n".join(_python_blocks(ROOT / "README.md")))
    assert {"simulate", "thesis_case", "SimOptions", "load_catalog", "Case"} <= attributes


@pytest.mark.parametrize("name", EXAMPLE_FILES)
def test_every_name_in_the_python_examples_resolves(name):
    missing = []
    for block in _python_blocks(ROOT / name):
        attributes, imported = _example_names(block)
        missing += [f"jl.{a}" for a in sorted(attributes) if not hasattr(jl, a)]
        missing += [
            f"{module}.{attr}"
            for module, attr in sorted(imported)
            if not hasattr(importlib.import_module(module), attr)
        ]
    assert missing == []


def test_the_contract_names_stay_at_the_top_level():
    for name in ("simulate", "thesis_catalog", "DirectDrive", "thesis_case", "thesis_position_pd"):
        assert name in jl.__all__


def test_the_top_level_is_curated():
    assert len(jl.__all__) <= 120
    assert len(set(jl.__all__)) == len(jl.__all__)
    assert all(hasattr(jl, name) for name in jl.__all__)
    # internals and thesis data live in their subpackages, not at the top
    for name in ("pack", "simulate_chunk", "ClosedLoop", "THESIS_GAINS", "LEG_ALPHAS"):
        assert name not in jl.__all__
    assert (
        jl.thesis.THESIS_GAINS is importlib.import_module("jointlab.thesis.numbers").THESIS_GAINS
    )


@pytest.mark.parametrize("layer", LAYERS)
def test_each_subpackage_exports_its_names_explicitly(layer):
    package = importlib.import_module(f"jointlab.{layer}")
    assert len(set(package.__all__)) == len(package.__all__)
    for name in package.__all__:
        value = getattr(package, name)
        home = getattr(value, "__module__", None)
        if inspect.isclass(value) or inspect.isfunction(value):
            assert home is not None and home.startswith(f"jointlab.{layer}."), name
    source = Path(package.__file__).read_text(encoding="utf-8")
    assert "import *" not in source
    # an export named like a submodule would hide the module (`import jointlab.sim.simulate`)
    submodules = {info.name for info in pkgutil.iter_modules(package.__path__)}
    assert set(package.__all__).isdisjoint(submodules)
    for name in submodules:
        assert importlib.import_module(f"jointlab.{layer}.{name}") is getattr(package, name)


def test_the_top_level_names_come_from_the_subpackages():
    layers = [importlib.import_module(f"jointlab.{layer}") for layer in LAYERS]
    exported = {name for package in layers for name in package.__all__}
    errors = set(vars(importlib.import_module("jointlab.errors")))
    # a function named like its module (jointlab.sim.simulate.simulate) is the exception
    named_like_module = {
        name
        for name in jl.__all__
        if getattr(getattr(jl, name), "__module__", "").endswith(f".{name}")
    }
    assert named_like_module == {"simulate", "codesign", "reproduce"}
    assert set(jl.__all__) <= exported | errors | named_like_module


def test_ci_runs_the_readme_test_command():
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    command = next(
        line.split("#")[0].strip() for line in readme.splitlines() if "pip install -e" in line
    )
    assert "python -m pytest" in command
    ci = (ROOT / ".ci" / "run").read_text(encoding="utf-8").splitlines()
    assert command in [line.strip() for line in ci]
