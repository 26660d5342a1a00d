"""Whether a composed scene can be laid out: refused at load with the entities named.

A scene file can be valid TOML with every id and template known and still describe a room no
robot can work in: two tables in one place, the robot started inside a cabinet, an apple beside
its table instead of on it, a box whose front is against a wall or another piece of furniture so
nothing can stand in front of it. `check_layout` finds these for the pose the composer chose
(seed jitter included) and raises `SceneError` naming what is wrong with what.
"""

from __future__ import annotations

import math

from services.executor.errors import SceneError
from services.executor.navigation import (
    FloorPlan,
    Rect,
    Standoff,
    rects_overlap,
    robot_rect,
    standoffs_for_entity,
    standoffs_for_point,
)
from services.executor.scene import ComposedScene

ON_TOP_MARGIN_M = 0.005
"""How far an object's centre may lie past its support's top edge, less its own radius."""


def check_layout(composed: ComposedScene) -> None:
    """Raise `SceneError` when the scene cannot be laid out as composed."""
    problems = [*_overlaps(composed), *_robot_start(composed), *_off_support(composed)]
    problems += _no_standoff(composed)
    if problems:
        raise SceneError(f"{composed.scene.name}: cannot be laid out: " + "; ".join(problems))


def _footprints(composed: ComposedScene) -> dict[str, Rect]:
    return FloorPlan(composed).obstacles


def _overlaps(composed: ComposedScene) -> list[str]:
    rects = _footprints(composed)
    ids = sorted(rects)
    out = []
    for i, a in enumerate(ids):
        for b in ids[i + 1 :]:
            if rects_overlap(rects[a], rects[b]):
                out.append(f"{a} and {b} overlap")
    plan = FloorPlan(composed)
    x0, x1, y0, y1 = plan.bounds
    for oid in ids:
        if any(not (x0 <= x <= x1 and y0 <= y <= y1) for x, y in rects[oid].corners()):
            out.append(f"{oid} stands partly outside the room")
    return out


def _robot_start(composed: ComposedScene) -> list[str]:
    body = robot_rect(composed.robot_start, margin_m=0.0)  # the chassis itself, no clearance
    hit = sorted(oid for oid, rect in _footprints(composed).items() if rects_overlap(body, rect))
    return [f"the robot starts inside {', '.join(hit)}"] if hit else []


def _off_support(composed: ComposedScene) -> list[str]:
    out = []
    for oid, obj in composed.objects.items():
        parent = obj.spec.parent
        support = composed.furniture.get(parent) if parent is not None else None
        if support is None:
            continue
        hx, hy, _ = support.half_size_m
        r = obj.template.radius_m
        edge = Rect(
            support.x_m,
            support.y_m,
            max(hx - r, 0.0) + ON_TOP_MARGIN_M,
            max(hy - r, 0.0) + ON_TOP_MARGIN_M,
            support.yaw_rad,
        )
        if edge.distance_to_point(obj.x_m, obj.y_m) > 0.0:
            out.append(f"{oid} is not on {parent} (it would fall off its edge)")
    return out


def _no_standoff(composed: ComposedScene) -> list[str]:
    plan = FloorPlan(composed)
    out = []
    for fid, placed in composed.furniture.items():
        if placed.spec.parent is not None and placed.spec.template != "drawer":
            continue  # a plate is reached from its table's sides
        standoffs = standoffs_for_entity(composed, fid)  # as navigate_to would try them
        if not any(plan.pose_free(s.pose) for s in standoffs):
            out.append(f"there is no room to stand in front of {fid}")
    return out


def check_reachable(composed: ComposedScene) -> None:
    """Raise `SceneError` unless the robot can drive from its start to a stand-off of every
    piece of furniture and to one from which the arm reaches the plate and every object on a
    table (the generator's rooms must be workable, not only laid out)."""
    plan = FloorPlan(composed)
    robot = composed.scene.robot
    start = (robot.x_m, robot.y_m, math.radians(robot.yaw_deg))
    problems = []
    targets: list[tuple[str, list[Standoff]]] = [
        (fid, standoffs_for_entity(composed, fid))
        for fid, p in composed.furniture.items()
        if p.spec.template != "drawer"
    ]
    for oid, obj in composed.objects.items():
        parent = composed.furniture.get(obj.spec.parent or "")
        if parent is not None and parent.spec.template == "table":
            point = (obj.x_m, obj.y_m, obj.z_m)
            targets.append((oid, standoffs_for_point(composed, point, support=parent)))
    for what, standoffs in targets:
        if not any(plan.pose_free(s.pose) and plan.plan(start, s.pose) for s in standoffs):
            problems.append(f"no stand-off for {what} can be driven to from the robot's start")
    if problems:
        raise SceneError(f"{composed.scene.name}: not workable: " + "; ".join(problems))
