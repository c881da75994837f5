"""The berth: quay, bollards, mooring-arm hooks and the mooring-success criterion (eqs. 20–21).

The quay edge is a straight segment; the water lies on the side the berth is on. Hooks sit on the
vessel's centreline, ``hook_bow`` metres forward and ``hook_stern`` metres aft of the CoG.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from functools import cached_property
from typing import Any

import numpy as np

from mooring_gym.ops import ARRAY, SCALAR, to_earth
from mooring_gym.validation import as_pair, require_numbers, require_range, require_text

__all__ = [
    "DEFAULT_PORT",
    "MooringCriterion",
    "PortLayout",
    "QuayFrame",
    "hold_station_offset",
    "hook_positions",
    "hull_outline",
    "mooring_margin",
    "mooring_success",
    "polygon_contains",
    "quay_contact",
    "route_bounds",
]


@dataclass(frozen=True)
class MooringCriterion:
    """Parameters of eqs. (20)–(21) and of the hold phase.

    Attributes:
        reach: r_reach, the mooring arm's reach from hook to bollard [m] (paper: 15 m).
        safety_distance: s_safety, the least distance of each hook from the quay edge [m]
            (paper: 6 m).
        hook_bow: l_M,A, hook A's distance forward of the CoG [m]. [A] 20 m, i.e. 7.5 m aft of the
            stem on the 55 m hull, where a deck-mounted arm clears the wheelhouse and the bow.
        hook_stern: l_M,B, hook B's distance aft of the CoG [m]. [A] 20 m (symmetric).
        arrival_distance: The hold phase starts once the CoG is within this distance of the berth
            point [m] ... (the paper leaves T_f open; see ``arrival_speed``).
        arrival_speed: ... and the speed over ground is below this [m/s].
        hold_duration: Length of the hold phase that must pass the criterion at every check [s].
    """

    reach: float = 15.0
    safety_distance: float = 6.0
    hook_bow: float = 20.0
    hook_stern: float = 20.0
    arrival_distance: float = 1.0
    arrival_speed: float = 0.1
    hold_duration: float = 60.0

    def __post_init__(self) -> None:
        require_numbers(
            "MooringCriterion",
            self,
            (
                "reach",
                "safety_distance",
                "hook_bow",
                "hook_stern",
                "arrival_distance",
                "arrival_speed",
                "hold_duration",
            ),
        )


class QuayFrame:
    """Distances to a straight quay edge from its start point, in its own frame.

    ``along`` runs from ``start`` to ``end``; ``offset`` is positive on the water side.
    """

    def __init__(self, start: Sequence[float], end: Sequence[float], water_side: float) -> None:
        self.x0, self.y0 = float(start[0]), float(start[1])
        dx, dy = float(end[0]) - self.x0, float(end[1]) - self.y0
        self.length = math.hypot(dx, dy)
        self.tx, self.ty = dx / self.length, dy / self.length
        # Normal into the water: the edge direction turned 90° to starboard, times the side.
        self.nx, self.ny = -self.ty * water_side, self.tx * water_side

    def coordinates(self, x: Any, y: Any) -> tuple[Any, Any]:
        """(along, offset) of a point (or arrays of points) [m]; offset > 0 on the water side."""
        ex, ey = x - self.x0, y - self.y0
        return ex * self.tx + ey * self.ty, ex * self.nx + ey * self.ny

    def distance(self, x: Any, y: Any, ops: Any = SCALAR) -> Any:
        """Distance from a point to the quay edge segment (its nearest point A_quay) [m]."""
        along, offset = self.coordinates(x, y)
        # Beyond an end the nearest point is that end; in between, the foot of the normal.
        beyond = ops.maximum(ops.maximum(-along, along - self.length), 0.0)
        return ops.hypot(beyond, offset)


PORT_EXTENT = 1.0e5
"""Largest accepted coordinate of a port layout [m] (100 km from its origin)."""


@dataclass(frozen=True)
class PortLayout:
    """The route, quay and bollards of a port, in the earth frame [north, east] [m].

    Attributes:
        waypoints: Way-points w_0 … w_N of the route; the last one is the berth (CoG position),
            and the berth heading is that of the last chord, which must run parallel to the quay.
        quay_start: One end of the straight quay edge [m].
        quay_end: The other end [m].
        bollard_bow: Bollard A, paired with the bow hook [m].
        bollard_stern: Bollard B, paired with the stern hook [m].
        corridor_half_width: The navigable area: points within this distance of the route [m].
        name: A label.
    """

    waypoints: tuple[tuple[float, float], ...]
    quay_start: tuple[float, float]
    quay_end: tuple[float, float]
    bollard_bow: tuple[float, float]
    bollard_stern: tuple[float, float]
    corridor_half_width: float = 40.0
    name: str = "custom"

    def __post_init__(self) -> None:
        require_text("PortLayout", self, "name")
        points = self.waypoints
        if isinstance(points, str | bytes | Mapping) or not isinstance(points, Iterable):
            raise ValueError("PortLayout.waypoints must be a sequence of (north, east) points [m]")
        wps = tuple(
            self._point(f"PortLayout.waypoints[{i}]", p) for i, p in enumerate(list(points))
        )
        object.__setattr__(self, "waypoints", wps)
        for name in ("quay_start", "quay_end", "bollard_bow", "bollard_stern"):
            object.__setattr__(self, name, self._point(f"PortLayout.{name}", getattr(self, name)))
        if len(wps) < 2:
            raise ValueError(f"PortLayout.waypoints needs at least 2 points, got {len(wps)}")
        if math.dist(self.quay_start, self.quay_end) < 1.0:
            raise ValueError("PortLayout.quay_start and quay_end must be at least 1 m apart")
        require_numbers("PortLayout", self, ("corridor_half_width",))
        require_range("PortLayout", self, {"corridor_half_width": (0.0, PORT_EXTENT)})
        berth, before = wps[-1], wps[-2]
        if math.dist(berth, before) < 1e-3:
            raise ValueError("PortLayout.waypoints: the last two way-points repeat")
        # The water side is where the berth lies.
        probe = QuayFrame(self.quay_start, self.quay_end, 1.0)
        _, offset = probe.coordinates(*berth)
        if offset == 0.0:
            raise ValueError(
                "PortLayout.waypoints: the berth (last way-point) lies on the quay edge"
            )

    @staticmethod
    def _point(name: str, value: Any) -> tuple[float, float]:
        north, east = as_pair(name, value, "m")
        if max(abs(north), abs(east)) > PORT_EXTENT:
            raise ValueError(f"{name} must lie within {PORT_EXTENT:g} m of the origin")
        return north, east

    @cached_property
    def quay(self) -> QuayFrame:
        """The quay edge's frame (water side towards the berth)."""
        probe = QuayFrame(self.quay_start, self.quay_end, 1.0)
        _, offset = probe.coordinates(*self.berth)
        return QuayFrame(self.quay_start, self.quay_end, 1.0 if offset > 0 else -1.0)

    @property
    def berth(self) -> tuple[float, float]:
        """The berth point, the last way-point [m]."""
        return self.waypoints[-1]

    @property
    def berth_heading(self) -> float:
        """Heading of the final leg, the heading at the berth [rad]."""
        (x0, y0), (x1, y1) = self.waypoints[-2], self.waypoints[-1]
        return math.atan2(y1 - y0, x1 - x0)

    def validate_berth(self, criterion: MooringCriterion, loa: float, beam: float) -> None:
        """Raise ValueError unless the berth pose satisfies eq. (21) and clears the quay.

        Checks that the final leg runs parallel to the quay (within 1°), that both hooks at the
        berth pose are within reach of their bollards and at least s_safety from the quay, and that
        the hull outline stays on the water side.
        """
        quay = self.quay
        psi = self.berth_heading
        cross = math.cos(psi) * quay.ty - math.sin(psi) * quay.tx
        if abs(cross) > math.sin(math.radians(1.0)):
            raise ValueError(
                "PortLayout.waypoints: the final leg must run parallel to the quay edge "
                f"(within 1°); it is {math.degrees(math.asin(min(1.0, abs(cross)))):.1f}° off"
            )
        (ax, ay), (bx, by) = hook_positions(*self.berth, psi, criterion)
        for hook, (hx, hy), bollard in (
            ("bow", (ax, ay), self.bollard_bow),
            ("stern", (bx, by), self.bollard_stern),
        ):
            reach = math.dist((hx, hy), bollard)
            if reach > criterion.reach:
                raise ValueError(
                    f"PortLayout.bollard_{hook}: {reach:.2f} m from the {hook} hook at the berth, "
                    f"beyond the reach of {criterion.reach} m"
                )
            gap = quay.distance(hx, hy)
            if gap < criterion.safety_distance:
                raise ValueError(
                    f"PortLayout.waypoints: at the berth the {hook} hook is {gap:.2f} m from the "
                    f"quay, less than the safety distance of {criterion.safety_distance} m"
                )
        outline = hull_outline(*self.berth, psi, loa, beam)
        if min(quay.coordinates(x, y)[1] for x, y in outline) <= 0.0:
            raise ValueError("PortLayout.waypoints: at the berth the hull overlaps the quay")


