import dataclasses
import math

import numpy as np
import pytest

from mooring_gym.berth import (
    DEFAULT_PORT,
    MooringCriterion,
    hook_positions,
    hull_outline,
    mooring_success,
    quay_contact,
)
from mooring_gym.envs.inline_mooring import InlineMooringEnv
from mooring_gym.episode import advance, approach_kpis, new_record
from mooring_gym.governor import NO_FLOOR, SurgeProfile
from mooring_gym.metrics import cross_track_error, heading_error
from mooring_gym.ops import ARRAY, SCALAR

CRIT = MooringCriterion()
BERTH = DEFAULT_PORT.berth
PSI = DEFAULT_PORT.berth_heading


def test_hooks_follow_eq20():
    (ax, ay), (bx, by) = hook_positions(10.0, 20.0, math.pi / 2, CRIT)
    assert (ax, ay) == pytest.approx((10.0, 40.0))
    assert (bx, by) == pytest.approx((10.0, 0.0))


def test_success_at_the_berth_and_its_limits():
    ok, (ra, rb, ga, gb) = mooring_success(DEFAULT_PORT, CRIT, *BERTH, PSI)
    assert ok
    assert ra == pytest.approx(7.0) and rb == pytest.approx(7.0)
    assert ga == pytest.approx(7.0) and gb == pytest.approx(7.0)
    # 1.5 m closer to the quay (south): hooks 5.5 m from the edge < s_safety = 6 m.
    ok, (_, _, ga, _) = mooring_success(DEFAULT_PORT, CRIT, BERTH[0] - 1.5, BERTH[1], PSI)
    assert not ok and ga == pytest.approx(5.5)
    # 13 m ahead the bow hook is sqrt(7² + 13²) = 14.76 m from its bollard: still in reach.
    assert mooring_success(DEFAULT_PORT, CRIT, BERTH[0], BERTH[1] + 13.0, PSI)[0]
    # 14 m ahead: 15.65 m, out of reach.
    ok, (ra, _, _, _) = mooring_success(DEFAULT_PORT, CRIT, BERTH[0], BERTH[1] + 14.0, PSI)
    assert not ok and ra == pytest.approx(math.hypot(7.0, 14.0))


def test_quay_contact():
    loa, beam = 55.0, 6.6
    assert not quay_contact(DEFAULT_PORT, hull_outline(*BERTH, PSI, loa, beam))
    # Hull side at 3.7 m from the edge: 3.6 m towards the quay still clear, 3.8 m touches.
    assert not quay_contact(DEFAULT_PORT, hull_outline(BERTH[0] - 3.6, BERTH[1], PSI, loa, beam))
    assert quay_contact(DEFAULT_PORT, hull_outline(BERTH[0] - 3.8, BERTH[1], PSI, loa, beam))
    # Bow poking across the quay's end point (quay ends at east 440 m).
    assert quay_contact(DEFAULT_PORT, hull_outline(BERTH[0] - 7.0, 440.0 + 27.0, PSI, loa, beam))
    # Beyond the quay's end the hull is free.
    assert not quay_contact(DEFAULT_PORT, hull_outline(BERTH[0] - 7.0, 500.0, PSI, loa, beam))


def test_port_validation_names_the_field():
    with pytest.raises(ValueError, match="bollard_bow"):
        dataclasses.replace(
            DEFAULT_PORT, bollard_bow=(BERTH[0] - 7.0, BERTH[1] + 40.0)
        ).validate_berth(CRIT, 55.0, 6.6)
    with pytest.raises(ValueError, match="parallel"):
        wps = (*DEFAULT_PORT.waypoints[:-1], (BERTH[0] + 3.0, BERTH[1]))
        dataclasses.replace(DEFAULT_PORT, waypoints=wps).validate_berth(CRIT, 55.0, 6.6)
    with pytest.raises(ValueError, match="safety"):
        wps = [(n - 2.0, e) if n == BERTH[0] else (n, e) for n, e in DEFAULT_PORT.waypoints]
        dataclasses.replace(DEFAULT_PORT, waypoints=tuple(wps)).validate_berth(CRIT, 55.0, 6.6)
    with pytest.raises(ValueError, match="waypoints"):
        dataclasses.replace(DEFAULT_PORT, waypoints=((0.0, 0.0),))
    with pytest.raises(ValueError, match="reach"):
        MooringCriterion(reach=-1.0)


def test_cross_track_and_heading_error_on_known_geometry():
    # Path heading north at the origin: a point 2 m east is 2 m to starboard.
    assert cross_track_error(0.0, 2.0, 0.0, 0.0, 0.0) == pytest.approx(2.0)
    # Path heading east: a point 3 m north is 3 m to port.
    assert cross_track_error(3.0, 5.0, 0.0, 5.0, math.pi / 2) == pytest.approx(-3.0)
    # Along-track offsets do not count.
    assert cross_track_error(7.0, 0.0, 0.0, 0.0, 0.0) == pytest.approx(0.0)
    assert math.degrees(heading_error(math.radians(179), math.radians(-179))) == pytest.approx(-2.0)
    assert math.degrees(heading_error(math.radians(-179), math.radians(179))) == pytest.approx(2.0)


