"""A world that changes under the robot, on PyRoboSim: the whole system with an events file, as
`artprof run --events` starts it, judged on the world's ground truth at the end."""

from __future__ import annotations

from pathlib import Path

import pytest

from artprof.system.runner import RunOptions
from services.pyrobosim.variants import variant
from tests.helpers.processes import run_and_read_back

pytestmark = [pytest.mark.integration]


def test_the_banana_moved_away_before_the_pick_is_found_where_it_went(tmp_path: Path) -> None:
    """The one banana lies on the kitchen table (the other is taken out of the world file); the
    robot sees it there; just before it grasps, someone carries it to the desk. The grasp closes
    on nothing, and the robot, told by nobody, searches again and brings the banana from the
    desk."""
    events = tmp_path / "events.toml"
    events.write_text(
        '[[events]]\nbefore = "pick_up"\nmove = "banana0"\nonto = "my_desk_desktop"\n'
    )
    options = RunOptions(
        world=str(variant("test_world.yaml", tmp_path, remove=(("banana", "counter0"),))),
        goals=["Banana on counter0_right"],
        extra_args={"executor": ["--events", str(events)]},
    )
    summary, truth = run_and_read_back(tmp_path, options)
    assert [(e.index, e.applied) for e in truth.events] == [(0, True)]
    assert truth.events[0].note.startswith("banana0 moved onto my_desk_desktop")
    assert summary["success"], summary["reason"]
    assert truth.objects["banana0"].touching == ["counter0_right"]
    done = [(a["class"], a["target"] or a["object"], a["result"]) for a in summary["actions"]]
    picks = [i for i, (cls, _, _) in enumerate(done) if cls == "PickingUpAnObject"]
    assert len(picks) == 2
    assert done[picks[0]][2].startswith("failed: no Banana within")  # closed on nothing
    assert ("LookingAt", "my_desk_desktop", "succeeded") in done[picks[0] : picks[1]]


def test_the_banana_taken_away_ends_the_run_saying_where_it_was_last_seen(tmp_path: Path) -> None:
    """Someone takes the one banana away just before the grasp: the robot searches every place
    where bananas are kept or left, and the run fails saying where the banana was last seen and
    every place looked at since."""
    events = tmp_path / "events.toml"
    events.write_text('[[events]]\nbefore = "pick_up"\nremove = "banana0"\n')
    options = RunOptions(
        world=str(variant("test_world.yaml", tmp_path, remove=(("banana", "counter0"),))),
        goals=["Banana on counter0_right"],
        extra_args={"executor": ["--events", str(events)]},
    )
    summary, truth = run_and_read_back(tmp_path, options)
    assert "banana0" not in truth.objects
    assert not summary["success"]
    reason = summary["reason"]
    assert "is nowhere the robot looked: last seen on table0_tabletop" in reason, reason
    since = reason.split("looked at since: ")[1]
    for place in ("counter0_right", "counter0_left", "my_desk_desktop"):
        assert place in since, reason
    assert len(summary["actions"]) <= 20
