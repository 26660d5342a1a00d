"""A goal on the MuJoCo robot, from pixels: the real processes, judged on the ground truth."""

from __future__ import annotations

from pathlib import Path

import pytest

from artprof.runner import RunOptions
from tests.helpers.processes import run_and_read_back
from tests.helpers.sequences import EXPECTED
from tests.integration.test_scenes import assert_apple_on_plate, executed

pytestmark = [pytest.mark.integration, pytest.mark.slow]


def test_every_apple_on_the_plate_in_scene_4_fetches_it_and_then_looks_where_apples_lie(
    tmp_path: Path,
) -> None:
    """The paper's scene 4 sequence brings the apple from the drawer; then, for "every", the
    robot looks at the places where apples lie that it has not covered yet, and, finding none
    there, every apple is on the plate."""
    options = RunOptions(scene=4, goals=["every Apple on Plate"])
    summary, truth = run_and_read_back(tmp_path, options)
    assert summary["success"] is True, summary["reason"]
    steps = executed(summary)
    assert steps[: len(EXPECTED[4])] == EXPECTED[4]
    assert {s[0] for s in steps[len(EXPECTED[4]) :]} <= {"LookingAt"}
    assert_apple_on_plate(truth)
    (goal,) = summary["goals"]
    assert goal["condition"] == "every Apple on Plate" and goal["holds"] is True
    assert goal["actions"] == [a["action"] for a in summary["actions"]]
