"""The base planner's fallback (`navigation.FloorPlan.lattice_path`): A* over poses (x, y on
the grid, yaw in `LATTICE_YAW_BINS` steps) with the exact footprint, where the holonomic base
slides in eight directions or turns in place one step. It finds the way where the disk grid's
path cannot be followed with the real rectangle (backing out of a corner before sliding along
a table, turning where it fits)."""

from __future__ import annotations

import heapq
import math
from typing import Protocol

from services.executor.floor import CLEARANCE_M, GRID_M, Pose, trace, wrap_angle_rad

LATTICE_YAW_BINS = 16
"""Yaw steps (22.5 deg) of the fallback planner over poses."""
TURN_COST_CELLS_PER_RAD = 4.0
"""Cost of turning in place, in grid cells per radian (20 cm of driving per radian)."""
LATTICE_MAX_STATES = 60_000

State = tuple[int, int, int]
"""A lattice pose: grid cell x, grid cell y, yaw step."""


class FreeSpace(Protocol):
    """Where the robot's exact footprint fits (the floor plan)."""

    bounds: tuple[float, float, float, float]

    def pose_free(
        self, pose: Pose, ignore: frozenset[str] = ..., margin_m: float = ...
    ) -> bool: ...

    def segment_free(self, a: Pose, b: Pose, start: Pose | None = None) -> bool: ...


class PoseLattice:
    """The lattice of poses over `space` for a drive from `start` (near which, where the robot
    already stands, a 5 mm margin is enough)."""

    def __init__(self, space: FreeSpace, start: Pose) -> None:
        self.space = space
        self.start = start
        self.x0_m, _, self.y0_m, _ = space.bounds
        self.step_yaw_rad = 2 * math.pi / LATTICE_YAW_BINS
        self._valid: dict[State, bool] = {}

    def key(self, p: Pose) -> State:
        return (
            round((p[0] - self.x0_m) / GRID_M),
            round((p[1] - self.y0_m) / GRID_M),
            round(p[2] / self.step_yaw_rad) % LATTICE_YAW_BINS,
        )

    def pose(self, k: State) -> Pose:
        return (
            self.x0_m + k[0] * GRID_M,
            self.y0_m + k[1] * GRID_M,
            wrap_angle_rad(k[2] * self.step_yaw_rad),
        )

    def ok(self, k: State) -> bool:
        v = self._valid.get(k)
        if v is None:
            p = self.pose(k)
            v = self._free(p)
            self._valid[k] = v
        return v

    def _free(self, p: Pose) -> bool:
        near_start = math.hypot(p[0] - self.start[0], p[1] - self.start[1]) < 0.3
        return self.space.pose_free(p, margin_m=0.005 if near_start else CLEARANCE_M)

    def attach(self, p: Pose, to_lattice: bool) -> State | None:
        """The nearest free lattice state (within 10 cm, the nearest yaw step) joined to the
        exact pose by a free straight move: a stand-off at the clearance's edge snaps to a
        cell a little inside it."""
        k0 = self.key(p)
        near = sorted(
            ((k0[0] + dx, k0[1] + dy, k0[2]) for dx in range(-2, 3) for dy in range(-2, 3)),
            key=lambda k: math.hypot(self.pose(k)[0] - p[0], self.pose(k)[1] - p[1]),
        )
        for k in near:
            a, b = (p, self.pose(k)) if to_lattice else (self.pose(k), p)
            if self.ok(k) and self.space.segment_free(a, b, self.start):
                return k
        return None

    def ok_between(self, a: State, b: State) -> bool:
        pa, pb = self.pose(a), self.pose(b)
        return self._free(((pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2, pa[2]))

    def step_ok(self, cur: State, nxt: State, move: State) -> bool:
        """Whether the move from `cur` to the free state `nxt` stays free."""
        dx, dy, dyaw = move
        if dyaw:  # the corners sweep while turning
            return self.space.segment_free(self.pose(cur), self.pose(nxt), self.start)
        # a diagonal slide between two free poses can clip a corner
        return not (dx and dy) or self.ok_between(cur, nxt)

    def path(self, goal: Pose) -> list[Pose] | None:
        """Poses from the start to `goal` through the lattice, None when the search finds no
        way within `LATTICE_MAX_STATES`."""
        s_key, g_key = self.attach(self.start, True), self.attach(goal, False)
        if s_key is None or g_key is None:
            return None
        turn_cost = self.step_yaw_rad * TURN_COST_CELLS_PER_RAD

        def h(k: State) -> float:
            dyaw = min((k[2] - g_key[2]) % LATTICE_YAW_BINS, (g_key[2] - k[2]) % LATTICE_YAW_BINS)
            turn_rad = dyaw * self.step_yaw_rad
            return math.hypot(g_key[0] - k[0], g_key[1] - k[1]) + turn_rad * TURN_COST_CELLS_PER_RAD

        moves = [(dx, dy, 0) for dx in (-1, 0, 1) for dy in (-1, 0, 1) if dx or dy]
        moves += [(0, 0, 1), (0, 0, -1)]
        cost = {s_key: 0.0}
        came: dict[State, State] = {}
        heap: list[tuple[float, State]] = [(h(s_key), s_key)]
        while heap:
            _, cur = heapq.heappop(heap)
            if cur == g_key:
                return [self.start, *(self.pose(k) for k in trace(came, cur)), goal]
            if len(cost) > LATTICE_MAX_STATES:
                return None
            for move in moves:
                dx, dy, dyaw = move
                nxt = (cur[0] + dx, cur[1] + dy, (cur[2] + dyaw) % LATTICE_YAW_BINS)
                if not self.ok(nxt) or not self.step_ok(cur, nxt, move):
                    continue
                c = cost[cur] + (turn_cost if dyaw else math.hypot(dx, dy))
                if c < cost.get(nxt, math.inf):
                    cost[nxt] = c
                    came[nxt] = cur
                    heapq.heappush(heap, (c + h(nxt), nxt))
        return None
