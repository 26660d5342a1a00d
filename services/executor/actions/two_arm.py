"""A hold with both arms (a grasp whose `arms` is 2, on a robot with two): each hand comes down
beside the object, pointing down, its fingers' axis along the line between the two hands, and
then *opens* against it. The finger on the object's side is stopped by it and pushes with the
finger actuators' force limit, the grasp's `grasp_force_n`; the outer finger opens freely. So
the object is squeezed between two pads with that force each, and friction (mu 1.5) carries
its weight: a hold of 2 mu F. The 3 kg watermelon (29 N) is held at 20 N a pad (60 N) and
drops at 5 N (15 N).

The hands' positions come from perception's estimate and size (the object's radius), never
from the simulator; the two arms follow their paths tick by tick together, each solved by its
own IK (`simulator/kinematics.py`, `solve_pose`). Put down lowers the two hands together until
the object's bottom is at the surface, then narrows the fingers (the inner pads draw back) and
lifts the hands away."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from schemas.executor import GraspParams
from services.executor.actions.common import LIFT_SUCCESS_M, ActionFailed, HeldBelief
from services.executor.actions.context import ActionContext, Outcome, after_letting_go
from services.executor.actions.placing import rests_on
from services.executor.hold import HAND_GAP_M, NARROW_EACH_M, hand_rotation
from services.executor.robot import JOINT_SPEED_RAD_S, MotionTimeoutError, Robot
from simulator import arm
from simulator.compose import Placed
from simulator.world import World

SQUEEZE_BELOW_CENTRE_M = 0.01
"""The grasp sites come down to this far below the object's centre: the pads (3 cm below the
site to 7 cm above it) then span its equator."""
CARRY_AHEAD_M = 0.45
"""Where a two-arm hold carries its object: its centre this far ahead of the base centre..."""
CARRY_HEIGHT_M = 0.78
"""... and at least this high (a 20 cm ball's bottom 0.3 m above a table top), over anything
the base drives or turns past."""
SET_DOWN_FROM_M = 0.10
"""A two-arm put-down comes down onto the spot from this far above where it lets go."""
HAND_SPEED_M_S = 0.2
SETTLE_TOL_RAD = 0.03


@dataclass(frozen=True)
class HandPose:
    """A grasp point in the world (the frame the robot believes in) and the direction of the
    finger axis of a hand pointing down, as an angle about vertical."""

    point_m: tuple[float, float, float]
    finger_yaw_rad: float


def _solve(r: Robot, k: int, pose: HandPose) -> tuple[float, ...] | None:
    bx, by, yaw = r.base_pose()
    p = arm.world_to_base(pose.point_m, (bx, by, yaw))
    sol = r.world.kinematics.arms[k].solve_pose(p, hand_rotation(pose.finger_yaw_rad - yaw))
    return None if sol is None else sol.q


def _line(
    r: Robot, starts: list[HandPose], goals: list[HandPose]
) -> list[list[tuple[float, ...]]] | None:
    """Per arm, one setpoint per tick along straight lines, all arms arriving together."""
    dist = max(
        float(np.linalg.norm(np.array(g.point_m) - np.array(s.point_m)))
        for s, g in zip(starts, goals, strict=True)
    )
    n = max(2, math.ceil(dist / HAND_SPEED_M_S / r.tick_s))
    out: list[list[tuple[float, ...]]] = [[] for _ in starts]
    for i in range(1, n + 1):
        f = 0.5 - 0.5 * math.cos(math.pi * i / n)
        for k, (s, g) in enumerate(zip(starts, goals, strict=True)):
            p = np.array(s.point_m) + (np.array(g.point_m) - np.array(s.point_m)) * f
            yaw = s.finger_yaw_rad + (g.finger_yaw_rad - s.finger_yaw_rad) * f
            q = _solve(r, k, HandPose((float(p[0]), float(p[1]), float(p[2])), yaw))
            if q is None:
                return None
            out[k].append(q)
    return out


def _joints(r: Robot, goals: list[tuple[float, ...]]) -> list[list[tuple[float, ...]]]:
    """Per arm, straight joint-space moves from the current setpoints, arriving together."""
    starts = [r.arm_target_of(k) for k in range(len(goals))]
    span = max(float(np.max(np.abs(np.array(g) - s))) for s, g in zip(starts, goals, strict=True))
    n = max(2, math.ceil(span / JOINT_SPEED_RAD_S / r.tick_s))
    out: list[list[tuple[float, ...]]] = [[] for _ in goals]
    for i in range(1, n + 1):
        f = 0.5 - 0.5 * math.cos(math.pi * i / n)
        for k, (s, g) in enumerate(zip(starts, goals, strict=True)):
            out[k].append(tuple(float(v) for v in s + (np.array(g) - s) * f))
    return out


def _follow(r: Robot, paths: list[list[tuple[float, ...]]]) -> None:
    """Stream each arm's path, one setpoint per tick, all together; then wait for them to
    settle (raises when they do not: something blocks them)."""
    for i in range(len(paths[0])):
        for k, path in enumerate(paths):
            r.set_arm_of(k, path[i])
        r.tick()
    for _ in range(round(1.5 / r.tick_s)):
        if all(
            float(np.max(np.abs(r.world.arm_q(k) - np.array(paths[k][-1])))) < SETTLE_TOL_RAD
            for k in range(len(paths))
        ):
            return
        r.tick()
    raise MotionTimeoutError("the arms did not reach their setpoints")


def _hand_poses(
    r: Robot, centre_m: tuple[float, float, float], z_m: float, reach_m: float
) -> list[HandPose]:
    """Both hands beside a centre, on the line across the robot's view of it (right arm on the
    right), their grasp points at height `z_m`, `reach_m` from the centre."""
    bx, by, _ = r.base_pose()
    fx, fy = centre_m[0] - bx, centre_m[1] - by
    n = math.hypot(fx, fy) or 1.0
    lx, ly = -fy / n, fx / n  # left of the line from the base to the object
    yaw = math.atan2(ly, lx)
    return [
        HandPose((centre_m[0] - lx * reach_m, centre_m[1] - ly * reach_m, z_m), yaw),
        HandPose((centre_m[0] + lx * reach_m, centre_m[1] + ly * reach_m, z_m), yaw),
    ]


def _raised(poses: list[HandPose], z_m: float) -> list[HandPose]:
    """The same hands with their grasp points at height `z_m`."""
    return [HandPose((p.point_m[0], p.point_m[1], z_m), p.finger_yaw_rad) for p in poses]


@dataclass(frozen=True)
class _TwoArmPlan:
    """A two-arm pick-up's hand poses (beside the object, above it, lifted) and paths."""

    radius_m: float
    reach_m: float
    at: list[HandPose]
    above: list[HandPose]
    lifted: list[HandPose]
    above_q: list[tuple[float, ...]]
    down: list[list[tuple[float, ...]]]
    up: list[list[tuple[float, ...]]]


