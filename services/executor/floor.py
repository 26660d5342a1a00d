"""The floor as both base planners see it (`navigation.py`, `lattice.py`): poses, oriented
rectangles (the furniture's footprints and the robot's), their overlap, the search grid, and
the trace of a search's path."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import TypeVar

ROBOT_HALF_LENGTH_M = 0.30
"""Base half length (x) with bumper margin; the arm's carry pose stays inside it."""
ROBOT_HALF_WIDTH_M = 0.22
"""Base half width (y) including a carried object at the carry pose."""
CLEARANCE_M = 0.03
"""Minimum gap between the robot and furniture along a path."""
GRID_M = 0.05
"""The cell of both searches, over the floor and over poses."""

Pose = tuple[float, float, float]
_K = TypeVar("_K")


@dataclass(frozen=True)
class Rect:
    """An oriented rectangle on the floor."""

    cx: float
    cy: float
    hx: float
    hy: float
    yaw: float

    @functools.cached_property
    def radius(self) -> float:
        """Of the circle around it (a quick no-overlap test)."""
        return math.hypot(self.hx, self.hy)

    @functools.cached_property
    def corners_cached(self) -> list[tuple[float, float]]:
        return self.corners()

    def corners(self) -> list[tuple[float, float]]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        out = []
        for sx, sy in ((1, 1), (1, -1), (-1, -1), (-1, 1)):
            lx, ly = sx * self.hx, sy * self.hy
            out.append((self.cx + c * lx - s * ly, self.cy + s * lx + c * ly))
        return out

    def axes(self) -> list[tuple[float, float]]:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        return [(c, s), (-s, c)]

    def distance_to_point(self, x: float, y: float) -> float:
        c, s = math.cos(self.yaw), math.sin(self.yaw)
        dx, dy = x - self.cx, y - self.cy
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ex, ey = max(abs(lx) - self.hx, 0.0), max(abs(ly) - self.hy, 0.0)
        return math.hypot(ex, ey)


def rects_overlap(a: Rect, b: Rect) -> bool:
    """Separating-axis test of two oriented rectangles."""
    if math.hypot(a.cx - b.cx, a.cy - b.cy) > a.radius + b.radius:
        return False
    ca, cb = a.corners_cached, b.corners_cached
    for ax, ay in [*a.axes(), *b.axes()]:
        pa = [ax * x + ay * y for x, y in ca]
        pb = [ax * x + ay * y for x, y in cb]
        if max(pa) < min(pb) or max(pb) < min(pa):
            return False
    return True


def robot_rect(pose: Pose, margin_m: float = CLEARANCE_M) -> Rect:
    return Rect(
        pose[0], pose[1], ROBOT_HALF_LENGTH_M + margin_m, ROBOT_HALF_WIDTH_M + margin_m, pose[2]
    )


def trace(came: dict[_K, _K], end: _K) -> list[_K]:
    """An A* search's nodes from its start to `end`, by the `came` links."""
    out = [end]
    while out[-1] in came:
        out.append(came[out[-1]])
    out.reverse()
    return out


def wrap_angle_rad(angle_rad: float) -> float:
    """The same angle in [-pi, pi)."""
    return (angle_rad + math.pi) % (2 * math.pi) - math.pi
