"""Math namespaces for code written once for scalars and for arrays.

The task's formulas (``berth``, ``governor``, ``metrics``, ``rewards``, the env's observation) take
an ``ops`` argument: :data:`SCALAR` evaluates them on Python floats (the single env, where NumPy's
per-call overhead would dominate), :data:`ARRAY` on NumPy arrays (the batched env). The dynamics
take the plain ``math`` / ``numpy`` / ``casadi`` modules, which provide ``sin``, ``cos``, ``sqrt``.
"""

from __future__ import annotations

import math
import operator
from types import SimpleNamespace
from typing import Any

import numpy as np

__all__ = ["ARRAY", "SCALAR"]


def _where(condition: Any, a: Any, b: Any) -> Any:
    return a if condition else b


def _clip(x: float, low: float, high: float) -> float:
    return low if x < low else (high if x > high else x)


# √(a² + b²) in both namespaces, rather than hypot: NumPy's hypot is several times slower than
# the three operations, and the scalar and the array form must round alike. The overflow guard
# of hypot is not needed at the magnitudes of a port (metres, metres per second).
def _norm_scalar(a: float, b: float) -> float:
    return math.sqrt(a * a + b * b)


def _norm_array(a: Any, b: Any) -> Any:
    return np.sqrt(a * a + b * b)


def _index_array(a: Any) -> Any:
    return a.astype(np.intp)


def _clip_array(a: Any, low: Any, high: Any) -> Any:
    # np.clip's result (NaN included) without its per-call overhead.
    return np.minimum(np.maximum(a, low), high)


SCALAR = SimpleNamespace(
    sin=math.sin,
    cos=math.cos,
    sqrt=math.sqrt,
    atan2=math.atan2,
    hypot=_norm_scalar,
    index=int,
    minimum=min,
    maximum=max,
    where=_where,
    clip=_clip,
    abs=abs,
    logical_not=operator.not_,
    degrees=math.degrees,
)
"""Python floats: ``where`` and ``clip`` as conditionals; ``index`` truncates a number ≥ 0."""

ARRAY = SimpleNamespace(
    sin=np.sin,
    cos=np.cos,
    sqrt=np.sqrt,
    atan2=np.arctan2,
    hypot=_norm_array,
    index=_index_array,
    minimum=np.minimum,
    maximum=np.maximum,
    where=np.where,
    clip=_clip_array,
    abs=np.abs,
    logical_not=np.logical_not,
    degrees=np.degrees,
)
"""NumPy arrays, element-wise."""
