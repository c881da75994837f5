import math

import numpy as np
import pytest

from mooring_gym.berth import DEFAULT_PORT
from mooring_gym.path import Route

ROUTE = Route(DEFAULT_PORT.waypoints)


def brute_force_closest(route, x, y, n=200_001):
    s = np.linspace(0.0, 1.0, n)
    pts = np.stack([sp(s) for sp in route._splines], axis=1)
    d = np.hypot(pts[:, 0] - x, pts[:, 1] - y)
    k = int(np.argmin(d))
    return s[k], d[k]


def test_chord_length_parameter_and_interpolation():
    w = np.array(DEFAULT_PORT.waypoints)
    chords = np.linalg.norm(np.diff(w, axis=0), axis=1)
    np.testing.assert_allclose(ROUTE.knots, np.concatenate([[0], np.cumsum(chords)]) / chords.sum())
    assert ROUTE.length == pytest.approx(chords.sum())
    for s, p in zip(ROUTE.knots, w, strict=True):
        np.testing.assert_allclose(ROUTE.point(float(s)), p, atol=1e-9)


def test_end_headings_follow_the_first_and_last_chords():
    assert ROUTE.heading(0.0) == pytest.approx(0.0, abs=1e-12)  # first leg due north
    assert ROUTE.heading(1.0) == pytest.approx(math.pi / 2, abs=1e-12)  # last leg due east


def test_spline_is_c2():
    for s in ROUTE.knots[1:-1]:
        lo = ROUTE.evaluate(float(s) - 1e-9)
        hi = ROUTE.evaluate(float(s) + 1e-9)
        np.testing.assert_allclose(lo, hi, rtol=1e-5, atol=1e-4)


def test_global_closest_point_matches_brute_force():
    rng = np.random.default_rng(0)
    for _ in range(40):
        s_true = rng.uniform(0, 1)
        x, y = ROUTE.point(s_true)
        x += rng.uniform(-30, 30)
        y += rng.uniform(-30, 30)
        s = ROUTE.closest_point_global(x, y)
        _, d_ref = brute_force_closest(ROUTE, x, y)
        px, py = ROUTE.point(s)
        assert math.hypot(px - x, py - y) == pytest.approx(d_ref, abs=1e-4)


def test_local_tracking_follows_an_offset_trajectory_without_jumps():
    s_prev = ROUTE.closest_point_global(*ROUTE.point(0.0))
    for s_true in np.linspace(0.0, 1.0, 800):
        x, y = ROUTE.point(float(s_true))
        psi = ROUTE.heading(float(s_true))
        x, y = x - 8.0 * math.sin(psi), y + 8.0 * math.cos(psi)  # 8 m to starboard
        s = ROUTE.closest_point_local(x, y, s_prev, window=10.0)
        _, d_ref = brute_force_closest(ROUTE, x, y, n=20_001)
        px, py = ROUTE.point(s)
        assert math.hypot(px - x, py - y) <= d_ref + 1e-3
        assert abs(s - s_prev) * ROUTE.length < 10.0
        s_prev = s


def test_local_search_does_not_jump_across_a_hairpin():
    # Two parallel legs 30 m apart joined by a U-turn.
    route = Route([(0, 0), (100, 0), (115, 15), (100, 30), (0, 30)])
    s = route.closest_point_global(0.0, 0.0)
    for north in np.linspace(0.0, 90.0, 60):
        # 17 m towards the return leg: closer to it (13 m) than to the leg we sail (17 m).
        s = route.closest_point_local(north, 17.0, s, window=8.0)
        _, east = route.point(s)
        assert east < 1.0, "jumped to the return leg"
    s_global = route.closest_point_global(50.0, 17.0)
    assert route.point(s_global)[1] > 29.0  # the global search does take the nearer leg


def test_remaining_distance_and_heading_ahead():
    assert ROUTE.remaining_distance(0.25) == pytest.approx(0.75 * ROUTE.length)
    # Heading 50 m of arc ahead against a dense-polyline computation.
    s_grid = np.linspace(0, 1, 200_001)
    pts = np.stack([sp(s_grid) for sp in ROUTE._splines], axis=1)
    arc = np.concatenate([[0], np.cumsum(np.linalg.norm(np.diff(pts, axis=0), axis=1))])
    for s in (0.1, 0.3, 0.55, 0.8):
        k = np.searchsorted(arc, np.interp(s, s_grid, arc) + 50.0)
        assert ROUTE.heading_ahead(s, 50.0) == pytest.approx(
            ROUTE.heading(float(s_grid[k])), abs=1e-3
        )
    assert ROUTE.heading_ahead(0.99, 50.0) == pytest.approx(ROUTE.heading(1.0), abs=1e-9)


