import math

import casadi
import numpy as np
import pytest
from scipy.optimize import brentq

from mooring_gym.dynamics import ModelCoefficients, rk4_step, state_derivative, velocity_over_ground
from mooring_gym.thrusters import allocate_thrust, rate_limit_azimuth, thrust_forces
from mooring_gym.vessel import KEMPENAAR_LOADED
from mooring_gym.wind import WindCoefficients, wind_load

WC = WindCoefficients()
DT = 0.4


def coeffs(vessel=KEMPENAAR_LOADED, windage=True):
    if not windage:
        vessel = vessel.replace(area_frontal=0.0, area_lateral=0.0)
    return ModelCoefficients.from_params(vessel, WC)


def simulate(state, inputs, wind, current, c, seconds, dt=DT):
    for _ in range(round(seconds / dt)):
        state = rk4_step(state, inputs, wind, current, c, dt)
    return state


def test_steady_surge_speed_is_thrust_over_damping():
    c = coeffs(windage=False)
    state = simulate((0, 0, 0, 0, 0, 0), (31.5e3, 0.0, 0.0), (0, 0), (0, 0), c, 800.0)
    assert state[3] == pytest.approx(31.5e3 / KEMPENAAR_LOADED.d11, rel=1e-6)
    assert state[3] == pytest.approx(2.0, abs=0.01)
    assert state[4] == pytest.approx(0.0, abs=1e-12) and state[5] == pytest.approx(0.0, abs=1e-12)


def test_steady_surge_in_still_air_includes_head_wind_drag():
    v = KEMPENAAR_LOADED
    c = coeffs()
    force = 31.5e3
    q = 0.5 * v.rho_air * WC.c_x * v.area_frontal
    # F = d11 u + q u² (the vessel's own motion is a head wind): positive root.
    u = (-v.d11 + math.sqrt(v.d11**2 + 4 * q * force)) / (2 * q)
    state = simulate((0, 0, 0, 0, 0, 0), (force, 0.0, 0.0), (0, 0), (0, 0), c, 800.0)
    assert state[3] == pytest.approx(u, rel=1e-5)


def test_free_surge_decay_is_exponential():
    v = KEMPENAAR_LOADED
    c = coeffs(windage=False)
    t = 40.0
    state = simulate((0, 0, 0, 2.0, 0, 0), (0, 0, 0), (0, 0), (0, 0), c, t)
    expected = 2.0 * math.exp(-v.d11 / v.mass_matrix[0, 0] * t)
    assert state[3] == pytest.approx(expected, rel=1e-7)
    # Distance sailed: ∫ u dt = u0 T (1 - e^{-t/T}).
    T = v.mass_matrix[0, 0] / v.d11
    assert state[0] == pytest.approx(2.0 * T * (1 - math.exp(-t / T)), rel=1e-7)


def test_vessel_drifts_with_the_current():
    c = coeffs(windage=False)
    current = (0.6, -0.8)  # 1 m/s towards south-east-ish
    state = simulate((10.0, 20.0, 0.3, 0, 0, 0), (0, 0, 0), (0, 0), current, c, 100.0)
    assert state[0] == pytest.approx(10.0 + 60.0, abs=1e-9)
    assert state[1] == pytest.approx(20.0 - 80.0, abs=1e-9)
    u, v = velocity_over_ground(state[2], state[3], state[4], current)
    assert math.hypot(u, v) == pytest.approx(1.0, abs=1e-12)


def test_drift_in_still_air_converges_to_current_minus_air_drag():
    v = KEMPENAAR_LOADED
    c = coeffs()
    # Heading along the current: the still air is a head wind at the drift speed u_g = 1 + u_r;
    # the surge balance 0 = q_x |w| w - d11 u_r with w = -u_g has a root in u_r ∈ (-1, 0).
    q = 0.5 * v.rho_air * WC.c_x * v.area_frontal
    u_r = brentq(lambda ur: -q * (1 + ur) ** 2 - v.d11 * ur, -1.0, 0.0)
    state = simulate((0, 0, 0, 0, 0, 0), (0, 0, 0), (0, 0), (1.0, 0.0), c, 1000.0)
    assert state[3] == pytest.approx(u_r, rel=1e-4)
    assert u_r < 0


