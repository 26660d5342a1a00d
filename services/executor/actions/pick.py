"""`pick_up`: grasp what lies at perception's estimate from above, correcting by touch when a
fingertip lands on it, and lift it only when both pads pinch a free object. The pads squeeze with
the grasp's force and friction alone holds the object: too little force for its weight and it
slips out during the lift."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from schemas.executor import GraspParams
from services.executor.actions import two_arm
from services.executor.actions.common import (
    DESCENT_BLOCKED_M,
    FINGER_MAX_EACH_M,
    FINGERTIP_ZONE_M,
    GRASP_CORRECTION_M,
    LIFT_SUCCESS_M,
    MAX_GRASP_CORRECTIONS,
    SIDE_ABOVE_M,
    SIDE_CLEAR_TIP_M,
    SIDE_PRE_M,
    SLIP_AT_LIFT_FRACTION,
    ActionFailed,
    HeldBelief,
    clear_height_m,
    radial_unit,
)
from services.executor.robot import MotionTimeoutError, Waypoint
from simulator import arm

if TYPE_CHECKING:
    from services.executor.actions.executor import Executor


@dataclass(frozen=True)
class _Touch:
    surface: bool
    direction: np.ndarray


@dataclass(frozen=True)
class _PickPlan:
    pre: Waypoint
    transit: list[tuple[float, ...]]
    down: list[tuple[float, ...]]
    lift: list[tuple[float, ...]]
    back: list[tuple[float, ...]]


def pick_up(
    ex: Executor,
    position_m: tuple[float, float, float],
    params: GraspParams,
    object_size_m: tuple[float, float, float] | None = None,
    hold_s: float = 0.0,
) -> tuple[str, dict[str, Any]]:
    w, r = ex.world, ex.robot
    if params.arms > r.arms:
        raise ActionFailed(
            "not_capable",
            f"the grasp holds with {params.arms} arms; this robot has {r.arms}; nothing was moved",
        )
    if w.hand_busy():
        raise ActionFailed("hands_full", f"already holding {w.held_object() or 'a handle'}")
    if params.arms > 1:
        return two_arm.pick_up_two_arms(ex, position_m, params, object_size_m, hold_s)
    side = params.approach == "side"
    px, py, pz = position_m
    requested = [px, py, pz]
    gz = pz + params.grasp_height_offset_m
    base_xy = np.array(ex.robot.base_pose()[:2])
    horiz = float(np.linalg.norm(np.array([px, py]) - base_xy))
    # the workspace is the one model of reach (the knowledge base's withinReach is the same
    # table); the IK of the whole path below is the backstop
    # a side grasp's reach is its path's IK alone (the table is for grasps from above)
    inside = side or ex.workspace.reaches_world((px, py, gz), ex.robot.base_pose())
    half_h = float(object_size_m[2]) / 2 if object_size_m is not None else None
    top_above_grasp = half_h - params.grasp_height_offset_m if half_h is not None else None
    plan = plan_pick(ex, px, py, gz, params, top_above_grasp) if inside else None
    if plan is None:
        raise ActionFailed(
            "not_reachable",
            f"({px:.2f}, {py:.2f}, {pz:.2f}) is out of the arm's reach from here "
            f"({horiz:.2f} m from the base centre)",
            distance_from_base_m=horiz,
        )
    opening_each = min(max(params.opening_m / 2, 0.01), FINGER_MAX_EACH_M)
    r.open_gripper(opening_each)
    corrections: list[list[float]] = []
    step_m = GRASP_CORRECTION_M
    if side:
        if not r.follow(plan.transit):
            raise MotionTimeoutError("arm did not reach the pre-grasp pose")
    elif not r.arrive(plan.pre):
        raise MotionTimeoutError("arm did not reach the pre-grasp pose")
    # from where the base stands now
    plan = plan_pick(ex, px, py, gz, params, top_above_grasp) or plan
    while not side:
        touch = r.follow_until(plan.down, lambda: fingertip_touch(ex, gz))
        if touch is None or touch.surface:
            break  # reached the grasp point, or both tips rest on the support: grasp here
        # a fingertip landed on something: the object lies under that finger, not between
        # the fingers; back up and shift the grasp towards that finger (tactile correction)
        if len(corrections) >= MAX_GRASP_CORRECTIONS:
            r.follow(r.plan_path([plan.pre]) or [])
            r.go_carry()
            raise ActionFailed(
                "nothing_grasped",
                "a fingertip kept landing on the object: the position estimate is off by more "
                "than the gripper can correct",
                requested_position_m=requested,
                corrections_m=corrections,
            )
        # a tip on the far side after a shift: the shift overshot; halve it (bisection)
        if corrections and float(np.dot(touch.direction, np.array(corrections[-1]))) < 0:
            step_m /= 2
        shift = touch.direction * step_m
        corrections.append([float(v) for v in shift])
        r.follow(r.plan_path([plan.pre]) or [])
        px, py = px + float(shift[0]), py + float(shift[1])
        new_plan = plan_pick(ex, px, py, gz, params)
        if new_plan is None:
            r.go_carry()
            raise ActionFailed(
                "not_reachable",
                "the corrected grasp point is out of reach",
                position_m=[px, py, gz],
            )
        plan = new_plan
        if not r.follow(r.plan_path([plan.pre]) or []):
            raise MotionTimeoutError("arm did not reach the corrected pre-grasp pose")
    if side and not r.follow(plan.down):  # in horizontally: the pads pass either side of it
        raise MotionTimeoutError("arm did not reach the side grasp point")
    lift, back = plan.lift, plan.back
    r.close_gripper(force_n=params.grasp_force_n)
    closed_at_s = w.time_s
    left, right = w.finger_contacts()
    robot_bodies = w.ids.robot_bodies
    object_bodies = set(w.ids.object_body.values())
    bodies_l = {int(w.model.geom_bodyid[g]) for g in left} - robot_bodies
    bodies_r = {int(w.model.geom_bodyid[g]) for g in right} - robot_bodies
    pinched = (bodies_l & bodies_r) & object_bodies
    if not pinched:
        r.open_gripper()
        r.go_carry()
        touched = sorted({w.entity_of_body(b) or w.body_name(b) for b in bodies_l | bodies_r})
        raise ActionFailed(
            "nothing_grasped",
            f"the fingers closed on nothing graspable at ({px:.3f}, {py:.3f}, {pz:.3f})",
            touched=touched,
            gripper_opening_m=w.gripper_opening_m(),
            requested_position_m=requested,
            grasp_point_m=[px, py, gz],
            corrections_m=corrections,
        )
    body = min(pinched)
    obj = w.entity_of_body(body) or w.body_name(body)
    z_rest = float(w.xpos_z(body))
    fault = ex.take_scene_fault("pick_up", obj)
    struck = {"done": False}

    def during(i: int, n: int) -> None:
        if fault is not None and not struck["done"] and i >= SLIP_AT_LIFT_FRACTION * n:
            struck["done"] = True
            # injected slip: the pads part a little and the object falls out
            r.set_fingers(w.gripper_opening_m() / 2 + 0.015)

    r.carry_pitch_rad = plan.pre.pitch_rad
    r.follow(lift, during)
    r.wait(0.3 + max(hold_s, 0.0))
    z_now = float(w.xpos_z(body))
    held = w.held_object() == obj and all(r.touching(w.geoms_of_body(body)))
    details: dict[str, Any] = {
        "object": obj,
        "requested_position_m": requested,
        "grasp_point_m": [px, py, gz],
        "corrections_m": corrections,
        "lifted_m": z_now - z_rest,
        "gripper_opening_m": w.gripper_opening_m(),
        "held_s": max(hold_s, 0.0),
        "closed_at_s": closed_at_s,
    }
    if not held or z_now - z_rest < LIFT_SUCCESS_M:
        r.open_gripper()
        r.go_carry()
        r.wait(0.5)
        pos = w.object_position_m(obj)
        details["object_position_m"] = [float(v) for v in pos]
        details["injected"] = fault is not None
        raise ActionFailed(
            "slipped",
            f"{obj} slipped out of the gripper during the lift",
            **details,
        )
    r.follow(back)
    if w.held_object() != obj:
        raise ActionFailed("slipped", f"{obj} slipped out while moving to carry", **details)
    details["lifted_m"] = float(w.xpos_z(body)) - z_rest
    pitch = plan.pre.pitch_rad
    if object_size_m is not None:
        ex.held = HeldBelief(
            -params.grasp_height_offset_m, float(object_size_m[2]), "perception", pitch
        )
    else:  # the fingers' gap is the object's width; take it for its height too
        ex.held = HeldBelief(-params.grasp_height_offset_m, w.gripper_opening_m(), "fingers", pitch)
    details["held_belief"] = dataclasses.asdict(ex.held)
    return f"holding {obj}, {details['lifted_m']:.2f} m above where it lay", details


def plan_pick(
    ex: Executor,
    px: float,
    py: float,
    gz: float,
    params: GraspParams,
    half_height_m: float | None = None,
) -> _PickPlan | None:
    """The whole pick-up path for a grasp point, or None when any of it is out of reach."""
    if params.approach == "side":
        return plan_side_pick(ex, (px, py, gz), params, half_height_m)
    r = ex.robot
    rim = clear_height_m(ex.world, px, py)
    # fingertips (3 cm below the grasp point) clear a container's rim on the way in; the
    # object's bottom (assumed within 5 cm of the grasp point) clears it on the way out
    pre_z = max(gz + params.approach_height_m, rim + 0.05)
    lift_z = max(gz + params.lift_height_m, rim + 0.07)
    grasp_wp = Waypoint((px, py, gz), arm.PITCH_DOWN)
    pre_wp = Waypoint((px, py, pre_z), arm.PITCH_DOWN)
    lift_wp = Waypoint((px, py, lift_z), arm.PITCH_DOWN)
    transit = r.plan_joint(pre_wp)
    down = r.plan_path([grasp_wp], start=pre_wp)
    lift = r.plan_path([lift_wp], start=grasp_wp)
    back = r.plan_joint(r.carry_waypoint(), start_q=lift[-1]) if lift else None
    if transit is None or down is None or lift is None or back is None:
        return None
    return _PickPlan(pre_wp, transit, down, lift, back)


def plan_side_pick(
    ex: Executor, grasp_m: tuple[float, float, float], params: GraspParams, top_m: float | None
) -> _PickPlan | None:
    """A side grasp's path: above the point `SIDE_PRE_M` before the grasp point (on the line
    from the arm's yaw axis through it), down to it, in horizontally to the grasp point, up by
    the lift height, to the carry pose with the gripper still horizontal. `top_m`: how far the
    object's top is above the grasp point, if known."""
    px, py, gz = grasp_m
    r = ex.robot
    u = radial_unit(ex, px, py)
    if u is None:
        return None
    ux, uy = u
    rim = clear_height_m(ex.world, px, py)
    pre_pt = (px - ux * SIDE_PRE_M, py - uy * SIDE_PRE_M, gz)
    top_z = gz + (top_m if top_m is not None else SIDE_ABOVE_M)
    above_z = max(gz + SIDE_ABOVE_M, top_z + 0.05, rim + 0.05)
    lift_z = max(gz + params.lift_height_m, rim + 0.07)
    f = arm.PITCH_FORWARD
    above_wp = Waypoint((pre_pt[0], pre_pt[1], above_z), f)
    pre_wp = Waypoint(pre_pt, f)
    grasp_wp = Waypoint((px, py, gz), f)
    lift_wp = Waypoint((px, py, lift_z), f)
    # there in straight lines, high: a joint-space swing from the carry pose to a level hand
    # sweeps its fingertips down in front of the robot, through what stands there
    start = r.carry_waypoint(arm.PITCH_DOWN)
    high_z = max(start.point_m[2], top_z + SIDE_CLEAR_TIP_M)
    rise = Waypoint((start.point_m[0], start.point_m[1], high_z), arm.PITCH_DOWN)
    over = Waypoint((pre_pt[0], pre_pt[1], high_z), f)
    transit = r.plan_path([rise, over, above_wp], start=start)
    down = r.plan_path([pre_wp, grasp_wp], start=above_wp)
    lift = r.plan_path([lift_wp], start=grasp_wp)
    back = r.plan_joint(r.carry_waypoint(f), start_q=lift[-1]) if lift else None
    if transit is None or down is None or lift is None or back is None:
        return None
    return _PickPlan(above_wp, transit, down, lift, back)


