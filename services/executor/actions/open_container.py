"""`open` (`open_box`, `open_drawer`): take a lid's or a drawer's handle and move it along its
joint (the hinge arc, the slide) until the container counts as open."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np

from services.executor.actions.common import (
    DRAWER_TARGET_FRACTION,
    HANDLE_PRE_M,
    LID_TARGET_RAD,
    OPEN_SUCCESS_FRACTION,
    ActionFailed,
    concat,
)
from services.executor.robot import MotionTimeoutError, Waypoint
from simulator import arm

if TYPE_CHECKING:
    from services.executor.actions.executor import Executor


HANDLE_GRIP_FORCE_N = 5.0
"""Each pad's push on a handle: the pinch lets the handle pivot between the pads as the lid
swings or the drawer slides (the `connect` holds it; a hard squeeze would lock the pivot)."""


def open_container(ex: Executor, cid: str) -> tuple[str, dict[str, Any]]:
    w, r = ex.world, ex.robot
    art = w.ids.articulations[cid]
    frac0 = w.articulation_fraction(cid)
    if frac0 >= OPEN_SUCCESS_FRACTION:
        return f"{cid} was already open", {"fraction": frac0}
    if w.hand_busy():
        raise ActionFailed(
            "hands_full", f"cannot open {cid} while holding {w.held_object() or 'something'}"
        )
    jnt = int(w.model.dof_jntid[art.dof_adr])
    anchor = np.array(w.data.xanchor[jnt])
    axis = np.array(w.data.xaxis[jnt])
    handle = np.array(w.data.site_xpos[art.handle_site])
    # the gripper comes horizontally from the robot's side, along the container's +x
    placed = w.composed.furniture[cid]
    yaw = placed.yaw_rad
    if placed.template.is_drawer and placed.spec.parent is not None:
        yaw = w.composed.furniture[placed.spec.parent].yaw_rad
    u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
    pre = Waypoint(tuple(float(v) for v in handle - HANDLE_PRE_M * u), arm.PITCH_FORWARD)  # type: ignore[arg-type]
    at = Waypoint(tuple(float(v) for v in handle), arm.PITCH_FORWARD)  # type: ignore[arg-type]
    q0 = float(w.data.qpos[art.qpos_adr])
    if art.kind == "lid":
        target_q = LID_TARGET_RAD
        pts = arc_points(handle, anchor, axis, target_q - q0, steps=18)
    else:
        target_q = art.range_min + DRAWER_TARGET_FRACTION * (art.range_max - art.range_min)
        pts = [handle + axis * (target_q - q0) * k / 6 for k in range(1, 7)]
    approach = concat(r.plan_joint(pre), lambda: r.plan_path([at], start=pre))
    moving, pitches = None, None
    for schedule in (
        (arm.PITCH_FORWARD, arm.PITCH_FORWARD),
        (arm.PITCH_FORWARD, 1.2),
        (arm.PITCH_FORWARD, 2.3),
    ):
        wps = [
            Waypoint(
                (float(p[0]), float(p[1]), float(p[2])),
                schedule[0] + (schedule[1] - schedule[0]) * (k + 1) / len(pts),
            )
            for k, p in enumerate(pts)
        ]
        moving = r.plan_path(wps, start=at)
        if moving is not None:
            pitches = schedule
            end = wps[-1]
            break
    dist = float(np.linalg.norm(handle[:2] - np.array(ex.robot.base_pose()[:2])))
    if approach is None or moving is None:
        raise ActionFailed(
            "not_reachable",
            f"the handle of {cid} is out of the arm's reach from here ({dist:.2f} m from "
            f"the base centre); navigate to {cid} first",
            distance_from_base_m=dist,
        )
    # let go, then back off: from a lid towards the robot, from a drawer's fin straight up
    retreat_pt = np.array(end.point_m)
    if art.kind == "lid":
        retreat_pt += HANDLE_PRE_M * -u
        retreat_pt[2] += 0.05
    else:
        retreat_pt[2] += 0.08
    retreat_wp = Waypoint(tuple(float(v) for v in retreat_pt), end.pitch_rad)  # type: ignore[arg-type]
    away = r.plan_path([retreat_wp], start=end)
    retreat = concat(
        away, lambda: r.plan_joint(r.carry_waypoint(), start_q=away[-1]) if away else None
    )
    if retreat is None:
        raise ActionFailed("not_reachable", f"no way back from the handle of {cid}")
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
    r.follow(moving, settle=False)
    r.wait(0.3)
    r.open_gripper(0.03)
    r.follow(retreat)
    r.wait(0.8)
    frac = w.articulation_fraction(cid)
    details = {
        "fraction": frac,
        "fraction_before": frac0,
        "pitch_schedule": list(pitches or ()),
    }
    if frac < OPEN_SUCCESS_FRACTION:
        raise ActionFailed("not_open", f"{cid} is only {100 * frac:.0f} % open", details)
    return f"{cid} is {100 * frac:.0f} % open", details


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