def test_bow_thruster_steady_state_is_damping_inverse():
    v = KEMPENAAR_LOADED
    c = coeffs(windage=False)
    f_b = 2.0e4
    state = simulate((0, 0, 0, 0, 0, 0), (0.0, f_b, 0.0), (0, 0), (0, 0), c, 1500.0)
    expected = np.linalg.solve(v.damping_matrix[1:, 1:], [f_b, v.l_bow * f_b])
    np.testing.assert_allclose(state[4:], expected, rtol=1e-6)


def fossen_wind(u_rw, v_rw, vessel=KEMPENAAR_LOADED, wc=WC):
    """Eq. (4) written with the angle, from the vessel's velocity relative to the air."""
    speed2 = u_rw**2 + v_rw**2
    gamma = -math.atan2(v_rw, u_rw)
    q = 0.5 * vessel.rho_air * speed2
    return (
        -wc.c_x * math.cos(gamma) * vessel.area_frontal * q,
        wc.c_y * math.sin(gamma) * vessel.area_lateral * q,
        wc.c_n * math.sin(2 * gamma) * vessel.area_lateral * vessel.loa * q,
    )


@pytest.mark.parametrize("angle_deg", [0, 30, 75, 90, 135, 180, 225, 300])
def test_wind_load_equals_the_angle_form(angle_deg):
    c = coeffs()
    a = math.radians(angle_deg)
    w = (12.0 * math.cos(a), 12.0 * math.sin(a))  # air relative to the vessel, body frame
    got = wind_load(w[0], w[1], c.q_x, c.q_y, c.q_n)
    np.testing.assert_allclose(got, fossen_wind(-w[0], -w[1]), rtol=1e-6, atol=1e-3)


def test_wind_force_signs():
    c = coeffs()
    head = wind_load(-20.0, 0.0, c.q_x, c.q_y, c.q_n)  # air coming from ahead
    assert head[0] < 0 and head[1] == pytest.approx(0.0) and head[2] == pytest.approx(0.0)
    from_port = wind_load(0.0, 20.0, c.q_x, c.q_y, c.q_n)  # air moving to starboard
    assert from_port[1] > 0 and from_port[0] == pytest.approx(0.0)
    from_starboard = wind_load(0.0, -20.0, c.q_x, c.q_y, c.q_n)
    assert from_starboard[1] < 0
    # Wind on the starboard bow (coming from ahead-starboard): the bow turns to port, downwind.
    bow_quarter = wind_load(-14.0, -14.0, c.q_x, c.q_y, c.q_n)
    assert bow_quarter[2] < 0
    # 20 m/s beam wind on the loaded hull: 15-21 kN (data sheet).
    assert 15e3 <= from_port[1] <= 21e3


def test_wind_pushes_a_free_vessel_downwind():
    c = coeffs()
    state = simulate((0, 0, 0, 0, 0, 0), (0, 0, 0), (0.0, 20.0), (0, 0), c, 60.0)
    assert state[1] > 1.0  # moved east with an eastward-blowing wind


def test_rotation_invariance():
    c = coeffs()
    theta = 1.1
    rot = np.array([[math.cos(theta), -math.sin(theta)], [math.sin(theta), math.cos(theta)]])
    wind, current = np.array([8.0, -5.0]), np.array([0.4, 0.9])
    s0 = (5.0, -3.0, 0.2, 1.5, 0.2, 0.01)
    inputs = (2e5, -4e4, 0.3)
    a = simulate(s0, inputs, wind, current, c, 40.0)
    p = rot @ np.array(s0[:2])
    b = simulate((p[0], p[1], s0[2] + theta, *s0[3:]), inputs, rot @ wind, rot @ current, c, 40.0)
    np.testing.assert_allclose(rot @ np.array(a[:2]), b[:2], atol=1e-8)
    assert b[2] == pytest.approx(a[2] + theta, abs=1e-10)
    np.testing.assert_allclose(a[3:], b[3:], rtol=1e-10, atol=1e-12)


