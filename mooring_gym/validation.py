"""Checks shared by the options and their dataclasses: clear ``ValueError``s that name the option.

Every option of the env takes its dataclass, a preset name where there are presets, or a mapping
of the dataclass's fields (what YAML, JSON, rl-zoo and ``EnvSpec.from_json`` pass). Numbers are
real and finite (NumPy scalars included; bools, strings and complex numbers are refused) and lie
in the physical range each field documents.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import typing
from collections.abc import Iterable, Mapping
from typing import Any, TypeVar

import numpy as np

__all__ = [
    "as_count",
    "as_flag",
    "as_number",
    "as_pair",
    "require_choice",
    "require_numbers",
    "require_range",
    "require_text",
    "resolve_option",
    "resolve_preset",
]

T = TypeVar("T")


def as_number(name: str, value: Any) -> float:
    """``value`` as a float if it is a finite real number (not a bool); else ValueError."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ValueError(
            f"{name} must be a finite real number, got {value!r} ({type(value).__name__})"
        )
    try:
        number = float(value)
    except OverflowError:  # an int beyond the floats
        raise ValueError(f"{name} must be a finite real number, got {value:.3e}") from None
    if not math.isfinite(number):
        raise ValueError(f"{name} must be a finite real number, got {value!r}")
    return number


def as_flag(name: str, value: Any) -> bool:
    """``value`` as a bool if it is one (NumPy's included); else ValueError.

    Not truthiness: ``"no"`` and ``2.5`` are refused rather than read as True.
    """
    if not isinstance(value, bool | np.bool_):
        raise ValueError(f"{name} must be True or False, got {value!r} ({type(value).__name__})")
    return bool(value)


def as_count(name: str, value: Any, low: int, high: int) -> int:
    """``value`` as an int if it is a whole number (NumPy's included, not a bool) in [low, high]."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Integral):
        raise ValueError(
            f"{name} must be an integer in [{low}, {high}], got {value!r} ({type(value).__name__})"
        )
    count = int(value)
    if not low <= count <= high:
        raise ValueError(f"{name} must be an integer in [{low}, {high}], got {count}")
    return count


def require_choice(owner: str, obj: Any, name: str, choices: Iterable[str]) -> None:
    """The named field must be one of the strings ``choices``; else ValueError listing them."""
    value, accepted = getattr(obj, name), list(choices)
    if not isinstance(value, str) or value not in accepted:
        raise ValueError(f"{owner}.{name} must be one of {accepted}, got {value!r}")


def as_pair(name: str, value: Any, unit: str) -> tuple[float, float]:
    """A (north, east) pair of finite numbers from any sequence of two; else ValueError."""
    if isinstance(value, str | bytes | Mapping) or not isinstance(value, Iterable):
        raise ValueError(f"{name} must be a (north, east) pair in {unit}, got {value!r}")
    items = list(value)
    if len(items) != 2:
        raise ValueError(f"{name} must be a (north, east) pair in {unit}, got {value!r}")
    return as_number(f"{name}[0]", items[0]), as_number(f"{name}[1]", items[1])


def require_numbers(owner: str, obj: Any, names: Iterable[str], *, strict: bool = True) -> None:
    """Each named field becomes a float, finite and > 0 (``strict``) or ≥ 0; else ValueError."""
    for name in names:
        number = as_number(f"{owner}.{name}", getattr(obj, name))
        if number <= 0.0 if strict else number < 0.0:
            bound = "> 0" if strict else ">= 0"
            raise ValueError(f"{owner}.{name} must be a finite number {bound}, got {number!r}")
        object.__setattr__(obj, name, number)


def require_range(owner: str, obj: Any, ranges: Mapping[str, tuple[float, float]]) -> None:
    """Each named field becomes a float within its closed [low, high] range; else ValueError."""
    for name, (low, high) in ranges.items():
        number = as_number(f"{owner}.{name}", getattr(obj, name))
        if not low <= number <= high:
            raise ValueError(f"{owner}.{name} must lie in [{low:g}, {high:g}], got {number!r}")
        object.__setattr__(obj, name, number)


def require_text(owner: str, obj: Any, name: str) -> None:
    """The named field must be a string."""
    if not isinstance(getattr(obj, name), str):
        raise ValueError(f"{owner}.{name} must be a string, got {getattr(obj, name)!r}")


def resolve_option(
    parameter: str, value: Any, cls: type[T], presets: Mapping[str, T] | None = None
) -> T:
    """``value`` as a ``cls``: itself, the preset it names, or ``cls`` built from a mapping.

    A mapping must name fields of ``cls`` (unknown keys and missing required ones are listed)
    and passes the same validation as the dataclass; nested dataclass fields take mappings too.
    Anything else raises ValueError naming ``parameter`` and what it accepts.
    """
    if isinstance(value, cls):
        return value
    if presets is not None and isinstance(value, str) and value in presets:
        return presets[value]
    if isinstance(value, Mapping):
        return _from_mapping(parameter, value, cls)
    names = f"one of {sorted(presets)}, " if presets else ""
    raise ValueError(
        f"{parameter} must be {names}a {cls.__name__} or a mapping of its fields "
        f"{_field_names(cls)}, got {value!r}"
    )


def resolve_preset(parameter: str, value: str | T, presets: Mapping[str, T], cls: type[T]) -> T:
    """The preset named ``value``, ``value`` itself if a ``cls``, or ``cls`` from a mapping."""
    return resolve_option(parameter, value, cls, presets)


def _field_names(cls: type) -> list[str]:
    return [f.name for f in dataclasses.fields(cls) if f.init]


def _from_mapping(parameter: str, mapping: Mapping[Any, Any], cls: type[T]) -> T:
    fields = [f for f in dataclasses.fields(cls) if f.init]  # type: ignore[arg-type]
    accepted = [f.name for f in fields]
    unknown = sorted(str(k) for k in mapping if k not in accepted)
    if unknown:
        raise ValueError(f"{parameter}: unknown key(s) {unknown}; accepted: {accepted}")
    required = [
        f.name
        for f in fields
        if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
    ]
    missing = [name for name in required if name not in mapping]
    if missing:
        raise ValueError(f"{parameter}: missing key(s) {missing}; accepted: {accepted}")
    hints = typing.get_type_hints(cls)
    kwargs = {}
    for name, value in mapping.items():
        hint = hints.get(name)
        nested = _dataclass_of(hint)
        # A dataclass field takes a mapping or an instance; an optional one also its other
        # forms (None, a preset's name), which its class checks.
        if nested is not None and (nested is hint or isinstance(value, Mapping)):
            value = resolve_option(f"{parameter}.{name}", value, nested)
        kwargs[name] = value
    try:
        return cls(**kwargs)
    except (ValueError, TypeError) as exc:
        raise ValueError(f"{parameter}: {exc}") from None


def _dataclass_of(hint: Any) -> type | None:
    """The dataclass a field holds: its type, or the one dataclass of an ``X | None``."""
    if dataclasses.is_dataclass(hint) and isinstance(hint, type):
        return hint
    members = [a for a in typing.get_args(hint) if a is not type(None)]
    if len(members) == 1 and dataclasses.is_dataclass(members[0]) and isinstance(members[0], type):
        return members[0]
    return None
