"""Gusts and the slowly varying current against their spectra, computed independently."""

import math

import numpy as np
import pytest
from scipy.integrate import quad

from mooring_gym import NO_GUSTS, STANDARD_GUSTS, GustModel, StartDistribution
from mooring_gym.envs.inline_mooring import InlineMooringEnv
from mooring_gym.gusts import (
    gust_series,
    gusts_at,
    harris_integral_time_scale,
    harris_spectrum,
    wind_series,
)

DT = 0.8
ZERO_START = StartDistribution(0.0, 0.0, 0.0, 0.0)


def harris_1971(f, kappa, mean_speed, length=1800.0):
    """Harris's spectrum as published: S(f) = 4 κ L V̄ / (2 + (f L / V̄)²)^(5/6)."""
    return 4.0 * kappa * length * mean_speed / (2.0 + (f * length / mean_speed) ** 2) ** (5 / 6)


def test_harris_spectrum_has_the_variance_and_integral_time_scale_of_the_published_form():
    mean, sigma = 12.0, 1.8
    total = quad(lambda f: harris_1971(f, 1.0, mean), 0, np.inf, limit=200)[0]
    assert total == pytest.approx(6.6779 * mean**2, rel=1e-4)  # 4 ∫(2 + x²)^(-5/6) dx = 6.68
    # Normalised to σ², the shape is Harris's.
    for f in (1e-4, 3e-3, 0.02, 0.4):
        assert harris_spectrum(f, sigma, mean, 1800.0) == pytest.approx(
            harris_1971(f, 1.0, mean) * sigma**2 / total, rel=1e-10
        )
    # Integral time scale S(0)/(4σ²) of the published form, and the figure the docs quote.
    t_u = harris_1971(0.0, 1.0, mean) / (4.0 * total)
    assert harris_integral_time_scale(mean, 1800.0) == pytest.approx(t_u, rel=1e-10)
    assert harris_integral_time_scale(10.0, 1800.0) == pytest.approx(15.1, abs=0.05)


def _series(model, wind, current, steps, seed=0):
    g = gust_series(model, wind, current, np.random.default_rng(seed), steps, DT, 5.0)
    return wind_series(model, g, DT, 50.0), g.current


def test_the_whole_series_is_the_step_by_step_one():
    g = gust_series(
        STANDARD_GUSTS, (12.0, -3.0), (0.5, 1.0), np.random.default_rng(2), 300, DT, 5.0
    )
    whole = wind_series(STANDARD_GUSTS, g, DT, 50.0)
    for k in range(300):
        wind, current = gusts_at(STANDARD_GUSTS, g, k, DT, 50.0)
        np.testing.assert_allclose(wind, whole[k], rtol=1e-13)
        assert current == tuple(g.current[k])


def test_wind_speed_series_has_the_mean_variance_and_time_scale_of_the_spectrum():
    mean = 10.0
    steps = 250_000  # 55 h: 100 periods of the lowest harmonic
    wind, _ = _series(STANDARD_GUSTS.replace(direction_ratio=0.0), (0.0, mean), (0.0, 0.0), steps)
    speed = np.hypot(wind[:, 0], wind[:, 1])
    sigma = STANDARD_GUSTS.turbulence_intensity * mean
    lo, hi = STANDARD_GUSTS.lowest_frequency, STANDARD_GUSTS.highest_frequency
    total = quad(lambda f: harris_1971(f, 1.0, mean), 0, np.inf, limit=200)[0]

    def spectrum(f):
        return harris_1971(f, 1.0, mean) * sigma**2 / total

    band = quad(spectrum, lo, hi, limit=400, points=[0.01, 0.1])[0]
    assert 0.9 < band / sigma**2 < 1.0  # the band holds most of the variance
    assert speed.mean() == pytest.approx(mean, abs=0.02 * sigma)
    assert speed.var() == pytest.approx(band, rel=0.03)
    # The integral of the autocorrelation up to 5 T_u, against the band's ∫ρ dτ (quadrature of
    # S(f) sin(2π f τ_m) / (2π f)).
    gust = speed - speed.mean()
    lags = int(5 * 15.1 / DT)
    acf = np.array([np.dot(gust[: steps - k], gust[k:]) / (steps - k) for k in range(lags + 1)])
    acf /= acf[0]
    sample = DT * (acf.sum() - 0.5 * (acf[0] + acf[-1]))  # trapezoid up to τ_m
    tau_m = lags * DT
    expected = (
        quad(
            lambda f: spectrum(f) * math.sin(2 * math.pi * f * tau_m) / (2 * math.pi * f),
            lo,
            hi,
            limit=2000,
        )[0]
        / band
    )
    assert sample == pytest.approx(expected, rel=0.1)
    assert 8.0 < sample < 15.1  # below the unbounded band's T_u, the same order


