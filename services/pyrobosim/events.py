"""Events on a PyRoboSim world (`schemas/events.py`): what a person does while the robot works.

`move` puts an object on another spawn (PyRoboSim samples a free pose there; `x_m`, `y_m`, when
given, are the pose), `remove` takes it out of the world, `close` and `open` shut or open a
storage location (by its spawn's id, as the map names it) or a door (a hallway). Never an object
in the robot's hand; a door the robot stands in is not closed (PyRoboSim refuses).
"""

from __future__ import annotations

from typing import Any

from pyrobosim.utils.pose import Pose

from schemas.events import Event, Names, check_names


def check_events(events: list[Event], world: Any, where: str) -> None:
    """Refuse events that name what the world does not have, with the names it has."""
    names = Names(
        world=f"world {world.scene}",
        objects=sorted(str(o.name) for o in world.sim.objects),
        supports=sorted(world.spawns),
        supports_are="spawn",
        openable=sorted(world.openable_places()),
        openable_are="storage place or door",
    )
    check_names(events, names, where)


def apply_event(world: Any, e: Event) -> tuple[bool, str]:
    """Make `e` happen in `world` (a `PyRoboSimWorld`): (whether it did, what or why not)."""
    sim = world.sim
    kind, target = e.effect
    if kind in ("move", "remove"):
        obj = sim.get_object_by_name(target)
        if obj is None:
            return False, f"{target} is no longer in the world"
        if world.robot.manipulated_object is obj:
            return False, f"{target} is in the robot's hand"
        if kind == "remove":
            ok = bool(sim.remove_object(obj, show=False))
            return ok, f"{target} taken away" if ok else f"PyRoboSim did not remove {target}"
        spawn = world.spawns[e.onto]
        pose = None if e.x_m is None or e.y_m is None else Pose(x=e.x_m, y=e.y_m)
        ok = bool(sim.update_object(obj, loc=spawn, pose=pose))
        if not ok:
            return False, f"no free pose for {target} on {e.onto}"
        return True, f"{target} moved onto {e.onto} at ({obj.pose.x:.2f}, {obj.pose.y:.2f})"
    entity = world.hallways.get(target) or world.spawns[target].parent
    result = sim.open_location(entity) if kind == "open" else sim.close_location(entity)
    done = "opened" if kind == "open" else "closed"
    if result.is_success():
        return True, f"{target} {done}"
    return False, f"PyRoboSim: {result.message or 'refused'} ({target} not {done})"
