"""The one way a command writes its results: files into --out, one JSON object, or text.

Every JSON goes through :func:`to_json`, so NaN and ±inf are ``null`` (never ``NaN``) and
anything else not representable fails loudly (``allow_nan=False``). An ``OSError`` on a
path the user named becomes an :class:`OutputPathError` that names the option.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
from collections.abc import Callable, Iterator, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from jointlab.errors import JointlabError
from jointlab.files import atomic_write_text
from jointlab.plotting import save_figure
from jointlab.tables import json_ready

if TYPE_CHECKING:
    import pandas as pd

Text = str | Callable[[], str]
Figure = Any  # a matplotlib Figure, drawn only when a file is asked for


class OutputPathError(JointlabError, ValueError):
    """A path the user named cannot be written; the message names the option."""


def to_json(payload: Any, indent: int | None = 2) -> str:
    """`payload` as JSON text: numpy as Python, NaN/±inf/<NA> as null, NaN never written."""
    return json.dumps(json_ready(payload), indent=indent, allow_nan=False)


def print_json(payload: Any) -> None:
    """Print `payload` as one JSON object on stdout."""
    print(to_json(payload))


def records(frame: pd.DataFrame) -> list[dict[str, Any]]:
    """A table as a list of JSON-ready row objects (missing values as None)."""
    return json_ready(frame.to_dict("records"))


def option_name(dest: str) -> str:
    """The option of an argparse destination: save_trajectory → --save-trajectory."""
    return "--" + dest.replace("_", "-")


def describe(option: str, path: Path | str, error: OSError) -> str:
    """One line naming the option, its value and what went wrong."""
    reason = error.strerror or str(error)
    if error.filename is not None and Path(error.filename) != Path(path):
        reason += f": {error.filename}"
    return f"{option} {path}: {reason}"


@contextlib.contextmanager
def writing(option: str, path: Path | str) -> Iterator[None]:
    """Turn an OSError while writing `path` (given as `option`) into an OutputPathError."""
    try:
        yield
    except JointlabError:
        raise
    except OSError as error:
        raise OutputPathError(describe(option, path, error)) from error


def path_error(args: argparse.Namespace, error: OSError) -> str | None:
    """The one-line message of an OSError on a path the user gave, or None if it is not one.

    The error's file is matched to a path option: the path itself or a file under it
    first, then a temporary file beside it (atomic writes make one in the same folder).
    """
    names = [Path(n) for n in (error.filename, error.filename2) if n is not None]
    given = [(dest, v) for dest, v in vars(args).items() if isinstance(v, Path)]
    for near in (False, True):
        for dest, value in given:
            for target in names:
                if near:
                    hit = target == value.parent or target.parent == value.parent
                else:
                    hit = target == value or value in target.parents
                if hit:
                    return describe(option_name(dest), value, error)
    return None


def emit(
    args: argparse.Namespace,
    payload: Any,
    text: Text,
    *,
    files: Mapping[str, pd.DataFrame | str] | None = None,
    figures: Mapping[str, Callable[[], Figure]] | None = None,
    to_paths: Mapping[str, Callable[[], pd.DataFrame | Figure]] | None = None,
) -> None:
    """Write what was asked for, then print the JSON object (--json) or the text.

    Everything is computed (tables as CSV, figures drawn, the JSON serialised) before the
    first file is written, so a failure leaves no partial output.

    Parameters
    ----------
    args : Namespace
        The parsed command line; ``args.out`` (if any) is the folder of `files` and
        `figures`, ``args.json`` chooses JSON over text.
    payload : object
        The JSON object of ``--json``.
    text : str or callable
        The readable output (or a function returning it).
    files : mapping, optional
        File name in --out → table (written as CSV) or text (written as is).
    figures : mapping, optional
        File name in --out → function drawing the figure.
    to_paths : mapping, optional
        Destination of a file option (``"save_trajectory"``, ``"plot"``) → function making
        its table (written as CSV) or figure; called only where that option is given.
    """
    out: Path | None = getattr(args, "out", None)
    # target path → (option, its value, content): all made before the first write
    texts: dict[Path, tuple[str, Path, str]] = {}
    drawn: dict[Path, tuple[str, Path, Figure]] = {}
    if out is not None:
        for name, content in (files or {}).items():
            texts[out / name] = ("--out", out, _as_text(content))
        for name, draw in (figures or {}).items():
            drawn[out / name] = ("--out", out, draw())
    for dest, make in (to_paths or {}).items():
        target = getattr(args, dest, None)
        if target is None:
            continue
        made = make()
        if _is_table(made):
            texts[target] = (option_name(dest), target, _as_text(made))
        else:
            drawn[target] = (option_name(dest), target, made)
    printed = to_json(payload) if args.json else (text() if callable(text) else text)
    if out is not None and (texts or drawn):
        with writing("--out", out):
            out.mkdir(parents=True, exist_ok=True)
    for target, (option, value, content_text) in texts.items():
        with writing(option, value):
            atomic_write_text(target, content_text)
    for target, (option, value, figure) in drawn.items():
        with writing(option, value):
            save_figure(figure, target)
    print(printed)


def _is_table(content: object) -> bool:
    """A DataFrame (pandas is imported only once something has made one)."""
    pandas = sys.modules.get("pandas")
    return pandas is not None and isinstance(content, pandas.DataFrame)


def _as_text(content: pd.DataFrame | str) -> str:
    if isinstance(content, str):
        return content
    return str(content.to_csv(index=False))
