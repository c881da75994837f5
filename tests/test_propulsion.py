"""The propeller, the engine's envelope and the bow thruster against closed forms and published
values."""

import math

import gymnasium as gym
import numpy as np
import pytest

import mooring_gym
from mooring_gym.dynamics import ModelCoefficients, VesselState, state_derivative
from mooring_gym.propulsion import (
    KEMPENAAR_POWER,
    WAGENINGEN_KQ,
    WAGENINGEN_KT,
    Engine,
    PowerModel,
    Propeller,
    TunnelThruster,
)
from mooring_gym.thrusters import PAPER_ACTUATORS, REALISTIC_ACTUATORS, ActuatorLimits
from mooring_gym.vessel import KEMPENAAR_LOADED
from mooring_gym.wind import WindCoefficients

RHO = 1000.0


def test_the_series_tables_have_the_published_size_and_end_terms():
    # Oosterveld & van Oossanen (1975): 39 thrust and 47 torque terms; first and last entries
    # as printed in Bernitsas, Ray & Kinley (1981), Tables 1 and 2.
    assert len(WAGENINGEN_KT) == 39 and len(WAGENINGEN_KQ) == 47
    assert WAGENINGEN_KT[0] == (0.00880496, 0, 0, 0, 0)
    assert WAGENINGEN_KT[-1] == (-0.00146564, 0, 3, 2, 2)
    assert WAGENINGEN_KQ[0] == (0.00379368, 0, 0, 0, 0)
    assert WAGENINGEN_KQ[-1] == (0.0000554194, 1, 6, 2, 2)
    # No two terms share exponents (a mistyped row would).
    for table in (WAGENINGEN_KT, WAGENINGEN_KQ):
        assert len({row[1:] for row in table}) == len(table)


def test_b4_70_open_water_curve_against_the_published_chart():
    # The B4-70 at P/D = 1.0 (Bernitsas et al. 1981's charts): K_T ≈ 0.45 and 10 K_Q ≈ 0.67 at
    # the bollard, zero thrust just above J = 1.0, peak efficiency ≈ 0.69 near J = 0.8.
    prop = Propeller(pitch_ratio=1.0, area_ratio=0.70, blades=4)
    kt0, kq0 = prop.coefficients(0.0)
    assert kt0 == pytest.approx(0.45, abs=0.01)
    assert 10 * kq0 == pytest.approx(0.67, abs=0.02)
    assert 1.0 < prop.zero_thrust_advance < 1.1
    j = np.linspace(0.05, 1.0, 200)
    kt, kq = prop.coefficients(j)
    efficiency = j * kt / (2 * math.pi * kq)
    assert float(efficiency.max()) == pytest.approx(0.69, abs=0.02)
    assert 0.75 < float(j[np.argmax(efficiency)]) < 0.9


@pytest.mark.parametrize("pitch", [0.6, 0.7, 1.0, 1.3])
def test_open_water_efficiency_stays_below_the_actuator_disk_bound(pitch):
    # Momentum theory (Rankine-Froude): no propeller beats the ideal efficiency
    # η_i = 2 / (1 + √(1 + C_T)), C_T = 8 K_T / (π J²), at the same loading.
    prop = Propeller(pitch_ratio=pitch)
    j = np.linspace(0.05, 0.95 * prop.zero_thrust_advance, 100)
    kt, kq = prop.coefficients(j)
    efficiency = j * kt / (2 * math.pi * kq)
    ideal = 2.0 / (1.0 + np.sqrt(1.0 + 8.0 * kt / (math.pi * j**2)))
    assert np.all(efficiency < ideal)
    assert np.all(kt > 0) and np.all(np.diff(kt) < 0)  # thrust falls with advance


