"""Distilled policies joined into one ensemble file (``mooring-gym-distill-ensemble``).

    python -m baselines.distilled_ensemble --out runs/ensemble.npz RUN_OR_POLICY [...]
    python -m baselines.evaluate --policy distilled:runs/ensemble.npz

The members are policy files or finished ``baselines.learning.distill`` runs; the ensemble is
:class:`baselines.controllers.distilled_policy.DistilledEnsemble`, which says how it acts and what
its file
holds.
"""

from __future__ import annotations

import sys
from pathlib import Path

from baselines.common import cli
from baselines.controllers.distilled_policy import (
    DistilledEnsemble,
    DistilledPolicy,
    load_distilled,
)

__all__ = ["main", "member_file"]


def member_file(source: Path) -> Path:
    """The policy file of a member given as a file or as a finished ``distill`` run.

    Raises ValueError for a folder that is not a finished distillation, or a missing file.
    """
    from baselines.learning.distill import read_finished_run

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
