"""A policy distilled from the NMPC: a small MLP evaluated in NumPy, stored without pickle.

The network maps the observation (``OBSERVATION_FIELDS``) and, from format v3, its
near-berth features (``symlog(x_i; s_i) = sign(x_i) ln(1 + |x_i| / s_i)`` of the fields of
``NEAR_BERTH_FEATURES``), normalised by the training data's mean and standard deviation, through
ReLU layers to four linear outputs ``(F̂_T, F̂_B, c, s) = W_L relu(… relu(W₁ x̂ + b₁) …) + b_L``,
and the normalised action is ``(clip(F̂_T), clip(F̂_B), atan2(s, c) / π)``, clipped to [-1, 1].
The azimuth command is an angle: as cos and sin it has no jump at ±180°, where the NMPC turns the
pod to brake (a regression on α/π would average +0.95 and −0.95 to a command pointing the other
way). The file is one ``.npz`` of plain arrays (``format``, ``mean``, ``std``, ``weight_<i>``,
``bias_<i>``, ``fields``: the observation's field names, both checked on load, and
``feature_fields``, ``feature_scales``: the symlog features; a file of format v2 has none), read
with ``allow_pickle=False``; ``baselines.learning.distill`` writes it and the policy spec
``distilled:PATH``
loads it. A forward pass is a few small matrix products: no torch is needed to act.
:class:`DistilledEnsemble` is several such learners acting as one; :func:`load_distilled` reads
either file.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from baselines.common.batching import OBSERVATION_SIZES
from baselines.common.files import write_bytes
from mooring_gym.berth import MooringCriterion
from mooring_gym.observation import ESTIMATE_FIELDS, OBSERVATION_FIELDS, OBSERVATION_INDEX
from mooring_gym.vessel import KEMPENAAR_LOADED

__all__ = [
    "ENSEMBLE_FORMAT",
    "FIELDS",
    "FORMAT",
    "NEAR_BERTH_FEATURES",
    "OUTPUTS",
    "STD_FLOOR",
    "DistilledEnsemble",
    "DistilledPolicy",
    "OutputPolicy",
    "as_action",
    "as_targets",
    "build_policy",
    "check_policy",
    "feature_map",
    "load_distilled",
    "policy_inputs",
    "read_arrays",
    "symlog",
]

STD_FLOOR = 1e-3
"""Floor of the normalising standard deviation (fields nearly constant in the data, such as the
hold-phase flag in approach-only data, are not blown up)."""

FIELDS = np.array([name for name, _, _ in OBSERVATION_FIELDS])
ALL_FIELDS = np.array([name for name, _, _ in (*OBSERVATION_FIELDS, *ESTIMATE_FIELDS)])
"""The fields of ``observation="estimate"``: a policy reads the first 28 or all 40."""
OUTPUTS = 4
"""The network's outputs: the two normalised forces, and cos, sin of the azimuth command."""


FORMAT = "mooring-gym distilled policy v3"
"""The file's format: v3 adds the symlog features; v2 (read too) has none; v1's force outputs
went through tanh (not read)."""
READABLE_FORMATS = (FORMAT, "mooring-gym distilled policy v2")


def _near_berth_features() -> tuple[tuple[str, float], ...]:
    """The fields read at fine resolution near the berth, with their symlog scales.

    A field standardised over a whole run (a remaining distance of 0–1000 m) resolves the last
    metre to 10⁻³ of its spread, and a learner of it can stop where its small force error
    balances the disturbance (traced in the third distillation: at rest just outside the
    arrival criterion's 1 m until the time limit). The scales are the criterion's
    (``MooringCriterion``): positions at the arrival distance, speeds at the arrival speed,
    angles and the yaw rate at those over half the hull (the ends moving by the tolerance).
    """
    criterion, half_hull = MooringCriterion(), 0.5 * KEMPENAAR_LOADED.loa
    distance, speed = criterion.arrival_distance, criterion.arrival_speed
    scales = {
        "cross_track_error": distance,
        "heading_error": distance / half_hull,
        "remaining_distance": distance,
        "surge": speed,
        "sway": speed,
        "yaw_rate": speed / half_hull,
        "berth_forward": distance,
        "berth_starboard": distance,
        "berth_heading_error": distance / half_hull,
        "bow_hook_to_bollard_forward": distance,
        "bow_hook_to_bollard_starboard": distance,
        "stern_hook_to_bollard_forward": distance,
        "stern_hook_to_bollard_starboard": distance,
    }
    return tuple(scales.items())