def test_bollard_thrust_is_the_closed_form_of_the_binding_engine_limit():
    # At V = 0, J = 0: with the rated speed binding, T = ρ n_r² D⁴ K_T0; with the torque limit
    # binding, ρ n² D⁵ K_Q0 = Q_r gives T = Q_r K_T0 / (D K_Q0).
    prop = KEMPENAAR_POWER.propeller
    kt0, kq0 = prop.coefficients(0.0)
    n_r = KEMPENAAR_POWER.engine.rated_shaft_speed
    point = KEMPENAAR_POWER.maximum(0.0)
    assert point.shaft_speed == n_r  # the Kempenaar's propeller is speed-limited at the bollard
    assert point.thrust == pytest.approx(RHO * n_r**2 * prop.diameter**4 * kt0, rel=1e-12)
    weak = PowerModel(engine=Engine(rated_power=1.5e5))
    q_r = weak.engine.rated_torque
    point = weak.maximum(0.0)
    assert point.shaft_speed < weak.engine.rated_shaft_speed
    assert point.torque == pytest.approx(q_r, rel=1e-9)
    assert point.thrust == pytest.approx(q_r * kt0 / (prop.diameter * kq0), rel=1e-9)


def test_the_engine_never_exceeds_its_rated_power_torque_or_speed():
    for model in (KEMPENAAR_POWER, PowerModel(engine=Engine(rated_power=1.5e5))):
        eng = model.engine
        for inflow in np.linspace(0.0, 7.0, 29):
            point = model.maximum(float(inflow))
            assert point.shaft_speed <= eng.rated_shaft_speed + 1e-12
            assert point.torque <= eng.rated_torque * (1 + 1e-9)
            assert point.power <= eng.rated_power * (1 + 1e-9)
            # power = 2π n Q / η, the definition
            assert point.power == pytest.approx(
                2 * math.pi * point.shaft_speed * point.torque / eng.transmission_efficiency
            )


def test_bollard_pulls_against_the_data_sheet():
    # The data sheet's 40-60 kN (main) and 18-26 kN (bow); the propeller thrust within 10 % of
    # the bollard-pull rule 0.9 (D P_D)^(2/3) kN for an open propeller (Wärtsilä), with P_D the
    # power delivered to it at the bollard.
    assert 40.0e3 <= KEMPENAAR_POWER.bollard_pull <= 60.0e3
    bow = KEMPENAAR_POWER.bow.bollard_thrust
    assert 18.0e3 <= bow <= 26.0e3
    assert bow == pytest.approx(0.9e3 * (1.0 * 130.0) ** (2.0 / 3.0))
    point = KEMPENAAR_POWER.maximum(0.0)
    delivered_kw = point.power * KEMPENAAR_POWER.engine.transmission_efficiency / 1e3
    rule = 0.9e3 * (KEMPENAAR_POWER.propeller.diameter * delivered_kw) ** (2.0 / 3.0)
    assert point.thrust == pytest.approx(rule, rel=0.10)
    assert REALISTIC_ACTUATORS.max_azimuth_force == KEMPENAAR_POWER.bollard_pull
    assert REALISTIC_ACTUATORS.max_bow_force == bow
    assert PAPER_ACTUATORS.power is None  # the paper's thrusters stay an idealised actuator


@pytest.mark.parametrize("rated", [1.5e5, 3.0e5])
def test_the_envelope_polynomial_follows_the_solved_envelope(rated):
    model = PowerModel(engine=Engine(rated_power=rated))
    env = model.envelope
    keep = 1.0 - model.propeller.thrust_deduction
    for v in np.linspace(0.0, env.inflow_limit, 57):
        solved = keep * model.maximum(float(v)).thrust
        assert abs(env.ahead(float(v)) - solved) <= env.fit_error + 1e-9
    assert env.fit_error < 0.03 * model.bollard_pull
    # Beyond its range the envelope is held: V < 0 at the bollard value, V > limit at the end's.
    assert env.ahead(-2.0) == env.ahead(0.0)
    assert env.ahead(9.0) == env.ahead(env.inflow_limit)


def test_limit_caps_ahead_and_astern_thrust_by_the_inflow():
    env = KEMPENAAR_POWER.envelope
    bollard = KEMPENAAR_POWER.bollard_pull
    assert env.limit(1.0e6, 0.0) == pytest.approx(bollard)
    assert env.limit(-1.0e6, 0.0) == pytest.approx(-0.65 * bollard)
    assert env.limit(1.0e4, 3.0) == pytest.approx(1.0e4, rel=1e-14)  # within: the command
    assert env.limit(1.0e6, 3.0) == pytest.approx(env.ahead(3.0))
    assert env.ahead(3.0) < bollard
    # Astern while the vessel moves ahead (a crash stop): the reversed propeller's own inflow
    # is -V < 0, where it keeps its bollard value.
    assert env.limit(-1.0e6, 3.0) == pytest.approx(-0.65 * bollard)
    assert env.limit(-1.0e6, -3.0) == pytest.approx(-0.65 * env.ahead(3.0))


