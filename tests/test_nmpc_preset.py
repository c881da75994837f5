"""The NMPC presets: the paper's is the default, the realistic one's terms against closed forms."""

from __future__ import annotations

import dataclasses
import math

import casadi
import numpy as np
import pytest

from baselines.controllers.approach import (
    ALONGSIDE_FLOOR,
    BEND_SHARE,
    BEND_SPEED_STEP,
    BOW_MARGIN,
    BRAKING_SHARE,
    alongside_speed,
    approach_time,
    braking_deceleration,
    planned_profile,
    route_curvature,
    turning_curvatures,
    with_alongside,
)
from baselines.controllers.nmpc import NMPC_PRESETS, NMPCConfig, NMPCPolicy, nmpc_config
from mooring_gym.world import resolve_options


def test_the_paper_preset_is_the_default_and_overrides_apply_on_top():
    assert NMPCConfig.preset() == NMPCConfig.preset("paper") == NMPCConfig()
    realistic = NMPCConfig.preset("realistic", horizon=30)
    assert realistic.horizon == 30 and realistic.estimator == "ekf"
    assert realistic.prediction_model == "plant" and realistic.approach == "planned"
    assert realistic.crab and realistic.quay_clearance == 1.0 and realistic.hold_offset == 0.5
    assert realistic.hook_clearance == 0.5 and realistic.compiled
    assert nmpc_config({"preset": "realistic", "horizon": 30}) == realistic
    assert nmpc_config({}) == NMPCConfig()
    with pytest.raises(ValueError, match=r"NMPC preset must be one of \['paper', 'realistic'\]"):
        NMPCConfig.preset("fast")
    with pytest.raises(ValueError, match=r"NMPCConfig\.approach must be one of"):
        NMPCConfig(approach="slow")
    with pytest.raises(ValueError, match=r"NMPCConfig\.quay_clearance must be a finite"):
        NMPCConfig(quay_clearance=-1.0)
    assert set(NMPC_PRESETS) == {"paper", "realistic"}


def test_a_hold_offset_that_could_not_arrive_is_refused_at_construction():
    task, world = resolve_options(plant="realistic")
    with pytest.raises(ValueError, match=r"NMPCConfig.hold_offset must lie in \[0, 1\) m"):
        NMPCPolicy.from_values(task, world, NMPCConfig(hold_offset=1.0))


def test_the_planned_speed_is_the_least_of_cruise_alongside_and_a_braking_curve():
    task, world = resolve_options(plant="realistic", actuators="realistic")
    profile = planned_profile(task, world)
    a_brake = braking_deceleration(world)
    # The realistic thrusters brake with their bollard thrust: 40.6 kN over m_11 (data sheet).
    assert a_brake == pytest.approx(40.6e3 / 850.2e3, rel=0.01)
    d = np.linspace(0.02, task.route.length, 100_001)
    u = np.array([profile.desired_surge(x) for x in d])
    # Decelerating towards the berth no faster than η a_brake (u du/dd by finite differences,
    # beyond the braking curve's last 2 m, where they cannot resolve its √)
    rate = u[1:] * np.diff(u) / np.diff(d)
    assert np.max(rate[d[1:] > 2.0]) <= BRAKING_SHARE * a_brake * (1 + 1e-3)
    # ... at the bow thruster's half-thrust speed alongside, the cruise speed far out but for
    # the bends' cap (its own test below).
    alongside = (d > 40.0) & (d <= 125.0)  # beyond the braking curve's 33 m
    assert np.allclose(u[alongside], world.plant.bow_half_speed)
    far = d >= 125.0 + profile.blend_length
    bends = np.sqrt(np.interp(d[far], profile.bend_distances, profile.bend_speeds_squared))
    assert np.allclose(u[far], np.minimum(2.0, bends))
    assert np.mean(u[far] == 2.0) > 0.5  # the straights at cruise
    assert profile.blend_length > task.loa  # the weak thrusters need a longer blend
    assert profile.desired_surge(0.01) == 0.0  # within δ
    # The paper's thrusters and plant: no alongside cap, the braking curve of 700 kN only.
    task_p, world_p = resolve_options()
    paper = planned_profile(task_p, world_p)
    assert paper.alongside_speed == 2.0
    assert paper.desired_surge(1.0) == pytest.approx(math.sqrt(2 * 0.5 * 700e3 / 850.2e3 * 0.986))


