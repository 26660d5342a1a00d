"""What every action shares: the failure it raises, the thresholds that judge it, and the
small path helpers (joining planned paths, the rim height to clear above furniture)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from services import backend
from services.executor.errors import ExecutorError
from services.executor.floor import Rect
from services.executor.robot import Robot
from simulator import arm
from simulator.world import World

OPEN_SUCCESS_FRACTION = 0.9
"""A lid or drawer counts as open past this fraction of its joint range."""
CLOSED_SUCCESS_FRACTION = 0.05
"""... and closed below this one (a lid resting on the rim, a drawer pushed home)."""
LIFT_SUCCESS_M = 0.03
"""A pick-up counts when the object is this far above where it rested, in the gripper."""
LID_TARGET_RAD = 1.70
"""The arm lifts the lid's handle to this angle (past vertical), then lets go; the lid rests on
its stop."""
DRAWER_TARGET_FRACTION = 0.98
HANDLE_PRE_M = 0.08
"""The gripper comes at a handle horizontally from this far in front of it (the fingertips 5 cm
short of it: under friction cones that hold objects, a tip brushing the handle on the swing
there catches instead of sliding off)."""
SIDE_PRE_M = 0.06
"""A side grasp comes at the object horizontally from this far before the grasp point (the
pads, open either side of it, clear it from there; farther back the arm cannot hold its
gripper level at table height close to the robot)."""
SIDE_ABOVE_M = 0.10
"""... after coming down to that point from this far above it."""
SIDE_CLEAR_TIP_M = 0.22
"""On its way to a side grasp the hand passes this far above the object's top: pointing down,
its fingertips reach 0.19 m below the grasp point."""
SIDE_BACK_M = 0.15
"""A level hand leaving an upright object it set down draws back this far towards the robot
above it before it turns down to the carry pose: turning, the fingertips sweep down in front of
the wrist."""
SLIP_AT_LIFT_FRACTION = 0.4
"""Scene slip faults strike at this fraction of the lift."""
FINGER_MAX_EACH_M = 0.07
"""Each finger's travel limit (14 cm between the pads at most)."""
GRASP_CORRECTION_M = 0.03
"""How far a pick-up first shifts its grasp point when a fingertip lands on something; halved
each time the other tip lands after a shift (the object lies between the two tries). Under
friction cones stiff enough to hold an object, a tip no longer slides down a sphere's flank to
centre it, so the correction must converge by itself."""
MAX_GRASP_CORRECTIONS = 3
NAV_GOAL_TOL_M = 0.03
NAV_GOAL_TOL_RAD = math.radians(3.0)
NAV_SPEED_M_S = 0.5


@dataclass(frozen=True)
class HeldBelief:
    """What the robot knows of the object in its hand, from the pick-up that took it (the
    request and its own fingers), never from the simulator: put_down plans with this."""

    centre_above_grasp_m: float
    """The object's centre relative to the grasp point, up positive (minus the grasp's
    `grasp_height_offset_m`)."""
    height_m: float
    """Perception's height of the object, or the gap the fingers closed to."""
    source: str
    """`perception` or `fingers`."""
    pitch_rad: float = arm.PITCH_DOWN
    """The gripper's pitch the object was taken at (`arm.PITCH_DOWN` from above,
    `arm.PITCH_FORWARD` from the side): it is carried and set down the same way."""
    arms: int = 1
    """The hands holding it (2: a two-arm hold, `two_arm.py`)."""
    hand_reach_m: float = 0.0
    """A two-arm hold: each hand's grasp point this far from the object's centre."""


class ActionFailed(ExecutorError, backend.ActionFailed):  # noqa: N818 (a result, not a bug)
    """Raised inside an action to end it with a failure result."""


def clear_height_m(world: World, x: float, y: float) -> float:
    """Height the gripper's fingertips must clear above furniture at (x, y)."""
    top = 0.0
    for p in world.composed.furniture.values():
        hx, hy, h = p.half_size_m
        rect = Rect(p.x_m, p.y_m, hx + 0.05, hy + 0.05, p.yaw_rad)
        if rect.distance_to_point(x, y) == 0.0 and p.template.opens:
            top = max(top, p.z_m + h)
    return top


def concat(
    first: list[tuple[float, ...]] | None,
    rest: Callable[[], list[tuple[float, ...]] | None],
) -> list[tuple[float, ...]] | None:
    """Two planned paths one after the other, None if either is."""
    if first is None:
        return None
    second = rest()
    return None if second is None else first + second


def radial_unit(robot: Robot, x_m: float, y_m: float) -> tuple[float, float] | None:
    """The horizontal unit vector from the arm's yaw axis towards a world point (the direction
    a level hand points there), in the frame the robot believes in; None right above the axis."""
    bx, by, yaw = robot.base_pose()
    fx, fy = robot.kin.axis_base_m
    ax = bx + fx * math.cos(yaw) - fy * math.sin(yaw)
    ay = by + fx * math.sin(yaw) + fy * math.cos(yaw)
    dx, dy = x_m - ax, y_m - ay
    n = math.hypot(dx, dy)
    if n < 1e-6:
        return None
    return (dx / n, dy / n)
