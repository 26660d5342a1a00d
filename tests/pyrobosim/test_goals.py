"""Goals on PyRoboSim worlds: the whole system, judged on the world's ground truth at the end."""

from __future__ import annotations

import functools
from pathlib import Path

import pytest
import yaml

from artprof.system.runner import RunOptions
from schemas import executor as ex
from services.pyrobosim.variants import shipped, variant
from tests.helpers.processes import run_and_read_back, snapshot_into

pytestmark = [pytest.mark.integration]

ROSCON = "roscon_2024_workshop_world.yaml"


def objects_of(world: Path, category: str) -> set[str]:
    """PyRoboSim's names of the world file's objects of a category (unnamed ones numbered)."""
    names: set[str] = set()
    counts: dict[str, int] = {}
    for obj in yaml.safe_load(world.read_text())["objects"]:
        cat = obj["category"]
        name = obj.get("name") or f"{cat}{counts.get(cat, 0)}"
        if "name" not in obj:
            counts[cat] = counts.get(cat, 0) + 1
        if cat == category:
            names.add(name)
    return names


def test_every_apple_goes_into_the_trash_can_and_the_can_is_left_closed(tmp_path: Path) -> None:
    """Nobody said where apples are or how many: the robot looks where apples are kept or left,
    opens the closed can (its hand free), brings each apple it finds, and closes the can after
    the last one went in."""
    world = shipped("test_world.yaml")
    options = RunOptions(world=str(world), goals=["every Apple in trash_top", "trash_top closed"])
    summary, truth = run_and_read_back(tmp_path, options)
    assert summary["success"], summary["reason"]
    apples = objects_of(world, "apple")
    assert len(apples) == 3
    assert {n for n, o in truth.objects.items() if "trash_top" in o.touching} >= apples
    assert truth.articulations_rad_or_m["trash_top"] == 0.0
    goals = {g["condition"]: g for g in summary["goals"]}
    assert goals["every Apple in trash_top"]["holds"] and goals["trash_top closed"]["holds"]
    done = [a["class"] for a in summary["actions"]]
    assert done[-1] == "ClosingAStorage" and done.count("ClosingAStorage") == 1
    assert goals["trash_top closed"]["actions"] == [summary["actions"][-1]["action"]]
    # opening needs a free hand: the can is opened before the first pick, so no apple is set
    # down anywhere but in the can
    assert done.index("OpeningAStorage") < done.index("PickingUpAnObject")
    puts = [a["target"] for a in summary["actions"] if a["class"] == "PuttingDownAnObject"]
    assert puts == ["trash_top"] * len(puts)


def test_every_banana_to_the_desk_behind_closed_doors_and_what_holds_costs_nothing(
    tmp_path: Path,
) -> None:
    """Both bananas (one on the table, one on the counter) go to the desk in the bedroom, whose
    doors are closed; the soda is on the desk already, so its condition takes no action."""
    world = variant("test_world.yaml", tmp_path, close=("kitchen-bedroom", "bathroom-bedroom"))
    options = RunOptions(
        world=str(world), goals=["every Banana on my_desk_desktop", "Coke on my_desk_desktop"]
    )
    summary, truth = run_and_read_back(tmp_path, options)
    assert summary["success"], summary["reason"]
    on_desk = {n for n, o in truth.objects.items() if "my_desk_desktop" in o.touching}
    bananas = objects_of(world, "banana")
    assert len(bananas) == 2 and bananas <= on_desk
    assert "soda" in on_desk
    assert all(not o.held for o in truth.objects.values())
    banana, coke = summary["goals"]
    assert banana["holds"] and coke["holds"]
    assert coke["actions"] == []
    done = [a["class"] for a in summary["actions"]]
    assert done.count("PuttingDownAnObject") >= 2 and "OpeningADoor" in done


