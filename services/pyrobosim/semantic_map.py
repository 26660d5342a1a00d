"""What a PyRoboSim world shows the rest of the system: the prior semantic map (object spawns,
rooms and doors) and the base's states along a path it drove."""

from __future__ import annotations

import math
from collections.abc import Set
from typing import Any

import msgspec
from shapely.geometry import Polygon

from schemas.executor import WorldState
from schemas.knowledge import BatteryModel, MapEntity, SemanticMap
from services.pyrobosim.mapping import Mapping


def footprint_size(polygon: Polygon, height: float) -> tuple[float, float, float]:
    """Length >= width of the polygon's smallest enclosing rectangle, and `height`."""
    rect = polygon.minimum_rotated_rectangle
    if isinstance(rect, Polygon):
        xs, ys = rect.exterior.coords.xy
        sides = [math.dist((xs[i], ys[i]), (xs[i + 1], ys[i + 1])) for i in range(2)]
    else:  # degenerate (a line or a point)
        minx, miny, maxx, maxy = polygon.bounds
        sides = [maxx - minx, maxy - miny]
    return (float(max(sides)), float(min(sides)), float(height))


def centroid(polygon: Polygon, z: float = 0.0) -> tuple[float, float, float]:
    c = polygon.centroid
    return (float(c.x), float(c.y), float(z))


def build_semantic_map(
    sim: Any, mapping: Mapping, openable: Set[str], robot_class: str
) -> SemanticMap:
    """One entity per object spawn (class of its location's category, centre at the surface
    height, `state` where its location opens), per room (`Room`) and per hallway (`Door`, with
    the rooms it `connects`). Objects are not in it: perception finds them."""
    entities: list[MapEntity] = []
    spawns = [spawn for loc in sim.locations for spawn in loc.children]
    for spawn in sorted(spawns, key=lambda s: str(s.name)):
        loc = spawn.parent
        height = float(loc.height)
        entities.append(
            MapEntity(
                id=str(spawn.name),
                cls=mapping.location_class(loc.category),
                position_m=centroid(spawn.polygon, height),
                size_m=footprint_size(spawn.polygon, height),
                yaw_rad=float(loc.pose.get_yaw()),
                room=str(loc.parent.name) if loc.parent is not None else None,
                state=("open" if spawn.is_open else "closed") if loc.name in openable else None,
                charger=bool(getattr(loc, "is_charger", False)),
            )
        )
    for room in sorted(sim.rooms, key=lambda r: str(r.name)):
        minx, miny, maxx, maxy = room.polygon.bounds
        dx, dy = float(maxx - minx), float(maxy - miny)
        entities.append(
            MapEntity(
                id=str(room.name),
                cls="Room",
                position_m=centroid(room.polygon),
                size_m=(max(dx, dy), min(dx, dy), 0.0),
            )
        )
    for hall in sorted(sim.hallways, key=lambda h: str(h.name)):
        entities.append(
            MapEntity(
                id=str(hall.name),
                cls="Door",
                position_m=centroid(hall.polygon),
                size_m=footprint_size(hall.polygon, 0.0),
                state="open" if hall.is_open else "closed",
                connects=[str(hall.room_start.name), str(hall.room_end.name)],
            )
        )
    return SemanticMap(
        scene=str(sim.name),
        entities=entities,
        robot_class=robot_class,
        battery=battery_model(sim.robots[0]) if sim.robots else None,
    )


PYROBOSIM_ACTIONS = {
    "pick": "pick_up",
    "place": "put_down",
    "open": "open",
    "close": "close",
    "detect": "detect",
}
"""PyRoboSim's action names -> the executor keys' (navigate's use is per metre)."""


def battery_use(robot: Any, action: str) -> float:
    """What one call of a PyRoboSim action takes off the robot's battery (`battery_usage` of its
    `action_execution_options`; per metre for navigate); 0 when it takes nothing."""
    options = (robot.action_execution_options or {}).get(action)
    return float(getattr(options, "battery_usage", 0.0) or 0.0) if options is not None else 0.0


def battery_model(robot: Any) -> BatteryModel | None:
    """What the robot's actions cost its battery (battery_use); None when none costs anything
    (PyRoboSim's battery then never drains)."""
    per_action = {ours: battery_use(robot, theirs) for theirs, ours in PYROBOSIM_ACTIONS.items()}
    per_action = {k: v for k, v in per_action.items() if v > 0}
    per_m = battery_use(robot, "navigate")
    if per_m <= 0 and not per_action:
        return None
    return BatteryModel(use_pct_per_m=per_m, use_pct_per_action=per_action)


def trail_states(poses: list[Any], speed_m_s: float, start: WorldState) -> list[WorldState]:
    """`start` moved along `poses` (PyRoboSim poses), stamped as at a constant speed."""
    out: list[WorldState] = []
    t, last = start.stamp_s, None
    for pose in poses:
        if last is not None:
            t += math.hypot(pose.x - last.x, pose.y - last.y) / speed_m_s
        out.append(
            msgspec.structs.replace(
                start,
                stamp_s=t,
                base_x_m=float(pose.x),
                base_y_m=float(pose.y),
                base_yaw_rad=float(pose.get_yaw()),
                location="",
                room="",
                busy=True,
                current_action="navigate_to",
            )
        )
        last = pose
    return out
