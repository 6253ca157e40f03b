"""Tables and JSON without silent NaN: missing values are <NA> in tables, null in JSON."""

from __future__ import annotations

import math
import sys
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import pandas as pd


def nullable(frame: pd.DataFrame) -> pd.DataFrame:
    """Float columns as pandas' nullable Float64: a missing value shows as <NA>, never NaN."""
    return frame.astype({c: "Float64" for c in frame.columns if frame[c].dtype.kind == "f"})


def json_ready(value: Any) -> Any:
    """`value` with numpy scalars as Python ones and NaN, ±inf and <NA> as None,
    through nested mappings (keys as str), lists and tuples (as lists).  pandas is not
    imported for it: a <NA> exists only once something has imported pandas."""
    if isinstance(value, Mapping):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_ready(v) for v in value]
    if isinstance(value, bool | np.bool_):
        return bool(value)
    if isinstance(value, int | np.integer):
        return int(value)
    if isinstance(value, float | np.floating):
        return float(value) if math.isfinite(value) else None
    pandas = sys.modules.get("pandas")
    if pandas is not None and value is pandas.NA:
        return None
    return value