def test_actions_that_fail_half_the_time_are_tried_again_and_a_seed_repeats_the_run(
    tmp_path: Path,
) -> None:
    """Pick, place, open and close each succeed half the time (PyRoboSim's simulated failures,
    reported as chance): each is tried again, up to 7 times, and the goal is reached. The same
    seed draws the same failures, so the run repeats exactly. (With this world seeds 1 and 3 end
    in a failure that is no chance: PyRoboSim samples no free spot in the can for the third
    apple, `not_placed`; seed 2 reaches the goal. docs/goals.md.)"""
    world = variant(
        "test_world.yaml",
        tmp_path,
        success=(("pick", 0.5), ("place", 0.5), ("open", 0.5), ("close", 0.5)),
    )
    goals = ["every Apple in trash_top", "trash_top closed"]
    runs = []
    for attempt in range(2):
        run_dir = tmp_path / f"run{attempt}"
        run_dir.mkdir()
        runs.append(run_and_read_back(run_dir, RunOptions(world=str(world), seed=2, goals=goals)))
    (summary, truth), (again, _) = runs
    assert summary["success"], summary["reason"]
    chance = [a for a in summary["actions"] if a["result"].startswith("failed: Simulated")]
    assert chance, "no action failed by chance: the probabilities did not reach the world"
    assert {n for n, o in truth.objects.items() if "trash_top" in o.touching} >= objects_of(
        world, "apple"
    )
    assert truth.articulations_rad_or_m["trash_top"] == 0.0
    steps = [(a["class"], a["object"], a["target"], a["result"]) for a in summary["actions"]]
    assert steps == [(a["class"], a["object"], a["target"], a["result"]) for a in again["actions"]]


def test_a_look_whose_reading_failed_is_repeated_before_the_place_counts_as_searched(
    tmp_path: Path,
) -> None:
    """PyRoboSim's detect succeeds one time in five. A look is a drive and a reading; a look
    whose readings all failed leaves the place unsearched (PlaceObserved is confirmed by sensing,
    ap:confirmedBySensing), so the robot looks there again, as a chance failure, before it turns
    to the next place: it finds the banana where it lies instead of giving up after one look at
    each place (which seed 3 did before looks were repeated)."""
    world = variant("test_world.yaml", tmp_path, success=(("detect", 0.2),))
    options = RunOptions(
        world=str(world),
        seed=3,
        task="PuttingSomethingSomewhere",
        object="Banana",
        place="my_desk_desktop",
    )
    summary, truth = run_and_read_back(tmp_path, options)
    assert summary["success"], summary["reason"]
    looks = [a["target"] for a in summary["actions"] if a["class"] == "LookingAt"]
    assert looks[:2] == ["table0_tabletop", "table0_tabletop"], looks
    on_desk = {n for n, o in truth.objects.items() if "my_desk_desktop" in o.touching}
    assert on_desk & objects_of(world, "banana"), on_desk


def test_the_robot_charges_before_a_fetch_would_leave_it_too_little_to_get_back(
    tmp_path: Path,
) -> None:
    """The ROSCon world with a battery at 30 %, driving at 3 % a metre: bringing the bread from
    the pantry to the table and getting back to the dock would not leave the 10 % reserve, so
    the knowledge base makes charging the first alternative (drive to the dock, where PyRoboSim
    charges on arrival: the charging action finds the battery full and is skipped). The run
    ends with the bread on the table and the battery far from empty. With a charge that lasts,
    nothing is charged."""
    battery = (("navigate", 3.0), ("pick", 2.0), ("place", 2.0), ("detect", 0.5))
    runs = {}
    for pct in (30.0, 90.0):
        world = variant(ROSCON, tmp_path, battery=battery, battery_pct=pct)
        states: list[ex.WorldState] = []
        read_state = functools.partial(snapshot_into, states)
        run_dir = tmp_path / f"run{pct:g}"
        run_dir.mkdir()
        options = RunOptions(
            world=str(world),
            task="PuttingSomethingSomewhere",
            object="Bread",
            place="table_tabletop",
        )
        summary, truth = run_and_read_back(run_dir, options, read_more=read_state)
        assert summary["success"], summary["reason"]
        on_table = {n for n, o in truth.objects.items() if "table_tabletop" in o.touching}
        assert on_table & objects_of(world, "bread")
        (end,) = states
        assert end.battery_pct is not None and end.battery_pct > 10.0
        runs[pct] = [(a["class"], a["target"]) for a in summary["actions"]]
    assert runs[30.0][0] == ("NavigatingTo", "charger_dock"), runs[30.0]
    assert all(target != "charger_dock" for _, target in runs[90.0]), runs[90.0]
