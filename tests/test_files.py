"""jointlab never deletes or replaces what it did not create (issue 13, items 1, 2, 6).

Each case runs in a temporary tree with a sentinel file that must survive."""

from __future__ import annotations

import os
import stat
import tempfile
import threading

import matplotlib.pyplot as plt
import pytest

from jointlab.errors import OutputPathError
from jointlab.files import (
    BUILD_SUFFIX,
    REPORT_MARKER,
    atomic_write_text,
    check_report_folder,
    make_build_folder,
    publish_report_folder,
    remove_build_folder,
)
from jointlab.plotting import save_figure


@pytest.fixture
def tree(tmp_path, monkeypatch):
    """tmp/report (a jointlab report) and tmp/report/sub, with the user's sentinel."""
    report = tmp_path / "report"
    report.mkdir()
    (report / "a.csv").write_text("x\n")
    (report / REPORT_MARKER).write_text("jointlab report\na.csv\n")
    (report / "sub").mkdir()
    sentinel = report / "sub" / "mine.txt"
    sentinel.write_text("keep me")
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    return report, sentinel


@pytest.mark.parametrize(
    ("where", "out", "problem"),
    [
        ("report", ".", "current folder"),
        ("report/sub", "..", "current folder or contains it"),
        ("report/sub", "/", "root folder"),
        ("report", "", "is empty"),
    ],
)
def test_report_folders_that_are_refused(tree, monkeypatch, where, out, problem):
    report, sentinel = tree
    monkeypatch.chdir(report.parent / where)
    with pytest.raises(OutputPathError, match=problem):
        check_report_folder(out)
    assert sentinel.read_text() == "keep me"


def test_home_and_the_temp_folder_are_refused(tree, monkeypatch, tmp_path):
    report, sentinel = tree
    monkeypatch.chdir(tmp_path / "tmp")
    monkeypatch.setenv("HOME", str(report))
    with pytest.raises(OutputPathError, match="home folder"):
        check_report_folder(report)
    monkeypatch.setattr(tempfile, "tempdir", str(report / "sub"))
    monkeypatch.setenv("HOME", str(tmp_path / "elsewhere"))
    with pytest.raises(OutputPathError, match="temporary folder"):
        check_report_folder(report)
    assert sentinel.read_text() == "keep me"


def test_a_report_with_a_foreign_file_is_not_replaced(tree, tmp_path, monkeypatch):
    report, sentinel = tree
    monkeypatch.chdir(tmp_path / "tmp")
    with pytest.raises(OutputPathError, match="sub was not written by jointlab"):
        check_report_folder(report)
    # through a symlink: the target is checked, and the link is not replaced
    link = tmp_path / "link"
    link.symlink_to(report)
    with pytest.raises(OutputPathError, match="sub was not written by jointlab"):
        check_report_folder(link)
    assert link.is_symlink() and sentinel.read_text() == "keep me"


def test_a_clean_report_is_replaced_and_an_empty_folder_filled(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "r"
    for content in ("one", "two"):
        built = tmp_path / f".build-{content}"
        built.mkdir()
        (built / "t.csv").write_text(content)
        publish_report_folder(built, check_report_folder(out))
    assert (out / "t.csv").read_text() == "two"
    assert (out / REPORT_MARKER).read_text() == "jointlab report\nt.csv\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r"]  # nothing left behind

    empty = tmp_path / "empty"
    empty.mkdir()
    inode = empty.stat().st_ino
    built = tmp_path / ".build"
    built.mkdir()
    (built / "t.csv").write_text("x")
    publish_report_folder(built, check_report_folder(empty))
    assert empty.stat().st_ino == inode  # the user's folder itself is kept
    assert (empty / "t.csv").read_text() == "x"