def _plan_two_arm_pick(
    r: Robot,
    position_m: tuple[float, float, float],
    params: GraspParams,
    object_size_m: tuple[float, float, float] | None,
) -> _TwoArmPlan:
    """Both hands beside the object at perception's size; raises `not_reachable` without
    moving when either arm cannot follow."""
    radius = (
        (float(object_size_m[0]) + float(object_size_m[1])) / 4
        if object_size_m is not None
        else params.opening_m / 2
    )
    cx, cy, cz = position_m
    reach = radius + HAND_GAP_M + NARROW_EACH_M
    grasp_z = cz - SQUEEZE_BELOW_CENTRE_M
    # the inner pads come down outside the object's widest circle: no need to pass above it
    above_z = grasp_z + params.approach_height_m
    at = _hand_poses(r, position_m, grasp_z, reach)
    above = _hand_poses(r, position_m, above_z, reach)
    lifted = _hand_poses(r, position_m, grasp_z + params.lift_height_m, reach)
    above_q = [_solve(r, k, p) for k, p in enumerate(above)]
    down = _line(r, above, at)
    up = _line(r, at, lifted)
    if any(q is None for q in above_q) or down is None or up is None:
        horiz = math.hypot(cx - r.base_pose()[0], cy - r.base_pose()[1])
        raise ActionFailed(
            "not_reachable",
            f"({cx:.2f}, {cy:.2f}, {cz:.2f}) is out of both arms' reach from here "
            f"({horiz:.2f} m from the base centre)",
            distance_from_base_m=horiz,
        )
    solved = [q for q in above_q if q is not None]
    return _TwoArmPlan(radius, reach, at, above, lifted, solved, down, up)


