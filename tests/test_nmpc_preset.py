"""The NMPC presets: the paper's is the default, the realistic one's terms against closed forms."""

from __future__ import annotations

import math

import casadi
import numpy as np
import pytest

from baselines.controllers.approach import (
    BRAKING_SHARE,
    approach_time,
    braking_deceleration,
    planned_profile,
)
from baselines.controllers.nmpc import NMPC_PRESETS, NMPCConfig, NMPCPolicy, nmpc_config
from mooring_gym.world import resolve_options


def test_the_paper_preset_is_the_default_and_overrides_apply_on_top():
    assert NMPCConfig.preset() == NMPCConfig.preset("paper") == NMPCConfig()
    realistic = NMPCConfig.preset("realistic", horizon=30)
    assert realistic.horizon == 30 and realistic.estimator == "ekf"
    assert realistic.prediction_model == "plant" and realistic.approach == "paper"
    assert realistic.crab and realistic.quay_clearance == 1.0 and realistic.hold_offset == 0.5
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


def test_the_planned_ramp_brakes_within_its_share_and_meets_the_bow_speed_a_ship_length_out():
    task, world = resolve_options(plant="realistic", actuators="realistic")
    profile = planned_profile(task, world)
    d = np.linspace(0.01, profile.deceleration_length, 200_001)
    u = profile.ramp(d, np)
    # u du/dd by finite differences: the ramp's deceleration over ground.
    deceleration = np.max(u[1:] * np.diff(u) / np.diff(d))
    a_brake = braking_deceleration(world)
    speed_alongside = float(profile.ramp(task.loa, np))
    u_half = world.plant.bow_half_speed
    # L_d is the larger of the two requirements: the one that binds holds with equality.
    assert deceleration <= BRAKING_SHARE * a_brake * (1 + 1e-4)
    assert speed_alongside <= u_half * (1 + 1e-9)
    assert math.isclose(deceleration, BRAKING_SHARE * a_brake, rel_tol=1e-4) or math.isclose(
        speed_alongside, u_half, rel_tol=1e-9
    )
    # The realistic thrusters brake with their bollard thrust: 40.6 kN over m_11 (data sheet).
    assert a_brake == pytest.approx(40.6e3 / 850.2e3, rel=0.01)
    # The paper's thrusters and plant keep the paper's profile.
    task_p, world_p = resolve_options()
    assert planned_profile(task_p, world_p) == task_p.surge_profile


def test_approach_time_equals_a_rollout_of_the_governor_and_its_closed_form():
    task, world = resolve_options(plant="realistic")
    profile = planned_profile(task, world)
    arrival = task.criterion.arrival_distance
    d, t, dt, u = task.route.length, 0.0, 0.005, profile.cruise_speed
    while d > arrival:
        # eq. (14) with the creep floor, for a vessel at its desired speed
        u = profile.desired_surge(d, u, floor=profile.creep_speed)
        d -= u * dt
        t += dt
    planned = approach_time(task, profile)
    assert planned == pytest.approx(t, rel=1e-3)
    u_c, l_d = profile.cruise_speed, profile.deceleration_length
    closed = (task.route.length - l_d) / u_c - 2 * l_d / (math.pi * u_c) * math.log(
        math.tan(math.pi * arrival / (4 * l_d))
    )
    assert planned == pytest.approx(closed, rel=1e-4)
    # The realistic world's time to the berth and the hold fit the registration's 800 s with
    # room for a third more (the acceleration from rest, the settling, the disturbance).
    assert 1.5 * (planned + task.criterion.hold_duration) < task.max_duration


def _penalty(policy):
    z = casadi.SX.sym("z", 3)
    return casadi.Function("p", [z], [policy._quay_penalty(z)])


def test_the_soft_quay_clearance_is_the_squared_shortfall_of_the_hull_on_the_quay_side():
    task, world = resolve_options(plant="realistic")
    config = NMPCConfig.preset("realistic")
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
    policy = NMPCPolicy.from_values(task, world, NMPCConfig.preset("realistic"))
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
