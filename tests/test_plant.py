"""The plant's effects against published values and independent computations."""

import dataclasses
import math

import numpy as np
import pytest
from scipy.optimize import brentq

from mooring_gym import PAPER_PLANT, REALISTIC_PLANT, PlantModel, StartDistribution
from mooring_gym.dynamics import ModelCoefficients, VesselState, control_interval, rk4_step
from mooring_gym.envs.inline_mooring import InlineMooringEnv
from mooring_gym.hydrodynamics import (
    SHALLOW_WATER_TABLE,
    HullForm,
    ResistanceCoefficients,
    ShallowWaterResistance,
    hoerner_drag_coefficient,
    ittc1957_friction,
    lackenby_speed,
    shallow_water_factors,
    surge_resistance,
)
from mooring_gym.thrusters import REALISTIC_ACTUATORS
from mooring_gym.vessel import KEMPENAAR_BALLAST, KEMPENAAR_LOADED
from mooring_gym.wind import WindCoefficients

LOADED = KEMPENAAR_LOADED
CALM = ((0.0, 0.0), (0.0, 0.0))
ZERO_START = StartDistribution(0.0, 0.0, 0.0, 0.0)


def test_ittc_line_at_hand_computed_reynolds_numbers():
    # log10 Re = 7: 0.075 / 5² = 0.003; log10 Re = 9: 0.075 / 49.
    assert ittc1957_friction(1.0e7) == pytest.approx(0.003, rel=1e-12)
    assert ittc1957_friction(1.0e9) == pytest.approx(0.075 / 49.0, rel=1e-12)


def test_holtrop_mennen_reproduces_the_published_example():
    # Holtrop & Mennen (1982), the worked example: L 205 m, B 32 m, T 10 m, ∇ 37500 m³,
    # lcb -0.75 %, A_BT 20 m², h_B 4 m, C_M 0.98, C_WP 0.75, A_T 16 m², U-shaped stern,
    # 25 knots. Published: S 7381.45 m², 1 + k1 = 1.156, m1 = -2.1274, m2 = -0.17087,
    # λ = 0.6513, C_A = 0.000352, R_W = 557.11 kN.
    form = HullForm(0.98, 0.75, -0.75, 10.0, 1025.0, 1.1883e-6)
    c = ResistanceCoefficients.holtrop_mennen(
        205.0, 32.0, 10.0, 37500.0, form, bulb_area=20.0, bulb_height=4.0, transom_area=16.0
    )
    assert c.wetted_surface == pytest.approx(7381.45, rel=1e-4)
    assert c.form_factor == pytest.approx(1.156, abs=5e-4)
    assert c.m1 == pytest.approx(-2.1274, abs=1e-4)
    assert c.lam == pytest.approx(0.6513, abs=1e-4)
    assert c.correlation == pytest.approx(0.000352, abs=1e-6)
    speed = 25.0 * 1852.0 / 3600.0
    fn = c.froude_per_speed * speed
    assert c.m2_scale * math.exp(-0.1 / fn**2) == pytest.approx(-0.17087, abs=1e-4)
    friction_only = ResistanceCoefficients.holtrop_mennen(
        205.0, 32.0, 10.0, 37500.0, form, wave=False, bulb_area=20.0, bulb_height=4.0,
        transom_area=16.0,
    )  # fmt: skip
    wave = surge_resistance(speed, c) - surge_resistance(speed, friction_only)
    assert wave == pytest.approx(557.11e3, rel=2e-3)