def test_the_smooth_bounds_sit_just_below_the_envelope_and_have_a_slope_at_zero_inflow():
    import casadi

    env = KEMPENAAR_POWER.envelope
    eps = 0.05
    # Below the true bounds by at most T_max(0) − T_max(ε/2): the envelope falls with V and the
    # smooth positive part lies in [max(V, 0), max(V, 0) + ε/2].
    worst = env.ahead(0.0) - env.ahead(eps / 2)
    assert 0.0 < worst < 0.002 * env.ahead(0.0)
    for v in np.linspace(-4.0, 4.0, 161):
        ahead, astern = env.smooth_bounds(float(v), math.sqrt, eps)
        true_ahead = env.limit(1.0e9, float(v))
        true_astern = -env.limit(-1.0e9, float(v))
        assert true_ahead - worst - 1e-9 <= ahead <= true_ahead + 1e-9
        assert true_astern - env.astern_factor * worst - 1e-9 <= astern <= true_astern + 1e-9
    # The clamp's kink at V = 0 is gone: a central difference of the symbolic bound's gradient
    # is continuous there, where max(V, 0)'s jumps from 0 to T_max'(0).
    v = casadi.SX.sym("v")
    ahead, _ = env.smooth_bounds(v, casadi.sqrt, eps)
    slope = casadi.Function("slope", [v], [casadi.gradient(ahead, v)])
    left, mid, right = (float(slope(x)) for x in (-1e-4, 0.0, 1e-4))
    assert abs(right - left) < 0.01 * abs(env.c1)  # the clamp jumps by |c₁|
    # The chain rule at V = 0: T_max'(ε/2) · ½ (the smooth part is ε/2 with slope ½ there).
    at = eps / 2
    slope_at = env.c1 + 2 * env.c2 * at + 3 * env.c3 * at**2 + 4 * env.c4 * at**3
    assert mid == pytest.approx(0.5 * slope_at, rel=1e-9)


def test_the_dynamics_feel_the_envelope_at_the_thrusters_inflow():
    plant = mooring_gym.PlantModel()  # the paper's hull, with the realistic thrusters' power
    hull = plant.hull_forces(KEMPENAAR_LOADED, REALISTIC_ACTUATORS)
    still_air = KEMPENAAR_LOADED.replace(area_frontal=0.0, area_lateral=0.0)  # no air drag
    coeffs = ModelCoefficients.from_params(still_air, WindCoefficients())
    m = KEMPENAAR_LOADED.mass_matrix[0, 0]
    calm = ((0.0, 0.0), (0.0, 0.0))
    for speed in (0.0, 2.0, 4.0):
        state = VesselState(0.0, 0.0, 0.0, speed, 0.0, 0.0)
        u_dot = state_derivative(state, (1.0e6, 0.0, 0.0), *calm, coeffs, math, hull)[3]
        expected = (KEMPENAAR_POWER.envelope.ahead(speed) - coeffs.d11 * speed) / m
        assert u_dot == pytest.approx(expected, rel=1e-12)
    # With the azimuth athwartships the inflow is the sway at the thruster, v + l_T r.
    state = VesselState(0.0, 0.0, 0.0, 0.0, 1.0, 0.02)
    inflow = 1.0 + KEMPENAAR_LOADED.l_azimuth * 0.02
    d = state_derivative(state, (1.0e6, 0.0, math.pi / 2), *calm, coeffs, math, hull)
    assert plant.hull_forces(KEMPENAAR_LOADED, None) is None  # the paper's model without it
    capped = (KEMPENAAR_POWER.envelope.ahead(inflow), 0.0, math.pi / 2)
    without = state_derivative(state, capped, *calm, coeffs, math, None)
    np.testing.assert_allclose(d[3:], without[3:], rtol=1e-9)


