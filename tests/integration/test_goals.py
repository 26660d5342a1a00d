"""A goal on the MuJoCo robot, from pixels: the real processes, judged on the ground truth."""

from __future__ import annotations

from pathlib import Path

import pytest

from artprof.runner import RunOptions
from tests.helpers.processes import run_and_read_back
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