@pytest.mark.parametrize("model", ["ittc1957", "holtrop_mennen"])
def test_steady_top_speed_is_the_root_of_thrust_equals_resistance(model):
    plant = PlantModel(surge_resistance=model)
    hull = plant.hull_forces(LOADED, None)
    still_air = LOADED.replace(area_frontal=0.0, area_lateral=0.0)  # no air drag on the hull
    c = ModelCoefficients.from_params(still_air, WindCoefficients(), plant)
    thrust = REALISTIC_ACTUATORS.max_azimuth_force
    root = brentq(lambda u: surge_resistance(u, hull.resistance) - thrust, 0.5, 30.0)
    state = VesselState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for _ in range(4000):  # 1600 s: many surge time constants
        state = rk4_step(state, (thrust, 0.0, 0.0), *CALM, c, 0.4, math, 1, hull)
    # Within the smoothing speed's effect: R is taken at √(u² + u0²), u0 = 0.01 m/s, which moves
    # the root by about u0²/u² relative.
    assert state.u_r == pytest.approx(root, rel=2e-5)
    assert 4.0 < root < 9.0  # a Kempenaar with 50 kN of bollard pull, not the 45 m/s of D_L
    # Doubling the speed takes about four times the thrust (quadratic resistance).
    r2, r4 = (surge_resistance(u, hull.resistance) for u in (2.0, 4.0))
    assert 3.5 < r4 / r2 < 4.6


def test_realistic_resistance_curve_and_top_speeds():
    hull = REALISTIC_PLANT.hull_forces(LOADED, None)
    top = brentq(lambda u: surge_resistance(u, hull.resistance) - 5.0e4, 0.5, 30.0)
    assert top == pytest.approx(5.55, abs=0.05)  # the figure docs/plant.md quotes


@pytest.mark.parametrize("vessel", [KEMPENAAR_LOADED, KEMPENAAR_BALLAST], ids=["loaded", "ballast"])
def test_resistance_rises_with_speed_and_is_smooth_across_the_regression_limit(vessel):
    curve = REALISTIC_PLANT.hull_forces(vessel, None).resistance
    speeds = np.linspace(0.01, 30.0, 20000)
    assert np.all(np.diff([surge_resistance(u, curve) for u in speeds]) > 0.0)
    limit = curve.froude_limit / curve.froude_per_speed  # Fn = 0.24: 5.5 m/s
    h = 1e-5
    left = (surge_resistance(limit, curve) - surge_resistance(limit - h, curve)) / h
    right = (surge_resistance(limit + h, curve) - surge_resistance(limit, curve)) / h
    assert right == pytest.approx(left, rel=1e-3)  # C¹: the tangent continues the curve


def test_shallow_water_factors_equal_the_table_and_vanish_in_deep_water():
    for ratio, published in SHALLOW_WATER_TABLE.items():
        np.testing.assert_allclose(shallow_water_factors(ratio), published, rtol=0.011)
    assert shallow_water_factors(1.5) == pytest.approx((1.91, 1.77, 1.93, 1.15), rel=0.006)
    assert shallow_water_factors(math.inf) == (1.0, 1.0, 1.0, 1.0)
    np.testing.assert_allclose(shallow_water_factors(1.0e6), 1.0, atol=1e-5)
    # At every depth, Kijima et al.'s closed form for Y_v, 1/(1 - T/h)^(0.4 C_B B/T) - T/h
    # (the published formula the table's Y_v comes from), within 1 %.
    c_b = LOADED.mass / (1000.0 * LOADED.lpp * LOADED.beam * LOADED.draught)
    for ratio in (1.25, 1.3, 1.75, 2.5, 3.0, 6.0):
        t = 1.0 / ratio
        kijima = 1.0 / (1.0 - t) ** (0.4 * c_b * LOADED.beam / LOADED.draught) - t
        assert shallow_water_factors(ratio)[0] == pytest.approx(kijima, rel=0.01)
    # Each factor grows monotonically towards shallower water.
    ratios = np.linspace(6.0, 1.2, 50)
    assert np.all(np.diff([shallow_water_factors(k) for k in ratios], axis=0) > 0)
    with pytest.raises(ValueError, match=r"h/T must be >= 1\.2"):
        shallow_water_factors(1.1)