def pick_up_two_arms(
    ctx: ActionContext,
    position_m: tuple[float, float, float],
    params: GraspParams,
    object_size_m: tuple[float, float, float] | None,
    hold_s: float,
) -> Outcome:
    w, r = ctx.world, ctx.robot
    plan = _plan_two_arm_pick(r, position_m, params, object_size_m)
    cx, cy, cz = position_m
    for k in range(r.arms):
        r.set_fingers_of(k, NARROW_EACH_M)
    _follow(r, _joints(r, plan.above_q))
    _follow(r, plan.down)
    # open against it: each inner pad pushes with the grasp's force
    for k in range(r.arms):
        r.set_grip_force_of(k, params.grasp_force_n)
        r.set_fingers_of(k, 0.07)
    r.wait(0.6)
    closed_at_s = w.time_s
    obj = _touched_by_both(w, r)
    if obj is None:
        _release(r, plan.at, plan.above)
        raise ActionFailed(
            "nothing_grasped",
            f"the hands closed on nothing at ({cx:.3f}, {cy:.3f}, {cz:.3f})",
            requested_position_m=[cx, cy, cz],
        )
    body = w.ids.object_body[obj]
    z_rest = w.xpos_z(body)
    _follow(r, plan.up)
    r.wait(0.3 + max(hold_s, 0.0))
    lifted_m = w.xpos_z(body) - z_rest
    details: dict[str, Any] = {
        "object": obj,
        "requested_position_m": [cx, cy, cz],
        "grasp_point_m": [list(p.point_m) for p in plan.at],
        "arms": 2,
        "lifted_m": lifted_m,
        "held_s": max(hold_s, 0.0),
        "closed_at_s": closed_at_s,
        "corrections_m": [],
    }
    if w.held_object() != obj or lifted_m < LIFT_SUCCESS_M:
        _release(r, plan.lifted, _raised(plan.lifted, plan.above[0].point_m[2] + 0.1))
        details["object_position_m"] = [float(v) for v in w.object_position_m(obj)]
        raise ActionFailed("slipped", f"{obj} slipped out from between the hands", **details)
    _to_carry(w, r, obj, plan, params, details)
    r.holding_with_arms = 2
    held = HeldBelief(
        SQUEEZE_BELOW_CENTRE_M,
        2 * plan.radius_m,
        "perception" if object_size_m is not None else "fingers",
        arm.PITCH_DOWN,
        arms=2,
        hand_reach_m=plan.reach_m,
    )
    message = f"holding {obj} with both arms, {lifted_m:.2f} m above where it lay"
    return Outcome(held, message, details)


def _to_carry(
    w: World, r: Robot, obj: str, plan: _TwoArmPlan, params: GraspParams, details: dict[str, Any]
) -> None:
    """Carry the lifted object high and close, over what stands on the table and the furniture
    the base drives past; raises `slipped` (the hands let go) when it fell out on the way."""
    bx, by, yaw = r.base_pose()
    grasp_z = plan.at[0].point_m[2]
    cx_b, cz_b = CARRY_AHEAD_M, max(grasp_z + params.lift_height_m, CARRY_HEIGHT_M)
    carry_centre = (bx + cx_b * math.cos(yaw), by + cx_b * math.sin(yaw), cz_b)
    carry = [
        HandPose(p.point_m, h.finger_yaw_rad)
        for p, h in zip(_hand_poses(r, carry_centre, cz_b, plan.reach_m), plan.lifted, strict=True)
    ]
    to_carry = _line(r, plan.lifted, carry)
    if to_carry is not None:
        _follow(r, to_carry)
    if w.held_object() != obj:
        _release(
            r,
            carry,
            [
                HandPose((p.point_m[0], p.point_m[1], p.point_m[2] + 0.1), p.finger_yaw_rad)
                for p in carry
            ],
        )
        raise ActionFailed("slipped", f"{obj} slipped out while moving to carry", **details)