def hook_positions(
    x: Any, y: Any, psi: Any, criterion: MooringCriterion, ops: Any = math
) -> tuple[tuple[Any, Any], tuple[Any, Any]]:
    """Hooks A_k = p + R(ψ)[l_M,A, 0]ᵀ and B_k = p − R(ψ)[l_M,B, 0]ᵀ of eq. (20) [m]."""
    c, s = ops.cos(psi), ops.sin(psi)
    return (
        (x + criterion.hook_bow * c, y + criterion.hook_bow * s),
        (x - criterion.hook_stern * c, y - criterion.hook_stern * s),
    )


def _hull_body(loa: float, beam: float) -> list[tuple[float, float]]:
    """A simplified plan-view outline in the body frame [m]: square stern, tapered bow."""
    half_l, half_b = 0.5 * loa, 0.5 * beam
    return [
        (half_l, 0.0),
        (half_l - 0.06 * loa, 0.8 * half_b),
        (half_l - 0.16 * loa, half_b),
        (-half_l, half_b),
        (-half_l, -half_b),
        (half_l - 0.16 * loa, -half_b),
        (half_l - 0.06 * loa, -0.8 * half_b),
    ]


def hull_outline(
    x: Any, y: Any, psi: Any, loa: float, beam: float, ops: Any = math
) -> list[tuple[Any, Any]]:
    """The hull outline's vertices in the earth frame [m] (convex, for the quay-contact test)."""
    c, s = ops.cos(psi), ops.sin(psi)
    offsets = (to_earth(c, s, bx, by) for bx, by in _hull_body(loa, beam))
    return [(x + dx, y + dy) for dx, dy in offsets]