def test_deep_water_is_the_deep_model():
    deep = ModelCoefficients.from_params(LOADED, WindCoefficients(), PlantModel(water_depth=None))
    very_deep = ModelCoefficients.from_params(
        LOADED, WindCoefficients(), PlantModel(water_depth=1.0e4)
    )
    assert deep == ModelCoefficients.from_params(LOADED, WindCoefficients())
    for name in ("d22", "d23", "d32", "d33"):
        assert getattr(very_deep, name) == pytest.approx(getattr(deep, name), rel=1e-3)
    shallow = ModelCoefficients.from_params(LOADED, WindCoefficients(), PlantModel(water_depth=3.9))
    assert shallow.d22 == pytest.approx(1.91 * LOADED.d22, rel=0.006)  # h/T = 1.5
    assert shallow.d33 == pytest.approx(1.77 * LOADED.d33, rel=0.006)


def _cross_flow_hull(depth=None):
    return PlantModel(cross_flow_drag=True, water_depth=depth).hull_forces(LOADED, None)


class _NoLinearDamping:
    d11 = d22 = d23 = d32 = d33 = 0.0


def test_beam_current_force_of_the_cross_flow_integral():
    # Hand computation: Hoerner's table at B/2T = 1.269 between (0.988, 0.8284) and
    # (1.308, 0.7599); Y = ½ ρ T C_D L v² for a uniform 2 m/s cross flow.
    ratio = LOADED.beam / (2.0 * LOADED.draught)
    c_d = 0.828415 + (ratio - 0.988002) * (0.759941 - 0.828415) / (1.30807 - 0.988002)
    assert hoerner_drag_coefficient(LOADED.beam, LOADED.draught) == pytest.approx(c_d, rel=1e-12)
    expected = 0.5 * 1000.0 * LOADED.draught * c_d * LOADED.lpp * 2.0**2
    assert expected == pytest.approx(216e3, rel=0.01)  # the data sheet's ≈ 216 kN
    _, y, n = _cross_flow_hull().damping(0.0, 2.0, 0.0, _NoLinearDamping, math)
    assert -y == pytest.approx(expected, rel=1e-12)
    assert n == pytest.approx(0.0, abs=1e-6 * expected)  # symmetric strips: no moment


def test_cross_flow_with_yaw_equals_a_hand_strip_sum_and_the_exact_integral():
    hull = _cross_flow_hull()
    v, r = 0.3, 0.02  # the flow changes sign along the hull (at x = -15 m)
    _, y, n = hull.damping(0.0, v, r, _NoLinearDamping, math)
    k = 0.5 * 1000.0 * LOADED.draught * hoerner_drag_coefficient(LOADED.beam, LOADED.draught)
    length, strips = LOADED.lpp, 20
    dx = length / strips
    xs = [-length / 2 + (i + 0.5) * dx for i in range(strips)]
    y_sum = -k * sum(abs(v + x * r) * (v + x * r) * dx for x in xs)
    n_sum = -k * sum(x * abs(v + x * r) * (v + x * r) * dx for x in xs)
    assert (y, n) == pytest.approx((y_sum, n_sum), rel=1e-12)
    # The exact integrals (w = v + x r): ∫ |w| w dx = [|w| w² / 3r], ∫ x |w| w dx by parts.
    fine = np.linspace(-length / 2, length / 2, 200001)
    flow = v + fine * r
    y_exact = -k * np.trapezoid(np.abs(flow) * flow, fine)
    n_exact = -k * np.trapezoid(fine * np.abs(flow) * flow, fine)
    primitive = lambda w: abs(w) * w**2 / (3.0 * r)  # noqa: E731
    assert y_exact == pytest.approx(
        -k * (primitive(v + r * length / 2) - primitive(v - r * length / 2)), rel=1e-6
    )
    assert y == pytest.approx(y_exact, rel=0.01) and n == pytest.approx(n_exact, rel=0.01)


