"""Collision-free base paths on the floor plan (where to stand is `standoffs.py`).

The floor plan is the furniture's footprints (oriented rectangles from the scene, the drawer's
footprint growing as it opens). Paths come from A* on a 5 cm grid with the robot as a disk of
its half-width, then shortcut and checked exactly with the robot's oriented rectangle along the
way (its yaw turning as it drives). Where that path cannot be followed with the real rectangle
(out of a corner, along a table it stands square to), A* over poses with the exact footprint
finds one (`FloorPlan.lattice_path`). No pose or path: the caller fails honestly.
"""

from __future__ import annotations

import functools
import heapq
import itertools
import math
from dataclasses import dataclass
from typing import TypeVar

from simulator.compose import ComposedScene

ROBOT_HALF_LENGTH_M = 0.30
"""Base half length (x) with bumper margin; the arm's carry pose stays inside it."""
ROBOT_HALF_WIDTH_M = 0.22
"""Base half width (y) including a carried object at the carry pose."""
CLEARANCE_M = 0.03
"""Minimum gap between the robot and furniture along a path."""
GRID_M = 0.05
LATTICE_YAW_BINS = 16
"""Yaw steps (22.5 deg) of the fallback planner over poses."""
TURN_COST_CELLS_PER_RAD = 4.0
"""Cost of turning in place, in grid cells per radian (20 cm of driving per radian)."""
LATTICE_MAX_STATES = 60_000
CHECK_STEP_M = 0.04
YAW_CHECK_STEP_RAD = 0.1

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


