"""Safe file output: nothing half-written, nothing of the user's replaced or deleted.

Three rules (STYLE.md, "Files and folders the user names"):

* A regular file is written to a temporary file beside it and renamed into place, so a
  reader never sees a partial file.
* A path that names a special file (a device, a FIFO, ``/dev/stdout``) is written in
  place; a symlink is followed and its target written, the link itself is never replaced.
* A report folder is replaced only if jointlab made it: it carries the marker file, which
  lists every file jointlab wrote there, and it holds nothing else.  jointlab refuses the
  current folder or one above it, the home folder, ``/``, and any folder that contains
  the temporary folder.
"""

from __future__ import annotations

import os
import shutil
import stat
import tempfile
import tomllib
from collections.abc import Callable
from pathlib import Path

from jointlab.errors import ConfigError, OutputPathError

REPORT_MARKER = ".jointlab-report"
"""File that marks a folder as a jointlab report; it lists the files jointlab wrote."""


def output_path(path: Path | str, *, argument: str = "path") -> Path:
    """Resolve a user's output file path once, at the boundary.

    Symlinks are followed (the target is what gets written).  Raises
    :class:`~jointlab.errors.OutputPathError` naming `argument` for an empty path, a
    folder, or a missing parent folder.
    """
    if str(path).strip() == "":
        raise OutputPathError(argument, str(path), "is empty")
    resolved = Path(path).expanduser().resolve()
    if resolved.is_dir():
        raise OutputPathError(argument, str(path), "is a folder, not a file")
    if not resolved.parent.is_dir():
        raise OutputPathError(argument, str(path), f"folder does not exist: {resolved.parent}")
    return resolved


def _is_special(path: Path) -> bool:
    try:
        mode = path.stat().st_mode
    except FileNotFoundError:
        return False
    return not stat.S_ISREG(mode) and not stat.S_ISDIR(mode)


def atomic_write(path: Path | str, write: Callable[[Path], None]) -> None:
    """Write a file through `write(target)` so that no partial file is ever left behind.

    `write` is called with the path to write: a temporary file beside the target, which
    is then renamed over it, or, for a special file (device, FIFO), the target itself.
    A symlink is followed.  On any exception, including KeyboardInterrupt and the
    SIGTERM the CLI turns into one, the temporary file is removed.
    """
    target = Path(path).resolve()
    if target.is_dir():
        raise IsADirectoryError(f"is a folder, not a file: {path}")
    if _is_special(target):
        write(target)
        return
    if not target.parent.is_dir():
        raise FileNotFoundError(f"folder does not exist: {target.parent}")
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=target.parent)
    os.close(fd)
    try:
        write(Path(tmp))
        default_mode(tmp)
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def atomic_write_text(path: Path | str, text: str) -> None:
    """Write `text` (UTF-8) to `path`; see :func:`atomic_write`."""
    if not isinstance(text, str):
        raise TypeError(f"text must be str, got {type(text).__name__}")

    def write(target: Path) -> None:
        with open(target, "w", encoding="utf-8", newline="") as handle:
            handle.write(text)

    atomic_write(path, write)


def default_mode(path: Path | str) -> None:
    """Give a file made by mkstemp (private, 0600) the mode open() would give it."""
    mask = os.umask(0)
    os.umask(mask)
    os.chmod(path, 0o666 & ~mask)


def _contains(folder: Path, other: Path) -> bool:
    return other == folder or folder in other.parents


def check_report_folder(out: Path | str, *, argument: str = "--out") -> Path:
    """Resolve a report folder and check that jointlab may write it, before any work.

    Returns the resolved path.  A folder that does not exist yet, or exists and is empty,
    may be written.  An existing folder may be replaced only if it carries
    :data:`REPORT_MARKER` and holds only the files that the marker lists.  Raises
    :class:`~jointlab.errors.OutputPathError` naming `argument`, and the file that makes
    the folder foreign, otherwise.
    """
    if str(out).strip() == "":
        raise OutputPathError(argument, str(out), "is empty")
    resolved = Path(out).expanduser().resolve()
    _check_location(resolved, str(out), argument)
    if resolved.exists() and not resolved.is_dir():
        raise OutputPathError(argument, str(out), "is a file, not a folder")
    if not resolved.parent.is_dir():
        raise OutputPathError(argument, str(out), f"folder does not exist: {resolved.parent}")
    if not os.access(resolved.parent, os.W_OK):
        raise OutputPathError(argument, str(out), f"cannot write in {resolved.parent}")
    if resolved.is_dir():
        foreign = _foreign_file(resolved)
        if foreign is not None:
            raise OutputPathError(
                argument,
                str(out),
                f"is not a jointlab report folder ({foreign} was not written by jointlab); "
                "choose another folder",
            )
    return resolved


def _check_location(resolved: Path, given: str, argument: str) -> None:
    """Refuse a report folder at ``/``, the home folder, the current folder or one above
    it, or one that contains the temporary folder (`resolved`: the resolved path)."""
    forbidden = {
        Path("/"): "is the root folder",
        Path.home().resolve(): "is the home folder",
    }
    if resolved in forbidden:
        raise OutputPathError(argument, given, forbidden[resolved])
    if _contains(resolved, Path.cwd().resolve()):
        raise OutputPathError(argument, given, "is the current folder or contains it")
    if _contains(resolved, Path(tempfile.gettempdir()).resolve()):
        raise OutputPathError(argument, given, "contains the temporary folder")


