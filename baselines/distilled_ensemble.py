"""An ensemble of distilled policies: the mean of their network outputs, acting in NumPy.

    python -m baselines.distilled_ensemble --out runs/ensemble.npz RUN_OR_POLICY [...]
    python -m baselines.evaluate --policy distilled:runs/ensemble.npz

Each member is an MLP of :mod:`baselines.distilled_policy` fitted by ``baselines.distill`` from
its own seed. The ensemble's outputs (F̂_T, F̂_B, c, s) are the members' averaged, and its action
is theirs as for one member: the forces clipped, the azimuth command atan2(s̄, c̄)/π, the
circular mean of the members' commands weighted by the length of each (c, s). Averaging M
learners fitted on different data and from different initialisations lowers the part of the
imitation error in which they disagree (by up to √M where their errors are independent;
Lakshminarayanan, Pritzel & Blundell 2017, "Simple and scalable predictive uncertainty
estimation using deep ensembles", for ensembles of networks from random initialisations). The
members must read the same features through layers of the same shapes, so that a forward pass
is one batched matrix product per layer over all members.

The file is one ``.npz`` of plain arrays, read with ``allow_pickle=False``: ``format``,
``fields``, ``feature_fields``, ``feature_scales`` as for one member, ``sources`` (where each
member came from), and the members' ``mean``, ``std``, ``weight_<i>``, ``bias_<i>`` stacked
along a first axis. The policy spec ``distilled:PATH`` reads it as it reads one member's file.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np

from baselines import cli
from baselines.distilled_policy import (
    FIELDS,
    FORMAT,
    DistilledPolicy,
    OutputPolicy,
    feature_map,
    policy_inputs,
    read_arrays,
)

__all__ = ["ENSEMBLE_FORMAT", "DistilledEnsemble", "load_distilled", "main", "member_file"]

ENSEMBLE_FORMAT = "mooring-gym distilled ensemble v1"
"""The ensemble file's format tag."""


class DistilledEnsemble(OutputPolicy):
    """Distilled policies acting as one: the mean of their outputs (see the module docstring).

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
            "fields": FIELDS,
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
    """The policy in a file of ``baselines.distill`` or of this module (ValueError otherwise)."""
    data = read_arrays(path)
    kind: type[OutputPolicy] = DistilledPolicy
    if str(np.asarray(data.get("format", ""))) == ENSEMBLE_FORMAT:
        kind = DistilledEnsemble
    return kind.from_file(path, data)


def member_file(source: Path) -> Path:
    """The policy file of a member given as a file or as a finished ``baselines.distill`` run.

    Raises ValueError for a folder that is not a finished distillation, or a missing file.
    """
    from baselines.distill import read_finished_run

    if source.is_dir():
        if read_finished_run(source) is None:  # ValueError: iterations still to run
            raise ValueError(f"{source}: not a baselines.distill run folder (config.json)")
        return source / "policy.npz"
    if not source.is_file():
        raise ValueError(f"{source}: no such policy file or run folder")
    return source


PROG = "python -m baselines.distilled_ensemble"


@cli.command(PROG)
def main(argv: list[str] | None = None) -> Path:
    """The command line (see the module docstring); returns the file written."""
    prog = PROG
    parser = cli.parser(
        prog, "mooring-gym-distill-ensemble", "Join distilled policies into one ensemble policy"
    )
    parser.add_argument("--out", type=Path, required=True, help="the ensemble's .npz file")
    parser.add_argument(
        "members", type=Path, nargs="+", help="policy.npz files or baselines.distill run folders"
    )
    parser.add_argument("--overwrite", action="store_true", help="replace --out if it exists")
    args = parser.parse_args(sys.argv[1:] if argv is None else argv)

    def plan() -> DistilledEnsemble:
        if args.out.suffix != ".npz":
            raise cli.UsageError(f"--out {args.out}: the ensemble is an .npz file")
        if args.out.exists() and not args.overwrite:
            raise cli.UsageError(f"--out {args.out} exists (--overwrite replaces it)")
        if args.out.is_dir():
            raise cli.UsageError(f"--out {args.out} is a folder")
        try:
            files = [member_file(source) for source in args.members]
            if len({f.resolve() for f in files}) != len(files):
                raise ValueError("a member is named twice")
            members = []
            for file in files:
                policy = load_distilled(file)
                if not isinstance(policy, DistilledPolicy):
                    raise ValueError(f"{file}: an ensemble, not one member")
                members.append(policy)
            return DistilledEnsemble(members, [f.as_posix() for f in files])
        except ValueError as exc:
            raise cli.UsageError(str(exc)) from None

    ensemble = cli.run(prog, plan)
    ensemble.save(args.out)
    print(
        f"wrote {args.out}: an ensemble of {len(ensemble.members)} distilled policies (evaluate: "
        f"python -m baselines.evaluate --policy distilled:{args.out})"
    )
    return args.out


if __name__ == "__main__":
    main()
