"""The shortest full-knowledge action sequence for a task in a PyRoboSim world.

The oracle reads the world as it is (every object where it lies, every door and lid as it
stands: `layout`) and searches breadth-first over the robot's own actions with PyRoboSim's
rules (`bench/goals/oracle.py`, the goals benchmark's search): drive to a place or door along
rooms joined by open doors, pick an object at the place it stands at (an open one, hands empty),
put it down at an open place, open or close a place or door it stands at with empty hands. A
task is the goal "an object of its class on its place", and it moves one there: an object lying
there from the start does not count. The number of actions is what the real system, which
starts knowing nothing of the objects, is measured against. It is a benchmark baseline, never
used by the system.
"""

from __future__ import annotations

import dataclasses

from bench.goals import oracle as search
from services.pyrobosim.world import PyRoboSimWorld


def layout(world: PyRoboSimWorld, object_class: str | None = None) -> search.Layout:
    """The oracle's view of `world`: its spawns with their rooms, its doors, what is open, and
    its objects with their classes (only those of `object_class`, when given)."""
    semantic_map = world.semantic_map()
    places = {e.id: e.room or "" for e in semantic_map.entities if e.cls not in {"Room", "Door"}}
    doors = {
        e.id: (e.connects[0], e.connects[1])
        for e in semantic_map.entities
        if e.cls == "Door" and e.connects and len(e.connects) == 2
    }
    state = world.state()
    objects = {}
    for name, obj in world.ground_truth().objects.items():
        cls = world.mapping.object_class(world.sim.get_object_by_name(name).category)
        if obj.touching and object_class in (None, cls):
            objects[name] = (cls, obj.touching[0])
    openable = frozenset(state.articulations)
    opened = frozenset(k for k, f in state.articulations.items() if f >= 0.5)
    return search.Layout(places, objects, openable, opened, doors, state.room)


def shortest_plan(lay: search.Layout, goal_place: str, max_actions: int = 14) -> list[str] | None:
    """The fewest actions that end with an object of the layout put down on `goal_place`, or
    None (an object lying there from the start does not count)."""
    # any object of the layout will do: one condition over them all
    movable = {o: ("Candidate", p) for o, (_, p) in lay.objects.items() if p != goal_place}
    goal = [search.Condition("on", "Candidate", goal_place)]
    return search.shortest_plan(dataclasses.replace(lay, objects=movable), goal, max_actions)
