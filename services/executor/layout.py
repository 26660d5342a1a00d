"""Whether a composed scene can be laid out: refused at load with the entities named.

A scene file can be valid TOML with every id and template known and still describe a room no
robot can work in: two tables in one place, the robot started inside a cabinet, an apple beside
its table instead of on it, a box whose front is against a wall or another piece of furniture so
nothing can stand in front of it. `check_layout` finds these for the pose the composer chose
(seed jitter included) and raises `SceneError` naming what is wrong with what.
"""

from __future__ import annotations

import math

from services.executor import floor
from services.executor.navigation import FloorPlan
from services.executor.standoffs import Standoff, standoffs_for_entity, standoffs_for_point
from simulator.compose import ComposedScene
from simulator.errors import SceneError

ON_TOP_MARGIN_M = 0.005
"""How far an object's centre may lie past its support's top edge, less its own radius."""
OBJECT_GAP_M = 0.01
"""Least gap between two objects' footprints (or an object's and a plate's) on one support."""


def check_layout(composed: ComposedScene, any_jitter: bool = False) -> None:
    """Raise `SceneError` when the scene cannot be laid out as composed. With `any_jitter`
    (for a scene composed without jitter) the furniture's and the robot's footprints are grown
    by the most the scene's jitter can move their edges (`jitter_slack_m`), so the layout holds
    whatever the seed: no overlap, nothing outside the room, room in front of every box and
    cabinet. (Objects move 1 cm on their support: that is left to those who place them.)"""
    rects = _footprints(composed, any_jitter)
    problems = [*_overlaps(composed, rects), *_robot_start(composed, rects, any_jitter)]
    problems += _off_support(composed)
    problems += _objects_touching(composed)
    problems += _no_standoff(composed, any_jitter)
    if problems:
        raise SceneError(f"{composed.scene.name}: cannot be laid out: " + "; ".join(problems))


def jitter_slack_m(composed: ComposedScene, half_x_m: float, half_y_m: float, robot: bool) -> float:
    """How far the scene's jitter can move an edge of a footprint of these half extents: the
    position's half-width on both axes, plus the yaw's half-width swinging a corner."""
    j = composed.scene.jitter
    pos, yaw_deg = (
        (j.robot_position_m, j.robot_yaw_deg)
        if robot
        else (j.furniture_position_m, j.furniture_yaw_deg)
    )
    return math.sqrt(2.0) * pos + math.hypot(half_x_m, half_y_m) * math.radians(yaw_deg)


def _footprints(composed: ComposedScene, any_jitter: bool = False) -> dict[str, floor.Rect]:
    """Furniture footprints as the scene starts (a drawer it opens sticks out of its cabinet),
    grown by their jitter slack with `any_jitter`."""
    rects = FloorPlan(composed, drawer_openings_m(composed)).obstacles
    if not any_jitter:
        return rects
    return {
        k: floor.Rect(
            r.cx, r.cy, r.hx + (m := jitter_slack_m(composed, r.hx, r.hy, False)), r.hy + m, r.yaw
        )
        for k, r in rects.items()
    }


def _overlaps(composed: ComposedScene, rects: dict[str, floor.Rect]) -> list[str]:
    ids = sorted(rects)
    out = []
    for i, a in enumerate(ids):
        for b in ids[i + 1 :]:
            if floor.rects_overlap(rects[a], rects[b]):
                out.append(f"{a} and {b} overlap")
    plan = FloorPlan(composed)
    x0, x1, y0, y1 = plan.bounds
    for oid in ids:
        if any(not (x0 <= x <= x1 and y0 <= y <= y1) for x, y in rects[oid].corners()):
            out.append(f"{oid} stands partly outside the room")
    return out


def _robot_start(
    composed: ComposedScene, rects: dict[str, floor.Rect], any_jitter: bool
) -> list[str]:
    body = floor.robot_rect(composed.robot_start, margin_m=0.0)  # the chassis itself, no clearance
    if any_jitter:
        m = jitter_slack_m(composed, body.hx, body.hy, True)
        body = floor.Rect(body.cx, body.cy, body.hx + m, body.hy + m, body.yaw)
    hit = sorted(oid for oid, rect in rects.items() if floor.rects_overlap(body, rect))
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
        edge = floor.Rect(
            support.x_m,
            support.y_m,
            max(hx - r, 0.0) + ON_TOP_MARGIN_M,
            max(hy - r, 0.0) + ON_TOP_MARGIN_M,
            support.yaw_rad,
        )
        if edge.distance_to_point(obj.x_m, obj.y_m) > 0.0:
            out.append(f"{oid} is not on {parent} (it would fall off its edge)")
    return out


def _objects_touching(composed: ComposedScene) -> list[str]:
    """Objects that would start pressed into each other, or on the rim of a plate beside them
    (either rolls away when the simulation starts): their footprints, as disks, come closer than
    `OBJECT_GAP_M`."""
    out = []
    objs = sorted(composed.objects.values(), key=lambda o: o.spec.id)
    plates = [p for p in composed.furniture.values() if p.template.dish]
    for i, a in enumerate(objs):
        ra = a.template.footprint_m()
        for b in objs[i + 1 :]:
            if a.spec.parent != b.spec.parent:
                continue
            rb = b.template.footprint_m()
            if math.hypot(a.x_m - b.x_m, a.y_m - b.y_m) < ra + rb + OBJECT_GAP_M:
                out.append(f"{a.spec.id} and {b.spec.id} overlap")
        for plate in plates:
            if a.spec.parent != plate.spec.parent:
                continue  # on the plate itself, or on another table
            rp = max(plate.half_size_m[0], plate.half_size_m[1])
            if math.hypot(a.x_m - plate.x_m, a.y_m - plate.y_m) < ra + rp + OBJECT_GAP_M:
                out.append(f"{a.spec.id} lies on the rim of {plate.spec.id}")
    return out