NEAR_BERTH_FEATURES = _near_berth_features()
"""(field, symlog scale in the field's unit) of the features a new policy reads."""


def symlog(values: np.ndarray, scales: np.ndarray) -> np.ndarray:
    """sign(x) ln(1 + |x| / s) (Hafner et al. 2023, DreamerV3): resolution 1/(s + |x|) at x."""
    return np.sign(values) * np.log1p(np.abs(values) / scales)


def feature_map(features: Sequence[tuple[str, float]]) -> tuple[np.ndarray, np.ndarray]:
    """(observation positions, symlog scales) of (field, scale) features: policy_inputs's."""
    index = np.array([OBSERVATION_INDEX[name] for name, _ in features], dtype=np.intp)
    return index, np.array([scale for _, scale in features], dtype=np.float64)


def policy_inputs(observations: np.ndarray, index: np.ndarray, scales: np.ndarray) -> np.ndarray:
    """The network's raw inputs (n, 28 + features): the observations, then their features.

    ``index`` and ``scales`` are :func:`feature_map`'s, built once (a policy keeps them).
    """
    obs = np.asarray(observations, dtype=np.float64)
    if not index.size:
        return obs
    return np.concatenate([obs, symlog(obs[:, index], scales)], axis=1)


def as_action(outputs: np.ndarray) -> np.ndarray:
    """The normalised actions (n, 3) of network outputs (n, 4): the forces clipped, atan2/π."""
    out = np.asarray(outputs, dtype=np.float64)
    forces = np.clip(out[:, :2], -1.0, 1.0)
    return np.column_stack([forces, np.arctan2(out[:, 3], out[:, 2]) / np.pi])


def as_targets(actions: np.ndarray) -> np.ndarray:
    """The fit's targets of normalised actions (n, 3): (a_T, a_B, cos πa_α, sin πa_α).

    The forces are clipped to [-1, 1] (the env's action bounds).
    """
    a = np.asarray(actions, dtype=np.float64)
    angle = np.pi * a[:, 2]
    return np.stack(
        [np.clip(a[:, 0], -1.0, 1.0), np.clip(a[:, 1], -1.0, 1.0), np.cos(angle), np.sin(angle)],
        axis=1,
    )


_Policy = TypeVar("_Policy", bound="OutputPolicy")


class OutputPolicy:
    """What acts from network outputs: the action of :meth:`outputs`, SB3's ``predict``, the file.

    A subclass gives :meth:`outputs` (n, 28) → (n, 4), :meth:`arrays` and :meth:`from_arrays`,
    and ``observation_size``: 28, or 40 for a policy of ``observation="estimate"``.
    """

    observation_size: int = len(OBSERVATION_FIELDS)

    def outputs(self, observations: np.ndarray) -> np.ndarray:
        """The network's outputs (n, 4): F̂_T, F̂_B, c, s of raw observations (n, 28)."""
        raise NotImplementedError

    def arrays(self) -> dict[str, np.ndarray]:
        """The policy as named plain arrays (what :meth:`save` writes)."""
        raise NotImplementedError

    @classmethod
    def from_arrays(cls: type[_Policy], data: Mapping[str, np.ndarray]) -> _Policy:
        """The policy of :meth:`arrays` (ValueError naming what is missing or mismatched)."""
        raise NotImplementedError

    def forward(self, observations: np.ndarray) -> np.ndarray:
        """Actions (n, 3) in [-1, 1] of raw observations (n, 28)."""
        return as_action(self.outputs(observations))

    def predict(
        self,
        observation: np.ndarray,
        state: Any = None,
        episode_start: Any = None,
        deterministic: bool = True,
    ) -> tuple[np.ndarray, None]:
        """SB3's convention: (28,) gives (3,), (n, 28) gives (n, 3) float32 actions."""
        obs = np.asarray(observation, dtype=np.float64)
        size = self.observation_size
        if obs.shape == (size,):
            return self.forward(obs[None])[0].astype(np.float32), None
        if obs.ndim == 2 and obs.shape[1:] == (size,):
            return self.forward(obs).astype(np.float32), None
        raise ValueError(
            f"{type(self).__name__}.predict: observation must have shape ({size},) or "
            f"(n, {size}), got {obs.shape}"
            + (" (a policy of observation='estimate' needs that env option)" if size > 28 else "")
        )

    def save(self, path: Path) -> Path:
        """Write the ``.npz`` atomically."""
        import io

        buffer = io.BytesIO()
        arrays: dict[str, Any] = self.arrays()
        np.savez(buffer, allow_pickle=False, **arrays)
        write_bytes(path, buffer.getvalue())
        return path

    @classmethod
    def load(cls: type[_Policy], path: Path) -> _Policy:
        """Read a file of :meth:`save` (no pickle is loaded; ValueError if it is not one)."""
        return cls.from_file(path, read_arrays(path))

    @classmethod
    def from_file(cls: type[_Policy], path: Path, data: Mapping[str, np.ndarray]) -> _Policy:
        """The policy of the arrays read from ``path`` (ValueError naming the file otherwise)."""
        try:
            return cls.from_arrays(data)
        except ValueError as exc:
            raise ValueError(f"{path}: not a distilled policy file ({exc})") from None