def test_cross_flow_on_arrays_equals_each_vessel_in_floats_bit_for_bit():
    # The batched env's array form (in place, strips × vessels) against the float loop, for
    # two batch sizes in turn (the strip grid is cached per shape) and per-vessel scales.
    hull = REALISTIC_PLANT.hull_forces(LOADED, None)
    coeffs = ModelCoefficients.from_params(LOADED, WindCoefficients(), REALISTIC_PLANT)
    rng = np.random.default_rng(7)
    for n in (5, 3, 5):
        u, v, r = rng.uniform(-3.0, 5.0, n), rng.uniform(-2.0, 2.0, n), rng.uniform(-0.1, 0.1, n)
        scale = rng.uniform(0.8, 1.2, n) * hull.cross_flow_scale
        arrays = dataclasses.replace(hull, cross_flow_scale=scale)
        x, y, m = arrays.damping(u, v, r, coeffs, np)
        for i in range(n):
            one = dataclasses.replace(hull, cross_flow_scale=float(scale[i]))
            floats = one.damping(float(u[i]), float(v[i]), float(r[i]), coeffs, math)
            assert (x[i], y[i], m[i]) == floats


def test_bow_thruster_keeps_half_its_thrust_at_the_half_speed():
    hull = PlantModel(bow_half_speed=1.25).hull_forces(LOADED, None)
    # (F_T, cos α, sin α, F_B): the bow thruster alone, at the half speed and at rest.
    assert hull.thrust((0.0, 1.0, 0.0, 1.0e4), 1.25, 0.0, 0.0, -25.0, 24.0) == pytest.approx(
        (0.0, 5.0e3, 24.0 * 5.0e3)
    )
    at_rest = hull.thrust((0.0, 1.0, 0.0, 1.0e4), 0.0, 0.0, 0.0, -25.0, 24.0)
    assert at_rest == pytest.approx((0.0, 1.0e4, 2.4e5))


def _env(**plant):
    return InlineMooringEnv(plant=plant, start=ZERO_START)


def test_thrust_lag_reaches_63_percent_at_one_time_constant():
    env = _env(thrust_time_constant=1.6)  # two control steps of 0.8 s
    env.reset(seed=0)
    full = env.world.actuators.max_azimuth_force
    thrust = []
    for _ in range(10):
        env.step(np.array([1.0, 0.0, 0.0], dtype=np.float32))
        thrust.append(env.measurement().thrust[0] / full)
    expected = [1.0 - math.exp(-0.8 * (k + 1) / 1.6) for k in range(10)]
    np.testing.assert_allclose(thrust, expected, rtol=1e-12)
    assert thrust[1] == pytest.approx(1.0 - math.exp(-1.0))  # 63.2 % at t = τ
    # The commanded input is what the NMPC's input-change cost counts from.
    assert env.measurement().applied_input[0] == full


def test_a_dead_time_of_k_steps_shifts_the_response_by_exactly_k_steps():
    rng = np.random.default_rng(4)
    actions = rng.uniform(-1, 1, (40, 3)).astype(np.float32)
    delayed, prompt = _env(dead_time_steps=3), _env()
    delayed.reset(seed=2)
    prompt.reset(seed=2)
    states = []
    for a in actions:
        delayed.step(a)
        states.append(delayed.physical_state)
    zero = np.zeros(3, dtype=np.float32)
    shifted = []
    for a in [zero, zero, zero, *actions[:-3]]:
        prompt.step(a)
        shifted.append(prompt.physical_state)
    assert states == shifted  # the same bits