def fingertip_touch(ex: Executor, object_z_m: float) -> _Touch | None:
    """What the fingertips rest on when a descent is held up, from contacts alone (the
    robot's touch).

    Both tips down: a surface (stop and grasp here). One tip on something no higher than the
    object's estimated top: the object lies under that finger (shift towards it). One tip on
    something higher: a rim or a wall (shift away). Contacts on the pads' inner faces (an
    object between the fingers) do not count."""
    w = ex.world
    commanded_z = ex.robot.kin.forward(tuple(ex.robot.arm_target()))[2]
    if w.grasp_site_m()[2] - commanded_z < DESCENT_BLOCKED_M:
        return None  # still following: a tip sliding down a flank centres the object itself
    rot = w.data.xmat[w.ids.gripper_body].reshape(3, 3)
    origin = w.data.xpos[w.ids.gripper_body]
    robot = w.ids.robot_bodies
    gb = w.model.geom_bodyid
    fl, fr = w.ids.finger_geoms
    tips: dict[float, float] = {}
    for k in range(w.data.ncon):
        c = w.data.contact[k]
        g1, g2 = int(c.geom1), int(c.geom2)
        for finger, sign in ((fl, 1.0), (fr, -1.0)):
            if finger not in (g1, g2):
                continue
            other = g2 if g1 == finger else g1
            if int(gb[other]) in robot:
                continue
            local = rot.T @ (np.array(c.pos) - origin)
            if local[2] > FINGERTIP_ZONE_M:
                tips[sign] = max(tips.get(sign, -1.0), float(c.pos[2]))
    if not tips:
        return None
    if len(tips) == 2:
        return _Touch(surface=True, direction=np.zeros(3))
    sign, z = next(iter(tips.items()))
    y = rot[:, 1] * sign
    y[2] = 0.0
    n = float(np.linalg.norm(y))
    if n < 1e-6:
        return None
    toward = y / n
    return _Touch(surface=False, direction=toward if z <= object_z_m + 0.07 else -toward)