def test_the_route_curvature_is_that_of_a_circle_of_known_radius():
    from mooring_gym.path import Route

    # A quarter circle of radius 100 m through 60 way-points: κ = 1/100 but near its ends.
    theta = np.linspace(0.0, math.pi / 2, 60)
    circle = Route([(100.0 * math.sin(t), 100.0 - 100.0 * math.cos(t)) for t in theta])
    assert circle.length == pytest.approx(50.0 * math.pi, rel=1e-4)
    d, kappa = route_curvature(circle)
    assert d[0] == 0.0 and d[-1] == pytest.approx(circle.length)
    inner = (d > 10.0) & (d < circle.length - 10.0)
    assert np.allclose(kappa[inner], 0.01, rtol=0.01)
    straight = Route([(0.0, 0.0), (50.0, 0.0), (100.0, 0.0)])
    assert np.allclose(route_curvature(straight)[1], 0.0, atol=1e-12)


def test_the_bend_cap_turns_within_its_share_and_brakes_into_the_bend():
    task, world = resolve_options(plant="realistic", actuators="realistic")
    profile = planned_profile(task, world)
    d = np.array(profile.bend_distances)
    cap = np.sqrt(profile.bend_speeds_squared)
    _, kappa = route_curvature(task.route)
    speeds = np.arange(BEND_SPEED_STEP, 2.0 + BEND_SPEED_STEP / 2, BEND_SPEED_STEP)
    reach = turning_curvatures(world, speeds)
    # Where the cap binds without braking, a steady turn at it takes at most the bend's share
    # of the thrusters, and one grid step faster more (the fastest speed that turns).
    from mooring_gym.dynamics import ModelCoefficients, steady_turn

    hull = world.plant.hull_forces(world.vessel, world.actuators)
    coeffs = ModelCoefficients.from_params(world.vessel, world.wind_coefficients, world.plant)
    lim = world.actuators
    sharpest = int(np.argmax(kappa))
    u = cap[sharpest]
    assert 1.0 < u < 2.0  # the 90 m bend: slower than cruise, not a crawl
    args = (coeffs, world.vessel, hull, lim.max_azimuth_force, lim.max_bow_force)
    assert steady_turn(u, u * kappa[sharpest], *args).utilisation <= BEND_SHARE + 1e-6
    faster = u + BEND_SPEED_STEP
    assert steady_turn(faster, faster * kappa[sharpest], *args).utilisation > BEND_SHARE
    assert reach[speeds <= u + 1e-9].min() >= kappa[sharpest]
    # Towards a bend (d falling) the cap falls no faster than the braking allows.
    rate = (cap[1:] ** 2 - cap[:-1] ** 2) / (2.0 * np.diff(d))
    assert np.max(rate) <= profile.braking_deceleration * (1 + 1e-9)
    # The paper's thrusters turn every bend at cruise: no cap, the profile unchanged.
    for options in ({}, {"plant": "realistic"}):
        paper = planned_profile(*resolve_options(**options))
        assert paper.bend_distances == () and paper.bend_speeds_squared == ()


def test_the_alongside_speed_keeps_the_bow_thrust_that_holding_at_the_berth_takes():
    # With the loss F_B/(1 + (u/u_½)²) the bow gives k φ F_B,max at u_side exactly.
    for fraction in (0.1, 0.3, 0.5):
        u = alongside_speed(fraction, 1.25, 2.0)
        if 0.5 < u < 2.0:
            assert 1.0 / (1.0 + (u / 1.25) ** 2) == pytest.approx(BOW_MARGIN * fraction)
    assert alongside_speed(0.0, 1.25, 2.0) == 2.0  # still water
    assert alongside_speed(0.9, 1.25, 2.0) == ALONGSIDE_FLOOR  # not even at rest


