"""The NMPC presets: the paper's is the default, the realistic one's terms against closed forms."""

from __future__ import annotations

import math

import casadi
import numpy as np
import pytest

from baselines.controllers.approach import (
    ALONGSIDE_FLOOR,
    BOW_MARGIN,
    BRAKING_SHARE,
    alongside_speed,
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
    # ... at the bow thruster's half-thrust speed alongside, the cruise speed far out.
    alongside = (d > 40.0) & (d <= 125.0)  # beyond the braking curve's 33 m
    assert np.allclose(u[alongside], world.plant.bow_half_speed)
    assert np.allclose(u[d >= 125.0 + profile.blend_length], 2.0)
    assert profile.blend_length > task.loa  # the weak thrusters need a longer blend
    assert profile.desired_surge(0.01) == 0.0  # within δ
    # The paper's thrusters and plant: no alongside cap, the braking curve of 700 kN only.
    task_p, world_p = resolve_options()
    paper = planned_profile(task_p, world_p)
    assert paper.alongside_speed == 2.0
    assert paper.desired_surge(1.0) == pytest.approx(math.sqrt(2 * 0.5 * 700e3 / 850.2e3 * 0.986))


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


def _penalty(policy):
    z = casadi.SX.sym("z", 3)
    return casadi.Function("p", [z], [policy._quay_penalty(z)])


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


def _smooth(x):
    """The penalty's documented smooth max(0, x), ε = 0.1 m."""
    return 0.5 * (x + math.sqrt(x * x + 0.01))


def _hook_term(clear_of_safety, margin=0.5):
    """One hook's term, alongside the quay (there c = smooth max(offset − s_safety, 0))."""
    return _smooth(margin - _smooth(clear_of_safety)) ** 2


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