def test_envs_cap_the_thrust_at_speed_and_the_paper_preset_does_not():
    for name, capped in (("realistic", True), ("paper", False)):
        env = gym.make("InlineMooring-v0", actuators=name, plant="realistic").unwrapped
        hull = env.world.hull
        assert (hull.propeller is not None) == capped
    lim = ActuatorLimits("mine", 5.0e4, 2.0e4, 0.2, power=KEMPENAAR_POWER)
    assert lim.power is KEMPENAAR_POWER
    with pytest.raises(ValueError, match=r"ActuatorLimits\.power must be a PowerModel or None"):
        ActuatorLimits("mine", 5.0e4, 2.0e4, 0.2, power="diesel")


@pytest.mark.parametrize(
    ("make", "match"),
    [
        (lambda: Propeller(pitch_ratio=1.6), r"Propeller\.pitch_ratio must lie in \[0\.5, 1\.4\]"),
        (lambda: Propeller(blades=4.5), r"Propeller\.blades must be a whole number"),
        (lambda: Propeller(area_ratio=0.2), r"Propeller\.area_ratio"),
        (lambda: Engine(rated_power=0.0), r"Engine\.rated_power"),
        (lambda: TunnelThruster(diameter=-1.0), r"TunnelThruster\.diameter"),
        (lambda: PowerModel(engine="big"), r"PowerModel\.engine must be a Engine"),
    ],
)
def test_bad_propulsion_values_are_refused_by_name(make, match):
    with pytest.raises(ValueError, match=match):
        make()


def test_the_power_model_takes_nested_mappings_like_every_option():
    env = gym.make(
        "InlineMooring-v0",
        actuators={
            "name": "bigger",
            "max_azimuth_force": 6.0e4,
            "max_bow_force": 2.0e4,
            "max_azimuth_rate": 0.26,
            "power": {"engine": {"rated_power": 4.0e5}, "propeller": {"diameter": 1.7}},
        },
    ).unwrapped
    assert env.world.actuators.power == PowerModel(
        propeller=Propeller(diameter=1.7), engine=Engine(rated_power=4.0e5)
    )
    with pytest.raises(ValueError, match=r"actuators\.power\.engine: unknown key\(s\) \['rpm'\]"):
        gym.make("InlineMooring-v0", actuators={**vars_of(REALISTIC_ACTUATORS), "power": {
            "engine": {"rpm": 5.0}}})  # fmt: skip


def vars_of(limits):
    return {
        "name": limits.name,
        "max_azimuth_force": limits.max_azimuth_force,
        "max_bow_force": limits.max_bow_force,
        "max_azimuth_rate": limits.max_azimuth_rate,
    }


def test_station_keeping_counts_the_envelope_and_the_bow_loss_in_the_current():
    # Heading north in a 1 m/s current towards the south: the water meets the hull from ahead at
    # u_r = 1 m/s; the azimuth, pushing ahead, sees that inflow, the tunnel thruster loses
    # 1 / (1 + (1/1.25)²) of its thrust.
    from mooring_gym.dynamics import station_keeping

    plant = mooring_gym.REALISTIC_PLANT
    hull = plant.hull_forces(KEMPENAAR_LOADED, REALISTIC_ACTUATORS)
    coeffs = ModelCoefficients.from_params(KEMPENAAR_LOADED, WindCoefficients(), plant)
    hold = station_keeping(
        0.0, (0.0, 0.0), (-1.0, 0.0), coeffs, KEMPENAAR_LOADED, hull,
        REALISTIC_ACTUATORS.max_azimuth_force, REALISTIC_ACTUATORS.max_bow_force,
    )  # fmt: skip
    assert hold.azimuth_angle == pytest.approx(0.0, abs=1e-12)
    assert hold.azimuth_available == pytest.approx(KEMPENAAR_POWER.envelope.ahead(1.0))
    bow = REALISTIC_ACTUATORS.max_bow_force / (1.0 + (1.0 / 1.25) ** 2)
    assert hold.bow_available == pytest.approx(bow)
    assert hold.feasible and hold.azimuth_force < hold.azimuth_available