def test_approach_stats_on_a_hand_made_trajectory():
    cte = np.array([1.0, -3.0, 2.0, 0.0])
    he = np.radians([0.5, -1.0, 0.0, 0.25])
    # The episode bookkeeping over four approach steps, far from the berth and the quay.
    task = InlineMooringEnv().task
    record = new_record()
    for k, (c, h) in enumerate(zip(cte, he, strict=True), start=1):
        record = advance(task, record, steps=k, time=0.8 * k, cte=float(c), he=float(h),
                         berth_distance=300.0, speed=2.0, route_distance=0.0, moorable=False,
                         contact=False, step_limit=1000, ops=SCALAR).record  # fmt: skip
    s = approach_kpis(record, math.nan, SCALAR)
    assert s["mean_cte_m"] == pytest.approx(1.5)
    assert s["max_cte_m"] == pytest.approx(3.0)
    assert s["mean_he_deg"] == pytest.approx(0.4375)
    assert s["max_he_deg"] == pytest.approx(1.0)
    assert math.isnan(approach_kpis(new_record(), math.nan, SCALAR)["mean_cte_m"])


@pytest.mark.parametrize(
    ("d", "u", "expected"),
    [
        (100.0, 0.3, 2.0),  # cruise, whatever the current speed
        (60.0, 1.0, 2.0),  # d = L_d: still cruise
        (30.0, 2.0, 2.0 * math.cos(math.pi / 4)),  # halfway: u_c cos(π/4)
        (30.0, 1.0, 1.0),  # never above the current surge speed
        (6.0, 5.0, 2.0 * math.cos(0.45 * math.pi)),
        (0.014, 1.0, 0.0),  # d ≤ δ
        (0.0, 1.0, 0.0),
    ],
)
def test_surge_profile_eq14(d, u, expected):
    assert SurgeProfile().desired_surge(d, u) == pytest.approx(expected)


def test_the_paper_rule_without_a_floor_is_eq14_as_printed():
    profile = SurgeProfile()
    for d, u in ((30.0, 0.0), (30.0, -0.3), (30.0, -0.0), (59.0, 1.7), (10.0, 3.0)):
        ramp = 2.0 * math.cos(0.5 * math.pi * (60.0 - d) / 60.0)
        literal = min(u, ramp)  # eq. (14)'s middle case, taken literally
        got = profile.desired_surge(d, u)
        assert got == literal and math.copysign(1.0, got) == math.copysign(1.0, literal)


def test_the_creep_floor_applies_only_where_the_literal_rule_cannot_start_the_vessel():
    auto = SurgeProfile()
    assert auto.episode_floor(618.0) == NO_FLOOR  # the protocol's start: the paper's rule
    assert auto.episode_floor(43.0) == 0.25  # within L_d = 60 m: u_d = 0 at rest otherwise
    assert SurgeProfile(creep="on").episode_floor(618.0) == 0.25
    assert SurgeProfile(creep="off").episode_floor(17.0) == NO_FLOOR
    np.testing.assert_array_equal(
        auto.episode_floor(np.array([17.0, 600.0]), ARRAY), [0.25, NO_FLOOR]
    )
    # At rest 30 m from the berth: the floor asks for 0.25 m/s; below the ramp only.
    assert auto.desired_surge(30.0, 0.0, floor=0.25) == 0.25
    assert auto.desired_surge(1.0, 0.0, floor=0.25) == pytest.approx(2 * math.sin(math.pi / 120))
    with pytest.raises(ValueError, match="creep must be one of"):
        SurgeProfile(creep="sometimes")
    with pytest.raises(ValueError, match="creep_speed must lie in"):
        SurgeProfile(creep_speed=3.0)


@pytest.mark.parametrize("creep", ["off", "auto"])
def test_a_vessel_at_rest_near_the_berth_starts_only_with_the_creep_floor(creep):
    # Measured before the floor existed: starts 17 m and 43 m from the berth timed out at rest.
    import gymnasium as gym

    from baselines import PDPathTracker

    env = gym.make("InlineMooring-v0", surge_profile={"creep": creep})
    route = env.unwrapped.task.route
    s_start = 1.0 - 30.0 / route.length  # 30 m before the berth, on the route, at rest
    x, y, dx, dy, _, _ = route.evaluate(s_start)
    obs, _ = env.reset(seed=0, options={"state": [x, y, math.atan2(dy, dx), 0.0, 0.0, 0.0]})
    pd = PDPathTracker.from_env(env)
    for _ in range(150):
        obs, *_ = env.step(pd.predict(obs)[0])
    moved = (env.unwrapped.measurement().path_parameter - s_start) * route.length
    if creep == "off":
        assert abs(moved) < 0.5  # eq. (14) taken literally: u_d = min(0, ramp) = 0
    else:
        assert moved > 5.0


