"""What the robot's gripper does at the spawn it stands at: pick the object nearest a point, put
the held one down (at a point, or packed against the edge and the others), open or close the
location. Each runs PyRoboSim's own action; a failure is an `ActionFailed` with a typed code
(`chance` where PyRoboSim's simulated failure drew it) and PyRoboSim's message.

The checks of where the robot stands and what it holds are the world's (`world.py`); these
functions take the spawn it stands at and return the action's summary and details.
"""

from __future__ import annotations

import math
from typing import Any

from pyrobosim.core import Object, ObjectSpawn
from pyrobosim.utils.pose import Pose
from shapely.geometry import Point

from services.backend import ActionFailed
from services.pyrobosim.choices import packed_pose
from services.pyrobosim.mapping import Mapping
from services.pyrobosim.outcomes import by_chance, message

PICK_RADIUS_M = 0.25
"""A pick takes the object nearest the requested point in x, y, if it is this close."""


def pick_nearest(
    robot: Any,
    spawn: ObjectSpawn,
    position_m: tuple[float, float, float],
    cls: str | None = None,
    mapping: Mapping | None = None,
) -> tuple[str, dict[str, Any]]:
    """Pick the object on `spawn` nearest `position_m` in x, y (within PICK_RADIUS_M), of the
    class `cls` when given: the robot's sensor names each object's category (`mapping` gives
    its class), so it grasps only what it was sent for."""
    if not spawn.is_open:
        raise ActionFailed("not_open", f"{spawn.parent.name} is not open. Cannot pick object.")
    near: list[tuple[float, Object]] = []
    for obj in spawn.children:
        d = math.hypot(obj.pose.x - position_m[0], obj.pose.y - position_m[1])
        near.append((d, obj))
    near.sort(key=lambda pair: pair[0])
    wanted = near
    if cls is not None and mapping is not None:
        wanted = [(d, o) for d, o in near if mapping.object_class(o.category) == cls]
    if not wanted or wanted[0][0] > PICK_RADIUS_M:
        what = "object" if cls is None else cls
        closest = f"; the nearest is {wanted[0][0]:.2f} m away" if wanted else ""
        other = next(((d, o) for d, o in near if d <= PICK_RADIUS_M), None)
        besides = "" if other is None or cls is None else f" ({other[1].name} lies there)"
        raise ActionFailed(
            "nothing_grasped",
            f"no {what} within {PICK_RADIUS_M} m of ({position_m[0]:.2f}, "
            f"{position_m[1]:.2f}) at {spawn.name}{closest}{besides}",
        )
    near = wanted
    distance, obj = near[0]
    result = robot.pick_object(obj)
    details = {"object": obj.name, "distance_m": distance}
    if not result.is_success():
        said = message(result, "pick failed")
        code = "not_open" if "not open" in said else "nothing_grasped"
        code = "chance" if by_chance(result) else code
        raise ActionFailed(code, f"{said} ({obj.name} at {spawn.name})", details)
    return f"holding {obj.name}", details


def place_held(
    robot: Any, spawn: ObjectSpawn, position_m: tuple[float, float, float] | None
) -> tuple[str, dict[str, Any]]:
    """Put the held object down on `spawn`: at `position_m` (anywhere on the spawn if that
    point is taken), or packed against the edge and the others so that more fits."""
    obj = robot.manipulated_object
    pose = None
    if position_m is not None:
        if not spawn.polygon.contains(Point(position_m[0], position_m[1])):
            raise ActionFailed(
                "not_reachable",
                f"({position_m[0]:.2f}, {position_m[1]:.2f}) is not on {spawn.name}, where "
                "the robot is",
                {"position_m": list(position_m)},
            )
        pose = Pose(x=position_m[0], y=position_m[1], z=0.0)
    sampled = pose is None
    if pose is None:  # pack it against the edge and the others, so that more fits
        pose = packed_pose(obj, spawn)
    result = robot.place_object(pose)
    if not result.is_success() and not sampled and "collision" in message(result, ""):
        result, sampled = robot.place_object(), True  # the point is taken: anywhere on the spawn
    details: dict[str, Any] = {"object": obj.name, "place": spawn.name, "sampled": sampled}
    if not result.is_success():
        said = message(result, "place failed")
        code = "not_open" if "not open" in said else "not_placed"
        code = "chance" if by_chance(result) else code
        raise ActionFailed(code, f"{said} (holding {obj.name})", details)
    details["position_m"] = [float(obj.pose.x), float(obj.pose.y), float(obj.pose.z)]
    return f"{obj.name} put down on {spawn.name}", details


def open_or_close_here(robot: Any, place: str, state: str) -> tuple[str, dict[str, Any]]:
    """PyRoboSim's open_location (`state` open) or close_location (closed) where the robot
    stands, at `place`."""
    act = robot.open_location if state == "open" else robot.close_location
    result = act()
    if not result.is_success():
        said = message(result, f"{'open' if state == 'open' else 'close'} failed")
        code = "hands_full" if "holding" in said else "blocked"
        code = "chance" if by_chance(result) else code
        raise ActionFailed(code, f"{said} ({place})")
    return message(result, f"{place} is {state}"), {"state": state}