def test_approach_time_equals_a_rollout_and_the_closed_form_of_eq_14():
    task, world = resolve_options(plant="realistic")
    arrival = task.criterion.arrival_distance
    for profile in (planned_profile(task, world), task.surge_profile):
        d, t, dt, u = task.route.length, 0.0, 0.005, profile.cruise_speed
        while d > arrival:
            u = profile.desired_surge(d, u)  # a vessel at its desired speed
            d -= u * dt
            t += dt
        assert approach_time(task, profile) == pytest.approx(t, rel=1e-3)
    # Eq. (14)'s cosine ramp in closed form.
    paper = task.surge_profile
    u_c, l_d = paper.cruise_speed, paper.deceleration_length
    closed = (task.route.length - l_d) / u_c - 2 * l_d / (math.pi * u_c) * math.log(
        math.tan(math.pi * arrival / (4 * l_d))
    )
    assert approach_time(task, paper) == pytest.approx(closed, rel=1e-4)
    # The realistic world's planned approach and the hold fit the registration's 800 s with
    # room for half as much again (the acceleration from rest, the settling, the disturbance).
    planned = approach_time(task, planned_profile(task, world))
    assert 1.5 * (planned + task.criterion.hold_duration) < task.max_duration
    # The slowest plan of either thruster set (alongside at the floor, the weak thrusters' bend
    # cap too) and the hold still fit, with a fifth to spare.
    for actuators in ("paper", "realistic"):
        task, world = resolve_options(plant="realistic", actuators=actuators)
        slowest = with_alongside(planned_profile(task, world), ALONGSIDE_FLOOR, task.loa)
        assert 1.2 * (approach_time(task, slowest) + task.criterion.hold_duration) < 800.0


def _penalty(policy, hooks=1.0):
    z = casadi.SX.sym("z", 3)
    return casadi.Function("p", [z], [policy._quay_penalty(z, hooks)])


def test_the_soft_quay_clearance_is_the_squared_shortfall_of_the_hull_on_the_quay_side():
    task, world = resolve_options(plant="realistic")
    config = NMPCConfig.preset("realistic", compiled=False, hook_clearance=None)
    penalty = _penalty(NMPCPolicy.from_values(task, world, config))
    quay_x = task.port.quay_start[0]  # the quay line runs east at x = 361.5 m (north)
    half_l, half_b = 0.5 * task.loa, 0.5 * task.beam
    berth_y = task.port.berth[1]
    # At the berth the hull's side is 3.4 m off the quay: no penalty; nor at the route start.
    # (the smoothing leaves 1e-3 a vertex there: the cost of 3 cm of position error)
    assert float(penalty([task.port.berth[0], berth_y, math.pi / 2])) < 0.01
    assert float(penalty([0.0, 0.0, 0.0])) < 0.01
    # Heading east, 0.4 m between the starboard side and the quay: the starboard vertices
    # (stern corner, shoulder at 0.16 L from the stem, and the bow's at 0.8 of the half beam)
    # fall short of the 1 m margin by 0.6 m, 0.6 m and 0.6 − 0.2 × half beam... (hand geometry)
    x = quay_x + half_b + 0.4
    shortfalls = [1.0 - 0.4, 1.0 - 0.4, 1.0 - (0.4 + 0.2 * half_b)]
    expected = sum(max(s, 0.0) ** 2 for s in shortfalls)
    expected *= config.quay_clearance_weight * config.cost_scale
    assert float(penalty([x, berth_y, math.pi / 2])) == pytest.approx(expected, rel=0.02)
    assert half_l > 0  # the bow point sits on the centreline, 3.6 m further off


def test_the_reference_offsets_the_berth_and_crabs_into_the_current_far_from_it():
    task, world = resolve_options(plant="realistic")
    policy = NMPCPolicy.from_values(task, world, NMPCConfig.preset("realistic", compiled=False))
    far_s = task.route.parameter_at(100.0)  # 100 m from the start: the first, northward leg
    ref = np.zeros((3, 5))
    for row, s, u_d in zip(ref, (0.0, 1.0, far_s), (0.0, 0.0, 1.5), strict=True):
        x, y, dx, dy, *_ = task.route.evaluate(s)
        row[:] = (x, y, math.atan2(dy, dx), u_d, s)
    current = (0.0, -1.5)  # 1.5 m/s towards the west, across the northward leg
    rows = policy._shaped(ref, current)
    berth = task.port.berth
    # At the berth: 0.5 m off the quay (north here), the berth's heading.
    assert rows[0, 0] == pytest.approx(berth[0] + 0.5) and rows[1, 0] == pytest.approx(berth[1])
    assert rows[2, 0] == pytest.approx(ref[1, 2])
    # Far out: the position untouched; the heading the water-relative course that keeps the
    # ground track on the route at 1.5 m/s in the current: about 45° east of the route's
    # (nearly northward) heading, exactly the course of ground velocity less the current.
    assert rows[0, 1] == ref[2, 0] and rows[1, 1] == ref[2, 1]
    psi = ref[2, 2]
    course = math.atan2(1.5 * math.sin(psi) + 1.5, 1.5 * math.cos(psi))
    assert abs(psi) < 0.05 and rows[2, 1] == pytest.approx(course, abs=1e-9)
    assert rows[2, 1] - psi == pytest.approx(math.radians(45.0), abs=0.03)
    # The paper's preset: the route's reference.
    paper = NMPCPolicy.from_values(task, world, NMPCConfig())
    np.testing.assert_array_equal(paper._shaped(ref, current), ref[1:, :3].T)


