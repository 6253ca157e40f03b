"""Batching: the distinct objects of a batch, read once (the models' and the core's
``pack``)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np


def distinct(objects: Sequence[Any]) -> tuple[list[Any], np.ndarray]:
    """The distinct objects of `objects` by identity, in order of first appearance, and
    the index of each item among them, shape (len(objects),).

    Parts are read once per distinct object: a sweep shares its controllers, motors and
    gearheads among many candidates, and the leg screen packs one chain per sample of
    its squat.  The caller holds `objects`, so ids stay unique.
    """
    seen: dict[int, int] = {}
    unique: list[Any] = []
    codes = []
    for obj in objects:
        code = seen.get(id(obj))
        if code is None:
            code = seen[id(obj)] = len(unique)
            unique.append(obj)
        codes.append(code)
    return unique, np.array(codes, dtype=np.intp)
