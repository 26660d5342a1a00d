"""A grasp from above turns its fingers along a container's side when the object lies against
it (an apple someone left at a box's wall): closing across the wall, one fingertip lands on the
wall's top whichever way the touch shifts the grasp."""

from __future__ import annotations

import math

import pytest

from schemas.events import Event
from services.executor.actions import Executor, grasp_roll
from simulator.scene import scene_path
from simulator.world import World
from tests.helpers.executors import object_at

SETTLE_STEPS = 250  # 0.5 s of physics


def _apple_in_box_at(offset_y_m: float) -> Executor:
    """Scene 3's box opened and the apple moved into it, `offset_y_m` off its middle towards a
    side wall (world y: the box stands at yaw 180 deg), before the first drive."""
    box = World(scene_path(3), seed=0).composed.furniture["box_1"]
    events = [
        Event(before="navigate_to", open="box_1"),
        Event(
            before="navigate_to",
            move="apple_1",
            onto="box_1",
            x_m=box.x_m,
            y_m=box.y_m + offset_y_m,
        ),
    ]
    ex = Executor(World(scene_path(3), seed=0), events=events)
    assert ex.navigate_to("box_1").success
    ex.world.step(SETTLE_STEPS)
    return ex


def test_an_apple_against_a_box_wall_is_taken_with_the_fingers_along_the_wall() -> None:
    ex = _apple_in_box_at(0.075)  # as near the wall as an event puts it
    x, y, z = object_at(ex.world, "apple_1")
    box = ex.world.composed.furniture["box_1"]
    assert box.y_m + 0.123 - (y + 0.04) < 0.012, "the apple lies within 1.2 cm of the wall"
    res = ex.pick_up((x, y, z))
    assert res.success, f"{res.code}: {res.reason} {res.details}"
    assert abs(res.details["grasp_roll_rad"]) == pytest.approx(math.pi / 2, abs=0.3)
    assert ex.world.held_object() == "apple_1"


def test_across_the_wall_the_same_grasp_fails(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(grasp_roll, "TIP_ROOM_M", -1.0)  # never turn
    ex = _apple_in_box_at(0.075)
    res = ex.pick_up(object_at(ex.world, "apple_1"))
    assert not res.success and res.code == "nothing_grasped"


def test_an_apple_in_the_middle_of_the_box_keeps_the_usual_grasp() -> None:
    ex = _apple_in_box_at(0.0)
    res = ex.pick_up(object_at(ex.world, "apple_1"))
    assert res.success, f"{res.code}: {res.reason} {res.details}"
    assert res.details["grasp_roll_rad"] == 0.0