def test_in_the_hold_the_reference_moves_to_the_hold_station_over_its_ramp():
    from baselines.controllers.hold import HOLD_STATION_RAMP, station_offset

    # The station at 3 σ of the sensors, within [the hold offset, eq. (21)'s best 3.5 m].
    for sensors, expected in (("ideal", 0.5), ("rtk", 0.5), ("dgps", 2.25)):
        task, world = resolve_options(plant="realistic", sensors=sensors)
        assert station_offset(task, world, 0.5) == pytest.approx(expected)
    wide = dataclasses.replace(
        world, sensors=dataclasses.replace(world.sensors, position_sigma=2.0)
    )
    assert station_offset(task, wide, 0.5) == pytest.approx(3.5, abs=0.011)
    policy = NMPCPolicy.from_values(task, world, NMPCConfig.preset("realistic", compiled=False))
    n = policy.config.horizon
    berth = task.port.berth
    ref = np.zeros((n + 1, 5))
    ref[:] = (*berth, math.pi / 2, 0.0, 1.0)  # the governor's reference at the berth
    rows = policy._shaped(ref, (0.0, 0.0))
    calm = [0.0, 0.0, 0.0, 0.0]  # wind, current: the berth heading holds, no yaw
    # Arrival at t = 100 s (DGPS): every stage k (at 100 + 0.8 k s) shifts by (2.25 − 0.5) m
    # times the cosine ramp of its time since arrival, away from the quay (north here).
    first = policy._at_station(rows, 100.0, calm)
    later = policy._at_station(rows, 110.0, calm)  # the arrival time is kept from the first call
    for moved, since in ((first, 0.0), (later, 10.0)):
        t = since + 0.8 * np.arange(1, n + 1)
        ramp = 0.5 * (1 - np.cos(np.pi * np.minimum(t / HOLD_STATION_RAMP, 1.0)))
        np.testing.assert_allclose(moved[0], berth[0] + 0.5 + 1.75 * ramp, atol=1e-9)
        np.testing.assert_allclose(moved[1:], rows[1:], atol=1e-12)
    assert policy._at_station(rows, 200.0, calm)[0] == pytest.approx(berth[0] + 2.25)
    policy.reset()  # a new episode forgets the arrival
    assert policy._at_station(rows, 5.0, calm)[0, 0] < berth[0] + 0.6


def _holding(world, wind, current):
    from baselines.controllers.hold import Holding
    from mooring_gym.dynamics import ModelCoefficients

    lim, vessel = world.actuators, world.vessel
    hull = world.plant.hull_forces(vessel, lim)
    coeffs = ModelCoefficients.from_params(vessel, world.wind_coefficients, world.plant)
    return Holding(wind, current, coeffs, vessel, hull, lim.max_azimuth_force, lim.max_bow_force)


