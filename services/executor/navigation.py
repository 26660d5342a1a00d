"""Collision-free base paths on the floor plan (where to stand is `standoffs.py`).

The floor plan is the furniture's footprints (oriented rectangles from the scene, the drawer's
footprint growing as it opens). Paths come from A* on a 5 cm grid with the robot as a disk of
its half-width, then shortcut and checked exactly with the robot's oriented rectangle along the
way (its yaw turning as it drives). Where that path cannot be followed with the real rectangle
(out of a corner, along a table it stands square to), A* over poses with the exact footprint
finds one (`FloorPlan.lattice_path`, `lattice.py`). No pose or path: the caller fails honestly.
"""

from __future__ import annotations

import heapq
import itertools
import math

from services.executor.floor import (
    CLEARANCE_M,
    GRID_M,
    ROBOT_HALF_LENGTH_M,
    ROBOT_HALF_WIDTH_M,
    Pose,
    Rect,
    rects_overlap,
    robot_rect,
    trace,
    wrap_angle_rad,
)
from services.executor.lattice import PoseLattice
from simulator.compose import ComposedScene

CHECK_STEP_M = 0.04
YAW_CHECK_STEP_RAD = 0.1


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

    def segment_free(
        self,
        a: Pose,
        b: Pose,
        start: Pose | None = None,
        ignore: frozenset[str] = frozenset(),
    ) -> bool:
        """Every pose along a->b is free (of what is not in `ignore`); near `start` (where the
        robot already stands, maybe closer than the clearance to a table) a 5 mm margin is
        enough."""
        dist = math.hypot(b[0] - a[0], b[1] - a[1])
        dyaw = wrap_angle_rad(b[2] - a[2])
        n = max(1, math.ceil(max(dist / CHECK_STEP_M, abs(dyaw) / YAW_CHECK_STEP_RAD)))
        for i in range(n + 1):
            s = i / n
            pose = (a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s, a[2] + dyaw * s)
            near_start = (
                start is not None and math.hypot(pose[0] - start[0], pose[1] - start[1]) < 0.3
            )
            margin = 0.005 if near_start else CLEARANCE_M
            if not self.pose_free(pose, ignore, margin_m=margin):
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
                pts = [center(c) for c in trace(came, cur)]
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
        dyaw = wrap_angle_rad(goal[2] - start[2])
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
        """A* over poses with the exact footprint (`lattice.PoseLattice`): the fallback where
        the disk grid's path cannot be followed with the real rectangle."""
        # the rectangle holds a disk of its half width: where that disk cannot pass, nothing can
        if self.grid_path(start, goal, radius_m=ROBOT_HALF_WIDTH_M + 0.005) is None:
            return None
        return PoseLattice(self, start).path(goal)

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
        full clearance, reached by a straight move with a 5 mm margin. A base that stands
        against furniture (a drive that pushed into a table and stopped there, turned) may
        move straight off what it touches: a straight move of a rectangle from overlapping a
        convex footprint to clear of it leaves it once and never comes back."""
        c, si = math.cos(start[2]), math.sin(start[2])
        touched = frozenset(
            oid
            for oid, rect in self.obstacles.items()
            if rects_overlap(robot_rect(start, 0.005), rect)
        )
        for lx, ly in ((-1.0, 0.0), (0.0, 1.0), (0.0, -1.0), (1.0, 0.0)):
            dx, dy = c * lx - si * ly, si * lx + c * ly
            for k in range(1, 6):
                d = 0.05 * k
                pose = (start[0] + dx * d, start[1] + dy * d, start[2])
                if self.pose_free(pose) and self.segment_free(start, pose, start, touched):
                    return pose
        return None

    def _shortcut(self, poses: list[Pose], start: Pose) -> list[Pose] | None:
        """`_greedy_shortcut` of a path whose every step is free, else None."""
        for a, b in itertools.pairwise(poses):
            if not self.segment_free(a, b, start):
                return None
        return self._greedy_shortcut(poses, start)