def random_cases(n, seed=0):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield (
            tuple(rng.normal(size=6) * [100, 100, 2, 2, 0.5, 0.05]),
            (rng.uniform(-7e5, 7e5), rng.uniform(-1.5e5, 1.5e5), rng.uniform(-math.pi, math.pi)),
            tuple(rng.normal(size=2) * 10),
            tuple(rng.normal(size=2)),
        )


def test_numpy_batch_equals_scalar_evaluation():
    c = coeffs()
    cases = list(random_cases(64))
    states = np.array([k[0] for k in cases]).T
    inputs = np.array([k[1] for k in cases]).T
    wind = np.array([k[2] for k in cases]).T
    current = np.array([k[3] for k in cases]).T
    batch = np.array(rk4_step(states, inputs, wind, current, c, DT, np))
    for j, (s, u, w, cur) in enumerate(cases):
        np.testing.assert_allclose(
            batch[:, j], rk4_step(s, u, w, cur, c, DT), rtol=1e-13, atol=1e-12
        )


def test_several_steps_equal_repeated_single_steps():
    c = coeffs()
    for s, u, w, cur in random_cases(10, seed=2):
        once = rk4_step(rk4_step(s, u, w, cur, c, DT), u, w, cur, c, DT)
        assert rk4_step(s, u, w, cur, c, DT, steps=2) == once


def test_casadi_evaluation_equals_float_evaluation():
    c = coeffs()
    x = casadi.SX.sym("x", 6)
    u = casadi.SX.sym("u", 3)
    p = casadi.SX.sym("p", 4)
    xs = [x[i] for i in range(6)]
    args = ([u[0], u[1], u[2]], [p[0], p[1]], [p[2], p[3]])
    f = casadi.Function("f", [x, u, p], [casadi.vertcat(*state_derivative(xs, *args, c, casadi))])
    step = casadi.Function("F", [x, u, p], [casadi.vertcat(*rk4_step(xs, *args, c, 0.8, casadi))])
    for s, inp, w, cur in random_cases(20, seed=1):
        pv = [*w, *cur]
        np.testing.assert_allclose(
            np.array(f(s, inp, pv)).ravel(),
            state_derivative(s, inp, w, cur, c),
            rtol=1e-12,
            atol=1e-12,
        )
        np.testing.assert_allclose(
            np.array(step(s, inp, pv)).ravel(),
            rk4_step(s, inp, w, cur, c, 0.8),
            rtol=1e-12,
            atol=1e-12,
        )
    # The floor under the wind speed keeps the Jacobian finite at zero relative wind.
    jac = casadi.Function("J", [x, u, p], [casadi.jacobian(f(x, u, p), x)])
    assert np.all(np.isfinite(np.array(jac([0, 0, 0, 0, 0, 0], [0, 0, 0], [0, 0, 0, 0]))))


def test_allocation_inverts_thrust_forces():
    v = KEMPENAAR_LOADED
    rng = np.random.default_rng(3)
    for _ in range(50):
        tau = rng.normal(size=3) * [1e5, 5e4, 1e6]
        f_t, f_b, alpha = allocate_thrust(*tau, v.l_azimuth, v.l_bow)
        assert f_t >= 0
        np.testing.assert_allclose(
            thrust_forces(f_t, f_b, alpha, v.l_azimuth, v.l_bow), tau, rtol=1e-9, atol=1e-6
        )


def test_azimuth_rate_limit_turns_the_short_way():
    step = math.radians(6.0)
    assert rate_limit_azimuth(0.0, 1.0, step) == pytest.approx(step)
    assert rate_limit_azimuth(0.0, -1.0, step) == pytest.approx(-step)
    assert rate_limit_azimuth(0.0, 0.05, step) == pytest.approx(0.05)
    # From 178° to -178°: 4° the short way, across ±180°.
    got = rate_limit_azimuth(math.radians(178), math.radians(-178), step)
    assert got == pytest.approx(math.radians(-178))
    # 90° takes 15 steps of 6°, i.e. 6 s at 15 °/s.
    a = 0.0
    for k in range(20):
        a = rate_limit_azimuth(a, math.pi / 2, step)
        if k == 13:
            assert a < math.pi / 2 - 1e-9
    assert a == pytest.approx(math.pi / 2)


