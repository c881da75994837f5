"""Parameter randomisation against the data sheet's values and analytic motions."""

import math

import numpy as np
import pytest

from mooring_gym import REALISTIC_PLANT
from mooring_gym.envs.inline_mooring import InlineMooringEnv
from mooring_gym.hydrodynamics import SHALLOW_WATER_TABLE
from mooring_gym.randomisation import (
    LOADING_FIELDS,
    STANDARD_RANDOMISATION,
    ParameterRandomisation,
    draw_parameters,
    vessel_at_draught,
)
from mooring_gym.vessel import KEMPENAAR_BALLAST, KEMPENAAR_LOADED

# The data sheet's two loading conditions (VESSEL.md, "Inertia and hydrodynamics"), typed in.
SHEET = {
    1.4: {"mass": 4.09e5, "inertia_z": 7.46e7, "d11": 7.96e3, "d22": 1.57e4, "d33": 6.56e6,
          "Y_vdot": -2.56e5, "N_rdot": -5.27e7, "area_lateral": 154.0},
    2.6: {"mass": 7.88e5, "inertia_z": 1.435e8, "d11": 1.57e4, "d22": 3.96e4, "d33": 1.74e7,
          "Y_vdot": -7.28e5, "N_rdot": -1.33e8, "area_lateral": 90.0},
}  # fmt: skip


def test_loading_moves_each_preset_onto_the_other_and_halfway_is_the_mean():
    for vessel, draught in ((KEMPENAAR_LOADED, 1.4), (KEMPENAAR_BALLAST, 2.6)):
        moved = vessel_at_draught(vessel, draught)
        assert moved.draught == draught
        for name, value in SHEET[draught].items():
            assert getattr(moved, name) == pytest.approx(value, rel=1e-12), name
        for name in ("loa", "lpp", "beam", "l_azimuth", "l_bow"):  # the hull's geometry stays
            assert getattr(moved, name) == getattr(vessel, name)
    half = vessel_at_draught(KEMPENAAR_LOADED, 2.0)
    for name, low in SHEET[1.4].items():
        assert getattr(half, name) == pytest.approx(0.5 * (low + SHEET[2.6][name]), rel=1e-12)


def test_a_user_vessel_keeps_its_own_values_scaled_by_the_loading_ratio():
    # A loaded Kempenaar with 10 % more sway damping keeps its 10 % at every draught.
    custom = KEMPENAAR_LOADED.replace(d22=1.1 * KEMPENAAR_LOADED.d22)
    assert vessel_at_draught(custom, 1.4).d22 == pytest.approx(1.1 * 1.57e4, rel=1e-12)


def test_draws_are_uniform_within_the_documented_ranges():
    rng = np.random.default_rng(3)
    drawn = [draw_parameters(STANDARD_RANDOMISATION, KEMPENAAR_LOADED, rng) for _ in range(4000)]
    draught = np.array([p.vessel.draught for p in drawn])
    assert 1.4 <= draught.min() < 1.42 and 2.58 < draught.max() <= 2.6
    # Uniform on [1.4, 2.6]: mean 2.0, σ = 1.2/√12 = 0.3464; the mean's σ is 0.0055.
    assert draught.mean() == pytest.approx(2.0, abs=0.02)
    assert draught.std() == pytest.approx(1.2 / math.sqrt(12.0), rel=0.03)
    factors = np.array([p.factors for p in drawn])
    spreads = np.array([0.1, 0.2, 0.1, 0.2, 0.25])  # the docstring's half-widths
    assert np.all(np.abs(factors - 1.0) <= spreads)
    np.testing.assert_allclose(factors.mean(axis=0), 1.0, atol=0.015)
    np.testing.assert_allclose(factors.std(axis=0), spreads / math.sqrt(3.0), rtol=0.05)
    # The factors act on the vessel: its sway added mass is the loading's times the first.
    p = drawn[0]
    loading = vessel_at_draught(KEMPENAAR_LOADED, p.vessel.draught)
    assert p.vessel.Y_vdot == pytest.approx(loading.Y_vdot * p.factors[0], rel=1e-12)
    assert p.vessel.d33 == pytest.approx(loading.d33 * p.factors[1], rel=1e-12)
    assert p.vessel.area_frontal == pytest.approx(loading.area_frontal * p.factors[4], rel=1e-12)