def read_arrays(path: Path) -> dict[str, np.ndarray]:
    """The named arrays of an ``.npz`` policy file, read without pickle (ValueError if none)."""
    import zipfile

    if not zipfile.is_zipfile(path):
        raise ValueError(f"{path}: not a distilled policy file (not an .npz archive)")
    try:
        with np.load(path, allow_pickle=False) as data:
            return {k: data[k] for k in data.files}
    except (OSError, ValueError) as exc:
        raise ValueError(f"{path}: not a distilled policy file ({exc})") from None


class DistilledPolicy(OutputPolicy):
    """An MLP of the observation with SB3's ``predict`` (see the module docstring).

    Args:
        mean, std: Input normalisation: the observation's fields, then the features'.
        weights: Each layer's (outputs, inputs) matrix, input layer first.
        biases: Each layer's bias.
        features: (field, symlog scale) of each feature; none reads the observation alone.
        observation_size: The observation's fields, 28 or 40 (``observation="estimate"``).
    """

    def __init__(
        self,
        mean: np.ndarray,
        std: np.ndarray,
        weights: Sequence[np.ndarray],
        biases: Sequence[np.ndarray],
        features: Sequence[tuple[str, float]] = (),
        observation_size: int = len(OBSERVATION_FIELDS),
    ) -> None:
        if observation_size not in OBSERVATION_SIZES:
            raise ValueError(
                f"distilled policy: observation_size must be one of {list(OBSERVATION_SIZES)}, "
                f"got {observation_size!r}"
            )
        self.observation_size = observation_size
        unknown = [name for name, _ in features if name not in OBSERVATION_INDEX]
        if unknown:
            raise ValueError(f"distilled policy: features of unknown fields {unknown}")
        self.features = tuple((str(name), float(scale)) for name, scale in features)
        if not all(math.isfinite(scale) and scale > 0.0 for _, scale in self.features):
            raise ValueError("distilled policy: every feature scale must be finite and > 0")
        self._index, self._scales = feature_map(self.features)
        size = observation_size + len(self.features)
        self.mean = np.asarray(mean, dtype=np.float64).reshape(size)
        self.std = np.maximum(np.asarray(std, dtype=np.float64).reshape(size), STD_FLOOR)
        self.weights = [np.asarray(w, dtype=np.float64) for w in weights]
        self.biases = [np.asarray(b, dtype=np.float64) for b in biases]
        inputs = size
        for w, b in zip(self.weights, self.biases, strict=True):
            if w.ndim != 2 or w.shape[1] != inputs or b.shape != (w.shape[0],):
                raise ValueError(
                    f"distilled policy: a layer of shape {w.shape} with bias {b.shape} does not "
                    f"follow {inputs} inputs"
                )
            inputs = w.shape[0]
        if inputs != OUTPUTS:
            raise ValueError(
                f"distilled policy: the last layer has {inputs} outputs, not {OUTPUTS} "
                "(thrust, bow thrust, cos and sin of the azimuth command)"
            )

    def outputs(self, observations: np.ndarray) -> np.ndarray:
        """The network's outputs (n, 4): F̂_T, F̂_B, c, s of raw observations (n, 28)."""
        h = (policy_inputs(observations, self._index, self._scales) - self.mean) / self.std
        last = len(self.weights) - 1
        for k, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            h = h @ w.T + b
            if k != last:
                h = np.maximum(h, 0.0)
        return h

    def arrays(self) -> dict[str, np.ndarray]:
        """The policy as named plain arrays (what :meth:`save` writes)."""
        fields = ALL_FIELDS[: self.observation_size]
        data = {"format": np.array(FORMAT), "fields": fields, "mean": self.mean, "std": self.std}
        data["feature_fields"] = np.array([name for name, _ in self.features], dtype="<U64")
        data["feature_scales"] = self._scales
        for k, (w, b) in enumerate(zip(self.weights, self.biases, strict=True)):
            data[f"weight_{k}"], data[f"bias_{k}"] = w, b
        return data

    @classmethod
    def from_arrays(cls, data: Mapping[str, np.ndarray]) -> DistilledPolicy:
        """The policy of :meth:`arrays` (ValueError naming what is missing or mismatched)."""
        if "format" not in data or str(np.asarray(data["format"])) not in READABLE_FORMATS:
            raise ValueError(f"distilled policy: not a file of the format {FORMAT!r} (retrain it)")
        fields = [] if data.get("fields") is None else list(np.asarray(data["fields"]))
        if len(fields) not in OBSERVATION_SIZES or fields != list(ALL_FIELDS[: len(fields)]):
            raise ValueError(
                "distilled policy: its observation fields are not this version's "
                "OBSERVATION_FIELDS (retrain it)"
            )
        layers = sum(1 for key in data if str(key).startswith("weight_"))
        try:
            weights = [data[f"weight_{k}"] for k in range(layers)]
            biases = [data[f"bias_{k}"] for k in range(layers)]
            names = [str(n) for n in np.asarray(data.get("feature_fields", []))]
            scales = np.asarray(data.get("feature_scales", []), dtype=np.float64)
            if len(names) != len(scales):
                raise ValueError("distilled policy: feature_fields and feature_scales differ")
            features = list(zip(names, scales.tolist(), strict=True))
            return cls(data["mean"], data["std"], weights, biases, features, len(fields))
        except KeyError as exc:
            raise ValueError(f"distilled policy: the file has no array {exc}") from None


