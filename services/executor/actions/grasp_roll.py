"""Which way a grasp from above closes its fingers. By default across the arm's radial
direction (roll 0). Where that puts a fingertip over a container's wall, as with an apple left
against a box's side, the fingers turn parallel to one of the container's own sides if that
leaves both tips more room.

The container's footprint comes from the executor's map (its placed pose and template size),
a drawer's from how far its slide's joint reads out. Nothing here reads where an object is."""

from __future__ import annotations

import math

from services.executor.actions.common import radial_unit
from services.executor.robot import Robot
from simulator.world import World

TIP_ROOM_M = 0.035
"""A fingertip this far inside a container's outer edge clears its wall (1.2 cm thick) with
the pad's own thickness and a margin: roll 0 is kept while both tips have this much."""
TURN_GAIN_M = 0.01
"""A turned grasp is taken only when its tips have at least this much more room."""


def _container_at(world: World, x_m: float, y_m: float) -> tuple[float, ...] | None:
    """(centre x, centre y, yaw, half x, half y) of the opening container whose footprint
    holds the point, a drawer where its slide has it now; None when none does."""
    for fid, p in world.composed.furniture.items():
        if not p.template.opens:
            continue
        cx, cy = p.x_m, p.y_m
        art = world.ids.articulations.get(fid)
        c, s = math.cos(p.yaw_rad), math.sin(p.yaw_rad)
        if art is not None and art.kind == "drawer":  # its slide runs along its -x
            out_m = float(world.data.qpos[art.qpos_adr])
            cx, cy = cx - c * out_m, cy - s * out_m
        hx, hy = p.half_size_m[0], p.half_size_m[1]
        dx, dy = x_m - cx, y_m - cy
        if abs(c * dx + s * dy) <= hx and abs(-s * dx + c * dy) <= hy:
            return (cx, cy, p.yaw_rad, hx, hy)
    return None


def _tip_room_m(
    box: tuple[float, ...], x_m: float, y_m: float, axis: tuple[float, float], half_m: float
) -> float:
    """The smaller room of the two fingertips inside the container's outer edge (negative
    outside it), the fingers closing along `axis` about (x_m, y_m)."""
    cx, cy, yaw, hx, hy = box
    c, s = math.cos(yaw), math.sin(yaw)
    room = math.inf
    for sign in (1.0, -1.0):
        dx = x_m + sign * axis[0] * half_m - cx
        dy = y_m + sign * axis[1] * half_m - cy
        room = min(room, hx - abs(c * dx + s * dy), hy - abs(-s * dx + c * dy))
    return room


def grasp_roll_rad(robot: Robot, world: World, x_m: float, y_m: float, opening_m: float) -> float:
    """The roll (about the gripper's axis) for a grasp from above at (x_m, y_m) whose fingers
    open `opening_m`: 0, or one that turns the finger axis along a side of the container the
    point lies in when that gives the tips more room (see the module's docstring)."""
    box = _container_at(world, x_m, y_m)
    u = radial_unit(robot, x_m, y_m)
    if box is None or u is None:
        return 0.0
    bearing = math.atan2(u[1], u[0])
    half = opening_m / 2
    # at roll r pointing down, the finger axis is Rz(bearing) (sin r, cos r): across the radial
    # direction at r = 0 (kinematics.gripper_rotation)
    best_roll = 0.0
    best_room = _tip_room_m(box, x_m, y_m, (-math.sin(bearing), math.cos(bearing)), half)
    if best_room >= TIP_ROOM_M:
        return 0.0
    for side in (box[2], box[2] + math.pi / 2):
        axis = (math.cos(side), math.sin(side))
        room = _tip_room_m(box, x_m, y_m, axis, half)
        if room >= best_room + TURN_GAIN_M:
            roll = bearing + math.pi / 2 - side
            # the fingers are symmetric: the same axis within a half turn of 0
            best_roll = (roll + math.pi / 2) % math.pi - math.pi / 2
            best_room = room
    return best_roll