def test_paper_plant_is_the_paper_model_bit_for_bit():
    # The default, the preset, an all-off mapping: one trajectory, and it is rk4_step's of
    # eqs. (1)-(6) with D_L, step by step.
    rng = np.random.default_rng(7)
    actions = (rng.uniform(-0.3, 0.3, (40, 3)) + np.array([0.2, 0.0, 0.0])).astype(np.float32)
    envs = [
        InlineMooringEnv(scenario="heavy", start=ZERO_START),
        InlineMooringEnv(scenario="heavy", start=ZERO_START, plant="paper"),
        InlineMooringEnv(scenario="heavy", start=ZERO_START, plant={"name": "off"}),
    ]
    runs = []
    for env in envs:
        env.reset(seed=9)
        run = []
        for a in actions:
            obs, reward, terminated, truncated, _ = env.step(a)
            run.append((obs.tobytes(), reward, env.physical_state))
            if terminated or truncated:
                break
        runs.append(run)
    assert runs[0] == runs[1] == runs[2] and len(runs[0]) >= 10
    env = envs[0]
    env.reset(seed=9)
    for a in actions[:10]:
        before = env.physical_state
        env.step(a)
        f_t, f_b, alpha_now = env.measurement().applied_input
        d = env.disturbance
        expected = rk4_step(before, (f_t, f_b, alpha_now), d.wind, d.current, env.model, 0.4,
                            math, 2)  # fmt: skip
        assert env.physical_state == expected


def test_control_interval_without_effects_is_rk4():
    c = ModelCoefficients.from_params(LOADED, WindCoefficients())
    state = VesselState(1.0, 2.0, 0.3, 1.5, -0.2, 0.01)
    inputs = (3.0e5, -5.0e4, 0.2)
    got, f_t, f_b = control_interval(state, inputs, (0.0, 0.0), (5.0, -3.0), (0.4, 0.2), c, 0.4,
                                     math, 2)  # fmt: skip
    assert got == rk4_step(state, inputs, (5.0, -3.0), (0.4, 0.2), c, 0.4, math, 2)
    assert (f_t, f_b) == inputs[:2]


def test_bad_plant_values_raise_naming_the_field():
    cases = [
        ("nope", r"plant must be one of \['paper', 'realistic'\]"),
        ({"surge_resistance": "cubic"}, "surge_resistance must be one of"),
        ({"water_depth": 2.0}, r"water_depth 2 m is 0.769 x the draught"),
        ({"water_depth": -1.0}, r"water_depth must lie in"),
        ({"thrust_time_constant": -0.5}, "thrust_time_constant must lie in"),
        ({"dead_time_steps": 1.5}, "dead_time_steps must be an integer"),
        ({"bow_half_speed": 0.0}, "bow_half_speed must lie in"),
        ({"cross_flow_drag": "yes"}, "cross_flow_drag must be True or False"),
        ({"depth": 4.0}, r"plant: unknown key\(s\) \['depth'\]"),
    ]
    for value, message in cases:
        with pytest.raises(ValueError, match=message):
            InlineMooringEnv(plant=value)
    # A hull the resistance regression does not cover is refused at construction.
    with pytest.raises(ValueError, match="prismatic coefficient"):
        InlineMooringEnv(plant="realistic", vessel=KEMPENAAR_BALLAST.replace(mass=8.0e5))


def test_realistic_plant_keeps_the_paper_plant_and_the_paper_kpis_untouched():
    assert PAPER_PLANT.is_paper and not REALISTIC_PLANT.is_paper
    assert PAPER_PLANT.hull_forces(LOADED, None) is None


# ------------------------------------------------------------ shallow-water resistance, Coriolis


def test_lackenby_speed_loss_is_the_published_closed_form_and_vanishes_in_deep_water():
    # Lackenby (1963): ΔV/V∞ = 0.1242 (A_M/h² − 0.05) + 1 − √tanh(g h / V∞²).
    area, depth, deep = 0.99 * 6.6 * 2.6, 4.0, 4.0
    loss = 0.1242 * (area / depth**2 - 0.05) + 1.0 - math.sqrt(math.tanh(9.81 * depth / deep**2))
    assert lackenby_speed(deep, depth, area) == pytest.approx(deep * (1.0 - loss), rel=1e-12)
    assert lackenby_speed(deep, 1.0e4, area) == pytest.approx(deep, rel=1e-6)
    # Below A_M/h² = 0.05 (the formula's lower limit) the blockage term is 0, not negative.
    assert lackenby_speed(2.0, 30.0, area) == pytest.approx(
        2.0 * math.sqrt(math.tanh(9.81 * 30.0 / 4.0)), rel=1e-12
    )


