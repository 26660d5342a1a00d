"""A goal on the MuJoCo robot, from pixels: the real processes, judged on the ground truth."""

from __future__ import annotations

import functools
from pathlib import Path

import pytest

from artprof.system.runner import RunOptions
from schemas import executor as ex
from simulator.scene import scene_path
from tests.helpers.processes import run_and_read_back, snapshot_into
from tests.helpers.sequences import EXPECTED
from tests.integration.test_scenes import assert_apple_on_plate, executed

pytestmark = [pytest.mark.integration, pytest.mark.slow]


def test_every_apple_on_the_plate_and_the_drawer_closed_in_scene_4(tmp_path: Path) -> None:
    """The paper's scene 4 sequence brings the apple from the drawer; then, for "every", the
    robot looks at the places where apples lie that it has not covered yet, and, finding none
    there, every apple is on the plate; last it drives back and pushes the drawer in, and the
    world's truth says the drawer is shut and the apple still on the plate."""
    options = RunOptions(scene=4, goals=["every Apple on Plate", "drawer_1 closed"])
    summary, truth = run_and_read_back(tmp_path, options)
    assert summary["success"] is True, summary["reason"]
    steps = executed(summary)
    assert steps[: len(EXPECTED[4])] == EXPECTED[4]
    looks = steps[len(EXPECTED[4]) : -2]
    assert {s[0] for s in looks} <= {"LookingAt"}
    assert steps[-2:] == [
        ("NavigatingTo", "drawer_1", "succeeded"),
        ("ClosingADrawer", "drawer_1", "succeeded"),
    ]
    assert_apple_on_plate(truth)
    lo, hi = truth.articulation_ranges["drawer_1"]
    assert (truth.articulations_rad_or_m["drawer_1"] - lo) / (hi - lo) < 0.05
    every, closed = summary["goals"]
    assert every["condition"] == "every Apple on Plate" and every["holds"] is True
    assert closed["condition"] == "drawer_1 closed" and closed["holds"] is True
    names = [a["action"] for a in summary["actions"]]
    assert every["actions"] == names[: len(names) - 2]
    assert closed["actions"] == names[-2:]


def test_a_battery_that_would_not_last_is_charged_on_the_way_and_never_runs_out(
    tmp_path: Path,
) -> None:
    """Scene 4 with a battery at 45 % that driving drains at 6 % a metre, and a charger at
    table_1: before a step would leave too little to get back to the charger with the reserve,
    the robot drives there and charges (Algorithm 1's pre-action for BatterySuffices); the apple
    still ends on the plate, and the battery is never empty."""
    text = (
        scene_path(4)
        .read_text()
        .replace(
            "[robot]\n",
            "[robot]\nbattery = { start_pct = 45.0, use_pct_per_m = 6.0, "
            "use_pct_per_action = { pick_up = 2.0, put_down = 2.0, open_box = 2.0, "
            "open_drawer = 2.0 } }\n",
            1,
        )
    )
    text = text.replace(
        "size_m = [0.6, 0.8, 0.38]\n", "size_m = [0.6, 0.8, 0.38]\ncharger = true\n", 1
    )
    scene_file = tmp_path / "scene4_battery.toml"
    scene_file.write_text(text)
    states: list[ex.WorldState] = []
    summary, truth = run_and_read_back(
        tmp_path,
        RunOptions(scene_file=scene_file),
        read_more=functools.partial(snapshot_into, states),
    )
    assert summary["success"] is True, summary["reason"]
    steps = executed(summary)
    charge = steps.index(("ChargingTheBattery", "table_1", "succeeded"))
    assert steps[charge - 1] == ("NavigatingTo", "table_1", "succeeded")
    assert_apple_on_plate(truth)
    (end,) = states
    assert end.battery_pct is not None and end.battery_pct > 0.0
