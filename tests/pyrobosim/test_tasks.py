"""The whole system on PyRoboSim worlds: real processes, the same knowledge base and planner.

Each run starts the router, the knowledge base, the planner and the PyRoboSim backend (standing
in for the executor and perception), runs one task through `artprof.system.runner` as `artprof run
--world` does, and reads the world back afterwards through the ground-truth key (measurement
only). The worlds are PyRoboSim's own `test_world.yaml` and `pddlstream_simple_world.yaml`, and
variants of them with a door shut or an object taken away.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from artprof.system.runner import RunOptions
from schemas.executor import GroundTruth
from services.pyrobosim.variants import shipped, variant
from tests.helpers.processes import recording_rows, run_and_read_back

pytestmark = [pytest.mark.integration]


def run_world(
    tmp_path: Path, world: Path, obj: str, place: str
) -> tuple[dict[str, Any], GroundTruth]:
    """Run the task with a recording; check the recording holds the run; read the world back."""
    options = RunOptions(
        world=str(world),
        task="PuttingSomethingSomewhere",
        object=obj,
        place=place,
        record=tmp_path / "run.rrd",
    )
    summary, truth = run_and_read_back(tmp_path, options)
    rows = recording_rows(tmp_path / "run.rrd")
    assert rows["/plan/action_results|TextLog"] == len(summary["actions"])
    assert rows["/knowledge/changes|TextLog"] > 0
    assert rows["/world/map|Boxes3D"] == 1
    if any(a["class"] in {"NavigatingTo", "LookingAt"} for a in summary["actions"]):
        assert rows["/world/robot_path|LineStrips3D"] >= 2  # the path grows as the robot drives
    return summary, truth


def classes(summary: dict[str, Any]) -> list[str]:
    return [a["class"] for a in summary["actions"]]


def on(truth: GroundTruth, place: str, prefix: str = "") -> list[str]:
    """Objects (PyRoboSim names) lying on a place, not held."""
    return sorted(
        name
        for name, o in truth.objects.items()
        if place in o.touching and not o.held and name.startswith(prefix)
    )


def test_an_apple_goes_into_the_closed_trash_can(tmp_path: Path) -> None:
    summary, truth = run_world(tmp_path, shipped("test_world.yaml"), "Apple", "trash_top")
    assert summary["success"], summary["reason"]
    # nothing told it where apples are: it looked, picked one, found the can closed, freed its
    # hand, opened it, and came back for the apple
    done = classes(summary)
    assert done[0] == "LookingAt"
    assert "OpeningAStorage" in done and done[-1] == "PuttingDownAnObject"
    assert done.index("OpeningAStorage") < len(done) - 1
    # fuji was in the can from the start; another apple is in it now
    apples_in = [n for n in on(truth, "trash_top") if n in {"gala", "apple0", "fuji"}]
    assert "fuji" in apples_in and len(apples_in) == 2, truth.objects
    assert all(not o.held for o in truth.objects.values())


def test_a_banana_is_found_where_the_first_place_looked_at_has_none(tmp_path: Path) -> None:
    world = variant("test_world.yaml", tmp_path, remove=(("banana", "table0"),))
    summary, truth = run_world(tmp_path, world, "Banana", "my_desk_desktop")
    assert summary["success"], summary["reason"]
    looked = [a["target"] for a in summary["actions"] if a["class"] == "LookingAt"]
    assert len(looked) >= 2 and len(set(looked)) == len(looked)  # never the same place twice
    assert looked[0] == "table0_tabletop"  # nearest table first: no banana there any more
    assert classes(summary)[-2:] == ["NavigatingTo", "PuttingDownAnObject"]
    assert len(on(truth, "my_desk_desktop", "banana")) == 1  # the counter's banana


def test_a_closed_door_on_the_shortest_route_is_driven_around(tmp_path: Path) -> None:
    world = variant("test_world.yaml", tmp_path, close=("kitchen-bedroom",))
    summary, truth = run_world(tmp_path, world, "Banana", "my_desk_desktop")
    assert summary["success"], summary["reason"]
    assert "OpeningADoor" not in classes(summary)  # the way through the bathroom is open
    assert on(truth, "my_desk_desktop", "banana") == ["banana0"]


def test_a_door_is_opened_when_every_route_is_closed(tmp_path: Path) -> None:
    world = variant("test_world.yaml", tmp_path, close=("kitchen-bedroom", "bathroom-bedroom"))
    summary, truth = run_world(tmp_path, world, "Banana", "my_desk_desktop")
    assert summary["success"], summary["reason"]
    done = classes(summary)
    assert done.count("OpeningADoor") == 1
    # hands are freed before the door, and the banana fetched again after it
    assert done.index("OpeningADoor") > done.index("PuttingDownAnObject")
    assert on(truth, "my_desk_desktop", "banana") == ["banana0"]
    # the route through the opened door is drawn point by point, not as one jump
    assert recording_rows(tmp_path / "run.rrd")["/world/robot_path|LineStrips3D"] >= 10


def test_the_pddlstream_world_an_apple_to_the_counter(tmp_path: Path) -> None:
    summary, truth = run_world(
        tmp_path, shipped("pddlstream_simple_world.yaml"), "Apple", "counter0_left"
    )
    assert summary["success"], summary["reason"]
    assert len(on(truth, "counter0_left", "apple")) == 1


def test_a_search_that_finds_nothing_lists_every_place_it_looked(tmp_path: Path) -> None:
    # the only coke of the world is taken away: nowhere to find one
    world = variant("test_world.yaml", tmp_path, remove=(("coke", "my_desk"),))
    summary, _ = run_world(tmp_path, world, "Coke", "table0_tabletop")
    assert not summary["success"]
    assert "no visible instance of Coke" in summary["reason"]
    looked = summary["reason"].split("places looked at: ")[1].split(")")[0].split(", ")
    assert {"table0_tabletop", "counter0_left", "counter0_right", "my_desk_desktop"} <= set(looked)