def polygon_contains(polygon: Sequence[tuple[Any, Any]], x: float, y: float) -> Any:
    """Whether (x, y) lies inside or on a convex polygon (vertices in either order)."""
    left = right = True
    n = len(polygon)
    for i in range(n):
        x0, y0 = polygon[i]
        x1, y1 = polygon[(i + 1) % n]
        cross = (x1 - x0) * (y - y0) - (y1 - y0) * (x - x0)
        left = left & (cross >= 0.0)
        right = right & (cross <= 0.0)
    return left | right


def quay_contact(port: PortLayout, outline: Sequence[tuple[Any, Any]]) -> Any:
    """Whether the hull outline touches or crosses the quay edge segment (bool or bool array)."""
    quay = port.quay
    touch: Any = False
    for x, y in outline:
        along, offset = quay.coordinates(x, y)
        touch = touch | ((offset <= 0.0) & (along >= 0.0) & (along <= quay.length))
    return (
        touch
        | polygon_contains(outline, *port.quay_start)
        | polygon_contains(outline, *port.quay_end)
    )


def mooring_success(
    port: PortLayout, criterion: MooringCriterion, x: Any, y: Any, psi: Any, ops: Any = SCALAR
) -> tuple[Any, tuple[Any, Any, Any, Any]]:
    """The criterion of eq. (21) at one time step (floats, or arrays of vessels).

    Returns:
        (success, (‖A_k − A_bollard‖, ‖B_k − B_bollard‖, ‖A_k − A_quay‖, ‖B_k − B_quay‖)) [m].
    """
    (ax, ay), (bx, by) = hook_positions(x, y, psi, criterion, ops)
    reach_a = ops.hypot(ax - port.bollard_bow[0], ay - port.bollard_bow[1])
    reach_b = ops.hypot(bx - port.bollard_stern[0], by - port.bollard_stern[1])
    gap_a = port.quay.distance(ax, ay, ops)
    gap_b = port.quay.distance(bx, by, ops)
    ok = (
        (reach_a <= criterion.reach)
        & (reach_b <= criterion.reach)
        & (gap_a >= criterion.safety_distance)
        & (gap_b >= criterion.safety_distance)
    )
    return ok, (reach_a, reach_b, gap_a, gap_b)


