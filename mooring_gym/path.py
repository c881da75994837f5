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

from mooring_gym.ops import ARRAY, SCALAR

__all__ = [
    "NEWTON_ITERATIONS",
    "NEWTON_STEP_TOL",
    "Route",
    "newton_terms",
    "newton_update",
    "search_bounds",
]

NEWTON_ITERATIONS = 10
"""Iterations of the closest-point Newton search before it counts as failed (then a scan)."""

NEWTON_STEP_TOL = 1e-7
"""The closest-point Newton iteration stops after a step in s smaller than this (70 µm on a
700 m route). It converges quadratically, so the point after that last step is accurate to the
order of the step squared: over random-action rollouts the same s as a 1e-12 tolerance to within
1e-10 m, with one iteration fewer."""


def _polynomial(
    c3: Any, c2: Any, c1: Any, c0: Any, c3x3: Any, c2x2: Any, c3x6: Any, h: Any
) -> tuple[Any, Any, Any]:
    """A cubic piece c3 h³ + c2 h² + c1 h + c0 and its first two derivatives at offset h.

    ``c3x3, c2x2, c3x6`` are 3 c3, 2 c2 and 6 c3, the derivatives' coefficients (formed once).
    Floats for one coordinate, or arrays: the batch evaluates x and y stacked as rows at once.
    """
    return ((c3 * h + c2) * h + c1) * h + c0, (c3x3 * h + c2x2) * h + c1, c3x6 * h + c2x2


def _piece_coefficients(c: np.ndarray) -> np.ndarray:
    """(7, pieces): a spline's powers c3, c2, c1, c0 and 3 c3, 2 c2, 6 c3 of :func:`_polynomial`."""
    return np.concatenate([c, [3.0 * c[0], 2.0 * c[1], 6.0 * c[0]]])


def _headings_ahead(
    s: Any, distances: Sequence[Any], tables: tuple[Any, ...], ops: Any
) -> list[Any]:
    """The unwrapped route headings ``distances`` metres of arc beyond s [rad] (floats or arrays).

    Linear interpolations in uniform tables: the arc length at s (once), then the heading at
    that arc length plus each distance (the end heading beyond the end of the route). ``tables``
    is (arc length on the s grid, heading on the arc grid, s spacing, arc spacing, last interval).
    """
    arc, heading, ds, da, last = tables
    q = s / ds
    i = ops.minimum(ops.index(q), last)
    here = arc[i] + (arc[i + 1] - arc[i]) * (q - i)
    out = []
    for distance in distances:
        target = here + distance
        q = target / da
        j = ops.minimum(ops.index(q), last)
        ahead = heading[j] + (heading[j + 1] - heading[j]) * (q - j)
        out.append(ops.where(target >= arc[-1], heading[-1], ahead))
    return out


def newton_terms(point: Any, x: Any, y: Any) -> tuple[Any, Any]:
    """g(s) = (r(s) − p)·r′(s) and g′(s) of the closest-point condition of eq. (12).

    ``point`` is :meth:`Route.evaluate` at s, p = (x, y); floats, arrays or CasADi symbols.
    """
    px, py, dx, dy, ddx, ddy = point
    ex = px - x
    ey = py - y
    return ex * dx + ey * dy, dx * dx + dy * dy + ex * ddx + ey * ddy


def newton_update(s: Any, g: Any, dg: Any, low: Any, high: Any, ops: Any) -> Any:
    """The Newton step s − g/g′ of :func:`newton_terms`, kept within [low, high]."""
    return ops.clip(s - g / dg, low, high)


