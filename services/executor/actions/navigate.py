"""`navigate_to`: pick a free stand-off pose for a map entity or a point, plan a path on the
floor plan and drive there with the arm in its carry pose."""

from __future__ import annotations

import math
from typing import Any

from services.executor import navigation, standoffs, viewing
from services.executor.actions.common import (
    NAV_GOAL_TOL_M,
    NAV_GOAL_TOL_RAD,
    NAV_SPEED_M_S,
    ActionFailed,
)
from services.executor.actions.context import ActionContext, Outcome
from services.executor.floor import wrap_angle_rad
from services.executor.robot import Robot
from simulator.compose import Placed
from simulator.world import World


def navigate(
    ctx: ActionContext,
    target: str | None,
    position_m: tuple[float, float, float] | None,
    view_xy_m: tuple[float, float] | None = None,
) -> Outcome:
    w, r = ctx.world, ctx.robot
    placed = w.composed.furniture.get(target) if target is not None else None
    look = placed is not None and view_xy_m is not None and placed.template.support_surface
    if look:
        assert placed is not None and view_xy_m is not None
        cands = _look_standoffs(ctx, placed, view_xy_m)
        what = str(target)
    elif target is not None:
        cands = standoffs.standoffs_for_entity(w.composed, target, _partly_out_m(w, target))
        what = target
    else:
        assert position_m is not None
        cands = standoffs.standoffs_for_point(w.composed, position_m)
        what = f"point ({position_m[0]:.2f}, {position_m[1]:.2f})"
    plan = navigation.FloorPlan(w.composed, drawer_open_m(w))
    start = r.base_pose()
    tried = []
    free = []
    for cand in cands:
        if plan.pose_free(cand.pose):
            free.append(cand)
        else:
            tried.append(f"{cand.note}: pose blocked by {plan.colliding(cand.pose) or 'walls'}")
    # every free stand-off by the quick planner first, then by the pose lattice
    attempts = [(c, False) for c in free] + [(c, True) for c in free]
    for cand, lattice in attempts:
        path = plan.plan(start, cand.pose, lattice=lattice)
        if path is None:
            if lattice:
                tried.append(f"{cand.note}: no collision-free path")
            continue
        # carry pose first, so the arm stays inside the footprint while driving
        if not r.go_carry():
            raise ActionFailed("timeout", "arm cannot reach its carry pose")
        held = w.held_object()
        r.drive(path[1:], speed_m_s=NAV_SPEED_M_S)
        r.wait(0.6)
        settle_on_goal(r, cand.pose)
        x, y, yaw = r.base_pose()
        err = math.hypot(x - cand.pose[0], y - cand.pose[1])
        yaw_err = abs(wrap_angle_rad(yaw - cand.pose[2]))
        details: dict[str, Any] = {
            "goal": list(cand.pose),
            "base_pose": [x, y, yaw],
            "path": [list(p) for p in path],
            "position_error_m": err,
            "yaw_error_rad": yaw_err,
            "reach_m": cand.reach_m,
        }
        if held is not None and w.held_object() != held:
            raise ActionFailed("slipped", f"dropped {held} while driving", **details)
        if look:
            ctx.looked_from.setdefault(str(target), []).append(cand.pose)
        if err > NAV_GOAL_TOL_M or yaw_err > NAV_GOAL_TOL_RAD:
            hits = plan.colliding((x, y, yaw))
            raise ActionFailed(
                "blocked",
                f"base stopped {err:.2f} m / {math.degrees(yaw_err):.1f} deg from its goal "
                f"{cand.note}" + (f" (touching {', '.join(hits)})" if hits else ""),
                **details,
            )
        return ctx.unchanged(f"at {what} ({cand.note})", details)
    raise ActionFailed(
        "no_path", f"no reachable collision-free stand-off pose for {what}", tried=tried
    )


def _look_standoffs(
    ctx: ActionContext, placed: Placed, view_xy_m: tuple[float, float]
) -> list[standoffs.Standoff]:
    """A look at a surface: the stand-offs ranked by where the camera covers its top, nearest
    the part to see, elsewhere than earlier looks at it stood; the arm in its carry pose first,
    as it drives and looks (it hides part of the image)."""
    w, r = ctx.world, ctx.robot
    if not r.go_carry():
        raise ActionFailed("timeout", "arm cannot reach its carry pose")
    cands = standoffs.view_standoffs(w.composed, placed.id)
    looked = ctx.looked_from.get(placed.id, [])
    return viewing.rank_for_view(w, r.base_pose(), cands, placed, view_xy_m, looked)


def _partly_out_m(w: World, target: str) -> float:
    """How far a drawer that is out but short of `PARTLY_OUT_BELOW` (a pull stopped midway)
    sticks out: its handle is that much nearer the cabinet's stand-off, too near for the arm to
    take it, so the robot stands back as far. A drawer open further is worked from the
    stand-off itself (what is in it, its handle to push it shut)."""
    art = w.ids.articulations.get(target)
    if art is None or art.kind != "drawer":
        return 0.0
    if w.articulation_fraction(target) >= PARTLY_OUT_BELOW:
        return 0.0
    return max(drawer_open_m(w)[target] - DRAWER_MARGIN_M, 0.0)


DRAWER_MARGIN_M = 0.02
"""The floor plan keeps this much beyond how far each drawer is out."""
PARTLY_OUT_BELOW = 0.8
"""A drawer out less than this share of its travel is partly out, not open (as the state's
readers count it: the knowledge base calls 0.8 open)."""


def drawer_open_m(world: World) -> dict[str, float]:
    """How far each drawer is out of its cabinet (its joint's sensed position), plus the floor
    plan's margin."""
    out = {}
    for cid, art in world.ids.articulations.items():
        if art.kind == "drawer":
            out[cid] = float(world.data.qpos[art.qpos_adr]) + DRAWER_MARGIN_M
    return out


SETTLE_TOL_M = 0.01
SETTLE_TOL_RAD = math.radians(1.0)
SETTLE_TRIES = 3


def settle_on_goal(r: Robot, goal: tuple[float, float, float]) -> None:
    """Localise on arrival and, while the fix puts the base off `goal` by more than
    SETTLE_TOL_M / SETTLE_TOL_RAD (the odometry drifted on the way), drive the short
    correction and localise again, as a navigation stack's goal check does."""
    for _ in range(SETTLE_TRIES):
        r.localise()
        x, y, yaw = r.base_pose()
        if (
            math.hypot(x - goal[0], y - goal[1]) <= SETTLE_TOL_M
            and abs(wrap_angle_rad(yaw - goal[2])) <= SETTLE_TOL_RAD
        ):
            return
        r.drive([goal], speed_m_s=NAV_SPEED_M_S)
        r.wait(0.3)
    r.localise()
