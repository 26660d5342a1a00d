"""Random events for generated rooms (`artprof scenes generate --events`, issue 27 part 4).

Each room gets one or two of the things a person does at home while the robot works:

- **moved**: the target is carried to another table (a spot where the generator would have
  left it: within the arm's reach of a free edge, clear of what stands there), into the box or
  into the drawer (a free spot there), before the robot's first drive, its second, or its first
  grasp;
- **closed**: the box or the drawer is shut after the robot opened it: the one that holds the
  target, just before the grasp (the robot opened it, or found it open), else one of the two
  before the robot's third drive;
- **removed**: the target is taken away just before the first grasp (so the robot has seen
  it: taken away before it was ever seen, it is a room without one, whose search ends as any
  search that finds nothing).

- **plate moved**: the plate is carried to another table (a spot within the arm's reach of a
  free edge, clear of what stands there), before the robot's first drive, its second, or its
  first grasp; never onto the table an event carries the target to.

Two events are never both about the target. The room's index entry lists its events and
whether its target still exists at the end (no `removed`): a run in such a room is to fetch it
(onto the plate, wherever it stands then), a run in the others to end with the "nowhere"
failure.
"""

from __future__ import annotations

import random
from collections.abc import Callable
from typing import Any

from schemas.events import Event
from simulator.errors import SceneError
from simulator.scene import SceneFile

KINDS = ("moved", "closed", "removed", "plate moved")
ABOUT_TARGET = frozenset({"moved", "removed"})


SpotOn = Callable[[random.Random, str, str], tuple[float, float]]
"""Where on a table (by id) a person would leave a thing (by id: the target, the plate): world
x, y within the arm's reach of a free edge and clear of what stands there (the generator's own
rule for things on tables)."""
TRIGGERS = (("navigate_to", 1), ("navigate_to", 2), ("pick_up", 1))


def draw_events(
    rng: random.Random, scene: SceneFile, target: dict[str, Any], spot_on: SpotOn
) -> tuple[list[Event], list[str]]:
    """One or two events for a generated room and the kinds drawn, in order."""
    first = rng.choice(KINDS)
    kinds = [first]
    if rng.random() < 0.5:
        rest = [k for k in KINDS if k != first and not {k, first} <= ABOUT_TARGET]
        kinds.append(rng.choice(rest))
    busy: set[str] = set()  # tables an event already carries something onto
    order = sorted(range(len(kinds)), key=lambda i: kinds[i] != "plate moved")  # the plate first
    events: list[Event | None] = [None] * len(kinds)
    for i in order:
        try:
            events[i] = _event(rng, kinds[i], scene, target, spot_on, busy)
        except SceneError:  # no table has room for the plate: a container is shut instead
            if "closed" not in kinds:
                kinds[i] = "closed"
                events[i] = _event(rng, "closed", scene, target, spot_on, busy)
    kept = [i for i, e in enumerate(events) if e is not None]  # the other event alone
    return [e for e in events if e is not None], [kinds[i] for i in kept]


def _event(
    rng: random.Random,
    kind: str,
    scene: SceneFile,
    target: dict[str, Any],
    spot_on: SpotOn,
    busy: set[str],
) -> Event:
    tables = [f.id for f in scene.furniture if f.cls == "Table"]
    apple = target["target"]
    if kind == "plate moved":
        plate = next(f for f in scene.furniture if f.cls == "Plate")
        trigger = rng.choice(TRIGGERS)
        for onto in rng.sample(tables, len(tables)):
            if onto != plate.parent and onto not in busy:
                try:
                    return _onto_table(rng, plate.id, onto, trigger, spot_on, busy)
                except SceneError:
                    continue
        raise SceneError("no table has room for the plate")
    if kind == "moved":
        places = [t for t in tables if t not in busy] + ["box_1", "drawer_1"]
        onto = rng.choice([p for p in places if p != target["parent"]])
        trigger = rng.choice(TRIGGERS)
        if onto in tables:  # where a person would leave it: within reach of a free edge
            try:
                return _onto_table(rng, apple, onto, trigger, spot_on, busy)
            except SceneError:  # that table is full: into the box instead
                return Event(before=trigger[0], nth=trigger[1], move=apple, onto="box_1")
        return Event(before=trigger[0], nth=trigger[1], move=apple, onto=onto)
    if kind == "closed":
        if target["kind"] in ("box", "drawer"):
            return Event(before="pick_up", nth=1, close=target["parent"])
        return Event(before="navigate_to", nth=3, close=rng.choice(("box_1", "drawer_1")))
    return Event(before="pick_up", nth=1, remove=apple)


def _onto_table(
    rng: random.Random,
    what: str,
    onto: str,
    trigger: tuple[str, int],
    spot_on: SpotOn,
    busy: set[str],
) -> Event:
    """`what` carried to a spot on table `onto` where a person would leave it (SceneError when
    the table has no room for it)."""
    x, y = (round(v, 4) for v in spot_on(rng, onto, what))  # as the scene file writes it
    busy.add(onto)
    return Event(before=trigger[0], nth=trigger[1], move=what, onto=onto, x_m=x, y_m=y)
