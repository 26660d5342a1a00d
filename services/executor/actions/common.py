"""What every action shares: the failure it raises, the thresholds that judge it, and the
small path helpers (joining planned paths, the rim height to clear above furniture)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from services import backend
from services.executor import navigation
from services.executor.errors import ExecutorError
from simulator.world import World

OPEN_SUCCESS_FRACTION = 0.9
"""A lid or drawer counts as open past this fraction of its joint range."""
LIFT_SUCCESS_M = 0.03
"""A pick-up counts when the object is this far above where it rested, in the gripper."""
LID_TARGET_RAD = 1.70
"""The arm lifts the lid's handle to this angle (past vertical), then lets go; the lid rests on
its stop."""
DRAWER_TARGET_FRACTION = 0.98
HANDLE_PRE_M = 0.06
"""The gripper comes at a handle horizontally from this far in front of it."""
SLIP_AT_LIFT_FRACTION = 0.4
"""Scene slip faults strike at this fraction of the lift."""
FINGER_MAX_EACH_M = 0.07
"""Each finger's travel limit (14 cm between the pads at most)."""
GRASP_CORRECTION_M = 0.03
"""How far a pick-up shifts its grasp point when a fingertip lands on something."""
MAX_GRASP_CORRECTIONS = 2
DESCENT_BLOCKED_M = 0.012
"""A descent counts as held up when the grasp point lags its setpoint by this much."""
FINGERTIP_ZONE_M = 0.18
"""Contacts farther than this from the wrist along the gripper are on the fingertips (the pads
end at 0.19 m)."""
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


class ActionFailed(ExecutorError, backend.ActionFailed):  # noqa: N818 (a result, not a bug)
    """Raised inside an action to end it with a failure result."""


def clear_height_m(world: World, x: float, y: float) -> float:
    """Height the gripper's fingertips must clear above furniture at (x, y)."""
    top = 0.0
    for p in world.composed.furniture.values():
        hx, hy, h = p.half_size_m
        rect = navigation.Rect(p.x_m, p.y_m, hx + 0.05, hy + 0.05, p.yaw_rad)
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
