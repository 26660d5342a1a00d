"""`open` (`open_box`, `open_drawer`) and `close`: take a lid's or a drawer's handle and move it
along its joint (the hinge arc, the slide) until the container counts as open, or back until it
counts as closed. Closing retraces the opening: the handle is taken where the opening left it,
with the gripper pitched as the opening ended, and carried back down the arc or in along the
slide."""

from __future__ import annotations

import math

import numpy as np

from services.executor.actions.common import (
    CLOSED_SUCCESS_FRACTION,
    DRAWER_TARGET_FRACTION,
    HANDLE_PRE_M,
    LID_TARGET_RAD,
    OPEN_SUCCESS_FRACTION,
    ActionFailed,
    concat,
)
from services.executor.actions.context import ActionContext, Outcome
from services.executor.robot import MotionTimeoutError, Robot, Waypoint
from simulator import arm
from simulator.ids import Articulation
from simulator.world import World

HANDLE_GRIP_FORCE_N = 5.0
"""Each pad's push on a handle: the pinch lets the handle pivot between the pads as the lid
swings or the drawer slides (the `connect` holds it; a hard squeeze would lock the pivot)."""


def open_container(ctx: ActionContext, cid: str) -> Outcome:
    return move_container(ctx, cid, opening=True)


def close_container(ctx: ActionContext, cid: str) -> Outcome:
    return move_container(ctx, cid, opening=False)


PITCH_SCHEDULES = (
    (arm.PITCH_FORWARD, arm.PITCH_FORWARD),
    (arm.PITCH_FORWARD, 1.2),
    (arm.PITCH_FORWARD, 2.3),
)
"""The gripper's pitch at the closed handle and at the open one, tried in turn: a lid's handle
swings up and over, and the wrist follows it as far as the arm allows."""


def move_container(ctx: ActionContext, cid: str, opening: bool) -> Outcome:
    w, r = ctx.world, ctx.robot
    art = w.ids.articulations[cid]
    frac0 = w.articulation_fraction(cid)
    if opening and frac0 >= OPEN_SUCCESS_FRACTION:
        return ctx.unchanged(f"{cid} was already open", {"fraction": frac0})
    if not opening and frac0 <= CLOSED_SUCCESS_FRACTION:
        return ctx.unchanged(f"{cid} was already closed", {"fraction": frac0})
    verb = "open" if opening else "close"
    if w.hand_busy():
        raise ActionFailed(
            "hands_full", f"cannot {verb} {cid} while holding {w.held_object() or 'something'}"
        )
    handle, pts, u = _handle_track(w, cid, opening)
    dist = float(np.linalg.norm(handle[:2] - np.array(r.base_pose()[:2])))
    plan = _plan_handle_moves(r, handle, pts, u, opening)
    if plan is None:
        raise ActionFailed(
            "not_reachable",
            f"the handle of {cid} is out of the arm's reach from here ({dist:.2f} m from "
            f"the base centre); navigate to {cid} first",
            distance_from_base_m=dist,
        )
    pre, at, moving, end, pitches = plan
    retreat = _plan_retreat(r, end, u, art.kind == "lid")
    if retreat is None:
        raise ActionFailed("not_reachable", f"no way back from the handle of {cid}")
    _take_handle(r, cid, art, pre, at)
    r.follow(moving, settle=False)
    r.wait(0.3)
    r.open_gripper(0.03)
    r.follow(retreat)
    r.wait(0.8)
    frac = w.articulation_fraction(cid)
    details = {
        "fraction": frac,
        "fraction_before": frac0,
        "pitch_schedule": list(pitches),
    }
    if opening and frac < OPEN_SUCCESS_FRACTION:
        raise ActionFailed("not_open", f"{cid} is only {100 * frac:.0f} % open", details)
    if not opening and frac > CLOSED_SUCCESS_FRACTION:
        raise ActionFailed("not_closed", f"{cid} is still {100 * frac:.0f} % open", details)
    return ctx.unchanged(f"{cid} is {100 * frac:.0f} % open", details)


def _handle_track(
    w: World, cid: str, opening: bool
) -> tuple[np.ndarray, list[np.ndarray], np.ndarray]:
    """Where the handle of `cid` is, the points it passes on its way open (or closed) along the
    hinge arc or the slide, and the horizontal direction the gripper comes at it from (the
    container's +x, from the robot's side)."""
    art = w.ids.articulations[cid]
    jnt = int(w.model.dof_jntid[art.dof_adr])
    anchor = np.array(w.data.xanchor[jnt])
    axis = np.array(w.data.xaxis[jnt])
    handle = np.array(w.data.site_xpos[art.handle_site])
    placed = w.composed.furniture[cid]
    yaw = placed.yaw_rad
    if placed.template.is_drawer and placed.spec.parent is not None:
        yaw = w.composed.furniture[placed.spec.parent].yaw_rad
    u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    q0 = float(w.data.qpos[art.qpos_adr])
    if art.kind == "lid":
        target_q = LID_TARGET_RAD if opening else art.range_min
        pts = arc_points(handle, anchor, axis, target_q - q0, steps=18)
    else:
        travel = art.range_max - art.range_min
        target_q = art.range_min + (DRAWER_TARGET_FRACTION * travel if opening else 0.0)
        pts = [handle + axis * (target_q - q0) * k / 6 for k in range(1, 7)]
    return handle, pts, u


