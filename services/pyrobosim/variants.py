"""Variants of PyRoboSim world files: what-if worlds for tests and benchmarks.

A variant changes what a person could change in a flat: a door shut, an object taken away or put
somewhere else. It never changes how the world file is written, so the loader is the real one.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import yaml

from services.pyrobosim.mapping import world_path


def shipped(name: str) -> Path:
    """A world file PyRoboSim ships (`test_world.yaml`)."""
    return world_path(name)


def variant(
    name: str,
    out_dir: Path,
    close: tuple[str, ...] = (),
    remove: tuple[tuple[str, str], ...] = (),
    move: tuple[tuple[str, str, str], ...] = (),
    success: tuple[tuple[str, float], ...] = (),
    battery: tuple[tuple[str, float], ...] = (),
    battery_pct: float | None = None,
    chargers: tuple[str, ...] = (),
    shut: tuple[str, ...] = (),
) -> Path:
    """A copy of a shipped world with hallways closed, objects removed or moved, actions that
    fail by chance.

    close: hallways by their rooms, `"kitchen-bedroom"` (either order);
    remove: (category, parent location) pairs, every such object goes;
    move: (category, from location, to location), the first such object moves;
    success: (PyRoboSim action, success probability) pairs for the robot (`("pick", 0.5)`):
    PyRoboSim's simulated failures, drawn from the run's seed;
    battery: (PyRoboSim action, battery use) pairs (`("navigate", 2.0)`: percent per metre; the
    others percent per call); battery_pct: the robot's charge at the start;
    chargers: locations by name that charge the robot (`is_charger`);
    shut: locations by name that start closed (`is_open: false`: a fridge, a dumpster).
    """
    source = shipped(name)
    world = _load(source)
    _close_hallways(world, close, name)
    _take_objects(world, remove, move, name)
    robot = world["robots"][0]
    options = robot.setdefault("action_execution_options", {})
    for action, probability in success:
        options.setdefault(action, {})["success_probability"] = probability
    for action, use in battery:
        options.setdefault(action, {})["battery_usage"] = use
    if battery_pct is not None:
        robot["initial_battery_level"] = battery_pct
    _mark_locations(world, chargers, shut, name)
    changes = (
        [f"closed-{c}" for c in close]
        + [f"no-{c}-{p}" for c, p in remove]
        + [f"{c}-{p}-to-{t}" for c, p, t in move]
        + [f"{a}-{p:g}" for a, p in success]
        + [f"battery-{a}-{u:g}" for a, u in battery]
        + ([f"charge-{battery_pct:g}"] if battery_pct is not None else [])
        + [f"charger-{c}" for c in chargers]
        + [f"shut-{c}" for c in shut]
    )
    out = out_dir / f"{source.stem}_{'_'.join(changes)}.yaml"
    out.write_text(yaml.safe_dump(world, sort_keys=False))
    return out


def _load(source: Path) -> dict[str, Any]:
    """A world file, its metadata's `$DATA/` and `$PWD/` paths resolved against its folder
    (they would resolve against the copy)."""
    world: dict[str, Any] = yaml.safe_load(source.read_text())
    data_dir = source.parent
    for kind in ("locations", "objects"):
        paths = world["metadata"][kind]
        world["metadata"][kind] = [
            str(p).replace("$DATA", str(data_dir)).replace("$PWD", str(data_dir))
            for p in (paths if isinstance(paths, list) else [paths])
        ]
    return world


def _close_hallways(world: dict[str, Any], close: tuple[str, ...], name: str) -> None:
    """Every hallway between the rooms of each `"a-b"` shut."""
    for pair in close:
        rooms = set(pair.split("-"))
        halls = [h for h in world["hallways"] if {h["room_start"], h["room_end"]} == rooms]
        assert halls, f"no hallway joins {pair} in {name}"
        for hall in halls:
            hall["is_open"] = False


def _take_objects(
    world: dict[str, Any],
    remove: tuple[tuple[str, str], ...],
    move: tuple[tuple[str, str, str], ...],
    name: str,
) -> None:
    """Every object of each (category, parent) in `remove` gone; the first of each (category,
    from, to) in `move` on `to`."""
    for category, parent in remove:
        before = len(world["objects"])
        world["objects"] = [
            o for o in world["objects"] if not (o["category"] == category and o["parent"] == parent)
        ]
        assert len(world["objects"]) < before, f"no {category} on {parent} in {name}"
    for category, parent, to in move:
        obj = next(
            o for o in world["objects"] if o["category"] == category and o["parent"] == parent
        )
        obj["parent"] = to
        obj.pop("pose", None)  # sampled on the new location


def _mark_locations(
    world: dict[str, Any], chargers: tuple[str, ...], shut: tuple[str, ...], name: str
) -> None:
    """The locations named in `chargers` charge the robot, those in `shut` start closed."""
    for loc in world["locations"]:
        if loc["name"] in chargers:
            loc["is_charger"] = True
        if loc["name"] in shut:
            loc["is_open"] = False
    missing = (set(chargers) | set(shut)) - {loc["name"] for loc in world["locations"]}
    assert not missing, f"no location {sorted(missing)} in {name}"