def _manifest(folder: Path) -> set[str] | None:
    marker = folder / REPORT_MARKER
    if not marker.is_file() or marker.is_symlink():
        return None
    lines = marker.read_text("utf-8", errors="replace").splitlines()
    if not lines or lines[0] != "jointlab report":
        return None
    return set(lines[1:])


def _foreign_file(folder: Path) -> str | None:
    """The first entry of `folder` that jointlab did not write, or None."""
    entries = sorted(p.name for p in folder.iterdir())
    if not entries:
        return None
    manifest = _manifest(folder)
    if manifest is None:
        return entries[0] if REPORT_MARKER not in entries else REPORT_MARKER
    for name in entries:
        path = folder / name
        if name == REPORT_MARKER:
            continue
        if name not in manifest or path.is_symlink() or not path.is_file():
            return name
    return None


def publish_report_folder(built: Path, out: Path) -> None:
    """Move a complete report from the temporary folder `built` into place at `out`.

    `out` must have passed :func:`check_report_folder` (a resolved path); it is checked
    again here, where it is replaced: not a symlink, not a protected location, and no
    file added meanwhile, so nothing of the user's is lost.  The marker, listing every
    file, is written last into `built`.  An old report is moved aside and only its listed
    files are removed.
    """
    if out.is_symlink() or out != out.resolve():
        raise OutputPathError("--out", str(out), "must be the resolved folder, not a symlink")
    _check_location(out, str(out), "--out")
    if built.is_symlink() or not built.is_dir():
        raise ValueError(f"not a folder a report was built in: {built}")
    names = sorted(p.name for p in built.iterdir() if p.name != REPORT_MARKER)
    (built / REPORT_MARKER).write_text("\n".join(["jointlab report", *names]) + "\n", "utf-8")
    if not out.exists():
        os.replace(built, out)
        return
    if not any(out.iterdir()):  # the user's empty folder: fill it, keep the folder
        for path in sorted(built.iterdir(), key=lambda p: p.name == REPORT_MARKER):
            if (out / path.name).exists() or (out / path.name).is_symlink():
                raise OutputPathError(
                    "--out", str(out), f"{path.name} appeared in it during the run"
                )
            os.replace(path, out / path.name)
        built.rmdir()
        return
    foreign = _foreign_file(out)
    if foreign is not None:
        raise OutputPathError("--out", str(out), f"{foreign} appeared in it during the run")
    old = Path(tempfile.mkdtemp(prefix=f".{out.name}.old.", dir=out.parent))
    os.replace(out, old / "report")
    os.replace(built, out)
    remove_report_folder(old / "report")
    old.rmdir()


def remove_report_folder(folder: Path) -> None:
    """Delete a folder jointlab made: only the files its marker lists, then the folder.

    Refuses a symlink and a folder without jointlab's marker (nothing is deleted)."""
    manifest = None if folder.is_symlink() else _manifest(folder)
    if manifest is None:
        raise ValueError(f"not a jointlab report folder, not removed: {folder}")
    for name in (*manifest, REPORT_MARKER):
        path = folder / name
        # only plain names of regular files directly in the folder: a marker that lists
        # "../x" or a sub-folder never makes jointlab delete outside its own files
        if Path(name).name != name or name in ("", ".", ".."):
            continue
        if path.is_file() and not path.is_symlink():
            path.unlink()
    folder.rmdir()  # fails, and keeps the folder, if anything else is in it


BUILD_SUFFIX = ".jointlab-build"
"""Name suffix of the temporary folders a report is built in (:func:`make_build_folder`)."""


def make_build_folder(out: Path) -> Path:
    """A new, private temporary folder beside the report folder `out` to build it in:
    ``.{out.name}.XXXXXXXX.jointlab-build``."""
    return Path(tempfile.mkdtemp(prefix=f".{out.name}.", suffix=BUILD_SUFFIX, dir=out.parent))


def remove_build_folder(folder: Path) -> None:
    """Delete a build folder that :func:`make_build_folder` made (on failure).

    Refuses anything else: a path that is a symlink, not a folder, or not named as
    :func:`make_build_folder` names its folders.
    """
    name = folder.name
    if (
        folder.is_symlink()
        or not folder.is_dir()
        or not (name.startswith(".") and name.endswith(BUILD_SUFFIX))
    ):
        raise ValueError(f"not a jointlab build folder, not removed: {folder}")
    shutil.rmtree(folder, ignore_errors=True)


def read_toml(path: Path | str) -> dict:
    """The table of a TOML file (UTF-8, a leading BOM dropped), for the robot, design and
    co-design files.

    Raises
    ------
    ConfigError
        Naming the file: unreadable, not UTF-8 (with the byte and its line), or not TOML.
    """
    name = str(path)
    try:
        raw = Path(path).read_bytes()
    except OSError as error:
        raise ConfigError(name, None, f"cannot read file: {error.strerror}") from None
    try:
        text = raw.decode("utf-8-sig")  # a leading BOM is dropped, as for the CSVs
    except UnicodeDecodeError as error:
        line = raw[: error.start].count(b"\n") + 1
        raise ConfigError(
            name,
            None,
            f"not UTF-8 text: byte 0x{raw[error.start]:02x} on line {line} "
            "(save the file as UTF-8)",
        ) from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        raise ConfigError(name, None, f"not valid TOML: {error}") from None
