"""A world that changes under the robot, on MuJoCo, from pixels (issue 27): scene 4 with events
as `artprof run --scene 4 --events` starts it, judged on the simulator's truth at the end."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from artprof.system.runner import RunOptions
from schemas.executor import GroundTruth
from tests.helpers.processes import run_and_read_back

pytestmark = [pytest.mark.integration, pytest.mark.slow]


def _run(tmp_path: Path, events: str) -> tuple[dict[str, Any], GroundTruth]:
    path = tmp_path / "events.toml"
    path.write_text(events)
    options = RunOptions(scene=4, extra_args={"executor": ["--events", str(path)]})
    return run_and_read_back(tmp_path, options)


def test_the_apple_carried_from_the_drawer_to_a_table_is_found_there(tmp_path: Path) -> None:
    """The robot opens the box, then the drawer, and sees the apple; just before the grasp
    someone carries it to table_1. Told by nobody, it finds it there and brings it."""
    summary, truth = _run(
        tmp_path, '[[events]]\nbefore = "pick_up"\nmove = "apple_1"\nonto = "table_1"\n'
    )
    assert [(e.index, e.applied) for e in truth.events] == [(0, True)]
    assert summary["success"], summary["reason"]
    apple = truth.objects["apple_1"]
    assert "plate_1" in apple.touching and not apple.held
    assert len(summary["actions"]) <= 20


def test_the_apple_taken_away_ends_the_run_with_the_nowhere_failure(tmp_path: Path) -> None:
    """Someone takes the apple away just before the grasp: the robot searches the places where
    apples are kept or left, and fails saying where it was last seen and what it looked at."""
    summary, truth = _run(tmp_path, '[[events]]\nbefore = "pick_up"\nremove = "apple_1"\n')
    assert "apple_1" not in truth.objects
    assert not summary["success"]
    assert "is nowhere the robot looked: last seen" in summary["reason"], summary["reason"]
    assert len(summary["actions"]) <= 20


def test_the_plate_carried_to_another_table_is_found_and_the_apple_set_on_it(
    tmp_path: Path,
) -> None:
    """While the robot takes the apple from the drawer, someone carries the plate from table_2
    to table_1. The robot drives to where its map puts the plate, sees none, looks for one,
    and sets the apple on it where it stands now."""
    summary, truth = _run(
        tmp_path,
        '[[events]]\nbefore = "pick_up"\nmove = "plate_1"\nonto = "table_1"\n'
        "x_m = 0.62\ny_m = 0.25\n",
    )
    assert [(e.index, e.applied) for e in truth.events] == [(0, True)]
    assert summary["success"], summary["reason"]
    assert truth.moved_furniture_m["plate_1"][:2] == pytest.approx((0.62, 0.25))
    apple = truth.objects["apple_1"]
    assert "plate_1" in apple.touching and not apple.held
    assert len(summary["actions"]) <= 20
