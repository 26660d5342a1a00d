"""Events on the MuJoCo world: someone moves, takes, closes and opens things while the robot
works, applied the instant they trigger, physically consistent, listed only on the evaluation
key (the ground truth)."""

from __future__ import annotations

from pathlib import Path

import pytest

from schemas.events import Event, EventError
from services.executor.actions import Executor
from simulator.scene import scene_path
from simulator.world import World

SETTLE_STEPS = 250  # 0.5 s of physics


def executor(events: list[Event], scene: int = 4) -> Executor:
    return Executor(World(scene_path(scene), seed=0), events=events)


def test_events_naming_what_the_scene_lacks_are_refused_at_load_with_the_ids_it_has() -> None:
    with pytest.raises(EventError, match=r"remove = 'pear_1' is no object of scene.*apple_1"):
        executor([Event(before="pick_up", remove="pear_1")])
    with pytest.raises(EventError, match=r"onto = 'cabinet_1' is no table, plate, box or drawer"):
        executor([Event(before="pick_up", move="apple_1", onto="cabinet_1")])
    with pytest.raises(EventError, match=r"close = 'table_1' is no box or drawer.*box_1, drawer_1"):
        executor([Event(at_s=1.0, close="table_1")])


def test_a_moved_object_rests_on_its_new_support_and_a_drawer_carries_what_is_in_it() -> None:
    ex = executor(
        [
            Event(before="navigate_to", open="drawer_1"),
            Event(before="navigate_to", nth=2, move="apple_1", onto="table_1"),
            Event(before="navigate_to", nth=3, move="apple_1", onto="drawer_1"),
            Event(before="navigate_to", nth=4, close="drawer_1"),
        ]
    )
    truth = ex.ground_truth()
    assert truth.events == []
    assert ex.navigate_to("table_2").success  # the drawer is opened before this drive
    assert ex.ground_truth().articulations_rad_or_m["drawer_1"] == pytest.approx(0.28, abs=0.01)
    assert ex.navigate_to("box_1").success
    ex.world.step(SETTLE_STEPS)
    apple = ex.ground_truth().objects["apple_1"]
    table_top = ex.world.composed.furniture["table_1"].support_z_m
    assert apple.touching == ["table_1"]
    assert apple.position_m[2] == pytest.approx(table_top + 0.04, abs=0.01)
    assert ex.navigate_to("table_2").success  # the apple goes into the open drawer
    ex.world.step(SETTLE_STEPS)
    assert ex.ground_truth().objects["apple_1"].touching == ["drawer_1"]
    open_xy = ex.ground_truth().objects["apple_1"].position_m[:2]
    assert ex.navigate_to("box_1").success  # the drawer is pushed in, the apple with it
    ex.world.step(SETTLE_STEPS)
    truth = ex.ground_truth()
    assert truth.articulations_rad_or_m["drawer_1"] == pytest.approx(0.0, abs=0.005)
    assert truth.objects["apple_1"].touching == ["drawer_1"]
    moved = [
        abs(a - b) for a, b in zip(truth.objects["apple_1"].position_m[:2], open_xy, strict=True)
    ]
    assert max(moved) == pytest.approx(0.28, abs=0.02)
    assert [(e.index, e.applied) for e in truth.events] == [
        (0, True),
        (1, True),
        (2, True),
        (3, True),
    ]
    assert truth.events[1].event == "before the 2nd navigate_to: move apple_1 onto table_1"


def test_a_timed_removal_happens_while_the_robot_drives_and_the_object_leaves_the_world() -> None:
    ex = executor([Event(at_s=2.0, remove="apple_1"), Event(at_s=1.0, close="box_1")], scene=3)
    assert "apple_1" in ex.ground_truth().objects
    assert ex.navigate_to("table_2").success
    truth = ex.ground_truth()
    assert "apple_1" not in truth.objects
    (closed, removed) = truth.events
    assert (closed.index, removed.index) == (1, 0)
    assert removed.stamp_s == pytest.approx(2.0, abs=0.06)
    assert removed.note == "apple_1 taken away"
    ex.reset()  # a reset brings it back, and the events are due again
    assert "apple_1" in ex.ground_truth().objects and ex.ground_truth().events == []


def test_a_scene_file_may_hold_its_own_events(tmp_path: Path) -> None:
    scene = tmp_path / "scene4_events.toml"
    scene.write_text(
        scene_path(4).read_text() + '\n[[events]]\nbefore = "open"\nremove = "apple_1"\n'
    )
    ex = Executor(World(scene, seed=0))
    assert [e.describe() for e in ex.events.events] == ["before the 1st open: remove apple_1"]
    bad = tmp_path / "bad.toml"
    bad.write_text(scene_path(4).read_text() + '\n[[events]]\nbefore = "open"\nremvoe = "x"\n')
    with pytest.raises(EventError, match=r"scene4: \[\[events\]\].*remvoe"):
        Executor(World(bad, seed=0))


def test_a_moved_plate_stands_on_its_new_table_with_what_lay_on_it() -> None:
    ex = executor(
        [
            Event(before="navigate_to", move="apple_1", onto="plate_1"),
            Event(before="navigate_to", nth=2, move="plate_1", onto="table_1", x_m=0.62, y_m=0.2),
        ]
    )
    assert ex.navigate_to("table_2").success  # the apple is put on the plate first
    ex.world.step(SETTLE_STEPS)
    assert ex.ground_truth().objects["apple_1"].touching == ["plate_1"]
    assert ex.navigate_to("table_1").success  # then the plate is carried, apple and all
    ex.world.step(SETTLE_STEPS)
    truth = ex.ground_truth()
    table_top = ex.world.composed.furniture["table_1"].support_z_m
    assert truth.moved_furniture_m == {"plate_1": pytest.approx((0.62, 0.2, table_top))}
    apple = truth.objects["apple_1"]
    assert apple.touching == ["plate_1"]
    assert apple.position_m[:2] == pytest.approx((0.62, 0.2), abs=0.12)
    # the executor's map is what it was told before the run: the plate's scene pose
    assert ex.world.composed.furniture["plate_1"].x_m == pytest.approx(0.3, abs=0.05)
    assert truth.events[1].note == "plate_1 moved onto table_1 at (0.62, 0.20)"


def test_a_plate_is_moved_only_onto_a_table() -> None:
    with pytest.raises(EventError, match=r"a dish moves onto a table, not 'box_1'"):
        executor([Event(before="pick_up", move="plate_1", onto="box_1")])
    with pytest.raises(EventError, match=r"remove = 'plate_1' is no object"):
        executor([Event(before="pick_up", remove="plate_1")])