def mooring_margin(
    port: PortLayout, criterion: MooringCriterion, x: Any, y: Any, psi: Any, ops: Any = SCALAR
) -> Any:
    """Eq. (21)'s least margin at a pose [m]: > 0 inside the criterion, < 0 outside it.

    min(r − ‖A − A_bollard‖, r − ‖B − B_bollard‖, ‖A − A_quay‖ − s_safety, ‖B − B_quay‖ − s_safety)
    of :func:`mooring_success`'s distances (floats or arrays).
    """
    _, (reach_a, reach_b, gap_a, gap_b) = mooring_success(port, criterion, x, y, psi, ops)
    r, s = criterion.reach, criterion.safety_distance
    return ops.minimum(ops.minimum(r - reach_a, r - reach_b), ops.minimum(gap_a - s, gap_b - s))


HOLD_STATION_STEP = 0.01
"""Resolution [m] of :func:`hold_station_offset`'s search."""


def hold_station_offset(port: PortLayout, criterion: MooringCriterion) -> float:
    """The CoG's offset from the berth point away from the quay [m] with the most margin.

    At the berth heading, the offset o along the quay's water-side normal that maximises
    :func:`mooring_margin` (searched every ``HOLD_STATION_STEP`` over o ∈ [−s_safety, r]): where
    a vessel holds with equal room towards the quay and away from it. At the default berth the
    hooks abeam the bollards give the window s_safety = 6 m to r = 15 m off the quay for the
    hooks, so o = 3.5 m (hooks 10.5 m off, 4.5 m of margin either way).
    """
    quay, (x0, y0), psi = port.quay, port.berth, port.berth_heading
    o = np.arange(-criterion.safety_distance, criterion.reach, HOLD_STATION_STEP)
    margin = mooring_margin(port, criterion, x0 + o * quay.nx, y0 + o * quay.ny, psi + 0 * o, ARRAY)
    return float(o[int(np.argmax(margin))])


def _default_port() -> PortLayout:
    # The route samples, every 50 m, a line of 150 m north, a 45° starboard turn of radius 120 m,
    # 140 m north-east, a second 45° turn of radius 120 m and a final leg east along the quay;
    # the spline through these points stays within 0.7 m of those lines and arcs.
    # Berth heading east (090°) with the quay on the starboard side. The CoG berths 7.0 m off the
    # quay edge: hooks 7.0 m from the quay (safety 6 m), hull side 3.7 m clear. Bollards 20 m
    # either side of the berth point, abeam of the hooks at the berth, so a hook stays within the
    # 15 m reach for up to 13 m of surge error.
    berth_n, berth_e, gap = 368.5, 360.0, 7.0
    quay_n = berth_n - gap
    return PortLayout(
        name="default",
        waypoints=(
            (0.0, 0.0),
            (50.0, 0.0),
            (100.0, 0.0),
            (150.0, 0.0),
            (198.6, 10.5),
            (238.9, 39.7),
            (274.3, 75.1),
            (309.7, 110.5),
            (344.2, 146.6),
            (365.3, 191.7),
            (berth_n, 241.5),
            (berth_n, 300.0),
            (berth_n, berth_e),
        ),
        quay_start=(quay_n, 290.0),
        quay_end=(quay_n, 440.0),
        bollard_bow=(quay_n, berth_e + 20.0),
        bollard_stern=(quay_n, berth_e - 20.0),
        corridor_half_width=40.0,
    )


DEFAULT_PORT = _default_port()
"""The embedded default port: a 615 m route with two 45° bends (north, north-east, east), ending
at a berth alongside a 150 m straight quay with two bollards."""


def route_bounds(port: PortLayout, margin: float = 30.0) -> np.ndarray:
    """[[north_min, east_min], [north_max, east_max]] around the route and quay [m]."""
    pts = np.array([*port.waypoints, port.quay_start, port.quay_end])
    return np.stack([pts.min(axis=0) - margin, pts.max(axis=0) + margin])
