"""Checks shared by the parameter dataclasses: clear ``ValueError``s that name the field."""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from typing import Any, TypeVar

__all__ = ["require_numbers", "resolve_preset"]

T = TypeVar("T")


def require_numbers(owner: str, obj: Any, names: Iterable[str], *, strict: bool = True) -> None:
    """Raise ValueError unless each named attribute is finite and > 0 (``strict``) or ≥ 0."""
    for name in names:
        value = getattr(obj, name)
        ok = isinstance(value, int | float) and math.isfinite(value)
        if not ok or (value <= 0.0 if strict else value < 0.0):
            bound = "> 0" if strict else ">= 0"
            raise ValueError(f"{owner}.{name} must be a finite number {bound}, got {value!r}")


def resolve_preset(parameter: str, value: str | T, presets: Mapping[str, T], cls: type) -> T:
    """The preset named ``value``, or ``value`` itself if it is a ``cls``; otherwise ValueError."""
    if isinstance(value, cls):
        return value  # type: ignore[return-value]
    if isinstance(value, str) and value in presets:
        return presets[value]
    raise ValueError(
        f"{parameter} must be one of {sorted(presets)} or a {cls.__name__}, got {value!r}"
    )