@pytest.mark.parametrize(
    ("waypoints", "match"),
    [
        ([(0, 0)], "at least 2"),
        ([(0, 0), (10, 0), (10, 0), (20, 0)], "repeat"),
        ([(0, 0), (float("nan"), 1)], "finite"),
        ([(0, 0, 0), (1, 1, 1)], "shape"),
    ],
)
def test_invalid_waypoints_raise(waypoints, match):
    with pytest.raises(ValueError, match=f"waypoints.*{match}|{match}.*"):
        Route(waypoints)


def test_batched_route_functions_equal_the_scalar_ones_bit_for_bit():
    # The batched env is pinned to the single env; here its route functions are pinned to the
    # scalar ones directly, including the local search's fallback far off the route.
    rng = np.random.default_rng(3)
    s = np.concatenate([rng.uniform(0.0, 1.0, 300), [0.0, 1.0, *ROUTE.knots]])
    batch = ROUTE.evaluate_batch(s)
    for k, sk in enumerate(s):
        assert tuple(b[k] for b in batch) == ROUTE.evaluate(float(sk))
    ahead = ROUTE.heading_ahead_batch(s, np.array([[25.0], [50.0]]))
    for k, sk in enumerate(s):
        assert (ahead[0, k], ahead[1, k]) == (
            ROUTE.heading_ahead(float(sk), 25.0),
            ROUTE.heading_ahead(float(sk), 50.0),
        )
    s_prev = rng.uniform(0.0, 1.0, 300)
    px, py = (np.array(c) for c in zip(*(ROUTE.point(float(v)) for v in s_prev), strict=True))
    # Near the route, and far off it (where Newton fails for some and the scan takes over).
    spread = np.where(np.arange(s_prev.size) < 100, 150.0, 20.0)
    x = px + rng.normal(0.0, 1.0, s_prev.size) * spread
    y = py + rng.normal(0.0, 1.0, s_prev.size) * spread
    window = rng.uniform(5.0, 40.0, s_prev.size)
    at = ROUTE.evaluate_batch(s_prev)
    half = window / np.sqrt(at[2] ** 2 + at[3] ** 2)
    low, high = np.maximum(s_prev - half, 0.0), np.minimum(s_prev + half, 1.0)
    assert ROUTE._newton_batch(x, y, s_prev, low, high)[1].sum() >= 3  # the fallback is taken
    local = ROUTE.closest_point_local_batch(x, y, s_prev, window)
    for k in range(s_prev.size):
        assert local[k] == ROUTE.closest_point_local(
            float(x[k]), float(y[k]), float(s_prev[k]), float(window[k])
        )


def test_wrap_angle_floats_and_arrays_agree_and_stay_in_range():
    from mooring_gym.ops import wrap_angle

    angles = np.concatenate(
        [np.random.default_rng(0).uniform(-50.0, 50.0, 2000), np.arange(-5, 6) * math.pi]
    )
    wrapped = wrap_angle(angles)
    assert [float(w) for w in wrapped] == [wrap_angle(float(a)) for a in angles]
    assert np.all(wrapped >= -math.pi) and np.all(wrapped < math.pi)
    np.testing.assert_allclose(np.cos(wrapped), np.cos(angles), atol=1e-12)
    np.testing.assert_allclose(np.sin(wrapped), np.sin(angles), atol=1e-12)
    assert wrap_angle(math.pi) == -math.pi


def test_closest_point_from_a_first_update_equals_the_whole_search():
    # The single env's plant kernel makes the search bounds and the first Newton update; the
    # search that goes on from them must end where the whole search does, bit for bit.
    from mooring_gym.ops import SCALAR
    from mooring_gym.path import newton_terms, newton_update, search_bounds

    rng = np.random.default_rng(5)
    for _ in range(500):
        s_prev = float(rng.uniform(0, 1))
        px, py = ROUTE.point(s_prev)
        x, y = px + rng.normal(0, 3), py + rng.normal(0, 3)
        window = float(rng.uniform(5, 20))
        at_prev = ROUTE.evaluate(s_prev)
        low, high = search_bounds(s_prev, window, at_prev, SCALAR)
        g, dg = newton_terms(at_prev, x, y)
        first = (low, high, dg, newton_update(s_prev, g, dg, low, high, SCALAR))
        whole = ROUTE.closest_point_local(x, y, s_prev, window)
        assert ROUTE.closest_point_local(x, y, s_prev, window, first=first) == whole