def test_the_hold_heading_turns_the_bow_up_only_where_the_berth_heading_cannot_hold():
    from baselines.controllers.hold import HOLD_MARGIN, HOLD_SHARE, hold_heading, hold_pose
    from mooring_gym.berth import hold_station_offset, mooring_margin
    from mooring_gym.dynamics import station_keeping

    task, world = resolve_options(plant="realistic", sensors="rtk")
    berth = task.port.berth_heading
    quay = task.port.quay
    station = hold_station_offset(task.port, task.criterion)
    x, y = task.port.berth[0] + station * quay.nx, task.port.berth[1] + station * quay.ny
    # The share against station_keeping's own thrusts, by hand.
    calm = _holding(world, (0.0, 0.0), (1.0, 0.0))
    hold = station_keeping(berth, (0.0, 0.0), (1.0, 0.0), *calm[2:])
    assert calm.share(berth) == pytest.approx(
        max(hold.azimuth_force / hold.azimuth_available, abs(hold.bow_force) / hold.bow_available)
    )
    # Still water and a beam current the berth heading holds within the share: no yaw, no
    # move (RTK's 3 σ is below the 0.5 m hold offset).
    assert hold_pose(task, world, 0.5, _holding(world, (0.0, 0.0), (0.0, 0.0)))[:2] == (0.5, 0.0)
    assert calm.share(berth) < HOLD_SHARE
    assert hold_pose(task, world, 0.5, calm)[:2] == (0.5, 0.0)
    # Heavy seed 10's mean wind and current (1.9 m/s along the quay): beam-on the bow cannot
    # hold (a share above 1). At the 0.5 m offset eq. (21)'s margin allows 1° of yaw; at the
    # station of most margin 10° (4.5 − 20 sin δ ≥ 1), where bowing up takes about half: the
    # pose moves out and turns, by the yaw of the least share, checked against every degree.
    heavy = _holding(world, (19.2, -5.5), (0.53, 1.93))
    assert heavy.share(berth) > 1.0
    allowed = [
        d
        for d in np.radians(np.arange(-12, 13))
        if mooring_margin(task.port, task.criterion, x, y, berth + d) >= HOLD_MARGIN
    ]
    assert math.degrees(max(abs(d) for d in allowed)) == pytest.approx(10.0)
    best = min(heavy.share(berth + d) for d in allowed)
    assert best > HOLD_SHARE and best < 0.6 * heavy.share(berth)
    yaw, share = hold_heading(task, station, heavy)
    assert yaw in allowed and share == pytest.approx(best) == heavy.share(berth + yaw)
    near_yaw, near_share = hold_heading(task, 0.5, heavy)
    assert abs(near_yaw) <= math.radians(1.0) + 1e-12 and near_share > 1.0 > share
    pose = hold_pose(task, world, 0.5, heavy)
    assert pose.offset == pytest.approx(station) and pose.yaw == yaw
    # 90 % of that disturbance: the near station holds within the thrusters (a share between
    # HOLD_SHARE and 1), so the vessel stays there, though the far station would take less.
    strong = _holding(world, (0.9 * 19.2, -0.9 * 5.5), (0.9 * 0.53, 0.9 * 1.93))
    near_yaw, near_share = hold_heading(task, 0.5, strong)
    assert HOLD_SHARE < near_share <= 1.0 and hold_heading(task, station, strong)[1] < near_share
    assert hold_pose(task, world, 0.5, strong) == (0.5, near_yaw, near_share)


def _smooth(x):
    """The penalty's documented smooth max(0, x), ε = 0.1 m."""
    return 0.5 * (x + math.sqrt(x * x + 0.01))


def _hook_term(clear_of_safety, margin=0.5):
    """One hook's term: the smooth shortfall of its offset less s_safety, squared."""
    return _smooth(margin - clear_of_safety) ** 2


def test_the_hook_clearance_is_the_squared_shortfall_of_both_hooks_inside_the_safety_margin():
    task, world = resolve_options(plant="realistic")
    config = NMPCConfig(hook_clearance=0.5)  # hooks only, not the hull
    penalty = _penalty(NMPCPolicy.from_values(task, world, config))
    berth_x, berth_y = task.port.berth
    weight = config.quay_clearance_weight * config.cost_scale
    # At the berth the hooks are 7 m off the quay, 1 m beyond s_safety = 6 m: clear but for
    # the smoothing (0.024 a hook, the cost of 15 cm of position error).
    at_berth = float(penalty([berth_x, berth_y, math.pi / 2]))
    assert at_berth == pytest.approx(weight * 2 * _hook_term(1.0), rel=1e-3) and at_berth < 0.05
    # 0.8 m nearer the quay: both hooks 0.2 m beyond s_safety, 0.3 m short of the margin.
    near = float(penalty([berth_x - 0.8, berth_y, math.pi / 2]))
    assert near == pytest.approx(weight * 2 * _hook_term(0.2), rel=1e-3)
    assert near > 100 * at_berth
    # Turned 2° at the berth: the bow hook 20 sin 2° = 0.70 m nearer the quay, the stern hook
    # as much further; only the bow hook falls short, by 0.5 − (1 − 0.70).
    turned = float(penalty([berth_x, berth_y, math.pi / 2 + math.radians(2.0)]))
    lateral = 20.0 * math.sin(math.radians(2.0))
    expected = _hook_term(1.0 - lateral) + _hook_term(1.0 + lateral)
    assert turned == pytest.approx(weight * expected, rel=1e-3)