def test_paper_thrusters_hold_heavy_wind_and_current_from_any_direction():
    from mooring_gym.dynamics import station_keeping_force
    from mooring_gym.thrusters import PAPER_ACTUATORS, REALISTIC_ACTUATORS

    v = KEMPENAAR_LOADED
    c = coeffs()
    worst_t = worst_b = 0.0
    for wd in np.linspace(0, 2 * math.pi, 49):
        for cd in np.linspace(0, 2 * math.pi, 49):
            wind = (20 * math.cos(wd), 20 * math.sin(wd))
            current = (2 * math.cos(cd), 2 * math.sin(cd))
            tau = station_keeping_force(math.pi / 2, wind, current, c, v.mass_matrix)
            # Holding that force keeps the vessel at rest: ν̇_r = 0 with this thrust.
            f_t, f_b, alpha = allocate_thrust(*tau, v.l_azimuth, v.l_bow)
            c_, s_ = math.cos(math.pi / 2), math.sin(math.pi / 2)
            state = (
                0,
                0,
                math.pi / 2,
                -(c_ * current[0] + s_ * current[1]),
                -(-s_ * current[0] + c_ * current[1]),
                0.0,
            )
            d = state_derivative(state, (f_t, f_b, alpha), wind, current, c)
            np.testing.assert_allclose(d, np.zeros(6), atol=1e-9)
            worst_t, worst_b = max(worst_t, f_t), max(worst_b, abs(f_b))
    # Data sheet: worst case ≈ 37 kN azimuth and ≈ 83 kN bow thrust (loaded).
    assert worst_t == pytest.approx(37e3, rel=0.1)
    assert worst_b == pytest.approx(83e3, rel=0.1)
    assert worst_t < PAPER_ACTUATORS.max_azimuth_force and worst_b < PAPER_ACTUATORS.max_bow_force
    assert worst_b > REALISTIC_ACTUATORS.max_bow_force  # the realistic bow thruster cannot


@pytest.mark.parametrize(
    ("plant", "actuators"), [("paper", "paper"), ("realistic", "paper"), ("realistic", "realistic")]
)
def test_a_steady_turn_holds_its_velocities_and_circles_at_u_over_r(plant, actuators):
    from mooring_gym.dynamics import steady_turn
    from mooring_gym.world import resolve_options

    _, world = resolve_options(plant=plant, actuators=actuators)
    v, lim = world.vessel, world.actuators
    hull = world.plant.hull_forces(v, lim)
    c = ModelCoefficients.from_params(v, world.wind_coefficients, world.plant)
    u, r = 1.5, 1.5 / 120.0
    turn = steady_turn(u, r, c, v, hull, lim.max_azimuth_force, lim.max_bow_force)
    assert 0.0 < turn.utilisation < 1.0  # within the limits: the envelope does not clamp it
    # Integrated with the env's RK4 for a minute, the thrusts keep ν_r where it started and the
    # track is the circle of radius |V|/r (V the speed over ground, still water).
    state = (0.0, 0.0, 0.0, u, turn.sway, r)
    inputs = (turn.azimuth_force, turn.bow_force, turn.azimuth_angle)
    track = [state]
    for _ in range(600):
        state = rk4_step(state, inputs, (0.0, 0.0), (0.0, 0.0), c, 0.1, hull=hull)
        track.append(state)
    np.testing.assert_allclose(state[3:], (u, turn.sway, r), rtol=1e-6, atol=1e-8)
    xy = np.array([(s[0], s[1]) for s in track])
    radius = math.hypot(u, turn.sway) / r
    # The turn's centre: radius off the start, square to the velocity over ground.
    course = math.atan2(turn.sway, u)
    centre = np.array([-radius * math.sin(course), radius * math.cos(course)])
    np.testing.assert_allclose(np.hypot(*(xy - centre).T), radius, rtol=1e-6)
    # No drift does better: the share is the least over the searched sways.
    for beta in np.linspace(-0.8, 0.8, 17):
        other = steady_turn(u, r, c, v, hull, lim.max_azimuth_force, lim.max_bow_force, (beta,))
        assert other.utilisation >= turn.utilisation - 1e-12