def search_bounds(s_prev: Any, window: Any, at_prev: Any, ops: Any) -> tuple[Any, Any]:
    """[low, high]: the parameters within ``window`` metres of arc around ``s_prev``, in [0, 1].

    ``at_prev`` is :meth:`Route.evaluate` at ``s_prev`` (its path speed scales the window).
    """
    half = window / ops.hypot(at_prev[2], at_prev[3])
    return ops.maximum(0.0, s_prev - half), ops.minimum(1.0, s_prev + half)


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
        # Piecewise coefficients, highest power first, with the derivatives' (see _polynomial).
        self._breaks = knots.tolist()
        cx = _piece_coefficients(self._splines[0].c)
        cy = _piece_coefficients(self._splines[1].c)
        self._coef = list(zip(map(tuple, cx.T.tolist()), map(tuple, cy.T.tolist()), strict=True))
        self._last_piece = len(knots) - 2
        self._breaks_arr = knots.copy()
        # (power, coordinate, piece): np.take along the pieces gives contiguous x and y rows for
        # _polynomial in one call (a fancy-index gather gives strided rows, 3x slower to compute).
        self._coef_arr = np.ascontiguousarray(np.stack([cx, cy], axis=1))
        self._interior_breaks = knots[1:-1].copy()
        n = self.GLOBAL_SAMPLES_PER_PIECE * (len(knots) - 1) + 1
        self._grid = np.linspace(0.0, 1.0, n)
        self._grid_x, self._grid_y = (sp(self._grid) for sp in self._splines)
        # Arc length on a fine grid of s, for look-ahead by distance and the inverse parameter_at.
        m = self.ARC_SAMPLES_PER_PIECE * (len(knots) - 1) + 1
        s_fine = np.linspace(0.0, 1.0, m)
        speed = np.hypot(self._splines[0](s_fine, 1), self._splines[1](s_fine, 1))
        arc = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(s_fine))])
        self.arc_length = float(arc[-1])
        self._arc_arr, self._arc_s_arr = arc, s_fine
        # The unwrapped route heading on a uniform grid of arc length (as many nodes): both tables
        # are uniform, so a look-ahead is index arithmetic, with no search.
        s_by_arc = self.parameter_at(np.linspace(0.0, self.arc_length, m))
        heading = np.unwrap(
            np.arctan2(self._splines[1](s_by_arc, 1), self._splines[0](s_by_arc, 1))
        )
        spacing = (1.0 / (m - 1), self.arc_length / (m - 1))
        self._ahead_tables = (arc.tolist(), heading.tolist(), *spacing, m - 2)
        self._ahead_arrays = (arc, heading, *spacing, m - 2)

    # ----------------------------------------------------------------- evaluation
    def evaluate(self, s: float) -> tuple[float, float, float, float, float, float]:
        """r(s), r′(s), r″(s) as (x, y, x′, y′, x″, y″) [m, m/1, m/1²] for s ∈ [0, 1]."""
        # The piece of s, clamped to the first and last (the env's hot path: no helper call).
        i = bisect.bisect_right(self._breaks, s) - 1
        i = 0 if i < 0 else (self._last_piece if i > self._last_piece else i)
        coef_x, coef_y = self._coef[i]
        h = s - self._breaks[i]
        x, dx, ddx = _polynomial(*coef_x, h)  # type: ignore[call-arg]
        y, dy, ddy = _polynomial(*coef_y, h)  # type: ignore[call-arg]
        return x, y, dx, dy, ddx, ddy

    def evaluate_batch(self, s: np.ndarray) -> tuple[np.ndarray, ...]:
        """:meth:`evaluate` for an array of parameters."""
        # Searching the interior breaks gives the piece index, already clamped to the end pieces.
        i = np.searchsorted(self._interior_breaks, s, side="right")
        coefficients = np.take(self._coef_arr, i, axis=2)  # the 7 coefficient rows of each s
        p, dp, ddp = _polynomial(*coefficients, s - self._breaks_arr[i])  # type: ignore[call-arg]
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
        return SCALAR.hypot(dx, dy)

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
        """Route heading ``distance`` ≥ 0 metres of arc length beyond s (clamped at the end) [rad].

        Unwrapped, so it is continuous in s; see :func:`_headings_ahead`.
        """
        return _headings_ahead(s, (distance,), self._ahead_tables, SCALAR)[0]

    def headings_ahead(self, s: float, distances: Sequence[float]) -> list[float]:
        """:meth:`heading_ahead` for several distances, with one arc-length lookup of s."""
        return _headings_ahead(s, distances, self._ahead_tables, SCALAR)

    def heading_ahead_batch(self, s: np.ndarray, distance: float | np.ndarray) -> np.ndarray:
        """:meth:`heading_ahead` for an array of parameters.

        ``distance`` broadcasts against ``s``: a (k, 1) column gives k look-aheads of every s in
        one pass, shape (k, len(s)).
        """
        return _headings_ahead(s, (distance,), self._ahead_arrays, ARRAY)[0]

    def closest_point_local_batch(
        self,
        x: np.ndarray,
        y: np.ndarray,
        s_prev: np.ndarray,
        window: np.ndarray,
        at_prev: tuple[np.ndarray, ...] | None = None,
    ) -> np.ndarray:
        """:meth:`closest_point_local` for arrays of vessels: the same Newton iterations, masked.

        The rare vessels whose Newton iteration fails fall back to the scalar scan.
        """
        if at_prev is None:
            at_prev = self.evaluate_batch(s_prev)
        low, high = search_bounds(s_prev, window, at_prev, ARRAY)
        s, failed = self._newton_batch(x, y, s_prev, low, high, at_prev)
        for k in np.flatnonzero(failed):
            s[k] = self.closest_point_local(
                float(x[k]), float(y[k]), float(s_prev[k]), float(window[k])
            )
        return s

    def _newton_batch(
        self,
        x: np.ndarray,
        y: np.ndarray,
        s: np.ndarray,
        low: np.ndarray,
        high: np.ndarray,
        at_s: tuple[np.ndarray, ...] | None = None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`newton` element-wise: (s, failed).

        Every iteration evaluates all elements and masks the update of the converged and failed
        ones: most vessels take the same few iterations, and gathering the rest costs more than
        the evaluation. ``at_s`` is :meth:`evaluate_batch` at ``s`` where the caller has it.
        """
        active = np.ones(s.shape, dtype=bool)
        failed = np.zeros(s.shape, dtype=bool)
        at = at_s
        for _ in range(NEWTON_ITERATIONS):
            g, dg = newton_terms(self.evaluate_batch(s) if at is None else at, x, y)
            at = None
            bad = dg <= 0.0
            if bad.any():
                failed |= bad & active
                active &= ~bad
                dg = np.where(bad, 1.0, dg)  # their update is masked; no division by zero
            s_new = newton_update(s, g, dg, low, high, ARRAY)
            moved = np.abs(s_new - s) >= NEWTON_STEP_TOL
            s = np.where(active, s_new, s)
            active &= moved  # the converged stop here, with their last update
            if not active.any():
                break
        return s, failed | active  # still active: no convergence within the iterations

    def sample(self, n: int = 400) -> np.ndarray:
        """(n, 2) points along the route, for plotting [m]."""
        grid = np.linspace(0.0, 1.0, n)
        return np.stack([sp(grid) for sp in self._splines], axis=1)

    # -------------------------------------------------------------- closest point
    def _grid_distance_sq(self, x: Any, y: Any) -> np.ndarray:
        """Squared distances from (x, y) to the search grid's points."""
        dx = self._grid_x - x
        dy = self._grid_y - y
        return dx * dx + dy * dy

    def closest_point_global(self, x: float, y: float) -> float:
        """s* of eq. (12) by a dense search over the whole route, refined by Newton's method."""
        k = int(np.argmin(self._grid_distance_sq(x, y)))
        step = 1.0 / (len(self._grid) - 1)
        return self._refine(
            x,
            y,
            float(self._grid[k]),
            max(0.0, self._grid[k] - step),
            min(1.0, self._grid[k] + step),
        )

    def closest_point_local(
        self,
        x: float,
        y: float,
        s_prev: float,
        window: float,
        at_prev: tuple[float, ...] | None = None,
        first: tuple[float, float, float, float] | None = None,
    ) -> float:
        """s* of eq. (12) searched within ``window`` metres of the previous s* along the route.

        The search cannot leave that window, so the closest point cannot jump across a bend to
        another part of the route; it is meant for consecutive control steps, with a window
        larger than the distance the vessel can sail in one step. ``at_prev`` is
        :meth:`evaluate` at ``s_prev`` where the caller has it (the previous step evaluated it);
        ``first`` is (low, high, g′, s₁) of :func:`search_bounds` and the first Newton update
        where the caller has computed them (the single env's plant kernel does).
        """
        if first is None:
            if at_prev is None:
                at_prev = self.evaluate(s_prev)
            low, high = search_bounds(s_prev, window, at_prev, SCALAR)
            s = self.newton(x, y, s_prev, low, high, at_prev)
        else:
            low, high, dg, s_first = first
            s = self.newton(x, y, s_prev, low, high, first=(dg, s_first))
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
        refined = self.newton(x, y, s, low, high)
        return s if refined is None else refined

    def newton(
        self,
        x: float,
        y: float,
        s: float,
        low: float,
        high: float,
        at_s: tuple[float, ...] | None = None,
        first: tuple[float, float] | None = None,
    ) -> float | None:
        """Solve g(s) = (r(s) − p)·r′(s) = 0 in [low, high]; None where g′ ≤ 0 or no convergence.

        At a bound with g pushing outwards the bound is the constrained minimum and is returned.
        ``at_s`` is :meth:`evaluate` at ``s`` where the caller has it; ``first`` is (g′, s₁) of
        the first iteration where the caller has made it (:func:`newton_update`).
        """
        at = at_s
        for k in range(NEWTON_ITERATIONS):
            if k == 0 and first is not None:
                dg, s_new = first
                if dg <= 0.0:
                    return None
            else:
                g, dg = newton_terms(self.evaluate(s) if at is None else at, x, y)
                at = None
                if dg <= 0.0:
                    return None
                s_new = newton_update(s, g, dg, low, high, SCALAR)
            if abs(s_new - s) < NEWTON_STEP_TOL:
                return s_new
            s = s_new
        return None