def test_the_hook_clearance_follows_the_reference_and_never_holds_the_vessel_back():
    # The bow turned 8° towards the quay on the route's line (7 m off the quay), the bow hook
    # 20 sin 8° = 2.8 m in: short of its margin by 2.3 m wherever the CoG is along the quay,
    # before its start or at the berth, so moving on costs nothing; the term's weight is the
    # reference's, 0 more than a ship length before the berth (the NLP's 4th reference row).
    task, world = resolve_options(plant="realistic")
    config = NMPCConfig.preset("realistic", compiled=False, quay_clearance=None)  # hooks only
    policy = NMPCPolicy.from_values(task, world, config)
    penalty = _penalty(policy)
    psi = math.pi / 2 + math.radians(8.0)  # heading east, the bow turned south (to the quay)
    berth_x = task.port.berth[0]
    ys = (task.port.quay_start[1] - 20.0, 330.0, task.port.berth[1])
    values = [float(penalty([berth_x, y, psi])) for y in ys]
    lateral = 20.0 * math.sin(math.radians(8.0))
    weight = config.quay_clearance_weight * config.cost_scale
    by_hand = weight * (_hook_term(1.0 - lateral) + _hook_term(1.0 + lateral))
    assert values == pytest.approx([by_hand] * 3, rel=1e-9)
    assert float(_penalty(policy, 0.0)([berth_x, ys[0], psi])) == 0.0
    ref = np.zeros((3, 5))
    for row, s in zip(ref, (0.0, 1.0 - 30.0 / task.route.length, 1.0), strict=True):  # D = L(1 − s)
        x, y, dx, dy, *_ = task.route.evaluate(s)
        row[:] = (x, y, math.atan2(dy, dx), 1.0, s)
    hook_rows = policy._shaped(ref, (0.0, 0.0))[3]
    assert hook_rows[0] == pytest.approx(0.5 * (1.0 + math.cos(math.pi * 30.0 / task.loa)))
    assert hook_rows[1] == pytest.approx(1.0)
    far = np.array([ref[0], ref[0], ref[0]])
    far[1:, 4] = 1.0 - 90.0 / task.route.length
    assert policy._shaped(far, (0.0, 0.0))[3] == pytest.approx([0.0, 0.0])


def test_the_turning_heading_weight_applies_only_where_the_bends_cap_the_speed():
    config = NMPCConfig.preset("realistic", compiled=False)
    assert config.turning_heading_weight == pytest.approx(1e6 * (55.0 / 2) ** 2, rel=0.01)
    weights = {}
    for actuators in ("paper", "realistic"):
        task, world = resolve_options(plant="realistic", actuators=actuators)
        policy = NMPCPolicy.from_values(task, world, config)
        weights[actuators] = policy._heading_weight()
        assert bool(policy.profile.bend_distances) == (actuators == "realistic")
    # The paper's 700 kN turn every bend at cruise: the paper's Q_ψ, the preset's NLP unchanged.
    assert weights == {"paper": 1e8, "realistic": 7.5e8}
    # Without the planned approach there is no cap to read: Q_ψ everywhere.
    task, world = resolve_options(plant="realistic", actuators="realistic")
    eq14 = NMPCPolicy.from_values(
        task, world, NMPCConfig.preset("realistic", approach="paper", compiled=False)
    )
    assert eq14._heading_weight() == 1e8
    with pytest.raises(ValueError, match="turning_heading_weight"):
        NMPCConfig(turning_heading_weight=-1.0)
