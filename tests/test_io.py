"""Safe file output."""

from __future__ import annotations

import os

import pytest

from jointlab.files import atomic_write_text


def test_atomic_write_gives_the_usual_mode_and_leaves_nothing_on_failure(tmp_path):
    old = os.umask(0o022)
    try:
        atomic_write_text(tmp_path / "a.csv", "x\n")
    finally:
        os.umask(old)
    assert (tmp_path / "a.csv").read_text() == "x\n"
    assert (tmp_path / "a.csv").stat().st_mode & 0o777 == 0o644  # not mkstemp's 0600

    with pytest.raises(TypeError):
        atomic_write_text(tmp_path / "b.csv", 3)  # type: ignore[arg-type]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.csv"]
    with pytest.raises(FileNotFoundError, match="folder does not exist"):
        atomic_write_text(tmp_path / "missing" / "c.csv", "x")