def _touched_by_both(w: World, r: Robot) -> str | None:
    """The object a pad of each hand touches (the robot's touch)."""
    gb = w.model.geom_bodyid
    touched = []
    for k in range(r.arms):
        left, right = w.finger_contacts(k)
        touched.append({int(gb[g]) for g in left | right})
    both = touched[0] & touched[1]
    for oid, body in sorted(w.ids.object_body.items()):
        if body in both:
            return oid
    return None


def _release(r: Robot, at: list[HandPose], away: list[HandPose]) -> None:
    """Narrow the fingers (the inner pads draw back), lift the hands away, fold them."""
    r.holding_with_arms = 1
    for k in range(r.arms):
        r.set_fingers_of(k, NARROW_EACH_M)
    r.wait(0.4)
    path = _line(r, at, away)
    if path is not None:
        _follow(r, path)
    home = [r.world.kinematics.arms[0].carry_q(), *[a.stow_q for a in r.world.kinematics.arms[1:]]]
    _follow(r, _joints(r, home))
    for k in range(r.arms):
        r.set_grip_force_of(k, 25.0)
        r.set_fingers_of(k, 0.03)


def put_down_two_arms(
    ctx: ActionContext, surface_m: tuple[float, float, float], where: str, place: Placed | None
) -> Outcome:
    """Lower the object held between the hands onto a surface point (of `place`, if given) and
    let go."""
    w, r = ctx.world, ctx.robot
    belief = ctx.held
    assert belief is not None and belief.arms == 2
    obj = w.held_object()
    if obj is None:
        raise ActionFailed("not_holding", "the hands hold nothing to put down")
    radius = belief.height_m / 2
    centre = (surface_m[0], surface_m[1], surface_m[2] + radius + 0.012)
    z = centre[2] - belief.centre_above_grasp_m
    now = [
        HandPose(tuple(float(v) for v in r.to_believed(w.grasp_site_m(k))), 0.0)  # type: ignore[arg-type]
        for k in range(r.arms)
    ]
    # from the carry pose straight to just above the spot (as high as a pick-up lifts): a
    # far spot is out of reach at the carry pose's height
    carried_over = _hand_poses(r, centre, z + SET_DOWN_FROM_M, belief.hand_reach_m)
    now = [HandPose(p.point_m, c.finger_yaw_rad) for p, c in zip(now, carried_over, strict=True)]
    set_down = _hand_poses(r, centre, z, belief.hand_reach_m)
    over = _line(r, now, carried_over)
    down = _line(r, carried_over, set_down)
    if over is None or down is None:
        raise ActionFailed(
            "not_reachable", f"{where} is out of both arms' reach from here; nothing was moved"
        )
    _follow(r, over)
    _follow(r, down)

    def let_go() -> Outcome:
        away = [
            HandPose(
                (p.point_m[0], p.point_m[1], p.point_m[2] + 2 * radius + 0.1), p.finger_yaw_rad
            )
            for p in set_down
        ]
        _release(r, set_down, away)
        r.wait(0.5)
        pos = w.object_position_m(obj)
        details: dict[str, Any] = {
            "object": obj,
            "object_position_m": [float(v) for v in pos],
            "arms": 2,
        }
        if w.held_object() is not None:
            raise ActionFailed("timeout", f"{obj} is still between the hands", **details)
        on_place = place is None or rests_on(w, obj, place)
        if not on_place or w.object_speed_m_s(obj) > 0.05:
            raise ActionFailed("not_placed", f"{obj} did not come to rest on {where}", **details)
        return Outcome(None, f"{obj} rests on {where}", details)

    return after_letting_go(let_go)