def test_a_file_added_during_the_run_stops_the_replacement(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "r"
    out.mkdir()
    (out / REPORT_MARKER).write_text("jointlab report\n")
    checked = check_report_folder(out)
    (out / "notes.txt").write_text("keep me")
    built = tmp_path / ".build"
    built.mkdir()
    with pytest.raises(OutputPathError, match="notes.txt appeared"):
        publish_report_folder(built, checked)
    assert (out / "notes.txt").read_text() == "keep me"


def test_a_symlink_is_followed_not_replaced(tmp_path):
    target = tmp_path / "target.csv"
    target.write_text("old")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    atomic_write_text(link, "new")
    assert link.is_symlink() and target.read_text() == "new"


def test_a_fifo_is_written_in_place(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    got: list[str] = []
    reader = threading.Thread(target=lambda: got.append(fifo.read_text()))
    reader.start()
    atomic_write_text(fifo, "through the pipe")
    reader.join(timeout=10)
    assert got == ["through the pipe"]
    assert stat.S_ISFIFO(fifo.stat().st_mode)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["pipe"]


def test_a_device_node_is_written_in_place(tmp_path):
    node = tmp_path / "null"
    try:
        os.mknod(node, stat.S_IFCHR | 0o666, os.makedev(1, 3))  # like /dev/null
    except PermissionError:
        pytest.skip("making a device node needs root")
    atomic_write_text(node, "discarded")
    assert stat.S_ISCHR(node.stat().st_mode)


def test_a_folder_where_a_file_is_expected(tmp_path):
    with pytest.raises(IsADirectoryError, match="is a folder"):
        atomic_write_text(tmp_path, "x")


def test_a_figure_is_saved_in_the_format_its_suffix_names(tmp_path):
    save_figure(plt.figure(), tmp_path / "f.pdf")
    assert (tmp_path / "f.pdf").read_bytes().startswith(b"%PDF")
    save_figure(plt.figure(), tmp_path / "f.png")
    assert (tmp_path / "f.png").read_bytes().startswith(b"\x89PNG")
    with pytest.raises(ValueError, match="suffix must be one of .png, .pdf, .svg"):
        save_figure(plt.figure(), tmp_path / "f.jpg")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.pdf", "f.png"]


def test_a_hostile_marker_never_deletes_outside_the_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    outside = tmp_path / "outside.txt"
    outside.write_text("keep me")
    out = tmp_path / "r"
    out.mkdir()
    (out / "t.csv").write_text("old")
    (out / REPORT_MARKER).write_text("jointlab report\nt.csv\n../outside.txt\n")
    built = tmp_path / ".build"
    built.mkdir()
    (built / "t.csv").write_text("new")
    publish_report_folder(built, check_report_folder(out))
    assert (out / "t.csv").read_text() == "new"
    assert outside.read_text() == "keep me"


def test_only_a_build_folder_is_removed(tmp_path):
    mine = tmp_path / "notes"
    mine.mkdir()
    (mine / "keep.txt").write_text("keep me")
    link = tmp_path / f".link{BUILD_SUFFIX}"
    link.symlink_to(mine)
    for folder in (mine, link):
        with pytest.raises(ValueError, match="not a jointlab build folder"):
            remove_build_folder(folder)
    assert (mine / "keep.txt").read_text() == "keep me"
    built = make_build_folder(tmp_path / "r")
    assert built.parent == tmp_path and built.name.startswith(".r.")
    assert built.name.endswith(BUILD_SUFFIX)
    (built / "t.csv").write_text("x")
    remove_build_folder(built)
    assert not built.exists()


def test_publishing_refuses_a_symlinked_report_folder(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    report = tmp_path / "report"
    report.mkdir()
    (report / REPORT_MARKER).write_text("jointlab report\n")
    link = tmp_path / "link"
    link.symlink_to(report)
    built = make_build_folder(link)
    with pytest.raises(OutputPathError, match="not a symlink"):
        publish_report_folder(built, link)
    assert link.is_symlink() and (report / REPORT_MARKER).is_file()


def test_removing_a_report_folder_refuses_a_symlink_or_an_unmarked_folder(tmp_path):
    """remove_report_folder deletes only inside a marked, real folder: a symlink to a
    marked report and an unmarked folder keep every file (sentinels)."""
    from jointlab.files import REPORT_MARKER, remove_report_folder

    report = tmp_path / "report"
    report.mkdir()
    (report / "a.csv").write_text("x")
    (report / REPORT_MARKER).write_text("jointlab report\na.csv\n")
    link = tmp_path / "link"
    link.symlink_to(report)
    with pytest.raises(ValueError, match="not a jointlab report folder"):
        remove_report_folder(link)
    assert (report / "a.csv").exists()
    plain = tmp_path / "plain"
    plain.mkdir()
    (plain / "keep.txt").write_text("user")
    with pytest.raises(ValueError, match="not a jointlab report folder"):
        remove_report_folder(plain)
    assert (plain / "keep.txt").read_text() == "user"
    remove_report_folder(report)  # the marked folder itself: its listed files, then it
    assert not report.exists()