ENSEMBLE_FORMAT = "mooring-gym distilled ensemble v1"
"""The ensemble file's format tag."""


class DistilledEnsemble(OutputPolicy):
    """Distilled policies acting as one: the mean of their outputs.

    Each member is a :class:`DistilledPolicy` fitted by ``baselines.learning.distill`` from its own
    seed.
    The ensemble's outputs (F̂_T, F̂_B, c, s) are the members' averaged, and its action is theirs
    as for one member: the forces clipped, the azimuth command atan2(s̄, c̄)/π, the circular mean
    of the members' commands weighted by the length of each (c, s). Averaging M learners fitted
    on different data and from different initialisations lowers the part of the imitation error
    in which they disagree (by up to √M where their errors are independent; Lakshminarayanan,
    Pritzel & Blundell 2017, "Simple and scalable predictive uncertainty estimation using deep
    ensembles", for ensembles of networks from random initialisations). The members must read
    the same features through layers of the same shapes, so that a forward pass is one batched
    matrix product per layer over all members.

    The file is one ``.npz`` of plain arrays, read with ``allow_pickle=False``: ``format``,
    ``fields``, ``feature_fields``, ``feature_scales`` as for one member, ``sources`` (where each
    member came from), and the members' ``mean``, ``std``, ``weight_<i>``, ``bias_<i>`` stacked
    along a first axis. The policy spec ``distilled:PATH`` reads it as it reads one member's file.

    Args:
        members: Two or more policies with the same features and layer shapes.
        sources: Where each member came from (its file), recorded in the ensemble's file.
    """

    def __init__(self, members: Sequence[DistilledPolicy], sources: Sequence[str] = ()) -> None:
        if len(members) < 2:
            raise ValueError(f"distilled ensemble: needs 2 or more members, got {len(members)}")
        first = members[0]
        for k, member in enumerate(members[1:], start=1):
            if member.features != first.features:
                raise ValueError(
                    f"distilled ensemble: member {k} reads other features than member 0 "
                    "(fit them with the same --features)"
                )
            if member.observation_size != first.observation_size:
                raise ValueError(
                    f"distilled ensemble: member {k} reads {member.observation_size} observation "
                    f"fields, member 0 {first.observation_size}"
                )
            shapes = [w.shape for w in member.weights]
            if shapes != [w.shape for w in first.weights]:
                raise ValueError(
                    f"distilled ensemble: member {k} has layers {shapes}, member 0 "
                    f"{[w.shape for w in first.weights]} (fit them with the same --hidden)"
                )
        if sources and len(sources) != len(members):
            raise ValueError("distilled ensemble: one source per member")
        self.members = tuple(members)
        self.sources = tuple(str(s) for s in sources) or tuple("" for _ in members)
        self.features = first.features
        self.observation_size = first.observation_size
        self._index, self._scales = feature_map(self.features)
        self._mean = np.stack([m.mean for m in members])[:, None, :]  # (M, 1, inputs)
        self._std = np.stack([m.std for m in members])[:, None, :]
        # (M, inputs, outputs) per layer: h (M, n, inputs) @ w gives (M, n, outputs). In single
        # precision: NumPy's stacked products of float64 take four times as long, and 1e-7 of
        # rounding is far below what the members' imitation errors are.
        layers = range(len(first.weights))
        self._weights = [
            np.stack([m.weights[k].T for m in members], dtype=np.float32) for k in layers
        ]
        self._biases = [
            np.stack([m.biases[k] for m in members], dtype=np.float32)[:, None, :] for k in layers
        ]

    def outputs(self, observations: np.ndarray) -> np.ndarray:
        """The members' outputs (n, 4) averaged: F̂_T, F̂_B, c, s of raw observations (n, 28)."""
        x = policy_inputs(observations, self._index, self._scales)
        h = ((x[None] - self._mean) / self._std).astype(np.float32)
        last = len(self._weights) - 1
        for k, (w, b) in enumerate(zip(self._weights, self._biases, strict=True)):
            h = h @ w + b
            if k != last:
                h = np.maximum(h, np.float32(0.0))
        return h.mean(axis=0, dtype=np.float64)

    def arrays(self) -> dict[str, np.ndarray]:
        """The ensemble as named plain arrays (what :meth:`save` writes)."""
        data = {
            "format": np.array(ENSEMBLE_FORMAT),
            "fields": ALL_FIELDS[: self.observation_size],
            "sources": np.array(self.sources, dtype="<U1024"),
            "feature_fields": np.array([name for name, _ in self.features], dtype="<U64"),
            "feature_scales": self._scales,
            "mean": self._mean[:, 0, :],
            "std": self._std[:, 0, :],
        }
        for k in range(len(self._weights)):  # each member's (outputs, inputs), as fitted
            data[f"weight_{k}"] = np.stack([m.weights[k] for m in self.members])
            data[f"bias_{k}"] = np.stack([m.biases[k] for m in self.members])
        return data

    @classmethod
    def from_arrays(cls, data: Mapping[str, np.ndarray]) -> DistilledEnsemble:
        """The ensemble of :meth:`arrays` (ValueError naming what is missing or mismatched)."""
        if "format" not in data or str(np.asarray(data["format"])) != ENSEMBLE_FORMAT:
            raise ValueError(f"distilled ensemble: not a file of the format {ENSEMBLE_FORMAT!r}")
        try:
            mean, std = np.asarray(data["mean"]), np.asarray(data["std"])
            layers = sum(1 for key in data if str(key).startswith("weight_"))
            weights = [np.asarray(data[f"weight_{k}"]) for k in range(layers)]
            biases = [np.asarray(data[f"bias_{k}"]) for k in range(layers)]
            sources = [str(s) for s in np.asarray(data["sources"])]
        except KeyError as exc:
            raise ValueError(f"distilled ensemble: the file has no array {exc}") from None
        if mean.ndim != 2 or any(a.ndim != 3 for a in weights) or len(sources) != len(mean):
            raise ValueError("distilled ensemble: its arrays are not stacked by member")
        shared = {k: data[k] for k in ("fields", "feature_fields", "feature_scales") if k in data}
        members = []
        for m in range(len(mean)):  # each member as its own file holds it
            member = {"format": np.array(FORMAT), **shared, "mean": mean[m], "std": std[m]}
            member |= {f"weight_{k}": w[m] for k, w in enumerate(weights)}
            member |= {f"bias_{k}": b[m] for k, b in enumerate(biases)}
            members.append(DistilledPolicy.from_arrays(member))
        return cls(members, sources)


def load_distilled(path: Path) -> OutputPolicy:
    """The policy in a file of ``baselines.learning.distill`` or of this module.

    Raises ValueError for any other file.
    """
    data = read_arrays(path)
    kind: type[OutputPolicy] = DistilledPolicy
    if str(np.asarray(data.get("format", ""))) == ENSEMBLE_FORMAT:
        kind = DistilledEnsemble
    return kind.from_file(path, data)


def check_policy(kind: str, argument: str, nmpc_options: dict[str, Any]) -> None:
    """``--policy distilled:PATH``: the file exists and loads (ValueError otherwise)."""
    if not Path(argument).is_file():
        raise ValueError(f"--policy {kind}:{argument}: no such policy file")
    load_distilled(Path(argument))


def build_policy(kind: str, argument: str, env: Any, seed: int | None, nmpc_options: Any) -> Any:
    """``--policy distilled:PATH``: one learner or an ensemble, as the file holds."""
    return load_distilled(Path(argument))
