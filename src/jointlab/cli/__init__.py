"""Command-line interface: a thin command table over the library (no physics here).

Each command is a module with ``add_parser(subparsers)`` (its options beside its
handler) and ``run(args) -> int``; shared options live in :mod:`jointlab.cli.options`
and the one way to write and print results in :mod:`jointlab.cli.output`. A new
command is a new module added to :data:`COMMANDS`.

Exit codes: 0 ok, 1 a run diverged or no candidate is feasible, 2 bad input (a message
naming the argument, file, row or column), 130 interrupted (Ctrl-C), 143 terminated
(SIGTERM). Both interruptions unwind through the same cleanup (temporary files of
atomic writes, the report's build folder) and print one line, no traceback.
"""

from __future__ import annotations

import argparse
import os
import signal
import sys
import threading
from collections.abc import Sequence

from jointlab.cli import (
    bandwidth,
    catalog,
    codesign,
    compare,
    design,
    export,
    map,
    reproduce,
    robustness,
    select,
    simulate,
    tune,
)
from jointlab.cli.output import path_error
from jointlab.errors import JointlabError
from jointlab.sim.budget import work_budget

#: The command modules, in the order ``jointlab --help`` lists them.
COMMANDS = (
    simulate,
    compare,
    select,
    tune,
    bandwidth,
    map,
    codesign,
    design,
    robustness,
    reproduce,
    catalog,
    export,
)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``jointlab`` command."""
    parser = argparse.ArgumentParser(
        prog="jointlab",
        description="Design, size and control robot joints (DD, QDD, SEA, QDD+SEA).",
    )
    subparsers = parser.add_subparsers(dest="command", required=True)
    for command in COMMANDS:
        command.add_parser(subparsers)
    return parser


class Terminated(BaseException):
    """SIGTERM, raised in the main thread so that cleanup runs as on Ctrl-C."""


def _terminate(signum: int, frame: object) -> None:
    signal.signal(signal.SIGTERM, signal.SIG_IGN)  # a second SIGTERM must not cut the cleanup
    raise Terminated


def _fail(message: object) -> int:
    print(f"jointlab: error: {message}", file=sys.stderr)
    return 2


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``jointlab`` console script."""
    args = build_parser().parse_args(argv)
    main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGTERM, _terminate) if main_thread else None
    try:
        with work_budget(getattr(args, "max_steps", None)):
            return args.handler(args)
    except KeyboardInterrupt:
        print("jointlab: interrupted", file=sys.stderr)
        return 130
    except Terminated:
        print("jointlab: terminated", file=sys.stderr)
        return 128 + signal.SIGTERM
    except (JointlabError, ValueError) as error:
        if os.environ.get("JOINTLAB_DEBUG"):
            raise
        return _fail(error)
    except BrokenPipeError:
        # the reader went away (`jointlab ... | head`): stop quietly, as a Unix tool does
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.stdout.fileno())  # no second error when Python flushes stdout
        return 128 + signal.SIGPIPE
    except OSError as error:
        # a path the user gave (permission denied, a folder where a file is expected, ...)
        message = path_error(args, error)
        if os.environ.get("JOINTLAB_DEBUG") or (
            message is None and not isinstance(error, FileNotFoundError | FileExistsError)
        ):
            raise
        return _fail(message or error)
    finally:
        if main_thread:
            signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    raise SystemExit(main())
