"""Top-down rendering of InlineMooring with pygame: an overview of the route and a berth close-up.

North is up and east to the right. Drawn: the route and its way-points, the navigable corridor,
the quay and the land behind it, the bollards with their reach circles, the safety margin, the
berth pose, the hull outline with its mooring hooks and thrust arrows, the reference point, and
wind and current arrows. Needs the ``render`` extra (``pip install mooring-gym[render]``).
"""

from __future__ import annotations

import math
import os
from collections.abc import Sequence
from typing import Any

import numpy as np

from mooring_gym.berth import (
    MooringCriterion,
    PortLayout,
    hook_positions,
    hull_outline,
    route_bounds,
)
from mooring_gym.path import Route
from mooring_gym.thrusters import ActuatorLimits
from mooring_gym.vessel import VesselParams

__all__ = ["TopDownRenderer", "frame"]

WATER = (196, 220, 236)
LAND = (205, 196, 170)
QUAY = (70, 70, 70)
ROUTE = (90, 90, 160)
CORRIDOR = (176, 204, 226)
HULL = (180, 60, 40)
BERTH = (120, 120, 120)
HOOK = (230, 180, 0)
BOLLARD = (20, 20, 20)
REACH = (40, 140, 60)
SAFETY = (200, 40, 40)
WIND = (60, 60, 60)
CURRENT = (0, 90, 200)
TEXT = (20, 20, 20)


class _View:
    """Maps earth coordinates (north, east) [m] to pixels of a panel (x right = east)."""

    def __init__(self, bounds: np.ndarray, origin: tuple[int, int], size: tuple[int, int]) -> None:
        (n0, e0), (n1, e1) = bounds
        self.scale = min(size[0] / (e1 - e0), size[1] / (n1 - n0))
        self.e_mid, self.n_mid = 0.5 * (e0 + e1), 0.5 * (n0 + n1)
        self.cx, self.cy = origin[0] + size[0] / 2, origin[1] + size[1] / 2
        self.rect = (*origin, *size)

    def px(self, north: float, east: float) -> tuple[int, int]:
        return (
            round(self.cx + (east - self.e_mid) * self.scale),
            round(self.cy - (north - self.n_mid) * self.scale),
        )


def frame(
    *,
    state: Any,
    track: Sequence[tuple[float, float]],
    azimuth_angle: float,
    forces: tuple[float, float],
    reference: tuple[float, float, float],
    wind: tuple[float, float],
    current: tuple[float, float],
    time: float,
    phase: str,
    actuators: ActuatorLimits,
) -> dict[str, Any]:
    """What :meth:`TopDownRenderer.draw` draws of one vessel: a pure function of its state.

    ``state`` is [x, y, ψ, ...], ``track`` the CoG positions so far, ``reference`` (x_r, y_r,
    ψ_r), ``forces`` (F_T, F_B) [N]; the single and the batched env both draw through it.
    """
    return {
        "state": tuple(float(v) for v in state),
        "track": track,
        "azimuth_angle": float(azimuth_angle),
        "forces": (float(forces[0]), float(forces[1])),
        "reference": tuple(float(v) for v in reference),
        "wind": (float(wind[0]), float(wind[1])),
        "current": (float(current[0]), float(current[1])),
        "time": float(time),
        "phase": phase,
        "max_azimuth_force": actuators.max_azimuth_force,
        "max_bow_force": actuators.max_bow_force,
    }


