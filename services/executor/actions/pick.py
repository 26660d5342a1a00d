"""`pick_up`: grasp what lies at perception's estimate from above, correcting by touch when a
fingertip lands on it, and lift it only when both pads pinch a free object. The pads squeeze with
the grasp's force and friction alone holds the object: too little force for its weight and it
slips out during the lift."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from schemas.executor import GraspParams
from services.executor.actions import two_arm
from services.executor.actions.common import (
    FINGER_MAX_EACH_M,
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
from services.executor.actions.context import ActionContext, Outcome
from services.executor.actions.grasp_roll import grasp_roll_rad
from services.executor.actions.touch import fingertip_touch
from services.executor.robot import MotionTimeoutError, Waypoint
from simulator import arm


@dataclass(frozen=True)
class _PickPlan:
    pre: Waypoint
    transit: list[tuple[float, ...]]
    down: list[tuple[float, ...]]
    lift: list[tuple[float, ...]]
    back: list[tuple[float, ...]]


@dataclass
class _Aim:
    """Where a pick-up grasps: perception's point, and the grasp point (at the grasp's height
    offset) as the corrections by touch moved it."""

    requested_m: list[float]
    x_m: float
    y_m: float
    z_m: float
    corrections_m: list[list[float]]
    roll_rad: float = 0.0
    """The gripper's roll about its axis for a grasp from above (grasp_roll.grasp_roll_rad)."""

    @property
    def grasp_point_m(self) -> list[float]:
        return [self.x_m, self.y_m, self.z_m]


@dataclass(frozen=True)
class _Pinch:
    """The object both pads pinch once the gripper closed."""

    body: int
    object_id: str
    closed_at_s: float


def pick_up(
    ctx: ActionContext,
    position_m: tuple[float, float, float],
    params: GraspParams,
    object_size_m: tuple[float, float, float] | None = None,
    hold_s: float = 0.0,
) -> Outcome:
    w, r = ctx.world, ctx.robot
    if params.arms > r.arms:
        raise ActionFailed(
            "not_capable",
            f"the grasp holds with {params.arms} arms; this robot has {r.arms}; nothing was moved",
        )
    if w.hand_busy():
        raise ActionFailed("hands_full", f"already holding {w.held_object() or 'a handle'}")
    if params.arms > 1:
        return two_arm.pick_up_two_arms(ctx, position_m, params, object_size_m, hold_s)
    px, py, pz = position_m
    aim = _Aim([px, py, pz], px, py, pz + params.grasp_height_offset_m, [])
    if params.approach != "side":
        aim.roll_rad = grasp_roll_rad(r, w, px, py, params.opening_m)
    half_h = float(object_size_m[2]) / 2 if object_size_m is not None else None
    top_above_grasp = half_h - params.grasp_height_offset_m if half_h is not None else None
    plan = _plan_in_reach(ctx, aim, params, top_above_grasp)
    r.open_gripper(min(max(params.opening_m / 2, 0.01), FINGER_MAX_EACH_M))
    plan = _come_down(ctx, plan, aim, params, top_above_grasp)
    pinch = _close_on_object(ctx, params, aim)
    details = _lift(ctx, plan, pinch, aim, hold_s)
    pitch = plan.pre.pitch_rad
    if object_size_m is not None:
        held = HeldBelief(
            -params.grasp_height_offset_m, float(object_size_m[2]), "perception", pitch
        )
    else:  # the fingers' gap is the object's width; take it for its height too
        held = HeldBelief(-params.grasp_height_offset_m, w.gripper_opening_m(), "fingers", pitch)
    details["held_belief"] = dataclasses.asdict(held)
    message = f"holding {pinch.object_id}, {details['lifted_m']:.2f} m above where it lay"
    return Outcome(held, message, details)


def _plan_in_reach(
    ctx: ActionContext, aim: _Aim, params: GraspParams, top_above_grasp_m: float | None
) -> _PickPlan:
    """The pick-up's path from where the base stands; raises `not_reachable` without moving."""
    px, py, pz = aim.requested_m
    base_xy = np.array(ctx.robot.base_pose()[:2])
    horiz = float(np.linalg.norm(np.array([px, py]) - base_xy))
    # the workspace is the one model of reach (the knowledge base's withinReach is the same
    # table); the IK of the whole path below is the backstop
    # a side grasp's reach is its path's IK alone (the table is for grasps from above)
    side = params.approach == "side"
    inside = side or ctx.workspace.reaches_world((px, py, aim.z_m), ctx.robot.base_pose())
    plan = None
    if inside:
        plan = plan_pick(ctx, px, py, aim.z_m, params, top_above_grasp_m, aim.roll_rad)
        if plan is None and aim.roll_rad != 0.0:  # the turned wrist out of reach: as it was
            aim.roll_rad = 0.0
            plan = plan_pick(ctx, px, py, aim.z_m, params, top_above_grasp_m)
    if plan is None:
        raise ActionFailed(
            "not_reachable",
            f"({px:.2f}, {py:.2f}, {pz:.2f}) is out of the arm's reach from here "
            f"({horiz:.2f} m from the base centre)",
            distance_from_base_m=horiz,
        )
    return plan