@pytest.mark.parametrize("vessel", [KEMPENAAR_LOADED, KEMPENAAR_BALLAST], ids=["loaded", "ballast"])
@pytest.mark.parametrize("depth", [3.2, 4.0, 6.0])
def test_shallow_water_speed_map_inverts_lackenby_by_root_finding(vessel, depth):
    area = 0.99 * vessel.beam * vessel.draught
    fit = ShallowWaterResistance.fit(depth, area)
    assert fit.fit_error < 5e-3  # the documented accuracy of the fitted inverse (0.5 % of V∞)
    assert fit.speed_limit <= 0.7 * math.sqrt(9.81 * depth) + 1e-12
    # The method's limiting speed: V_h(V∞) rises to a maximum, then falls; invert below it.
    grid = np.linspace(1e-3, 60.0, 60001)
    peak = float(grid[np.argmax(lackenby_speed(grid, depth, area))])
    for speed in np.linspace(0.05, fit.speed_limit, 25):
        root = brentq(lambda v, s=speed: lackenby_speed(v, depth, area) - s, 1e-3, peak)
        assert fit.deep_speed(speed) == pytest.approx(root, rel=fit.fit_error + 1e-9)
    # Beyond the fit: along the tangent, still rising (R keeps growing, smoothly).
    lim, h = fit.speed_limit, 1e-6
    left = (fit.deep_speed(lim) - fit.deep_speed(lim - h)) / h
    right = (fit.deep_speed(lim + h) - fit.deep_speed(lim)) / h
    assert right == pytest.approx(left, rel=1e-4) and right > 0.0


def test_shallow_water_resistance_factor_at_the_port_depth():
    # The loaded hull in 4 m of water: R_h(V) / R_∞(V) of 1.3-1.7 at 2-4 m/s by the issue's
    # independent Lackenby/Schlichting estimate (here 1.29-1.71), rising with speed.
    hull = PlantModel(
        surge_resistance="holtrop_mennen", water_depth=4.0, shallow_water_resistance=True
    ).hull_forces(LOADED, None)
    deep = PlantModel(surge_resistance="holtrop_mennen").hull_forces(LOADED, None)
    coeffs = ModelCoefficients.from_params(LOADED, WindCoefficients())
    factors = []
    for speed in (2.0, 3.0, 4.0):
        shallow_x = hull.damping(speed, 0.0, 0.0, coeffs, math)[0]
        deep_x = deep.damping(speed, 0.0, 0.0, coeffs, math)[0]
        factors.append(shallow_x / deep_x)
    assert all(1.25 <= f <= 1.75 for f in factors)
    assert factors == sorted(factors)
    with pytest.raises(ValueError, match="shallow_water_resistance needs a water_depth"):
        PlantModel(shallow_water_resistance=True)


def _coriolis_by_matrices(vessel, nu):
    """−C_RB(ν) ν − C_A(ν) ν (Fossen 2021, eqs. 6.43 and 6.52, 3 DOF, x_g = 0, M_A symmetric)
    without C_A's terms linear in (v, r) at the surge speed u (those are in Clarke's D_L)."""
    u, v, r = nu
    m = vessel.mass
    x_u, y_v = vessel.X_udot, vessel.Y_vdot
    y_r = 0.5 * (vessel.Y_rdot + vessel.N_vdot)
    c_rb = np.array([[0.0, 0.0, -m * v], [0.0, 0.0, m * u], [m * v, -m * u, 0.0]])
    a1, a2 = -x_u * u, -y_v * v - y_r * r  # M_A ν's surge and sway entries
    c_a = np.array([[0.0, 0.0, -a2], [0.0, 0.0, a1], [a2, -a1, 0.0]])
    force = -(c_rb @ nu) - (c_a @ nu)
    linear = np.array([0.0, x_u * u * r, (y_v - x_u) * u * v + y_r * u * r])  # in Clarke's D_L
    return force - linear