def _no_standoff(composed: ComposedScene, any_jitter: bool) -> list[str]:
    """Pieces with no free stand-off pose. With `any_jitter` the pose (which moves with its
    piece) keeps the clearance plus that piece's slack from the other pieces' grown footprints."""
    exact = FloorPlan(composed, drawer_openings_m(composed))
    grown = _footprints(composed, any_jitter)
    out = []
    for fid, placed in composed.furniture.items():
        if placed.spec.parent is not None and not placed.template.is_drawer:
            continue  # a plate is reached from its table's sides
        own = fid if placed.spec.parent is None else placed.spec.parent
        rect = exact.obstacles[own]
        standoffs = standoffs_for_entity(composed, fid)  # as navigate_to would try them

        slack = [
            _standoff_slack_m(composed, rect, s.pose) if any_jitter else 0.0 for s in standoffs
        ]
        if not any(
            _standoff_free(exact, grown, own, k, s.pose)
            for s, k in zip(standoffs, slack, strict=True)
        ):
            out.append(f"there is no room to stand in front of {fid}")
    return out


def _standoff_slack_m(composed: ComposedScene, piece: floor.Rect, pose: floor.Pose) -> float:
    """How far the scene's jitter can move an edge of the robot standing at `pose`, a pose that
    moves with its piece: the piece's position jitter, and its yaw jitter swinging the pose
    about the piece's centre (a box's stand-off is 0.8 m out) and the robot's corners about the
    pose."""
    j = composed.scene.jitter
    lever_m = math.hypot(pose[0] - piece.cx, pose[1] - piece.cy) + math.hypot(
        floor.ROBOT_HALF_LENGTH_M + floor.CLEARANCE_M, floor.ROBOT_HALF_WIDTH_M + floor.CLEARANCE_M
    )
    return math.sqrt(2.0) * j.furniture_position_m + lever_m * math.radians(j.furniture_yaw_deg)


def _standoff_free(
    exact: FloorPlan, grown: dict[str, floor.Rect], own: str, slack_m: float, pose: floor.Pose
) -> bool:
    if not exact.pose_free(pose, ignore=frozenset(exact.obstacles) - {own}):
        return False  # the walls, or its own footprint (the pose moves with it)
    if slack_m and not exact.pose_free(
        pose, ignore=frozenset(exact.obstacles), margin_m=floor.CLEARANCE_M + slack_m
    ):
        return False  # the walls, once the jitter has moved the pose
    body = floor.robot_rect(pose, floor.CLEARANCE_M + slack_m)
    return not any(floor.rects_overlap(body, r) for k, r in grown.items() if k != own)


def drawer_openings_m(composed: ComposedScene, fraction: float | None = None) -> dict[str, float]:
    """How far each drawer sticks out of its cabinet: as the scene opens it, or at `fraction`
    of its travel (the keys and the 2 cm of the executor's floor plan)."""
    out = {}
    for did, p in composed.furniture.items():
        if p.template.is_drawer:
            frac = composed.open_fractions.get(did, 0.0) if fraction is None else fraction
            out[did] = frac * p.template.travel_m + 0.02
    return out


def check_reachable(composed: ComposedScene) -> None:
    """Raise `SceneError` unless the robot can drive from its start to a stand-off of every
    piece of furniture and to one from which the arm reaches the plate and every object on a
    table (the generator's rooms must be workable, not only laid out): with the drawers as the
    scene leaves them, and again with every drawer open (a search opens them and leaves them
    open)."""
    for opens in (drawer_openings_m(composed), drawer_openings_m(composed, 1.0)):
        _check_reachable(composed, FloorPlan(composed, opens))


def _check_reachable(composed: ComposedScene, plan: FloorPlan) -> None:
    robot = composed.scene.robot
    start = (robot.x_m, robot.y_m, math.radians(robot.yaw_deg))
    problems = []
    targets: list[tuple[str, list[Standoff]]] = [
        (fid, standoffs_for_entity(composed, fid))
        for fid, p in composed.furniture.items()
        if not p.template.is_drawer
    ]
    for oid, obj in composed.objects.items():
        parent = composed.furniture.get(obj.spec.parent or "")
        if parent is not None and parent.template.support_surface:
            point = (obj.x_m, obj.y_m, obj.z_m)
            targets.append((oid, standoffs_for_point(composed, point, support=parent)))
    for what, standoffs in targets:
        free = [s for s in standoffs if plan.pose_free(s.pose)]
        if not any(plan.plan(start, s.pose, lattice=False) for s in free) and not any(
            plan.plan(start, s.pose) for s in free
        ):
            problems.append(f"no stand-off for {what} can be driven to from the robot's start")
    if problems:
        raise SceneError(f"{composed.scene.name}: not workable: " + "; ".join(problems))
