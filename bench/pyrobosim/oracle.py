"""The shortest full-knowledge action sequence for a task in a PyRoboSim world.

The oracle reads the world as it is (every object where it lies, every door and lid as it
stands) and searches breadth-first over the robot's own actions with PyRoboSim's rules: drive to
a place or door along rooms joined by open doors, pick an object at the place it stands at (an
open one, hands empty), put down at an open place, open a closed place or door it stands at with
empty hands. The number of actions is what the real system, which starts knowing nothing of the
objects, is measured against. It is a benchmark baseline, never used by the system.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

from services.pyrobosim.world import PyRoboSimWorld


@dataclass(frozen=True)
class _State:
    at: str  # a spawn, a door, or "" (the start)
    room: str
    held: str  # object name or ""
    where: tuple[tuple[str, str], ...]  # (object, spawn) of the candidate objects not held
    opened: frozenset[str]


@dataclass(frozen=True)
class Layout:
    """What the oracle knows of a world."""

    spawn_room: dict[str, str]
    doors: dict[str, tuple[str, str]]
    closed: frozenset[str]
    """Spawns and doors closed at the start."""
    openable: frozenset[str]
    candidates: dict[str, str]
    """Objects of the task's class -> the spawn they lie on."""
    start_room: str


def layout(world: PyRoboSimWorld, object_class: str) -> Layout:
    """The oracle's view of `world` for a task about objects of `object_class`."""
    semantic_map = world.semantic_map()
    spawn_room = {
        e.id: e.room or "" for e in semantic_map.entities if e.cls not in {"Room", "Door"}
    }
    doors = {
        e.id: (e.connects[0], e.connects[1])
        for e in semantic_map.entities
        if e.cls == "Door" and e.connects and len(e.connects) == 2
    }
    state = world.state()
    openable = frozenset(state.articulations)
    closed = frozenset(k for k, f in state.articulations.items() if f < 0.5)
    truth = world.ground_truth()
    candidates = {
        name: obj.touching[0]
        for name, obj in truth.objects.items()
        if obj.touching
        and world.mapping.object_class(world.sim.get_object_by_name(name).category) == object_class
    }
    return Layout(spawn_room, doors, closed, openable, candidates, state.room)


def _reachable(lay: Layout, room: str, opened: frozenset[str]) -> set[str]:
    seen, queue = {room}, deque([room])
    while queue:
        here = queue.popleft()
        for door, (a, b) in lay.doors.items():
            if (door in lay.closed and door not in opened) or here not in (a, b):
                continue
            other = b if here == a else a
            if other not in seen:
                seen.add(other)
                queue.append(other)
    return seen


def _is_open(lay: Layout, place: str, opened: frozenset[str]) -> bool:
    return place not in lay.closed or place in opened


def shortest_plan(lay: Layout, goal_place: str, max_actions: int = 14) -> list[str] | None:
    """The fewest actions that end with a candidate object put down on `goal_place`, or None
    (the task moves an object there, so one lying there from the start does not count)."""
    start = _State("", lay.start_room, "", tuple(sorted(lay.candidates.items())), frozenset())
    queue: deque[tuple[_State, list[str]]] = deque([(start, [])])
    seen = {start}
    while queue:
        state, plan = queue.popleft()
        if plan and plan[-1] == f"put_down({goal_place})":
            return plan
        if len(plan) >= max_actions:
            continue
        for step, nxt in _successors(lay, state):
            if nxt not in seen:
                seen.add(nxt)
                queue.append((nxt, [*plan, step]))
    return None


def _successors(lay: Layout, s: _State) -> list[tuple[str, _State]]:
    out: list[tuple[str, _State]] = []
    rooms = _reachable(lay, s.room, s.opened)
    for spawn, room in lay.spawn_room.items():
        if room in rooms and spawn != s.at:
            out.append((f"navigate_to({spawn})", _State(spawn, room, s.held, s.where, s.opened)))
    for door, (a, b) in lay.doors.items():
        if door != s.at and (a in rooms or b in rooms):
            side = s.room if s.room in (a, b) else (a if a in rooms else b)
            out.append((f"navigate_to({door})", _State(door, side, s.held, s.where, s.opened)))
    here_open = _is_open(lay, s.at, s.opened)
    if s.at in lay.openable and not here_open and not s.held:
        out.append((f"open({s.at})", _State(s.at, s.room, "", s.where, s.opened | {s.at})))
    if s.at in lay.spawn_room and here_open:
        if not s.held:
            for obj, spawn in s.where:
                if spawn == s.at:
                    where = tuple((o, "" if o == obj else p) for o, p in s.where)
                    out.append((f"pick_up({obj})", _State(s.at, s.room, obj, where, s.opened)))
        else:
            where = tuple((o, s.at if o == s.held else p) for o, p in s.where)
            out.append((f"put_down({s.at})", _State(s.at, s.room, "", where, s.opened)))
    return out
