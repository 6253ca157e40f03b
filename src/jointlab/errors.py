"""Exception hierarchy of jointlab (each subclasses a builtin)."""

from __future__ import annotations


class JointlabError(Exception):
    """Base class of every error jointlab raises on purpose."""


class SchedulerError(JointlabError, ConnectionError):
    """The Dask scheduler named by the user cannot be reached (or Dask is missing)."""


class _FileCellError(JointlabError, ValueError):
    """A data file is malformed; the message names file, row and column."""

    def __init__(self, path: str, row: int | None, column: str | None, problem: str) -> None:
        self.path = path
        self.row = row
        self.column = column
        self.problem = problem
        where = str(path)
        if row is not None:
            where += f", row {row}"
        if column is not None:
            where += f", column '{column}'"
        super().__init__(f"{where}: {problem}")


class CatalogError(_FileCellError):
    """A catalogue file is malformed; the message names file, row and column."""


class TaskError(_FileCellError):
    """A task (trajectory or torque profile, e.g. a CSV file) is malformed; the message
    names the file, row and column."""


class UnknownComponentError(JointlabError, KeyError):
    """A component id is not in the catalogue; the message lists the valid ids."""

    def __str__(self) -> str:  # KeyError quotes its argument; keep the message readable
        return str(self.args[0])


class InfeasibleDesignError(JointlabError, ValueError):
    """A design breaks a limit that the caller asked to enforce."""


class BudgetError(JointlabError, ValueError):
    """A run or a table would exceed a stated work or memory budget; names the parameter."""


class ConfigError(JointlabError, ValueError):
    """A configuration file is malformed; the message names the file and the key."""

    def __init__(self, path: str, key: str | None, problem: str) -> None:
        self.path = path
        self.key = key
        self.problem = problem
        where = str(path) if key is None else f"{path}, key '{key}'"
        super().__init__(f"{where}: {problem}")


class OutputPathError(JointlabError, ValueError):
    """An output path the user named cannot or must not be written; names the argument."""

    def __init__(self, argument: str, value: str, problem: str) -> None:
        self.argument = argument
        self.value = value
        self.problem = problem
        super().__init__(f"{argument} {value!r}: {problem}")


class ParameterError(JointlabError, ValueError):
    """A constructor or function argument is out of range or of the wrong kind.

    The message names the field (``Motor.mass``, ``alpha``), the value given and what it
    must be, e.g. ``Motor.mass must be a finite number >= 0, got -1``.
    """

    def __init__(self, field: str, value: object, problem: str) -> None:
        self.field = field
        self.value = value
        self.problem = problem
        super().__init__(f"{field} {problem}, got {value!r}")