def _come_down(
    ctx: ActionContext,
    plan: _PickPlan,
    aim: _Aim,
    params: GraspParams,
    top_above_grasp_m: float | None,
) -> _PickPlan:
    """To the pre-grasp pose, then to the grasp point: in horizontally for a side grasp, down
    with the tactile correction for one from above. The plan it ends on."""
    r = ctx.robot
    side = params.approach == "side"
    if side:
        if not r.follow(plan.transit):
            raise MotionTimeoutError("arm did not reach the pre-grasp pose")
    elif not r.arrive(plan.pre):
        raise MotionTimeoutError("arm did not reach the pre-grasp pose")
    # from where the base stands now
    plan = (
        plan_pick(ctx, aim.x_m, aim.y_m, aim.z_m, params, top_above_grasp_m, aim.roll_rad) or plan
    )
    if not side:
        return _descend_by_touch(ctx, plan, aim, params)
    if not r.follow(plan.down):  # in horizontally: the pads pass either side of it
        raise MotionTimeoutError("arm did not reach the side grasp point")
    return plan


def _descend_by_touch(
    ctx: ActionContext, plan: _PickPlan, aim: _Aim, params: GraspParams
) -> _PickPlan:
    """Down to the grasp point; where a fingertip lands on something first, back up and shift
    the grasp (`aim`) towards that finger or away from a rim, and try again."""
    r = ctx.robot
    step_m = GRASP_CORRECTION_M
    corrections = aim.corrections_m
    while True:
        touch = r.follow_until(plan.down, lambda: fingertip_touch(ctx.world, ctx.robot, aim.z_m))
        if touch is None or touch.surface:
            return plan  # reached the grasp point, or both tips rest on the support: grasp here
        # a fingertip landed on something: the object lies under that finger, not between
        # the fingers; back up and shift the grasp towards that finger (tactile correction)
        if len(corrections) >= MAX_GRASP_CORRECTIONS:
            r.follow(r.plan_path([plan.pre]) or [])
            r.go_carry()
            raise ActionFailed(
                "nothing_grasped",
                "a fingertip kept landing on the object: the position estimate is off by more "
                "than the gripper can correct",
                requested_position_m=aim.requested_m,
                corrections_m=corrections,
                grasp_roll_rad=aim.roll_rad,
            )
        # a tip on the far side after a shift: the shift overshot; halve it (bisection)
        if corrections and float(np.dot(touch.direction, np.array(corrections[-1]))) < 0:
            step_m /= 2
        shift = touch.direction * step_m
        corrections.append([float(v) for v in shift])
        r.follow(r.plan_path([plan.pre]) or [])
        aim.x_m, aim.y_m = aim.x_m + float(shift[0]), aim.y_m + float(shift[1])
        new_plan = plan_pick(ctx, aim.x_m, aim.y_m, aim.z_m, params, roll_rad=aim.roll_rad)
        if new_plan is None:
            r.go_carry()
            raise ActionFailed(
                "not_reachable",
                "the corrected grasp point is out of reach",
                position_m=aim.grasp_point_m,
            )
        plan = new_plan
        if not r.follow(r.plan_path([plan.pre]) or []):
            raise MotionTimeoutError("arm did not reach the corrected pre-grasp pose")


def _close_on_object(ctx: ActionContext, params: GraspParams, aim: _Aim) -> _Pinch:
    """Close the gripper with the grasp's force; raises `nothing_grasped` (the gripper opened
    again, the arm at carry) unless both pads pinch the same object."""
    w, r = ctx.world, ctx.robot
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
            f"the fingers closed on nothing graspable at ({aim.x_m:.3f}, {aim.y_m:.3f}, "
            f"{aim.requested_m[2]:.3f})",
            touched=touched,
            gripper_opening_m=w.gripper_opening_m(),
            requested_position_m=aim.requested_m,
            grasp_point_m=aim.grasp_point_m,
            corrections_m=aim.corrections_m,
        )
    body = min(pinched)
    return _Pinch(body, w.entity_of_body(body) or w.body_name(body), closed_at_s)