def test_coriolis_terms_equal_fossens_matrices_less_what_the_linear_derivatives_hold():
    hull = PlantModel(coriolis=True).hull_forces(LOADED, None)
    coeffs = ModelCoefficients.from_params(LOADED, WindCoefficients())
    rng = np.random.default_rng(3)
    for _ in range(50):
        nu = rng.uniform(-1, 1, 3) * [4.0, 1.0, 0.03]
        x, y, n = hull.damping(*nu, coeffs, math)
        damped = np.array(
            [
                -coeffs.d11 * nu[0],
                -coeffs.d22 * nu[1] - coeffs.d23 * nu[2],
                -coeffs.d32 * nu[1] - coeffs.d33 * nu[2],
            ]
        )
        np.testing.assert_allclose(
            [x, y, n], damped + _coriolis_by_matrices(LOADED, nu), rtol=1e-9, atol=1e-6
        )
    # In the route's 120 m bends at 2 m/s: the centripetal m u r of 26 kN that the paper's model
    # leaves out (the 28 kN also counts the added mass's −X_u̇ u r, which Clarke's Y_r
    # holds).
    _, y, _ = hull.damping(2.0, 0.0, 2.0 / 120.0, coeffs, math)
    assert y + coeffs.d23 * 2.0 / 120.0 == pytest.approx(-LOADED.mass * 2.0 * 2.0 / 120.0)
    assert LOADED.mass * 2.0 * 2.0 / 120.0 == pytest.approx(26.27e3, rel=1e-3)


def test_steady_turn_is_the_closed_form_balance_of_the_coriolis_model():
    # A steady turn of the paper's damping with the Coriolis terms, in still air: 0 = τ +
    # (−C ν) − D_L ν, solved by fsolve from Fossen's matrices, against the simulated end state.
    from scipy.optimize import fsolve

    plant = PlantModel(coriolis=True)
    hull = plant.hull_forces(LOADED, None)
    still = LOADED.replace(area_frontal=0.0, area_lateral=0.0)
    coeffs = ModelCoefficients.from_params(still, WindCoefficients())
    force, alpha = 1.6e4, math.radians(-20.0)  # about 1 m/s, where this model turns stably
    tau = np.array(
        [
            force * math.cos(alpha),
            force * math.sin(alpha),
            LOADED.l_azimuth * force * math.sin(alpha),
        ]
    )
    state = VesselState(0.0, 0.0, 0.0, 1.0, 0.0, 0.0)
    for _ in range(6000):  # 2400 s: tens of the slowest time constant
        state = rk4_step(state, (force, 0.0, alpha), *CALM, coeffs, 0.4, math, 1, hull)
    d_l = LOADED.damping_matrix

    def balance(nu):
        return tau + _coriolis_by_matrices(LOADED, nu) - d_l @ nu

    nu = fsolve(balance, [state.u_r, state.v_r, state.r], xtol=1e-13)
    np.testing.assert_allclose(balance(nu), 0.0, atol=1e-6)
    np.testing.assert_allclose([state.u_r, state.v_r, state.r], nu, rtol=1e-6, atol=1e-9)
    assert state.r > 0.0  # the azimuth to port of the stern turns the bow to starboard
    radius = math.hypot(state.u_r, state.v_r) / state.r
    # The closed form of the linear sway–yaw balance at this u (surge from the solve):
    # [d22, d23 + m u; d32, d33] [v, r] = [τ_v, τ_r].
    a = np.array([[d_l[1, 1], d_l[1, 2] + LOADED.mass * nu[0]], [d_l[2, 1], d_l[2, 2]]])
    v_lin, r_lin = np.linalg.solve(a, tau[1:])
    assert state.r == pytest.approx(r_lin, rel=1e-6)
    assert state.v_r == pytest.approx(v_lin, rel=1e-6)
    assert 50.0 < radius < 2000.0
