"""Math namespaces for code written once for scalars and for arrays.

The task's formulas (``berth``, ``governor``, ``metrics``, ``rewards``, the env's observation) take
an ``ops`` argument: :data:`SCALAR` evaluates them on Python floats (the single env, where NumPy's
per-call overhead would dominate), :data:`ARRAY` on NumPy arrays (the batched env). The dynamics
take the plain ``math`` / ``numpy`` / ``casadi`` modules, which provide ``sin``, ``cos``, ``sqrt``.

The frame helpers (:func:`to_body`, :func:`to_earth`, :func:`wrap_angle`) are plain arithmetic and
serve all of these alike.
"""

from __future__ import annotations

import math
import operator
from types import SimpleNamespace
from typing import Any

import numpy as np

__all__ = [
    "ARRAY",
    "SCALAR",
    "arithmetic_max",
    "arithmetic_min",
    "horner",
    "smooth_max",
    "to_body",
    "to_earth",
    "wrap_angle",
]

_TWO_PI = 2.0 * math.pi


def to_body(c: Any, s: Any, north: Any, east: Any) -> tuple[Any, Any]:
    """R(ψ)ᵀ [north, east]: an earth-frame vector in the body frame [forward, starboard].

    ``c, s`` are cos ψ and sin ψ, formed once by the caller for all its rotations.
    """
    return c * north + s * east, -s * north + c * east


def to_earth(c: Any, s: Any, forward: Any, starboard: Any) -> tuple[Any, Any]:
    """R(ψ) [forward, starboard]: a body-frame vector in the earth frame [north, east]."""
    return c * forward - s * starboard, s * forward + c * starboard


def wrap_angle(angle: Any) -> Any:
    """Wrap an angle (float, array or CasADi symbol) to [-π, π) [rad], up to rounding at the ends.

    Whole turns are subtracted (floor) rather than taken with ``%``: NumPy's floored modulo is
    four times slower, and floats and arrays take the same operations, so they round alike.
    """
    turns = (angle + math.pi) / _TWO_PI
    if isinstance(turns, float) or not isinstance(turns, np.ndarray | np.generic):
        whole = math.floor(turns)  # a float, or a CasADi symbol (its own __floor__)
    else:
        whole = np.floor(turns)
    return angle - _TWO_PI * whole


def arithmetic_min(a: Any, b: Any) -> Any:
    """min(a, b) as ½ (a + b − |a − b|), for floats, arrays and CasADi symbols alike.

    The dynamics' namespaces (math, NumPy, CasADi) share no ``where`` or ``fmin``, but all take
    the built-in ``abs`` (NumPy's vectorised, CasADi's fabs; exact).
    """
    return 0.5 * (a + b - abs(a - b))


def arithmetic_max(a: Any, b: Any) -> Any:
    """max(a, b) as ½ (a + b + |a − b|) (see :func:`arithmetic_min`)."""
    return 0.5 * (a + b + abs(a - b))


def smooth_max(a: Any, b: Any, epsilon: float, sqrt: Any = math.sqrt) -> Any:
    """max(a, b) smoothed over ε: ½ (a + b + √((a − b)² + ε²)) ≥ max(a, b), within ε/2 of it.

    The smooth twin of :func:`arithmetic_max` for an NLP, whose Newton steps need a second
    derivative; ``sqrt`` of the namespace (``casadi.sqrt`` on symbols).
    """
    gap = a - b
    return 0.5 * (a + b + sqrt(gap * gap + epsilon * epsilon))


def horner(x: Any, coefficients: tuple[Any, ...]) -> Any:
    """c₀ + c₁ x + c₂ x² + … by Horner's rule (floats, arrays or symbols; the c may be symbols)."""
    *rest, last = coefficients
    value = last
    for c in reversed(rest):
        value = c + x * value
    return value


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


def _interp_scalar(x: float, xp: Any, fp: Any) -> float:
    return float(np.interp(x, xp, fp))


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
    logical_and=operator.and_,
    logical_or=operator.or_,
    degrees=math.degrees,
    wrap_angle=wrap_angle,
    interp=_interp_scalar,
    dynamics=math,
)
"""Python floats: ``where`` and ``clip`` as conditionals; ``index`` truncates a number ≥ 0; the
logical operations on bools (``&``, ``|``); ``interp`` piecewise-linear in a table (NumPy's, as a
float); ``dynamics``: the module the dynamics take."""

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
    logical_and=np.logical_and,
    logical_or=np.logical_or,
    degrees=np.degrees,
    wrap_angle=wrap_angle,
    interp=np.interp,
    dynamics=np,
)
"""NumPy arrays, element-wise."""
