"""Time to the berth of the planned approach and of eq. (14), per plant and thrusters, as JSON.

    python -m studies.approach_time --out results/preset-realistic/approach_time.json

For each world a vessel at the profile's speed takes ``approach_time`` seconds from the route's
start to the arrival distance (``baselines.controllers.approach``): in still water, and the
slowest the preset plans (alongside at its 0.5 m/s floor); beside them the hold and the
episode limit, which the realistic preset's approach must fit.
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from baselines.common.files import print_json, provenance
from baselines.controllers.approach import (
    ALONGSIDE_FLOOR,
    approach_time,
    planned_profile,
    with_alongside,
)
from mooring_gym.world import resolve_options

WORLDS: dict[str, dict[str, Any]] = {
    "paper_plant_paper_thrusters": {},
    "realistic_plant_paper_thrusters": {"plant": "realistic"},
    "realistic_plant_realistic_thrusters": {"plant": "realistic", "actuators": "realistic"},
}


def main(argv: list[str] | None = None) -> dict[str, Any]:
    """Command-line entry point: print (and with ``--out`` write) the times as JSON."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=None, help="also write the JSON here")
    args = parser.parse_args(argv)
    result: dict[str, Any] = {}
    for name, options in WORLDS.items():
        task, world = resolve_options(**options)
        planned = planned_profile(task, world)
        result[f"{name}_s"] = approach_time(task, planned)
        # The slowest the preset plans: alongside at the floor, where the bow thruster could
        # not hold the berth's current even at rest.
        slowest = with_alongside(planned, ALONGSIDE_FLOOR, task.loa)
        result[f"{name}_slowest_s"] = approach_time(task, slowest)
        result[f"{name}_eq14_s"] = approach_time(task, task.surge_profile)
    task, _ = resolve_options()
    result["hold_s"] = task.criterion.hold_duration
    result["episode_limit_s"] = task.max_duration
    result["provenance"] = provenance()
    return print_json(result, args.out)


if __name__ == "__main__":
    main()