class FloorPlan:
    """Obstacles and room bounds of a composed scene."""

    def __init__(self, composed: ComposedScene, drawer_open_m: dict[str, float] | None = None):
        room = composed.scene.room
        self.bounds = (room.x_min_m, room.x_max_m, room.y_min_m, room.y_max_m)
        self.obstacles: dict[str, Rect] = {}
        self._disk_cache: dict[tuple[tuple[int, int], float], bool] = {}
        opens = drawer_open_m or {}
        drawers_of = {
            p.spec.parent: p.id for p in composed.furniture.values() if p.template.is_drawer
        }
        for p in composed.furniture.values():
            if p.spec.parent is not None:
                continue  # plates stand on tables, drawers sit in cabinets
            hx, hy, _ = p.half_size_m
            rect = Rect(p.x_m, p.y_m, hx, hy, p.yaw_rad)
            extra = opens.get(drawers_of.get(p.id, ""), 0.0)
            if extra > 0:  # an open drawer sticks out of the front (-x) face
                cx, cy = p.to_world_xy(-extra / 2, 0.0)
                rect = Rect(cx, cy, hx + extra / 2, hy, p.yaw_rad)
            self.obstacles[p.id] = rect

    def pose_free(
        self, pose: Pose, ignore: frozenset[str] = frozenset(), margin_m: float = CLEARANCE_M
    ) -> bool:
        rr = robot_rect(pose, margin_m)
        x0, x1, y0, y1 = self.bounds
        for cx, cy in rr.corners():
            if not (x0 <= cx <= x1 and y0 <= cy <= y1):
                return False
        return all(
            not rects_overlap(rr, rect) for oid, rect in self.obstacles.items() if oid not in ignore
        )

    def colliding(self, pose: Pose) -> list[str]:
        rr = robot_rect(pose)
        return sorted(oid for oid, rect in self.obstacles.items() if rects_overlap(rr, rect))

    def disk_free(self, x: float, y: float, radius_m: float) -> bool:
        x0, x1, y0, y1 = self.bounds
        if not (x0 + radius_m <= x <= x1 - radius_m and y0 + radius_m <= y <= y1 - radius_m):
            return False
        return all(rect.distance_to_point(x, y) > radius_m for rect in self.obstacles.values())

    # ------------------------------------------------------------------ paths

    def segment_free(self, a: Pose, b: Pose, start: Pose | None = None) -> bool:
        """Every pose along a->b is free; near `start` (where the robot already stands, maybe
        closer than the clearance to a table) a 5 mm margin is enough."""
        dist = math.hypot(b[0] - a[0], b[1] - a[1])
        dyaw = _wrap(b[2] - a[2])
        n = max(1, math.ceil(max(dist / CHECK_STEP_M, abs(dyaw) / YAW_CHECK_STEP_RAD)))
        for i in range(n + 1):
            s = i / n
            pose = (a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s, a[2] + dyaw * s)
            near_start = (
                start is not None and math.hypot(pose[0] - start[0], pose[1] - start[1]) < 0.3
            )
            if not self.pose_free(pose, margin_m=0.005 if near_start else CLEARANCE_M):
                return False
        return True

    def grid_path(
        self, start: Pose, goal: Pose, radius_m: float | None = None
    ) -> list[tuple[float, float]] | None:
        """A* over the grid with the robot as a disk that it fits in whatever its yaw (a disk of
        its half width only near start and goal, where it may stand close to furniture), or as
        a disk of `radius_m` all the way."""
        radius_far = (
            math.hypot(ROBOT_HALF_LENGTH_M + CLEARANCE_M, ROBOT_HALF_WIDTH_M + CLEARANCE_M) + 0.01
        )
        radius_near = ROBOT_HALF_WIDTH_M + CLEARANCE_M / 2
        if radius_m is not None:
            radius_far = radius_near = radius_m
        x0, _, y0, _ = self.bounds

        def cell(x: float, y: float) -> tuple[int, int]:
            return (round((x - x0) / GRID_M), round((y - y0) / GRID_M))

        def center(c: tuple[int, int]) -> tuple[float, float]:
            return (x0 + c[0] * GRID_M, y0 + c[1] * GRID_M)

        s, g = cell(start[0], start[1]), cell(goal[0], goal[1])
        free_cache: dict[tuple[int, int], bool] = {s: True, g: True}

        def free(c: tuple[int, int]) -> bool:
            v = free_cache.get(c)
            if v is None:
                x, y = center(c)
                near = min(
                    math.hypot(x - start[0], y - start[1]), math.hypot(x - goal[0], y - goal[1])
                )
                radius = radius_near if near < 0.5 else radius_far
                v = self._disk_cache.get((c, radius))
                if v is None:
                    v = self._disk_cache[(c, radius)] = self.disk_free(x, y, radius)
                free_cache[c] = v
            return v

        open_heap: list[tuple[float, tuple[int, int]]] = [(0.0, s)]
        came: dict[tuple[int, int], tuple[int, int]] = {}
        cost = {s: 0.0}
        steps = [(dx, dy) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if dx or dy]
        while open_heap:
            _, cur = heapq.heappop(open_heap)
            if cur == g:
                pts = [center(c) for c in _trace(came, cur)]
                pts[0] = (start[0], start[1])
                pts[-1] = (goal[0], goal[1])
                return pts
            for dx, dy in steps:
                nxt = (cur[0] + dx, cur[1] + dy)
                if not free(nxt):
                    continue
                c = cost[cur] + math.hypot(dx, dy)
                if c < cost.get(nxt, math.inf):
                    cost[nxt] = c
                    came[nxt] = cur
                    h = math.hypot(g[0] - nxt[0], g[1] - nxt[1])
                    heapq.heappush(open_heap, (c + h, nxt))
            if len(cost) > 40000:
                break
        return None

    def plan(self, start: Pose, goal: Pose, lattice: bool = True) -> list[Pose] | None:
        """Poses from start to goal, each straight segment checked with the exact footprint.

        A start closer to furniture than the clearance (standing at a table) first backs off
        (or sidesteps) until it is clear. Without `lattice`, only the disk grid's path is tried
        (callers with several goals try them all so first: the lattice is slow to give up)."""
        if not self.pose_free(start):
            escaped = self._escape(start)
            if escaped is None:
                return None if not lattice else self._lattice_plan(start, goal)
            rest = self.plan(escaped, goal, lattice)
            return None if rest is None else [start, *rest]
        pts = self.grid_path(start, goal)
        if pts is None:
            return None
        dyaw = _wrap(goal[2] - start[2])
        radius_far = (
            math.hypot(ROBOT_HALF_LENGTH_M + CLEARANCE_M, ROBOT_HALF_WIDTH_M + CLEARANCE_M) + 0.01
        )
        # yaw schedules: turn while driving, else turn in place where the robot fits whatever
        # its yaw (spots nearest the middle of the path first), at the start or at the goal
        spots = [i for i, p in enumerate(pts) if self.disk_free(p[0], p[1], radius_far)]
        spots.sort(key=lambda i: abs(i - len(pts) / 2))
        schedules: list[int | None] = [None, *spots[:6], 0, len(pts) - 1]
        for turn_at in schedules:
            poses: list[Pose] = []
            for i, (x, y) in enumerate(pts):
                if turn_at is None:
                    frac = i / (len(pts) - 1) if len(pts) > 1 else 1.0
                    poses.append((x, y, start[2] + dyaw * frac))
                elif i < turn_at:
                    poses.append((x, y, start[2]))
                elif i == turn_at:
                    poses.append((x, y, start[2]))
                    poses.append((x, y, start[2] + dyaw))
                else:
                    poses.append((x, y, start[2] + dyaw))
            smoothed = self._shortcut(poses, start)
            if smoothed is not None:
                return smoothed
        return self._lattice_plan(start, goal) if lattice else None

    def _lattice_plan(self, start: Pose, goal: Pose) -> list[Pose] | None:
        poses = self.lattice_path(start, goal)
        return None if poses is None else self._greedy_shortcut(poses, start)

    def lattice_path(self, start: Pose, goal: Pose) -> list[Pose] | None:
        """A* over poses (x, y on the grid, yaw in `LATTICE_YAW_BINS` steps) with the exact
        footprint: the holonomic base slides in eight directions or turns in place one step.
        The fallback where the disk grid's path cannot be followed with the real rectangle
        (backing out of a corner before sliding along a table, turning where it fits)."""
        # the rectangle holds a disk of its half width: where that disk cannot pass, nothing can
        if self.grid_path(start, goal, radius_m=ROBOT_HALF_WIDTH_M + 0.005) is None:
            return None
        x0, _, y0, _ = self.bounds
        step_yaw = 2 * math.pi / LATTICE_YAW_BINS

        def key(p: Pose) -> tuple[int, int, int]:
            return (
                round((p[0] - x0) / GRID_M),
                round((p[1] - y0) / GRID_M),
                round(p[2] / step_yaw) % LATTICE_YAW_BINS,
            )

        def pose(k: tuple[int, int, int]) -> Pose:
            return (x0 + k[0] * GRID_M, y0 + k[1] * GRID_M, _wrap(k[2] * step_yaw))

        valid: dict[tuple[int, int, int], bool] = {}

        def ok(k: tuple[int, int, int]) -> bool:
            v = valid.get(k)
            if v is None:
                p = pose(k)
                near_start = math.hypot(p[0] - start[0], p[1] - start[1]) < 0.3
                v = self.pose_free(p, margin_m=0.005 if near_start else CLEARANCE_M)
                valid[k] = v
            return v

        def attach(p: Pose, to_lattice: bool) -> tuple[int, int, int] | None:
            """The nearest free lattice state (within 10 cm, the nearest yaw step) joined to the
            exact pose by a free straight move: a stand-off at the clearance's edge snaps to a
            cell a little inside it."""
            k0 = key(p)
            near = sorted(
                ((k0[0] + dx, k0[1] + dy, k0[2]) for dx in range(-2, 3) for dy in range(-2, 3)),
                key=lambda k: math.hypot(pose(k)[0] - p[0], pose(k)[1] - p[1]),
            )
            for k in near:
                a, b = (p, pose(k)) if to_lattice else (pose(k), p)
                if ok(k) and self.segment_free(a, b, start):
                    return k
            return None

        def ok_between(a: tuple[int, int, int], b: tuple[int, int, int]) -> bool:
            pa, pb = pose(a), pose(b)
            mid = ((pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2, pa[2])
            near_start = math.hypot(mid[0] - start[0], mid[1] - start[1]) < 0.3
            return self.pose_free(mid, margin_m=0.005 if near_start else CLEARANCE_M)

        s_attached, g_attached = attach(start, True), attach(goal, False)
        if s_attached is None or g_attached is None:
            return None
        s_key, g_key = s_attached, g_attached
        gx, gy = g_key[0], g_key[1]

        def h(k: tuple[int, int, int]) -> float:
            dyaw = min((k[2] - g_key[2]) % LATTICE_YAW_BINS, (g_key[2] - k[2]) % LATTICE_YAW_BINS)
            return math.hypot(gx - k[0], gy - k[1]) + dyaw * step_yaw * TURN_COST_CELLS_PER_RAD

        moves = [(dx, dy, 0) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if dx or dy]
        moves += [(0, 0, 1), (0, 0, -1)]
        cost = {s_key: 0.0}
        came: dict[tuple[int, int, int], tuple[int, int, int]] = {}
        heap: list[tuple[float, tuple[int, int, int]]] = [(h(s_key), s_key)]
        while heap:
            _, cur = heapq.heappop(heap)
            if cur == g_key:
                return [start, *(pose(k) for k in _trace(came, cur)), goal]
            if len(cost) > LATTICE_MAX_STATES:
                return None
            for dx, dy, dyaw in moves:
                nxt = (cur[0] + dx, cur[1] + dy, (cur[2] + dyaw) % LATTICE_YAW_BINS)
                if not ok(nxt):
                    continue
                if dyaw and not self.segment_free(pose(cur), pose(nxt), start):
                    continue  # the corners sweep while turning
                if not dyaw and dx and dy and not ok_between(cur, nxt):
                    continue  # a diagonal slide between two free poses can clip a corner
                c = cost[cur] + (step_yaw * TURN_COST_CELLS_PER_RAD if dyaw else math.hypot(dx, dy))
                if c < cost.get(nxt, math.inf):
                    cost[nxt] = c
                    came[nxt] = cur
                    heapq.heappush(heap, (c + h(nxt), nxt))
        return None

    def _greedy_shortcut(self, poses: list[Pose], start: Pose) -> list[Pose] | None:
        """The fewest straight segments through `poses`, each checked exactly."""
        out = [poses[0]]
        i = 0
        while i < len(poses) - 1:
            j = len(poses) - 1
            while j > i + 1 and not self.segment_free(poses[i], poses[j], start):
                j -= 1
            if not self.segment_free(poses[i], poses[j], start):
                return None
            out.append(poses[j])
            i = j
        return out

    def _escape(self, start: Pose) -> Pose | None:
        """The nearest pose (backwards first, then sideways, then forwards, at most 25 cm) with
        full clearance, reached by a straight move with a 5 mm margin."""
        c, si = math.cos(start[2]), math.sin(start[2])
        for lx, ly in ((-1.0, 0.0), (0.0, 1.0), (0.0, -1.0), (1.0, 0.0)):
            dx, dy = c * lx - si * ly, si * lx + c * ly
            for k in range(1, 6):
                d = 0.05 * k
                pose = (start[0] + dx * d, start[1] + dy * d, start[2])
                if self.pose_free(pose) and self.segment_free(start, pose, start=start):
                    return pose
        return None

    def _shortcut(self, poses: list[Pose], start: Pose) -> list[Pose] | None:
        """`_greedy_shortcut` of a path whose every step is free, else None."""
        for a, b in itertools.pairwise(poses):
            if not self.segment_free(a, b, start):
                return None
        return self._greedy_shortcut(poses, start)


# ---------------------------------------------------------------------- stand-off poses


def _trace(came: dict[_K, _K], end: _K) -> list[_K]:
    """An A* search's nodes from its start to `end`, by the `came` links."""
    out = [end]
    while out[-1] in came:
        out.append(came[out[-1]])
    out.reverse()
    return out


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi
