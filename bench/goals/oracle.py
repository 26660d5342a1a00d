"""The fewest actions that make a goal's conditions hold, for a robot that knows the world.

The oracle reads the world as it is (every object where it lies, every door and container as it
stands) and searches breadth-first over the robot's own actions under the rules both executors
share: drive to a place (PyRoboSim: through rooms joined by open doors; to a door, too), open or
close the container or door it stands at with its hand empty, pick an object that lies where it
stands (an open container's inside), put the held object down where it stands (open). It never
looks for anything and never charges: it knows where things are, and it is no battery planner,
so a run that must charge carries those actions against the ratio. Put-downs are considered only
on the places the goal names (setting an object down elsewhere never shortens a plan that
already knows where everything is). It is a benchmark baseline, never used by the system.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

START = ""
"""Where the robot starts: at no place (a MuJoCo robot's start is no stand-off of anything)."""


@dataclass(frozen=True)
class Condition:
    relation: str
    """`on` (`in` is the same), `open` or `closed`."""
    subject: str
    """An object's name or class; for open/closed, the container's or door's id."""
    place: str = ""
    """Where `subject` must be (a place id), for `on`."""
    every: bool = False


@dataclass(frozen=True)
class Layout:
    """What the oracle knows of a world."""

    places: dict[str, str]
    """Every place the robot can drive to and act at -> its room ("" without rooms)."""
    objects: dict[str, tuple[str, str]]
    """Object name -> (its class, the place it lies at)."""
    openable: frozenset[str]
    open_at_start: frozenset[str]
    doors: dict[str, tuple[str, str]] = field(default_factory=dict)
    """Door id -> the two rooms it joins (PyRoboSim hallways)."""
    start_room: str = ""


@dataclass(frozen=True)
class _State:
    at: str
    room: str
    held: str
    where: tuple[tuple[str, str], ...]
    open: frozenset[str]


def holds(lay: Layout, goal: list[Condition], where: dict[str, str], open_: frozenset[str]) -> bool:
    """Whether every condition holds with the objects at `where` and `open_` open."""
    for c in goal:
        if c.relation in ("open", "closed"):
            if (c.subject in open_) != (c.relation == "open"):
                return False
            continue
        matching = [o for o, (cls, _) in lay.objects.items() if c.subject in (o, cls)]
        there = [o for o in matching if where.get(o) == c.place]
        if (c.every and len(there) < len(matching)) or not there:
            return False
    return True


def shortest_plan(lay: Layout, goal: list[Condition], max_actions: int = 30) -> list[str] | None:
    """The fewest actions after which every condition of `goal` holds, or None."""
    start = _State(
        START,
        lay.start_room,
        "",
        tuple(sorted((o, p) for o, (_, p) in lay.objects.items())),
        lay.open_at_start,
    )
    goal_places = frozenset(c.place for c in goal if c.place)
    queue: deque[tuple[_State, list[str]]] = deque([(start, [])])
    seen = {start}
    while queue:
        state, plan = queue.popleft()
        if holds(lay, goal, dict(state.where), state.open) and not state.held:
            return plan
        if len(plan) >= max_actions:
            continue
        for step, nxt in _successors(lay, state, goal_places):
            if nxt not in seen:
                seen.add(nxt)
                queue.append((nxt, [*plan, step]))
    return None


def _reachable_rooms(lay: Layout, room: str, open_: frozenset[str]) -> set[str]:
    seen, queue = {room}, deque([room])
    while queue:
        here = queue.popleft()
        for door, (a, b) in lay.doors.items():
            if door not in open_ or here not in (a, b):
                continue
            other = b if here == a else a
            if other not in seen:
                seen.add(other)
                queue.append(other)
    return seen


def _successors(lay: Layout, s: _State, goal_places: frozenset[str]) -> list[tuple[str, _State]]:
    out: list[tuple[str, _State]] = []
    rooms = _reachable_rooms(lay, s.room, s.open) if lay.doors else {s.room}
    for place, room in lay.places.items():
        if place != s.at and (not lay.doors or room in rooms):
            out.append((f"navigate_to({place})", _State(place, room, s.held, s.where, s.open)))
    for door, (a, b) in lay.doors.items():
        if door != s.at and (a in rooms or b in rooms):
            side = s.room if s.room in (a, b) else (a if a in rooms else b)
            out.append((f"navigate_to({door})", _State(door, side, s.held, s.where, s.open)))
    here_open = s.at not in lay.openable or s.at in s.open
    if s.at in lay.openable and not s.held:
        verb, opened = ("close", s.open - {s.at}) if here_open else ("open", s.open | {s.at})
        out.append((f"{verb}({s.at})", _State(s.at, s.room, "", s.where, opened)))
    if s.at in lay.places and here_open:
        if not s.held:
            for obj, place in s.where:
                if place == s.at:
                    where = tuple((o, "" if o == obj else p) for o, p in s.where)
                    out.append((f"pick_up({obj})", _State(s.at, s.room, obj, where, s.open)))
        elif s.at in goal_places:
            where = tuple((o, s.at if o == s.held else p) for o, p in s.where)
            out.append((f"put_down({s.at})", _State(s.at, s.room, "", where, s.open)))
    return out


def expected_tries(plan: list[str], success: dict[str, float]) -> float:
    """The plan's expected number of executed actions when each action kind succeeds with
    probability `success[kind]` (1 when not given) and a failed try is repeated."""
    return sum(1.0 / success.get(step.split("(")[0], 1.0) for step in plan)
