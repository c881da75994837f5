"""The hold bound (``mooring_gym.feasibility``) against a closed form of a vessel drifting astern.

On the paper's linear plant with the current along the berth heading, surge decouples from
sway and yaw: m₁₁ u̇_r = F − d₁₁ u_r with u over ground = u_r − v. The best a thruster of F can
do from an arrival (at most d_arr ahead of the berth, at most u_arr ahead over ground) is full
thrust ahead throughout, and the CoG's position along the quay is then

    x(t) = x₀ + u∞ t + (u₀ − u∞) τ (1 − e^(−t/τ)),  u∞ = F/d₁₁ − v,  τ = m₁₁/d₁₁.

The hold passes while both hooks stay within reach of their bollards, abeam of them 7 m off the
quay at the berth (6 m at the closest the safety distance allows): |x| ≤ √(r² − gap²). So the
strongest current the hold survives lies between v_lo (gap 7 m) and v_hi (gap 6 m), and the
static balance holds only up to F/d₁₁, well below: a drift through the reach passes the hold.
(Measured by bisection, the bound switches between 0.9990 and 1.0001 v_hi: its witness closes
the quay to the safety distance while it drifts.)
"""

from __future__ import annotations

import math

import gymnasium as gym
import pytest

import mooring_gym  # noqa: F401  (registers the env)
from mooring_gym.feasibility import HOLD_MARGIN, hold_bound
from mooring_gym.thrusters import PAPER_ACTUATORS

THRUST = 10_000.0  # N: a weak azimuth thruster, so the currents that matter are a knot or two
BOW_THRUST = 100.0  # N: next to none. (With the paper's 150 kN, a vessel yawed a few degrees
# pushes against the current with its bow thruster too, which the bound finds: it then holds
# 0.6 % beyond the azimuth thruster's closed form.)


def _critical_current(gap: float) -> float:
    """The closed form's strongest current [m/s] for hooks ``gap`` metres off the quay."""
    env = gym.make("InlineMooring-v0")
    base = env.unwrapped
    task, vessel = base.task, base.world.vessel
    crit, m = task.criterion, HOLD_MARGIN
    tau = vessel.mass_matrix[0][0] / vessel.d11
    hold = task.hold_checks_needed * task.control_dt
    x0, u0 = crit.arrival_distance - m, 0.9 * crit.arrival_speed  # the bound's arrival
    limit = math.sqrt((crit.reach - m) ** 2 - gap**2)
    growth = tau * (1.0 - math.exp(-hold / tau))
    # x(hold) = x0 + u∞ hold + (u0 − u∞) growth = −limit, solved for u∞, then v = F/d11 − u∞.
    terminal = -(limit + x0 + u0 * growth) / (hold - growth)
    return THRUST / vessel.d11 - terminal


def _bound(current: float) -> object:
    actuators = PAPER_ACTUATORS.replace(
        name="weak", max_azimuth_force=THRUST, max_bow_force=BOW_THRUST
    )
    env = gym.make("InlineMooring-v0", actuators=actuators, current=(0.0, -current))
    env.reset(seed=0)
    base = env.unwrapped
    assert math.isclose(base.task.port.berth_heading, math.pi / 2)  # the current runs astern
    return hold_bound(
        base.task, base.world, base.disturbance, base.episode_vessel, base.episode_hull
    )


def test_the_bound_brackets_the_closed_form_drift_and_exceeds_the_static_balance() -> None:
    crit_gap = 7.0  # the default berth's hooks off the quay
    v_lo = _critical_current(crit_gap)
    v_hi = _critical_current(6.0 + HOLD_MARGIN)
    static_limit = THRUST / 15_700.0
    assert static_limit < 0.5 * v_lo  # the case the static balance gets wrong
    inside = _bound(v_lo)
    assert inside.holdable, inside
    assert not inside.static_feasible  # the vessel cannot stand still, yet the hold passes
    assert inside.status == "witness"
    assert inside.drift_m > 5.0  # it passes drifting astern through the reach
    outside = _bound(1.01 * v_hi)
    assert not outside.holdable, outside
    assert outside.violation_m > 0.0


def test_an_episode_the_static_balance_holds_is_a_static_witness() -> None:
    bound = _bound(0.5 * THRUST / 15_700.0)
    assert bound.holdable and bound.static_feasible
    assert bound.status == "static"
    assert bound.drift_m == pytest.approx(0.0, abs=1e-6)


def test_the_smooth_max_bounds_max_from_above_within_half_its_epsilon():
    from mooring_gym.ops import smooth_max

    for a, b in ((0.0, 0.0), (1.0, -2.0), (-3.0, 0.5), (0.01, 0.0)):
        value = smooth_max(a, b, 0.1)
        assert max(a, b) <= value <= max(a, b) + 0.05 + 1e-12
        assert value == pytest.approx(0.5 * (a + b + math.hypot(a - b, 0.1)), rel=1e-15)
    assert smooth_max(0.0, 0.0, 0.1) == pytest.approx(0.05)  # the largest gap, at a = b
