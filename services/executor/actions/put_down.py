"""`put_down`: set the held object down on a map entity (a table's nearest free spot, a
drawer's tray, a plate) or at a surface point, and check it came to rest there."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from services.executor import workspace
from services.executor.actions import two_arm
from services.executor.actions.common import (
    SIDE_BACK_M,
    ActionFailed,
    HeldBelief,
    clear_height_m,
    concat,
    radial_unit,
)
from services.executor.actions.context import ActionContext, Outcome, after_letting_go
from services.executor.actions.placing import place_point, rests_on
from services.executor.robot import MotionTimeoutError, Robot, Waypoint
from simulator import arm
from simulator.compose import Placed


@dataclass(frozen=True)
class _SetDown:
    """A put-down's moves: above the release pose, down to it, and back to carry after the
    gripper opened."""

    above: Waypoint
    down: Waypoint
    retreat: list[tuple[float, ...]]


def put_down(
    ctx: ActionContext,
    target: str | None,
    position_m: tuple[float, float, float] | None,
    spot_xy_m: tuple[float, float] | None = None,
) -> Outcome:
    w, r = ctx.world, ctx.robot
    obj = w.held_object()
    if obj is None:
        raise ActionFailed("not_holding", "the gripper holds nothing to put down")
    place: Placed | None = None
    if target is not None:
        surface, place = place_point(w, r, target)
        if spot_xy_m is not None:  # the knowledge base's free spot on it, at its height
            surface = (float(spot_xy_m[0]), float(spot_xy_m[1]), surface[2])
    else:
        assert position_m is not None
        surface = position_m
    where = target or f"({surface[0]:.2f}, {surface[1]:.2f}, {surface[2]:.2f})"
    if ctx.held is not None and ctx.held.arms > 1:
        return two_arm.put_down_two_arms(ctx, surface, where, place)
    # what the robot knows of what it holds (the pick-up's request and its fingers), not the
    # simulator's pose and size of it
    belief = ctx.held or HeldBelief(0.0, w.gripper_opening_m(), "fingers")
    moves = _plan_set_down(ctx, surface, belief, where)
    if not r.arrive(moves.above) or not r.follow(
        r.plan_path([moves.down], start=moves.above) or []
    ):
        raise MotionTimeoutError("arm did not reach the release pose")
    r.open_gripper()

    def let_go() -> Outcome:
        r.wait(0.4)
        r.follow(moves.retreat)
        r.wait(0.5)
        pos = w.object_position_m(obj)
        touching = {w.entity_of_body(b) for b in w.contacts_of_body(w.ids.object_body[obj])}
        details: dict[str, Any] = {
            "object": obj,
            "object_position_m": [float(v) for v in pos],
            "touching": sorted(t for t in touching if t),
        }
        if w.held_object() is not None or w.gripper_holding():
            raise ActionFailed("timeout", f"{obj} is still in the gripper", **details)
        if place is not None:
            ok = rests_on(w, obj, place)
        else:
            ok = (
                math.hypot(pos[0] - surface[0], pos[1] - surface[1]) < 0.05
                and abs(pos[2] - (surface[2] + belief.height_m / 2)) < 0.03
            )
        if not ok or w.object_speed_m_s(obj) > 0.05:
            raise ActionFailed("not_placed", f"{obj} did not come to rest on {where}", **details)
        return Outcome(None, f"{obj} rests on {where}", details)

    return after_letting_go(let_go)


def _plan_set_down(
    ctx: ActionContext, surface: tuple[float, float, float], belief: HeldBelief, where: str
) -> _SetDown:
    """The moves that set the object's bottom just above `surface`, carried the way it was
    taken; raises `not_reachable` without moving when any of them is out of reach."""
    r = ctx.robot
    offset = np.array([0.0, 0.0, belief.centre_above_grasp_m])  # object centre from grasp point
    half_h = belief.height_m / 2
    release_center = np.array([surface[0], surface[1], surface[2] + half_h + 0.012])
    release_site = release_center - offset
    rim = clear_height_m(ctx.world, surface[0], surface[1])
    above_z = max(float(release_site[2]) + 0.12, rim + 0.06 + half_h + 0.06)
    pitch = belief.pitch_rad  # set down the way it was taken: from above, or upright
    above = Waypoint((float(release_site[0]), float(release_site[1]), above_z), pitch)
    down = Waypoint(tuple(float(v) for v in release_site), pitch)  # type: ignore[arg-type]
    approach = concat(r.plan_joint(above), lambda: r.plan_path([down], start=above))
    retreat = _plan_retreat(r, above, down)
    base_xy = np.array(r.base_pose()[:2])
    horiz = float(np.linalg.norm(np.array(surface[:2]) - base_xy))
    judged_at = (surface[0], surface[1], surface[2] + workspace.PLACE_HALF_HEIGHT_M)
    # the workspace table is for the hand pointing down; a level hand has its path's IK alone
    if pitch == arm.PITCH_DOWN and not ctx.workspace.reaches_world(judged_at, r.base_pose()):
        approach = None
    if approach is None or retreat is None:
        raise ActionFailed(
            "not_reachable",
            f"{where} is out of the arm's reach from here ({horiz:.2f} m from the base "
            "centre); nothing was moved",
            distance_from_base_m=horiz,
        )
    return _SetDown(above, down, retreat)


def _plan_retreat(r: Robot, above: Waypoint, down: Waypoint) -> list[tuple[float, ...]] | None:
    """From the release pose back to the carry pose with the hand pointing down; None when the
    arm cannot follow it."""
    # opened, the pads clear the object either side: straight up (a level hand's pads slide
    # up past an upright object's sides and over its top)
    up = r.plan_path([above], start=down)
    pitch = above.pitch_rad
    u = radial_unit(r, down.point_m[0], down.point_m[1])
    if pitch != arm.PITCH_DOWN and up is not None and u is not None:
        # as far back as the arm can hold its hand level there (an arm whose shoulder stands
        # in line with the object, as the RedBot's right one, folds too far at 15 cm)
        drawn = None
        for back_m in (SIDE_BACK_M, 0.10, 0.06):
            back = (above.point_m[0] - u[0] * back_m, above.point_m[1] - u[1] * back_m)
            level = Waypoint((back[0], back[1], above.point_m[2]), pitch)
            drawn = r.plan_path([level], start=above)
            if drawn is not None:
                break
        up = up + drawn if drawn is not None else None
    return concat(
        up,
        lambda: r.plan_joint(r.carry_waypoint(arm.PITCH_DOWN), start_q=up[-1]) if up else None,
    )