def _plan_retreat(
    r: Robot, end: Waypoint, u: np.ndarray, lid: bool
) -> list[tuple[float, ...]] | None:
    """Once the gripper let go at `end`, back off (from a lid towards the robot, from a
    drawer's fin straight up) and to the carry pose; None when the arm cannot."""
    retreat_pt = np.array(end.point_m)
    if lid:
        retreat_pt += HANDLE_PRE_M * -u
        retreat_pt[2] += 0.05
    else:
        retreat_pt[2] += 0.08
    retreat_wp = Waypoint(tuple(float(v) for v in retreat_pt), end.pitch_rad)  # type: ignore[arg-type]
    away = r.plan_path([retreat_wp], start=end)
    return concat(
        away, lambda: r.plan_joint(r.carry_waypoint(), start_q=away[-1]) if away else None
    )


def _take_handle(r: Robot, cid: str, art: Articulation, pre: Waypoint, at: Waypoint) -> None:
    """Come at the handle from `pre` and pinch it; raises `handle_missed` (the arm back at
    carry) unless both fingers touch it."""
    r.open_gripper(0.03)
    if not r.arrive(pre) or not r.follow(r.plan_path([at], start=pre) or []):
        raise MotionTimeoutError(f"arm did not reach the handle of {cid}")
    r.close_gripper(force_n=HANDLE_GRIP_FORCE_N)
    handle_geoms = {art.handle_geom}
    if not r.engage(art.eq_id, handle_geoms):
        left, right = r.touching(handle_geoms)
        r.open_gripper()
        r.follow(r.plan_path([pre]) or [])
        r.go_carry()
        raise ActionFailed(
            "handle_missed",
            f"the fingers did not pinch the handle of {cid}",
            left_touching=left,
            right_touching=right,
        )


def _plan_handle_moves(
    r: Robot,
    handle: np.ndarray,
    pts: list[np.ndarray],
    u: np.ndarray,
    opening: bool,
) -> tuple[Waypoint, Waypoint, list[tuple[float, ...]], Waypoint, tuple[float, float]] | None:
    """The approach to the handle (from `HANDLE_PRE_M` in front of it, along `u`) and the path
    that carries it through `pts`, under the first pitch schedule the arm can follow; None when
    none fits. Closing takes the handle pitched as an opening would have left it, and brings
    the pitch back to forward along the way."""
    for schedule in PITCH_SCHEDULES:
        start_pitch, end_pitch = schedule if opening else schedule[::-1]
        # the gripper points along sin(pitch) u + cos(pitch) z (pitch from vertical-up)
        d = math.sin(start_pitch) * u + math.cos(start_pitch) * np.array([0.0, 0.0, 1.0])
        pre_pt = handle - HANDLE_PRE_M * d
        pre = Waypoint(tuple(float(v) for v in pre_pt), start_pitch)  # type: ignore[arg-type]
        at = Waypoint(tuple(float(v) for v in handle), start_pitch)  # type: ignore[arg-type]
        approach = concat(r.plan_joint(pre), lambda: r.plan_path([at], start=pre))  # noqa: B023
        if approach is None:
            continue
        wps = [
            Waypoint(
                (float(p[0]), float(p[1]), float(p[2])),
                start_pitch + (end_pitch - start_pitch) * (k + 1) / len(pts),
            )
            for k, p in enumerate(pts)
        ]
        moving = r.plan_path(wps, start=at)
        if moving is not None:
            return pre, at, moving, wps[-1], schedule
    return None


def arc_points(
    point: np.ndarray, anchor: np.ndarray, axis: np.ndarray, angle: float, steps: int
) -> list[np.ndarray]:
    """Points of `point` rotated about the axis through `anchor` (Rodrigues), `steps` of them."""
    k = axis / np.linalg.norm(axis)
    v = point - anchor
    out = []
    for i in range(1, steps + 1):
        th = angle * i / steps
        rot = (
            v * math.cos(th) + np.cross(k, v) * math.sin(th) + k * np.dot(k, v) * (1 - math.cos(th))
        )
        out.append(anchor + rot)
    return out
