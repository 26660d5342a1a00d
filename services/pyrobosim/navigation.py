"""Where the PyRoboSim robot drives: the spawn at a world point, and a path to a goal it can
drive, or why there is none: no path through the open doors, or none the battery's charge
reaches (`ActionFailed`, `no_path` or `out_of_battery`, with the closed doors or the charge it
would use)."""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

from pyrobosim.core import ObjectSpawn
from shapely.geometry import Point

from services.backend import ActionFailed
from services.pyrobosim.choices import path_within_charge
from services.pyrobosim.semantic_map import battery_use

SNAP_RADIUS_M = 0.5
"""A point outside every spawn navigates to the nearest spawn this close to it."""


def spawn_at(
    spawns: Iterable[ObjectSpawn], position_m: tuple[float, float, float]
) -> ObjectSpawn | None:
    """The spawn whose polygon holds the point (x, y), else the nearest within 0.5 m."""
    point = Point(position_m[0], position_m[1])
    best: tuple[float, ObjectSpawn] | None = None
    for spawn in spawns:
        d = float(spawn.polygon.distance(point))
        if d == 0.0:
            return spawn
        if d <= SNAP_RADIUS_M and (best is None or d < best[0]):
            best = (d, spawn)
    return best[1] if best is not None else None


def drivable_path(
    robot: Any, hallways: list[Any], goal: Any, start: str
) -> tuple[Any, dict[str, Any]]:
    """The path to drive from `start` to `goal` (the shortest of a few when the charge is low)
    and the action's details so far: from, goal, the paths planned."""
    context: dict[str, Any] = {"from": start, "goal": goal.name}
    per_m = battery_use(robot, "navigate")
    path, planned = path_within_charge(robot, goal, per_m)
    if planned > 1:
        context["paths_planned"] = planned
    if path is None or path.num_poses == 0:
        closed = sorted(h.name for h in hallways if not h.is_open)
        raise ActionFailed(
            "no_path",
            f"Failed to plan a path. (from {start or 'here'} to {goal.name}; closed doors: "
            f"{', '.join(closed) or 'none'})",
            {**context, "closed_doors": closed},
        )
    use = float(path.length) * per_m
    if per_m > 0.0 and use >= float(robot.battery_level):
        raise ActionFailed(
            "out_of_battery",
            f"the shortest of {planned} paths to {goal.name} ({path.length:.1f} m) would use "
            f"{use:.1f} % of the battery, which has {robot.battery_level:.1f} %: not "
            "driving into an empty battery",
            {**context, "path_length_m": float(path.length), "use_pct": use},
        )
    return path, context
