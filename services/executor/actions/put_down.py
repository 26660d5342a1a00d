"""`put_down`: set the held object down on a map entity (a table's nearest free spot, a
drawer's tray, a plate) or at a surface point, and check it came to rest there."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from services.executor import navigation, workspace
from services.executor.actions import two_arm
from services.executor.actions.common import (
    SIDE_BACK_M,
    ActionFailed,
    HeldBelief,
    clear_height_m,
    concat,
    radial_unit,
)
from services.executor.errors import ExecutorError
from services.executor.robot import MotionTimeoutError, Waypoint
from simulator import arm
from simulator.compose import Placed
from simulator.world import World

if TYPE_CHECKING:
    from services.executor.actions.executor import Executor


def place_point(ex: Executor, target: str) -> tuple[tuple[float, float, float], Placed]:
    """Surface point to set an object down on/in a map entity."""
    p = ex.furniture(target)
    if p.template.holds_drawer:
        raise ExecutorError(f"cannot put things on {target}; use its drawer")
    if p.template.support_surface:
        # the point of the table top nearest the arm, 10 cm in from the edge
        bx, by, _ = ex.robot.base_pose()
        c, s = math.cos(p.yaw_rad), math.sin(p.yaw_rad)
        lx = c * (bx - p.x_m) + s * (by - p.y_m)
        ly = -s * (bx - p.x_m) + c * (by - p.y_m)
        hx, hy, _ = p.half_size_m
        lx = min(max(lx, -hx + 0.1), hx - 0.1)
        ly = min(max(ly, -hy + 0.1), hy - 0.1)
        x, y = p.to_world_xy(lx, ly)
        return (x, y, p.support_z_m), p
    if p.template.is_drawer:
        art = ex.world.ids.articulations[target]
        out = float(ex.world.data.qpos[art.qpos_adr])
        x, y = p.to_world_xy(-out - 0.08, 0.0)
        return (x, y, p.support_z_m), p
    return (p.x_m, p.y_m, p.support_z_m), p


def put_down(
    ex: Executor,
    target: str | None,
    position_m: tuple[float, float, float] | None,
    spot_xy_m: tuple[float, float] | None = None,
) -> tuple[str, dict[str, Any]]:
    w, r = ex.world, ex.robot
    obj = w.held_object()
    if obj is None:
        raise ActionFailed("not_holding", "the gripper holds nothing to put down")
    place: Placed | None = None
    if target is not None:
        surface, place = place_point(ex, target)
        if spot_xy_m is not None:  # the knowledge base's free spot on it, at its height
            surface = (float(spot_xy_m[0]), float(spot_xy_m[1]), surface[2])
    else:
        assert position_m is not None
        surface = position_m
    if ex.held is not None and ex.held.arms > 1:
        where = target or f"({surface[0]:.2f}, {surface[1]:.2f}, {surface[2]:.2f})"
        return two_arm.put_down_two_arms(ex, surface, where, place)
    body = w.ids.object_body[obj]
    # what the robot knows of what it holds (the pick-up's request and its fingers), not the
    # simulator's pose and size of it
    belief = ex.held or HeldBelief(0.0, w.gripper_opening_m(), "fingers")
    offset = np.array([0.0, 0.0, belief.centre_above_grasp_m])  # object centre from grasp point
    half_h = belief.height_m / 2
    release_center = np.array([surface[0], surface[1], surface[2] + half_h + 0.012])
    release_site = release_center - offset
    rim = clear_height_m(ex.world, surface[0], surface[1])
    above_z = max(float(release_site[2]) + 0.12, rim + 0.06 + half_h + 0.06)
    pitch = belief.pitch_rad  # set down the way it was taken: from above, or upright
    above = Waypoint((float(release_site[0]), float(release_site[1]), above_z), pitch)
    down = Waypoint(tuple(float(v) for v in release_site), pitch)  # type: ignore[arg-type]
    approach = concat(r.plan_joint(above), lambda: r.plan_path([down], start=above))
    # opened, the pads clear the object either side: straight up (a level hand's pads slide
    # up past an upright object's sides and over its top)
    up = r.plan_path([above], start=down)
    u = radial_unit(ex, float(release_site[0]), float(release_site[1]))
    if pitch != arm.PITCH_DOWN and up is not None and u is not None:
        # as far back as the arm can hold its hand level there (an arm whose shoulder stands
        # in line with the object, as the RedBot's right one, folds too far at 15 cm)
        drawn = None
        for back_m in (SIDE_BACK_M, 0.10, 0.06):
            back = (above.point_m[0] - u[0] * back_m, above.point_m[1] - u[1] * back_m)
            drawn = r.plan_path([Waypoint((back[0], back[1], above_z), pitch)], start=above)
            if drawn is not None:
                break
        up = up + drawn if drawn is not None else None
    retreat = concat(
        up,
        lambda: r.plan_joint(r.carry_waypoint(arm.PITCH_DOWN), start_q=up[-1]) if up else None,
    )
    base_xy = np.array(ex.robot.base_pose()[:2])
    horiz = float(np.linalg.norm(np.array(surface[:2]) - base_xy))
    where = target or f"({surface[0]:.2f}, {surface[1]:.2f}, {surface[2]:.2f})"
    judged_at = (surface[0], surface[1], surface[2] + workspace.PLACE_HALF_HEIGHT_M)
    # the workspace table is for the hand pointing down; a level hand has its path's IK alone
    if pitch == arm.PITCH_DOWN and not ex.workspace.reaches_world(judged_at, ex.robot.base_pose()):
        approach = None
    if approach is None or retreat is None:
        raise ActionFailed(
            "not_reachable",
            f"{where} is out of the arm's reach from here ({horiz:.2f} m from the base "
            "centre); nothing was moved",
            distance_from_base_m=horiz,
        )
    if not r.arrive(above) or not r.follow(r.plan_path([down], start=above) or []):
        raise MotionTimeoutError("arm did not reach the release pose")
    r.open_gripper()
    ex.held = None
    r.wait(0.4)
    r.follow(retreat)
    r.wait(0.5)
    pos = w.object_position_m(obj)
    touching = {w.entity_of_body(b) for b in w.contacts_of_body(body)}
    details: dict[str, Any] = {
        "object": obj,
        "object_position_m": [float(v) for v in pos],
        "touching": sorted(t for t in touching if t),
    }
    if w.held_object() is not None or w.gripper_holding():
        raise ActionFailed("timeout", f"{obj} is still in the gripper", **details)
    if place is not None:
        ok = rests_on(ex.world, obj, place)
    else:
        ok = (
            math.hypot(pos[0] - surface[0], pos[1] - surface[1]) < 0.05
            and abs(pos[2] - (surface[2] + half_h)) < 0.03
        )
    if not ok or w.object_speed_m_s(obj) > 0.05:
        raise ActionFailed("not_placed", f"{obj} did not come to rest on {where}", **details)
    return f"{obj} rests on {where}", details


def rests_on(world: World, obj: str, place: Placed) -> bool:
    """The object touches the place (or what the place is part of) and lies inside its
    footprint."""
    w = world
    pos = w.object_position_m(obj)
    touching = {w.entity_of_body(b) for b in w.contacts_of_body(w.ids.object_body[obj])}
    if place.id not in touching:
        return False
    hx, hy, _ = place.half_size_m
    rect = navigation.Rect(place.x_m, place.y_m, hx, hy, place.yaw_rad)
    if place.template.is_drawer:
        art = w.ids.articulations[place.id]
        out = float(w.data.qpos[art.qpos_adr])
        cx, cy = place.to_world_xy(-out, 0.0)
        rect = navigation.Rect(cx, cy, hx, hy, place.yaw_rad)
    return rect.distance_to_point(float(pos[0]), float(pos[1])) == 0.0