def test_the_episode_vessel_drives_the_plant_a_free_surge_decay():
    # Paper plant, calm water, no thrust, v = r = 0: m' u̇ = −d11 u, so u(t) = u₀ exp(−d11 t/m')
    # with m' = m − X_u̇ of the episode's vessel; each seed draws its own decay. (No windage:
    # in calm air the moving hull would feel the air's drag too.)
    no_windage = KEMPENAAR_LOADED.replace(area_frontal=0.0, area_lateral=0.0)
    env = InlineMooringEnv(scenario="none", vessel=no_windage, plant={"randomisation": "standard"})
    rates = []
    for seed in (0, 1, 2):
        env.reset(seed=seed)
        x, y, psi = env.physical_state[:3]
        env.reset(seed=seed, options={"state": [x, y, psi, 1.5, 0.0, 0.0]})
        v = env.episode_vessel
        rate = v.d11 / (v.mass - v.X_udot)
        for _ in range(10):
            env.step(np.zeros(3, dtype=np.float32))
        assert env.physical_state.u_r == pytest.approx(1.5 * math.exp(-rate * 8.0), rel=1e-9)
        rates.append(rate)
    assert len(set(rates)) == 3
    nominal = KEMPENAAR_LOADED.d11 / (KEMPENAAR_LOADED.mass - KEMPENAAR_LOADED.X_udot)
    assert all(r != nominal for r in rates)


def test_shallow_water_follows_the_drawn_draught():
    # h = 4 m at T = 2.0 m is h/T = 2: the published factor on Y_v is 1.32 (Kijima's form
    # through the table, within 1 %); the sway damping at T = 2.0 m is the presets' mean.
    fixed = ParameterRandomisation(draught=(2.0, 2.0), added_mass=0.0, lift_damping=0.0,
                                   resistance=0.0, cross_flow_drag=0.0, wind_area=0.0)  # fmt: skip
    env = InlineMooringEnv(plant={"water_depth": 4.0, "randomisation": fixed})
    env.reset(seed=0)
    d22_half = 0.5 * (1.57e4 + 3.96e4)
    assert env.model.d22 == pytest.approx(d22_half * SHALLOW_WATER_TABLE[2.0][0], rel=0.01)


def test_no_randomisation_draws_nothing_and_keeps_the_vessel():
    runs = []
    for plant in ("paper", {"randomisation": "none"}, {"randomisation": None}):
        env = InlineMooringEnv(scenario="heavy", plant=plant)
        obs, _ = env.reset(seed=4)
        assert env.episode_vessel is env.world.vessel and env.episode_parameters is None
        runs.append((obs.tobytes(), env.np_random.random()))
    assert runs[0] == runs[1] == runs[2]


def test_the_corners_of_the_ranges_are_checked_at_construction():
    # 4 m of water suits the ballast draught (h/T 2.9) but not the loaded one the draws reach.
    with pytest.raises(ValueError, match=r"water_depth 3 m is 1.15 x the draught 2.6 m"):
        InlineMooringEnv(vessel="ballast", plant={"water_depth": 3.0, "randomisation": "standard"})
    InlineMooringEnv(vessel="ballast", plant={"water_depth": 3.0})  # without the draws: fine
    # A vessel outside the data sheet's draughts cannot be loaded along them.
    with pytest.raises(ValueError, match=r"needs a vessel draught in \[1.4, 2.6\]"):
        InlineMooringEnv(vessel=KEMPENAAR_LOADED.replace(draught=3.0),
                         plant={"randomisation": "standard"})  # fmt: skip


def test_bad_randomisation_values_raise_naming_the_field():
    cases = [
        ("heavy", "randomisation must be 'none', 'standard'"),
        ({"draught": (1.0, 2.0)}, r"draught must satisfy 1.4 <= low <= high <= 2.6"),
        ({"draught": (2.5, 2.0)}, r"draught must satisfy"),
        ({"draught": 2.0}, r"draught must be a \(low, high\) pair"),
        ({"lift_damping": 0.7}, r"lift_damping must lie in \[0, 0.5\]"),
        ({"wind_area": True}, "wind_area must be a finite real number"),
        ({"loading": 1.0}, r"unknown key\(s\) \['loading'\]"),
    ]
    for value, message in cases:
        with pytest.raises(ValueError, match=message):
            InlineMooringEnv(plant={"randomisation": value})


def test_realistic_randomised_plant_validates_and_every_field_is_documented():
    plant = REALISTIC_PLANT.replace(randomisation="standard")
    assert plant.randomisation is STANDARD_RANDOMISATION and not plant.is_paper
    env = InlineMooringEnv(plant=plant)
    env.reset(seed=0)
    assert env.episode_hull is not None and env.episode_hull != env.world.hull
    assert set(LOADING_FIELDS) <= set(KEMPENAAR_LOADED.__dataclass_fields__)
