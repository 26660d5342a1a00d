"""Where a put-down sets its object on a map entity (a table's nearest free spot, a drawer's
tray, a plate), and whether the object came to rest there: shared by the one-arm and the
two-arm put-down."""

from __future__ import annotations

import math

from services.executor.errors import ExecutorError
from services.executor.floor import Rect
from services.executor.robot import Robot
from simulator.compose import Placed
from simulator.world import World


def place_point(
    world: World, robot: Robot, target: str
) -> tuple[tuple[float, float, float], Placed]:
    """Surface point to set an object down on/in a map entity."""
    p = world.composed.furniture[target]
    if p.template.holds_drawer:
        raise ExecutorError(f"cannot put things on {target}; use its drawer")
    if p.template.support_surface:
        # the point of the table top nearest the arm, 10 cm in from the edge
        bx, by, _ = robot.base_pose()
        c, s = math.cos(p.yaw_rad), math.sin(p.yaw_rad)
        lx = c * (bx - p.x_m) + s * (by - p.y_m)
        ly = -s * (bx - p.x_m) + c * (by - p.y_m)
        hx, hy, _ = p.half_size_m
        lx = min(max(lx, -hx + 0.1), hx - 0.1)
        ly = min(max(ly, -hy + 0.1), hy - 0.1)
        x, y = p.to_world_xy(lx, ly)
        return (x, y, p.support_z_m), p
    if p.template.is_drawer:
        art = world.ids.articulations[target]
        out = float(world.data.qpos[art.qpos_adr])
        x, y = p.to_world_xy(-out - 0.08, 0.0)
        return (x, y, p.support_z_m), p
    return (p.x_m, p.y_m, p.support_z_m), p


def rests_on(world: World, obj: str, place: Placed) -> bool:
    """The object touches the place (or what the place is part of) and lies inside its
    footprint."""
    w = world
    pos = w.object_position_m(obj)
    touching = {w.entity_of_body(b) for b in w.contacts_of_body(w.ids.object_body[obj])}
    if place.id not in touching:
        return False
    hx, hy, _ = place.half_size_m
    rect = Rect(place.x_m, place.y_m, hx, hy, place.yaw_rad)
    if place.template.is_drawer:
        art = w.ids.articulations[place.id]
        out = float(w.data.qpos[art.qpos_adr])
        cx, cy = place.to_world_xy(-out, 0.0)
        rect = Rect(cx, cy, hx, hy, place.yaw_rad)
    return rect.distance_to_point(float(pos[0]), float(pos[1])) == 0.0