class TopDownRenderer:
    """Draws frames of InlineMooring (``draw``) as RGB arrays, or into a window (``human``)."""

    def __init__(
        self,
        port: PortLayout,
        route: Route,
        vessel: VesselParams,
        criterion: MooringCriterion,
        human: bool = False,
        fps: int = 10,
    ) -> None:
        if not human:
            os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
        os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")
        try:
            import pygame
        except ImportError as exc:  # pragma: no cover - depends on the install
            raise ImportError("rendering needs pygame: pip install 'mooring-gym[render]'") from exc
        self._pg = pygame
        pygame.font.init()  # only fonts: a full pygame.init() would open the audio device
        self.port, self.route, self.vessel, self.criterion = port, route, vessel, criterion
        self.human, self.fps = human, fps
        self.size = (1000, 600)
        self.surface = pygame.Surface(self.size)
        self.font = pygame.font.Font(None, 20)
        self.window: Any = None
        self.clock: Any = None
        self.overview = _View(route_bounds(port, margin=40.0), (0, 0), (600, 600))
        bn, be = port.berth
        half = 0.5 * vessel.loa + 25.0
        self.zoom = _View(
            np.array([[bn - half, be - half], [bn + half, be + half]]), (600, 100), (400, 400)
        )
        self.route_points = route.sample(600)
        self._background: Any = None

    def draw(self, frame: dict[str, Any]) -> np.ndarray | None:
        """Draw one frame; returns an (H, W, 3) uint8 array, or None in ``human`` mode."""
        pg = self._pg
        surf = self.surface
        if self._background is None:
            # The port does not move: draw it once and blit it every frame.
            surf.fill(WATER)
            for view in (self.overview, self.zoom):
                surf.set_clip(pg.Rect(view.rect))
                self._draw_port(view)
            surf.set_clip(None)
            self._background = surf.copy()
        surf.blit(self._background, (0, 0))
        for view in (self.overview, self.zoom):
            surf.set_clip(pg.Rect(view.rect))
            self._draw_vessel(view, frame)
        surf.set_clip(None)
        pg.draw.rect(surf, TEXT, pg.Rect(self.zoom.rect), 1)
        self._draw_legend(frame)
        if self.human:
            if self.window is None:
                pg.display.init()
                self.window = pg.display.set_mode(self.size)
                pg.display.set_caption("InlineMooring-v0")
                self.clock = pg.time.Clock()
            self.window.blit(surf, (0, 0))
            pg.event.pump()
            pg.display.flip()
            self.clock.tick(self.fps)
            return None
        return np.transpose(np.array(pg.surfarray.pixels3d(surf)), (1, 0, 2)).copy()

    def _draw_port(self, view: _View) -> None:
        pg, surf, port, crit = self._pg, self.surface, self.port, self.criterion
        quay = port.quay
        lw = max(1, round(view.scale * 0.5))
        surf.fill(WATER, pg.Rect(view.rect))
        # Navigable corridor: every point within the half-width of the route, as discs.
        radius = round(port.corridor_half_width * view.scale)
        for n, e in self.route_points[::2]:
            pg.draw.circle(surf, CORRIDOR, view.px(n, e), radius)
        pts = [view.px(n, e) for n, e in self.route_points]
        # Land behind the quay edge (a 40 m deep strip) and the edge itself.
        depth = 40.0
        q0, q1 = port.quay_start, port.quay_end
        land = [
            q0,
            q1,
            (q1[0] - depth * quay.nx, q1[1] - depth * quay.ny),
            (q0[0] - depth * quay.nx, q0[1] - depth * quay.ny),
        ]
        pg.draw.polygon(surf, LAND, [view.px(*p) for p in land])
        pg.draw.line(surf, QUAY, view.px(*q0), view.px(*q1), max(2, lw))
        # Safety margin: the line s_safety off the quay edge.
        sd = crit.safety_distance
        m0 = (q0[0] + sd * quay.nx, q0[1] + sd * quay.ny)
        m1 = (q1[0] + sd * quay.nx, q1[1] + sd * quay.ny)
        _dashed(pg, surf, SAFETY, view.px(*m0), view.px(*m1))
        # Route and way-points.
        pg.draw.lines(surf, ROUTE, False, pts, 1)
        for n, e in port.waypoints:
            pg.draw.circle(surf, ROUTE, view.px(n, e), 3)
        # Berth pose (ghost hull), bollards and their reach circles.
        ghost = hull_outline(*port.berth, port.berth_heading, self.vessel.loa, self.vessel.beam)
        pg.draw.polygon(surf, BERTH, [view.px(*p) for p in ghost], 1)
        for bollard in (port.bollard_bow, port.bollard_stern):
            pg.draw.circle(
                surf, REACH, view.px(*bollard), max(2, round(crit.reach * view.scale)), 1
            )
            pg.draw.circle(surf, BOLLARD, view.px(*bollard), max(2, round(0.6 * view.scale)))

    def _draw_vessel(self, view: _View, frame: dict[str, Any]) -> None:
        pg, surf, crit = self._pg, self.surface, self.criterion
        track = frame["track"]
        if len(track) > 1:
            pg.draw.lines(surf, HULL, False, [view.px(n, e) for n, e in track], 1)
        # Reference point of eq. (17) at the current instant.
        xr, yr, _ = frame["reference"]
        cx, cy = view.px(xr, yr)
        pg.draw.line(surf, ROUTE, (cx - 4, cy - 4), (cx + 4, cy + 4), 2)
        pg.draw.line(surf, ROUTE, (cx - 4, cy + 4), (cx + 4, cy - 4), 2)
        # Hull, hooks and thrust arrows.
        x, y, psi = frame["state"][:3]
        hull = hull_outline(x, y, psi, self.vessel.loa, self.vessel.beam)
        pg.draw.polygon(surf, HULL, [view.px(*p) for p in hull])
        for hook in hook_positions(x, y, psi, crit):
            pg.draw.circle(surf, HOOK, view.px(*hook), max(2, round(0.8 * view.scale)))
        c, s = math.cos(psi), math.sin(psi)
        f_t, f_b = frame["forces"]
        alpha = frame["azimuth_angle"]
        scale = 15.0  # metres of arrow at full thrust
        lt, lb = self.vessel.l_azimuth, self.vessel.l_bow
        stern = (x + lt * c, y + lt * s)
        ft = f_t / frame["max_azimuth_force"] * scale
        tip = (stern[0] + ft * math.cos(psi + alpha), stern[1] + ft * math.sin(psi + alpha))
        pg.draw.line(surf, HOOK, view.px(*stern), view.px(*tip), 2)
        bow = (x + lb * c, y + lb * s)
        fb = f_b / frame["max_bow_force"] * scale
        tip = (bow[0] - s * fb, bow[1] + c * fb)
        pg.draw.line(surf, HOOK, view.px(*bow), view.px(*tip), 2)

    def _draw_legend(self, frame: dict[str, Any]) -> None:
        pg, surf = self._pg, self.surface
        wind, current = math.hypot(*frame["wind"]), math.hypot(*frame["current"])
        lines = [
            f"t = {frame['time']:6.1f} s   phase: {frame['phase']}",
            f"wind {wind:4.1f} m/s   current {current:3.1f} m/s",
        ]
        for i, text in enumerate(lines):
            surf.blit(self.font.render(text, True, TEXT), (610, 10 + 20 * i))
        surf.blit(self.font.render("berth close-up", True, TEXT), (610, 82))
        # Arrows show where the air and the water move to; length grows with speed.
        for k, (label, vec, colour, full) in enumerate(
            (("wind", frame["wind"], WIND, 20.0), ("current", frame["current"], CURRENT, 2.0))
        ):
            ox, oy = 650 + 120 * k, 540
            pg.draw.circle(surf, colour, (ox, oy), 35, 1)
            speed = math.hypot(*vec)
            if speed > 0.0:
                length = 32.0 * min(speed / full, 1.0)
                tx = ox + vec[1] / speed * length
                ty = oy - vec[0] / speed * length
                pg.draw.line(surf, colour, (ox, oy), (tx, ty), 3)
                pg.draw.circle(surf, colour, (round(tx), round(ty)), 4)
            surf.blit(self.font.render(f"{label} (towards)", True, colour), (ox - 40, oy + 40))

    def close(self) -> None:
        """Close the window, if one was opened."""
        if self.window is not None:
            self._pg.display.quit()
            self.window = None


def _dashed(
    pg: Any,
    surf: Any,
    colour: tuple[int, int, int],
    a: tuple[int, int],
    b: tuple[int, int],
    dash: float = 6.0,
) -> None:
    length = math.dist(a, b)
    n = max(1, int(length / dash))
    for i in range(0, n, 2):
        t0, t1 = i / n, min(1.0, (i + 1) / n)
        pg.draw.line(
            surf,
            colour,
            (a[0] + (b[0] - a[0]) * t0, a[1] + (b[1] - a[1]) * t0),
            (a[0] + (b[0] - a[0]) * t1, a[1] + (b[1] - a[1]) * t1),
            1,
        )
