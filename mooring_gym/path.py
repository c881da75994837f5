"""The spline route of the reference governor (eqs. 8–13).

Chord-length parameter, C² cubic splines x(s), y(s), closest point and remaining distance.

Spline end conditions (the paper only says "C² cubic splines"): clamped at both ends to the
direction of the first and the last chord, so that the reference heading at the start is that of
the first leg and at the berth exactly that of the final leg (which the port layout lays parallel
to the quay).

Evaluation is done with plain Python floats on the piecewise-polynomial coefficients: one env step
evaluates the spline a handful of times, and NumPy's per-call overhead would dominate.
"""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from scipy.interpolate import CubicSpline

__all__ = ["Route"]


def _polynomial(c3: Any, c2: Any, c1: Any, c0: Any, h: Any) -> tuple[Any, Any, Any]:
    """A cubic piece c3 h³ + c2 h² + c1 h + c0 and its first two derivatives at offset h.

    Floats for one coordinate, or arrays: the batch evaluates x and y stacked as rows at once.
    """
    return (
        ((c3 * h + c2) * h + c1) * h + c0,
        (3.0 * c3 * h + 2.0 * c2) * h + c1,
        6.0 * c3 * h + 2.0 * c2,
    )


class Route:
    """A C² cubic-spline route r(s) = [x(s), y(s)], s ∈ [0, 1], through way-points (eqs. 8–11).

    Args:
        waypoints: (N+1, 2) way-points w_0 … w_N in the earth frame [north, east] [m]; at least
            two, finite, and consecutive way-points distinct.
        min_spacing: Smallest accepted distance between consecutive way-points [m].
    """

    #: Samples per spline piece in the global closest-point search.
    GLOBAL_SAMPLES_PER_PIECE = 64
    #: Samples per spline piece of the arc-length table (trapezoidal rule).
    ARC_SAMPLES_PER_PIECE = 256

    def __init__(self, waypoints: Sequence[Sequence[float]], min_spacing: float = 1e-3) -> None:
        points = np.asarray(waypoints, dtype=float)
        if points.ndim != 2 or points.shape[1] != 2:
            raise ValueError(
                f"waypoints must have shape (N, 2) [north, east] in metres, got {points.shape}"
            )
        if len(points) < 2:
            raise ValueError(f"waypoints needs at least 2 points, got {len(points)}")
        if not np.all(np.isfinite(points)):
            raise ValueError("waypoints must be finite")
        chords = np.linalg.norm(np.diff(points, axis=0), axis=1)  # eq. (8)
        repeated = np.flatnonzero(chords < min_spacing)
        if repeated.size:
            i = int(repeated[0])
            raise ValueError(
                f"waypoints {i} and {i + 1} repeat ({points[i].tolist()}); consecutive "
                f"way-points must be at least {min_spacing} m apart"
            )
        self.waypoints = points
        self.length = float(chords.sum())  # eq. (9): L
        knots = np.concatenate([[0.0], np.cumsum(chords) / self.length])  # eqs. (10)-(11)
        knots[-1] = 1.0
        self.knots = knots
        # Clamped ends: |r'| = L, the speed of the chord-length parameter along a straight leg.
        start_slope = (points[1] - points[0]) / chords[0] * self.length
        end_slope = (points[-1] - points[-2]) / chords[-1] * self.length
        self._splines = [
            CubicSpline(
                knots,
                points[:, k],
                bc_type=((1, float(start_slope[k])), (1, float(end_slope[k]))),
            )
            for k in range(2)
        ]
        # Piecewise coefficients, highest power first: p(s) = c0 h³ + c1 h² + c2 h + c3.
        self._breaks = knots.tolist()
        cx = self._splines[0].c
        cy = self._splines[1].c
        self._coef = [(*cx[:, i].tolist(), *cy[:, i].tolist()) for i in range(len(knots) - 1)]
        self._last_piece = len(knots) - 2
        self._breaks_arr = knots.copy()
        # (power, coordinate, piece): a gather gives x and y rows for _polynomial in one call.
        self._coef_arr = np.stack([cx, cy], axis=1)
        self._interior_breaks = knots[1:-1].copy()
        n = self.GLOBAL_SAMPLES_PER_PIECE * (len(knots) - 1) + 1
        self._grid = np.linspace(0.0, 1.0, n)
        grid_x, grid_y = (sp(self._grid) for sp in self._splines)
        self._grid_complex = grid_x + 1j * grid_y
        # Arc length and unwrapped heading on a fine grid, for look-ahead by distance.
        m = self.ARC_SAMPLES_PER_PIECE * (len(knots) - 1) + 1
        s_fine = np.linspace(0.0, 1.0, m)
        dx = self._splines[0](s_fine, 1)
        dy = self._splines[1](s_fine, 1)
        speed = np.hypot(dx, dy)
        arc = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(s_fine))])
        self.arc_length = float(arc[-1])
        self._arc_s = s_fine.tolist()
        self._arc = arc.tolist()
        self._arc_heading = np.unwrap(np.arctan2(dy, dx)).tolist()
        self._arc_ds = 1.0 / (m - 1)
        self._arc_arr, self._arc_s_arr = arc, s_fine
        self._arc_heading_arr = np.asarray(self._arc_heading)

    # ----------------------------------------------------------------- evaluation
    def evaluate(self, s: float) -> tuple[float, float, float, float, float, float]:
        """r(s), r′(s), r″(s) as (x, y, x′, y′, x″, y″) [m, m/1, m/1²] for s ∈ [0, 1]."""
        # The piece of s, clamped to the first and last (the env's hot path: no helper call).
        i = bisect.bisect_right(self._breaks, s) - 1
        i = 0 if i < 0 else (self._last_piece if i > self._last_piece else i)
        a3, a2, a1, a0, b3, b2, b1, b0 = self._coef[i]
        h = s - self._breaks[i]
        x, dx, ddx = _polynomial(a3, a2, a1, a0, h)
        y, dy, ddy = _polynomial(b3, b2, b1, b0, h)
        return x, y, dx, dy, ddx, ddy

    def evaluate_batch(self, s: np.ndarray) -> tuple[np.ndarray, ...]:
        """:meth:`evaluate` for an array of parameters."""
        # Searching the interior breaks gives the piece index, already clamped to the end pieces.
        i = np.searchsorted(self._interior_breaks, s, side="right")
        p, dp, ddp = _polynomial(*self._coef_arr[:, :, i], s - self._breaks_arr[i])
        return p[0], p[1], dp[0], dp[1], ddp[0], ddp[1]

    def point(self, s: float) -> tuple[float, float]:
        """r(s) [m]."""
        x, y, *_ = self.evaluate(s)
        return x, y

    def heading(self, s: float) -> float:
        """Path heading ψ_r(s) = atan2(y′(s), x′(s)) of eq. (17) [rad]."""
        _, _, dx, dy, _, _ = self.evaluate(s)
        return math.atan2(dy, dx)

    def path_speed(self, s: float) -> float:
        """v_c(s) = ‖r′(s)‖ of eq. (15) [m per unit s]."""
        _, _, dx, dy, _, _ = self.evaluate(s)
        return math.hypot(dx, dy)

    def remaining_distance(self, s: float) -> float:
        """D = L (1 − s) of eq. (13) [m]."""
        return self.length * (1.0 - s)

    def parameter_at(self, arc_length: Any) -> Any:
        """The parameter s at ``arc_length`` metres along the route from w_0 (clamped to [0, 1]).

        Linear interpolation in the arc-length table; a float for a float, an array for an array.
        """
        s = np.interp(arc_length, self._arc_arr, self._arc_s_arr)
        return float(s) if np.ndim(s) == 0 else s

    def heading_ahead(self, s: float, distance: float) -> float:
        """Route heading ``distance`` metres of arc length beyond s (clamped at the end) [rad].

        Linear interpolation in the arc-length table: unwrapped, so it is continuous in s.
        """
        ds = self._arc_ds
        i = min(int(s / ds), len(self._arc) - 2)
        arc = self._arc
        target = arc[i] + (arc[i + 1] - arc[i]) * (s - self._arc_s[i]) / ds + distance
        if target >= arc[-1]:
            return self._arc_heading[-1]
        j = bisect.bisect_right(arc, target, lo=i) - 1
        w = (target - arc[j]) / (arc[j + 1] - arc[j])
        return self._arc_heading[j] + w * (self._arc_heading[j + 1] - self._arc_heading[j])

    def heading_ahead_batch(self, s: np.ndarray, distance: float | np.ndarray) -> np.ndarray:
        """:meth:`heading_ahead` for an array of parameters.

        ``distance`` broadcasts against ``s``: a (k, 1) column gives k look-aheads of every s in
        one pass, shape (k, len(s)).
        """
        ds = self._arc_ds
        arc, heading = self._arc_arr, self._arc_heading_arr
        i = np.minimum((s / ds).astype(np.int64), len(arc) - 2)
        target = arc[i] + (arc[i + 1] - arc[i]) * (s - self._arc_s_arr[i]) / ds + distance
        j = np.clip(np.searchsorted(arc, target, side="right") - 1, 0, len(arc) - 2)
        w = (target - arc[j]) / (arc[j + 1] - arc[j])
        return np.where(
            target >= arc[-1], heading[-1], heading[j] + w * (heading[j + 1] - heading[j])
        )

    def closest_point_local_batch(
        self, x: np.ndarray, y: np.ndarray, s_prev: np.ndarray, window: np.ndarray
    ) -> np.ndarray:
        """:meth:`closest_point_local` for arrays of vessels: the same Newton iterations, masked.

        The rare vessels whose Newton iteration fails fall back to the scalar scan.
        """
        speed = np.hypot(*self.evaluate_batch(s_prev)[2:4])
        half = window / speed
        low = np.maximum(0.0, s_prev - half)
        high = np.minimum(1.0, s_prev + half)
        s, failed = self._newton_batch(x, y, s_prev.copy(), low, high)
        for k in np.flatnonzero(failed):
            s[k] = self.closest_point_local(
                float(x[k]), float(y[k]), float(s_prev[k]), float(window[k])
            )
        return s

    def closest_point_global_batch(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """:meth:`closest_point_global` for arrays of points."""
        grid = self._grid[np.argmin(self._grid_distance(x[:, None], y[:, None]), axis=1)]
        step = 1.0 / (len(self._grid) - 1)
        s, failed = self._newton_batch(
            x, y, grid.copy(), np.maximum(0.0, grid - step), np.minimum(1.0, grid + step)
        )
        return np.where(failed, grid, s)  # as _refine: keep the grid point where Newton fails

    def _newton_batch(
        self, x: np.ndarray, y: np.ndarray, s: np.ndarray, low: np.ndarray, high: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`_newton` element-wise: (s, failed); each iteration only on the unconverged."""
        s = s.copy()
        failed = np.zeros(s.shape, dtype=bool)
        idx = np.arange(s.size)
        for _ in range(10):
            si = s[idx]
            px, py, dx, dy, ddx, ddy = self.evaluate_batch(si)
            ex, ey = px - x[idx], py - y[idx]
            g = ex * dx + ey * dy
            dg = dx * dx + dy * dy + ex * ddx + ey * ddy
            bad = dg <= 0.0
            if bad.any():
                failed[idx[bad]] = True
                good = ~bad
                idx, si, g, dg = idx[good], si[good], g[good], dg[good]
            # np.clip's result, without its per-call overhead.
            s_new = np.minimum(np.maximum(si - g / dg, low[idx]), high[idx])
            s[idx] = s_new
            idx = idx[np.abs(s_new - si) >= 1e-12]  # the converged stop here
            if idx.size == 0:
                break
        failed[idx] = True  # no convergence within the iterations
        return s, failed

    def sample(self, n: int = 400) -> np.ndarray:
        """(n, 2) points along the route, for plotting [m]."""
        grid = np.linspace(0.0, 1.0, n)
        return np.stack([sp(grid) for sp in self._splines], axis=1)

    # -------------------------------------------------------------- closest point
    def _grid_distance(self, x: Any, y: Any) -> np.ndarray:
        """Distances from (x, y) to the search grid's points (complex: two array operations)."""
        return np.abs(self._grid_complex - (x + 1j * y))

    def closest_point_global(self, x: float, y: float) -> float:
        """s* of eq. (12) by a dense search over the whole route, refined by Newton's method."""
        k = int(np.argmin(self._grid_distance(x, y)))
        step = 1.0 / (len(self._grid) - 1)
        return self._refine(
            x,
            y,
            float(self._grid[k]),
            max(0.0, self._grid[k] - step),
            min(1.0, self._grid[k] + step),
        )

    def closest_point_local(self, x: float, y: float, s_prev: float, window: float) -> float:
        """s* of eq. (12) searched within ``window`` metres of the previous s* along the route.

        The search cannot leave that window, so the closest point cannot jump across a bend to
        another part of the route; it is meant for consecutive control steps, with a window
        larger than the distance the vessel can sail in one step.
        """
        speed = self.path_speed(s_prev)
        half = window / speed
        low = max(0.0, s_prev - half)
        high = min(1.0, s_prev + half)
        s = self._newton(x, y, s_prev, low, high)
        if s is not None:
            return s
        # Newton left the convex region (far off the path inside a bend): scan the window first.
        best_s, best_d2 = s_prev, math.inf
        n = 8
        for j in range(n + 1):
            s = low + (high - low) * j / n
            px, py = self.point(s)
            d2 = (px - x) ** 2 + (py - y) ** 2
            if d2 < best_d2:
                best_s, best_d2 = s, d2
        step = (high - low) / n
        return self._refine(x, y, best_s, max(low, best_s - step), min(high, best_s + step))

    def _refine(self, x: float, y: float, s: float, low: float, high: float) -> float:
        """Newton's method from ``s`` inside [low, high]; ``s`` itself where Newton fails."""
        refined = self._newton(x, y, s, low, high)
        return s if refined is None else refined

    def _newton(self, x: float, y: float, s: float, low: float, high: float) -> float | None:
        """Solve g(s) = (r(s) − p)·r′(s) = 0 in [low, high]; None where g′ ≤ 0 or no convergence.

        At a bound with g pushing outwards the bound is the constrained minimum and is returned.
        """
        for _ in range(10):
            px, py, dx, dy, ddx, ddy = self.evaluate(s)
            ex = px - x
            ey = py - y
            g = ex * dx + ey * dy
            dg = dx * dx + dy * dy + ex * ddx + ey * ddy
            if dg <= 0.0:
                return None
            s_new = min(max(s - g / dg, low), high)
            if abs(s_new - s) < 1e-12:
                return s_new
            s = s_new
        return None
