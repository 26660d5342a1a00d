"""What the PyRoboSim robot decides for itself before it acts: where on a place to set an object
down (packed against the edge and what already stands there, so that more fits), and which of
its planned paths to drive when the battery is low (the shortest of a few, never one that would
empty it)."""

from __future__ import annotations

from typing import Any

import numpy as np
from pyrobosim.utils.polygon import sample_from_polygon, transform_polygon
from pyrobosim.utils.pose import Pose

PLACE_CANDIDATES = 40
"""Free poses compared at most when choosing where to set an object down."""
PLACE_SAMPLES = 400
"""Poses drawn at most to find those candidates."""
ROOM_PROBES = 200
"""Poses that measure the room a candidate leaves for another object like the one set down."""
PATH_PLANS = 5
"""Paths planned at most for one drive when the first would use more charge than is left."""


def packed_pose(obj: Any, spawn: Any) -> Pose | None:
    """A free pose for `obj` on `spawn` that leaves the most room for another object like it:
    of up to PLACE_CANDIDATES free poses drawn, the one after which the most of ROOM_PROBES
    probe poses still fit (PyRoboSim's own placement takes the first free pose it draws, which
    can leave a small bin full with one object in the middle). None when no pose drawn is free
    (PyRoboSim then samples by itself and reports the place full). Draws from numpy's seeded
    generator, like PyRoboSim."""
    others = [o.collision_polygon for o in spawn.children if o is not obj]
    candidates = _free_placements(obj, spawn, others, PLACE_SAMPLES, PLACE_CANDIDATES)
    if len(candidates) <= 1:
        return candidates[0][0] if candidates else None
    probes = [placed for _, placed in _free_placements(obj, spawn, others, ROOM_PROBES, None)]
    # the object set down keeps its raw polygon; one that comes later keeps clear of it

    def room(candidate: tuple[Pose, Any]) -> int:
        return sum(not probe.intersects(candidate[1]) for probe in probes)

    return max(candidates, key=room)[0]


def _free_placements(
    obj: Any, spawn: Any, others: list[Any], samples: int, keep: int | None
) -> list[tuple[Pose, Any]]:
    """Free poses for `obj` on `spawn` among `samples` drawn, with the object's polygon there;
    at most `keep` of them."""
    out: list[tuple[Pose, Any]] = []
    for _ in range(samples):
        x, y = sample_from_polygon(spawn.polygon)
        if x is None or y is None:
            continue
        pose = Pose(x=x, y=y, yaw=float(np.random.uniform(-np.pi, np.pi)))
        placed = transform_polygon(obj.raw_collision_polygon, pose)
        if placed.within(spawn.polygon) and not any(placed.intersects(o) for o in others):
            out.append((pose, placed))
            if keep is not None and len(out) >= keep:
                break
    return out


def path_within_charge(
    robot: Any, goal: Any, use_pct_per_m: float, plans: int = PATH_PLANS
) -> tuple[Any, int]:
    """The path to drive to `goal` and how many were planned. With a battery that drains
    (`use_pct_per_m` > 0), a path that would use more than the charge left is planned again, up
    to `plans` times, and the shortest is kept (PyRoboSim's RRT draws a different path each
    time; none found is not planned again); the caller refuses to drive one that would still
    empty the battery."""
    path = robot.plan_path(goal=goal)
    planned = 1
    if use_pct_per_m <= 0.0:
        return path, planned
    while (
        planned < plans
        and path is not None
        and path.num_poses > 0
        and float(path.length) * use_pct_per_m > float(robot.battery_level)
    ):
        other = robot.plan_path(goal=goal)
        planned += 1
        if other is not None and other.num_poses > 0 and other.length < path.length:
            path = other
    return path, planned
