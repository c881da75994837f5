"""Turn a ``--policy`` spec into an object with stable-baselines3's ``predict``.

Specs: ``nmpc``, ``pd``, ``random``, ``ALGO:PATH[@STATS]`` for a stable-baselines3 model file
(:mod:`baselines.controllers.sb3_policy`), ``distilled:PATH`` for a policy of
``baselines.learning.distill`` or an
ensemble of them (an ``.npz`` of plain arrays, read without pickle), or ``package.module:factory``
for a user's callable ``factory(env) -> policy``.

Each kind is an entry of :data:`POLICY_KINDS`: the module that checks and builds it, imported
by name only when a spec of that kind is read, so that reading a spec loads one controller.
A kind's module defines ``check_policy(kind, argument, nmpc_options)`` (raises ValueError, builds
nothing heavy) and ``build_policy(kind, argument, env, seed, nmpc_options)``.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass
from typing import Any

from baselines.common import cli

__all__ = [
    "POLICY_KINDS",
    "SB3_ALGORITHMS",
    "SB3_CONTRIB_CLASSES",
    "PolicyKind",
    "check_policy_spec",
    "make_policy",
    "sb3_class",
]


@dataclass(frozen=True)
class PolicyKind:
    """One kind of ``--policy`` spec.

    Attributes:
        module: The module with its ``check_policy`` and ``build_policy``.
        argument: Whether the spec is ``KIND:ARGUMENT`` (a file) rather than the bare ``KIND``.
        extras: Modules it needs, named in the error when one is missing (with its extra).
    """

    module: str
    argument: bool = False
    extras: tuple[str, ...] = ()


SB3_ALGORITHMS = ("a2c", "ddpg", "ppo", "recurrentppo", "sac", "td3", "tqc")
"""The stable-baselines3 (and sb3-contrib) algorithms a model spec may name."""
SB3_CONTRIB_CLASSES = {"recurrentppo": "RecurrentPPO", "tqc": "TQC"}
"""The algorithms of sb3-contrib, by their class names there (the rest are SB3's, upper case)."""


def sb3_class(algo: str) -> Any:
    """The algorithm class of an :data:`SB3_ALGORITHMS` name (imports its library)."""
    if algo in SB3_CONTRIB_CLASSES:
        return getattr(importlib.import_module("sb3_contrib"), SB3_CONTRIB_CLASSES[algo])
    return getattr(importlib.import_module("stable_baselines3"), algo.upper())


POLICY_KINDS: dict[str, PolicyKind] = {
    "nmpc": PolicyKind("baselines.controllers.nmpc", extras=("casadi",)),
    "pd": PolicyKind("baselines.controllers.pd_tracker"),
    "random": PolicyKind("baselines.controllers.random_policy"),
    "distilled": PolicyKind("baselines.controllers.distilled_policy", argument=True),
    **{
        algo: PolicyKind(
            "baselines.controllers.sb3_policy",
            argument=True,
            extras=("stable_baselines3", "torch")
            + (("sb3_contrib",) if algo in SB3_CONTRIB_CLASSES else ()),
        )
        for algo in SB3_ALGORITHMS
    },
}
"""The spec kinds by name (an SB3 algorithm's name is its kind)."""


def _kind(spec: str) -> tuple[str, PolicyKind | None, str]:
    """(kind, its entry or None for a user's ``module:factory``, the argument after the colon).

    ValueError for a spec of no kind.
    """
    if spec in POLICY_KINDS and not POLICY_KINDS[spec].argument:
        return spec, POLICY_KINDS[spec], ""
    head, sep, tail = spec.partition(":")
    if not sep:
        raise ValueError(_UNKNOWN_SPEC.format(spec=spec))
    entry = POLICY_KINDS.get(head.lower())
    if entry is not None and entry.argument:
        return head.lower(), entry, tail
    return head, None, tail


def check_policy_spec(spec: str, nmpc_options: dict[str, Any] | None = None) -> None:
    """Raise UsageError (one line) unless ``spec`` can build a policy; builds nothing heavy.

    Checks the NMPC options, a policy file (exists, of its kind, its extra installed, its
    statistics readable) or a factory (importable, callable), so that a run fails before its
    first episode rather than in it.
    """
    head = spec
    try:
        head, entry, argument = _kind(spec)
        if entry is None:
            factory = getattr(importlib.import_module(head), argument, None)
            if not callable(factory):
                raise ValueError(f"--policy {spec}: {head} has no callable {argument!r}")
            return
        for module in entry.extras:
            cli.require_extra(module, f"--policy {head}")
        importlib.import_module(entry.module).check_policy(head, argument, nmpc_options or {})
    except ImportError as exc:
        raise cli.UsageError(f"--policy {spec}: cannot import {exc.name or head!r}") from None
    except (ValueError, TypeError) as exc:
        raise cli.UsageError(str(exc)) from None


_UNKNOWN_SPEC = (
    "--policy must be one of ['nmpc', 'pd', 'random'], ALGO:PATH[@STATS] with ALGO in "
    f"{list(SB3_ALGORITHMS)}, distilled:PATH, or module:factory; got {{spec!r}}"
)


def make_policy(spec: str, env: Any, seed: int | None = None, **nmpc_options: Any) -> Any:
    """Build the policy named by ``spec`` for ``env`` (see the module docstring)."""
    head, entry, argument = _kind(spec)
    if entry is not None:
        build = importlib.import_module(entry.module).build_policy
        return build(head, argument, env, seed, nmpc_options)
    try:
        factory = getattr(importlib.import_module(head), argument)
    except (ImportError, AttributeError) as exc:
        raise ValueError(f"--policy {spec}: cannot import {argument!r} from {head!r}") from exc
    return factory(env)