def test_a_stall_within_the_deceleration_length_switches_the_floor_on():
    # Hand-computed cases of SurgeProfile.stalled: within L_d = 60 m, slower than 0.05 m/s,
    # while the ramp 2 cos(π/2 (60 − d)/60) asks for more than 0.25 m/s (d > 4.8 m).
    auto = SurgeProfile()
    assert auto.stalled(57.0, 0.02) and auto.stalled(30.0, -0.5)
    assert not auto.stalled(61.0, 0.0)  # beyond L_d: u_d = u_c, no stall
    assert not auto.stalled(57.0, 0.06)  # still moving
    assert not auto.stalled(4.0, 0.0)  # ramp 2 cos(π/2 · 56/60) = 0.209 < 0.25: the berth
    assert not SurgeProfile(creep="off").watches_stalls
    np.testing.assert_array_equal(
        auto.stalled(np.array([57.0, 57.0]), np.array([0.0, 1.0]), ARRAY), [True, False]
    )
    with pytest.raises(ValueError, match="stall_speed must lie in"):
        SurgeProfile(stall_speed=0.3)


@pytest.mark.parametrize("creep", ["off", "auto"])
def test_a_vessel_stalled_by_a_head_current_gets_the_floor_from_the_next_step(creep):
    # Starting 68.5 m out at 0.8 m/s with no thrust against a 1 m/s head current, the vessel
    # stops within L_d and drifts back; eq. (14) taken literally gives it u_d = u (≤ 0). The
    # stall is read from the state a step starts from, as the env reads it.
    base = InlineMooringEnv()
    bh = base.task.port.berth_heading
    start = {"along_track": 75.0, "cross_track": 0.0, "heading": 0.0, "surge": 0.8,
             "from_berth": True}  # fmt: skip
    env = InlineMooringEnv(current=(-math.cos(bh), -math.sin(bh)), wind=(0.0, 0.0), start=start,
                           surge_profile={"creep": creep})  # fmt: skip
    env.reset(seed=0)
    # The start is beyond L_d: no floor at reset.
    assert env.task.route.remaining_distance(env.measurement().path_parameter) > 60.0
    assert env.measurement().surge_floor == NO_FLOOR
    stall = None
    for k in range(60):
        m = env.measurement()
        remaining = env.task.route.remaining_distance(m.path_parameter)
        obs, *_ = env.step(np.zeros(3, dtype=np.float32))
        if stall is None and SurgeProfile().stalled(remaining, m.surge):
            stall = k
        if stall is not None and creep == "auto":
            # From the step that starts stalled: u_d = min(max(u, 0.25), ramp) = 0.25 in the ramp.
            assert env.measurement().surge_floor == 0.25
            d = env.task.route.remaining_distance(env.measurement().path_parameter)
            if d < 60.0:
                assert obs[7] == np.float32(0.25)
    assert stall is not None
    if creep == "off":
        assert env.measurement().surge_floor == NO_FLOOR


def test_the_hold_station_is_midway_in_the_hooks_window_and_its_margin_is_eq21s():
    from mooring_gym.berth import hold_station_offset, mooring_margin

    task = InlineMooringEnv().task
    port, crit = task.port, task.criterion
    quay = port.quay
    # Hooks abeam the bollards at the berth heading: their window off the quay runs from
    # s_safety to the reach, and the berth point is 7 m off; the middle is (6 + 15)/2 − 7.
    berth_gap = quay.coordinates(*port.berth)[1]
    expected = (crit.safety_distance + crit.reach) / 2 - berth_gap
    assert expected == pytest.approx(3.5)
    o = hold_station_offset(port, crit)
    assert o == pytest.approx(expected, abs=0.011)
    x, y = port.berth[0] + o * quay.nx, port.berth[1] + o * quay.ny
    assert mooring_margin(port, crit, x, y, port.berth_heading) == pytest.approx(4.5, abs=0.011)
    # The margin's sign is eq. (21)'s verdict, at the berth (1 m to the safety distance) and
    # past either edge of the window.
    for shift, inside in ((0.0, True), (-1.2, False), (8.2, False), (4.0, True)):
        px, py = port.berth[0] + shift * quay.nx, port.berth[1] + shift * quay.ny
        margin = mooring_margin(port, crit, px, py, port.berth_heading)
        assert (margin >= 0) == inside
        assert mooring_success(port, crit, px, py, port.berth_heading)[0] == inside
    assert mooring_margin(port, crit, *port.berth, port.berth_heading) == pytest.approx(1.0)