def test_direction_wander_and_current_are_gauss_markov_with_their_variance():
    steps = 400_000  # 1000 time constants of the current
    wind, current = _series(STANDARD_GUSTS, (8.0, 6.0), (1.0, 0.0), steps, seed=3)
    angle = np.unwrap(np.arctan2(wind[:, 1], wind[:, 0]))
    assert angle.mean() == pytest.approx(math.atan2(6.0, 8.0), abs=0.01)
    assert angle.std() == pytest.approx(0.8 * 0.145, rel=0.05)
    c_speed = np.hypot(current[:, 0], current[:, 1])
    c_angle = np.arctan2(current[:, 1], current[:, 0])
    assert c_speed.mean() == pytest.approx(1.0, abs=0.01)
    assert c_speed.std() == pytest.approx(0.1, rel=0.08)
    assert c_angle.std() == pytest.approx(math.radians(5.0), rel=0.08)
    # The autocorrelation of a first-order process at one time constant, e^-1, over an ensemble
    # of episodes (each starts in the stationary distribution).
    lag = int(300.0 / DT)
    ends = []
    for seed in range(3000):
        c = _series(STANDARD_GUSTS, (0.0, 0.0), (1.0, 0.0), lag + 1, seed=seed)[1]
        ends.append(np.hypot(c[[0, lag], 0], c[[0, lag], 1]))
    ends = np.array(ends)
    assert ends.std(axis=0) == pytest.approx([0.1, 0.1], rel=0.05)
    assert np.corrcoef(ends.T)[0, 1] == pytest.approx(math.exp(-1.0), abs=0.05)


def test_no_gusts_keeps_the_paper_episode_bit_for_bit_and_draws_nothing():
    rng = np.random.default_rng(1)
    actions = rng.uniform(-1, 1, (60, 3)).astype(np.float32)
    runs = []
    for gusts in (None, "none", NO_GUSTS, {"name": "calm", "turbulence_intensity": 0.0,
                                            "current_speed_ratio": 0.0,
                                            "current_direction_sigma": 0.0}):  # fmt: skip
        env = InlineMooringEnv(scenario="heavy") if gusts is None else (
            InlineMooringEnv(scenario="heavy", gusts=gusts))  # fmt: skip
        obs, _ = env.reset(seed=4)
        run = [obs.tobytes()]
        for a in actions:
            obs, reward, terminated, truncated, _ = env.step(a)
            run.append((obs.tobytes(), reward))
            if terminated or truncated:
                break
        runs.append((run, env.np_random.random()))  # the generator's next number too
    assert all(r == runs[0] for r in runs[1:])


def test_env_wind_and_current_follow_the_series_around_the_scenario_mean():
    env = InlineMooringEnv(scenario="heavy", gusts="standard", start=ZERO_START,
                           max_duration=400.0)  # fmt: skip
    env.reset(seed=2)
    mean = env.disturbance
    assert mean.wind_speed == pytest.approx(20.0) and mean.current_speed == pytest.approx(2.0)
    speeds, currents = [], []
    for _ in range(200):
        _, _, terminated, truncated, info = env.step(np.array([0.2, 0.0, 0.0], dtype=np.float32))
        d = info["disturbance"]
        assert env.measurement().disturbance.wind == (d["wind_north"], d["wind_east"])
        speeds.append(d["wind_speed"])
        currents.append(d["current_speed"])
        if terminated or truncated:
            break
    speeds = np.array(speeds)
    assert speeds.std() > 0.05 * 20.0  # it gusts
    assert abs(speeds.mean() - 20.0) < 3 * 0.145 * 20.0  # around the mean (160 s of it)
    assert np.ptp(currents) > 0.0 and abs(np.mean(currents) - 2.0) < 0.6


def test_gusts_move_the_vessel_differently_than_the_mean_wind():
    steady = InlineMooringEnv(scenario="heavy", start=ZERO_START)
    gusty = InlineMooringEnv(scenario="heavy", start=ZERO_START, gusts="standard")
    steady.reset(seed=6)
    gusty.reset(seed=6)
    assert steady.disturbance == gusty.disturbance  # the same draw of the mean
    a = np.array([0.1, 0.0, 0.0], dtype=np.float32)
    for _ in range(20):
        steady.step(a)
        gusty.step(a)
    assert steady.physical_state != gusty.physical_state


def test_bad_gust_values_raise_naming_the_field():
    cases = [
        ("storm", r"gusts must be one of \['none', 'standard'\]"),
        ({"turbulence_intensity": 0.9}, r"GustModel.turbulence_intensity must lie in \[0, 0.5\]"),
        ({"components": 0}, "GustModel.components must be an integer"),
        ({"lowest_frequency": 0.05, "highest_frequency": 0.01}, "must be below highest_frequency"),
        ({"highest_frequency": 1.0}, r"highest_frequency must lie in"),
        ({"direction_time_constant": -3.0}, "direction_time_constant must lie in"),
        ({"intensity": 0.1}, r"gusts: unknown key\(s\) \['intensity'\]"),
    ]
    for value, message in cases:
        with pytest.raises(ValueError, match=message):
            InlineMooringEnv(gusts=value)
    assert GustModel().turbulence_intensity == STANDARD_GUSTS.turbulence_intensity