def _lift(
    ctx: ActionContext, plan: _PickPlan, pinch: _Pinch, aim: _Aim, hold_s: float
) -> dict[str, Any]:
    """Lift the pinched object, hold it there `hold_s`, then to the carry pose; the details of a
    lift that held, else raises `slipped` (a scene's slip fault strikes during the lift)."""
    w, r = ctx.world, ctx.robot
    body, obj = pinch.body, pinch.object_id
    z_rest = float(w.xpos_z(body))
    fault = ctx.scene_faults.take("pick_up", obj)
    struck = {"done": False}

    def during(i: int, n: int) -> None:
        if fault is not None and not struck["done"] and i >= SLIP_AT_LIFT_FRACTION * n:
            struck["done"] = True
            # injected slip: the pads part a little and the object falls out
            r.set_fingers(w.gripper_opening_m() / 2 + 0.015)

    r.carry_pitch_rad = plan.pre.pitch_rad
    r.follow(plan.lift, during)
    r.wait(0.3 + max(hold_s, 0.0))
    z_now = float(w.xpos_z(body))
    held = w.held_object() == obj and all(r.touching(w.geoms_of_body(body)))
    details: dict[str, Any] = {
        "object": obj,
        "requested_position_m": aim.requested_m,
        "grasp_point_m": aim.grasp_point_m,
        "corrections_m": aim.corrections_m,
        "grasp_roll_rad": aim.roll_rad,
        "lifted_m": z_now - z_rest,
        "gripper_opening_m": w.gripper_opening_m(),
        "held_s": max(hold_s, 0.0),
        "closed_at_s": pinch.closed_at_s,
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
    r.follow(plan.back)
    if w.held_object() != obj:
        raise ActionFailed("slipped", f"{obj} slipped out while moving to carry", **details)
    details["lifted_m"] = float(w.xpos_z(body)) - z_rest
    return details


def plan_pick(
    ctx: ActionContext,
    px: float,
    py: float,
    gz: float,
    params: GraspParams,
    half_height_m: float | None = None,
    roll_rad: float = 0.0,
) -> _PickPlan | None:
    """The whole pick-up path for a grasp point, or None when any of it is out of reach; a grasp
    from above closes its fingers at `roll_rad` (the side grasp has none)."""
    if params.approach == "side":
        return plan_side_pick(ctx, (px, py, gz), params, half_height_m)
    r = ctx.robot
    rim = clear_height_m(ctx.world, px, py)
    # fingertips (3 cm below the grasp point) clear a container's rim on the way in; the
    # object's bottom (assumed within 5 cm of the grasp point) clears it on the way out
    pre_z = max(gz + params.approach_height_m, rim + 0.05)
    lift_z = max(gz + params.lift_height_m, rim + 0.07)
    grasp_wp = Waypoint((px, py, gz), arm.PITCH_DOWN, roll_rad)
    pre_wp = Waypoint((px, py, pre_z), arm.PITCH_DOWN, roll_rad)
    lift_wp = Waypoint((px, py, lift_z), arm.PITCH_DOWN, roll_rad)
    transit = r.plan_joint(pre_wp)
    down = r.plan_path([grasp_wp], start=pre_wp)
    lift = r.plan_path([lift_wp], start=grasp_wp)
    back = r.plan_joint(r.carry_waypoint(), start_q=lift[-1]) if lift else None
    if transit is None or down is None or lift is None or back is None:
        return None
    return _PickPlan(pre_wp, transit, down, lift, back)


def plan_side_pick(
    ctx: ActionContext,
    grasp_m: tuple[float, float, float],
    params: GraspParams,
    top_m: float | None,
) -> _PickPlan | None:
    """A side grasp's path: above the point `SIDE_PRE_M` before the grasp point (on the line
    from the arm's yaw axis through it), down to it, in horizontally to the grasp point, up by
    the lift height, to the carry pose with the gripper still horizontal. `top_m`: how far the
    object's top is above the grasp point, if known."""
    px, py, gz = grasp_m
    r = ctx.robot
    u = radial_unit(r, px, py)
    if u is None:
        return None
    ux, uy = u
    rim = clear_height_m(ctx.world, px, py)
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
