"""Argument checks shared by the constructors: each names the field and the value.

Every check raises :class:`jointlab.errors.ParameterError` (a ``ValueError``) and returns
nothing; the value is never converted, so a valid input is kept exactly as given.
A number is a real (``int``, ``float``, NumPy scalar), never a ``bool`` or a string.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable
from typing import Any

import numpy as np

from jointlab.errors import ParameterError


def is_number(value: Any) -> bool:
    """True for a real number that is not a bool (``int``, ``float``, NumPy scalars)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def finite(field: str, value: Any) -> None:
    """`value` must be a finite real number."""
    if not (is_number(value) and math.isfinite(value)):
        raise ParameterError(field, value, "must be a finite number")


def positive(field: str, value: Any) -> None:
    """`value` must be a finite number > 0."""
    if not (is_number(value) and math.isfinite(value) and value > 0):
        raise ParameterError(field, value, "must be a finite number > 0")


def non_negative(field: str, value: Any) -> None:
    """`value` must be a finite number >= 0."""
    if not (is_number(value) and math.isfinite(value) and value >= 0):
        raise ParameterError(field, value, "must be a finite number >= 0")


def at_least(field: str, value: Any, minimum: float, why: str = "") -> None:
    """`value` must be a finite number >= `minimum`."""
    if not (is_number(value) and math.isfinite(value) and value >= minimum):
        raise ParameterError(field, value, f"must be a finite number >= {minimum:g}{why}")


def above(field: str, value: Any, minimum: float, why: str = "") -> None:
    """`value` must be a finite number > `minimum` (strictly)."""
    if not (is_number(value) and math.isfinite(value) and value > minimum):
        raise ParameterError(field, value, f"must be a finite number > {minimum:g}{why}")


def in_interval(field: str, value: Any, low: float, high: float, text: str) -> None:
    """`value` must be a finite number with low < value <= high; `text` shows the interval."""
    if not (is_number(value) and math.isfinite(value) and low < value <= high):
        raise ParameterError(field, value, f"must be a finite number in {text}")


def derived(field: str, value: Any, quantity: float, formula: str) -> None:
    """A quantity derived from `value` (e.g. ω = 2π f) must be finite, not overflow."""
    if not math.isfinite(quantity):
        raise ParameterError(field, value, f"is too large: {formula} is not finite")


def optional(check, field: str, value: Any, *args: Any) -> None:
    """Apply `check` unless `value` is None."""
    if value is not None:
        check(field, value, *args)


def choice(field: str, value: Any, choices: Iterable[str]) -> None:
    """`value` must be one of `choices` (a ``Literal`` alias's ``typing.get_args``)."""
    options = tuple(choices)
    if not (isinstance(value, str) and value in options):
        raise ParameterError(field, value, f"must be one of {', '.join(options)}")


def flag(field: str, value: Any) -> None:
    """`value` must be a bool (NumPy's included)."""
    if not isinstance(value, bool | np.bool_):
        raise ParameterError(field, value, "must be True or False")


def text(field: str, value: Any) -> None:
    """`value` must be a string."""
    if not isinstance(value, str):
        raise ParameterError(field, value, "must be a string")
