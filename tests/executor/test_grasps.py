"""Grasp strategies through physics on the Table 4 scene: a level hand takes an upright cup from
the side and sets it down upright, a grasp asking for more arms than the robot has is refused
before anything moves, and a pinch sized for an orange cannot take a football.

Positions come from the simulator as a stand-in for perception's estimate (as in
test_actions.py); sizes are what perception reports for these objects."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest

from schemas.executor import GraspParams
from services.executor.actions import Executor
from simulator.world import World
from tests.helpers.executors import executor_on_file, object_at

TABLE4 = "simulator/scenes/table4.toml"
CUP = GraspParams(approach="side", opening_m=0.09, grasp_force_n=15.0)
ORANGE = GraspParams(approach="top", opening_m=0.10, grasp_force_n=10.0)


@pytest.fixture
def table4() -> Iterator[Executor]:
    yield from executor_on_file(TABLE4)


at = object_at


def tilt_deg(w: World, obj: str) -> float:
    """How far the object's axis leans from vertical."""
    z_axis = w.data.xmat[w.ids.object_body[obj]].reshape(3, 3)[:, 2]
    return math.degrees(math.acos(min(1.0, float(z_axis[2]))))


def test_a_cup_is_taken_from_the_side_held_upright_and_set_down_upright(table4: Executor) -> None:
    w = table4.world
    cup = at(w, "cup_1")
    assert table4.navigate_to(position_m=cup).success
    res = table4.pick_up(cup, CUP, (0.06, 0.06, 0.15))
    assert res.success, res.reason
    assert w.held_object() == "cup_1"
    assert res.details["held_belief"]["pitch_rad"] == pytest.approx(math.pi / 2)
    # the hand is level: the gripper's axis is horizontal, and the cup stands in it
    gripper_z = w.data.xmat[w.ids.gripper_body].reshape(3, 3)[:, 2]
    assert abs(float(gripper_z[2])) < 0.1
    assert tilt_deg(w, "cup_1") < 5.0
    table4.robot.wait(2.0)
    assert w.held_object() == "cup_1", "held two seconds by friction"
    put = table4.put_down("table_1")
    assert put.success, put.reason
    assert tilt_deg(w, "cup_1") < 5.0
    assert w.object_position_m("cup_1")[2] == pytest.approx(0.38 + 0.075, abs=0.01)


def test_a_grasp_with_more_arms_than_the_robot_has_is_refused_before_anything_moves(
    table4: Executor,
) -> None:
    w = table4.world
    base0 = w.base_pose()
    ball = at(w, "football_1")
    res = table4.pick_up(ball, GraspParams(approach="side", arms=2, opening_m=0.12))
    assert not res.success and res.code == "not_capable"
    assert "2 arms" in res.reason
    assert np.allclose(w.base_pose(), base0, atol=1e-3)
    assert w.gripper_opening_m() == pytest.approx(0.06, abs=0.005), "the gripper never opened"
    assert np.allclose(at(w, "football_1"), ball, atol=1e-3)


def test_an_orange_pinch_cannot_take_a_football(table4: Executor) -> None:
    w = table4.world
    ball = at(w, "football_1")
    assert table4.navigate_to(position_m=ball).success
    res = table4.pick_up(ball, ORANGE, (0.2, 0.2, 0.2))
    assert not res.success and res.code == "nothing_grasped"
    assert w.held_object() is None


def test_an_orange_pinch_cannot_take_the_water_bottle_from_above(table4: Executor) -> None:
    """Its top stands 10 cm above its middle, where a top pinch closes; the palm is 7 cm above
    the pads' middle: the hand cannot come down far enough."""
    w = table4.world
    bottle = at(w, "water_bottle_1")
    assert table4.navigate_to(position_m=bottle).success
    res = table4.pick_up(bottle, ORANGE, (0.06, 0.06, 0.2))
    assert not res.success and res.code == "nothing_grasped"
