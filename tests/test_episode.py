"""The episode's phase machine: each transition on hand-made inputs, floats and arrays alike."""

from __future__ import annotations

import math

import numpy as np
import pytest

from mooring_gym.envs.inline_mooring import InlineMooringEnv
from mooring_gym.episode import OUTCOME_CODES, EpisodeRecord, advance, new_record
from mooring_gym.ops import ARRAY, SCALAR

TASK = InlineMooringEnv().task
NEEDED = TASK.hold_checks_needed  # 60 s / 0.8 s = 75


def holding(checks):
    return EpisodeRecord(True, 400, 40.0, 1.0, 4.0, 0.1, checks, checks * 0.8, 320.0, 0)


CASES = {
    # name: (record, inputs, expected outcome)
    "approach": (new_record(), dict(berth_distance=50.0, speed=1.0), ""),
    "arrival": (new_record(), dict(berth_distance=0.5, speed=0.05), ""),
    "arrival too fast": (new_record(), dict(berth_distance=0.5, speed=0.2), ""),
    "hold check passed": (holding(10), dict(moorable=True), ""),
    "moored": (holding(NEEDED - 1), dict(moorable=True), "moored"),
    "mooring failed": (holding(30), dict(moorable=False), "mooring_failed"),
    "contact ends a mooring": (
        holding(NEEDED - 1), dict(moorable=True, contact=True), "quay_contact"
    ),
    "left the area": (new_record(), dict(route_distance=41.0), "left_area"),
    "time limit": (new_record(), dict(steps=1000), "time_limit"),
}  # fmt: skip


def _inputs(**changes):
    base = dict(steps=501, time=400.8, cte=-0.3, he=0.02, berth_distance=30.0, speed=1.0,
                route_distance=0.3, moorable=False, contact=False)  # fmt: skip
    return {**base, **changes}


@pytest.mark.parametrize("name", list(CASES))
def test_each_transition(name):
    record, changes, expected = CASES[name]
    end = advance(TASK, record, **_inputs(**changes), step_limit=1000, ops=SCALAR)
    assert OUTCOME_CODES[end.outcome] == expected
    w = TASK.reward_weights
    new = end.record
    if not record.hold:  # the approach statistics count this step
        assert new.approach_steps == record.approach_steps + 1
        assert new.sum_cte == record.sum_cte + 0.3 and new.max_he == max(record.max_he, 0.02)
        assert end.hold_check == -1
    else:  # they do not; eq. (21) was checked
        assert new.approach_steps == record.approach_steps and new.sum_cte == record.sum_cte
        assert end.hold_check == int(changes["moorable"])
    arrived = name == "arrival"
    assert new.hold == (record.hold or arrived)
    assert (
        (new.arrival_time == 400.8)
        if arrived
        else (new.arrival_time == record.arrival_time or math.isnan(record.arrival_time))
    )
    assert end.terms["arrival"] == (w.arrival if arrived else 0.0)
    passed = record.hold and changes.get("moorable", False)
    assert new.hold_checks == record.hold_checks + passed
    assert end.terms["hold"] == (w.hold if passed else 0.0)
    assert end.terms["success"] == (w.success if passed and new.hold_checks >= NEEDED else 0.0)
    assert end.terms["quay_contact"] == (-w.quay_contact if changes.get("contact") else 0.0)
    assert end.terms["left_area"] == (-w.left_area if expected == "left_area" else 0.0)


def test_arrays_decide_as_floats_vessel_by_vessel():
    names = list(CASES)
    records = [CASES[n][0] for n in names]
    inputs = [_inputs(**CASES[n][1]) for n in names]
    batch = EpisodeRecord(*(np.array(v) for v in zip(*records, strict=True)))
    arrays = {k: np.array([i[k] for i in inputs]) for k in inputs[0]}
    end = advance(TASK, batch, **arrays, step_limit=1000, ops=ARRAY)
    for i, (record, kw) in enumerate(zip(records, inputs, strict=True)):
        one = advance(TASK, record, **kw, step_limit=1000, ops=SCALAR)
        assert end.outcome[i] == one.outcome and end.hold_check[i] == one.hold_check
        for field, a, b in zip(EpisodeRecord._fields, end.record, one.record, strict=True):
            assert a[i] == b or (math.isnan(a[i]) and math.isnan(b)), field
        for k in one.terms:
            assert end.terms[k][i] == one.terms[k], k
