"""The RedBot-like dual-arm robot (`[robot] model = "redbot"`): both arms hold a ball between
them by friction alone, so the operator's force decides whether it stays; one-hand grasps work
as on the youBot, through the 6-joint arm's IK.

Positions come from the simulator as a stand-in for perception's estimate (as in
test_actions.py); sizes are what perception reports for these objects. The force is the
football operator's, read from the ontology."""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path

import pytest
import rdflib

from schemas.executor import GraspParams
from services.executor.actions import Executor
from tests.helpers.executors import executor_on_file, object_at

SCENE = "simulator/scenes/experiment1_redbot.toml"
BALL_SIZE_M = (0.2, 0.2, 0.2)
AP = rdflib.Namespace("http://artprof.org/ontology#")


def football_force_n() -> float:
    g = rdflib.Graph()
    g.parse(Path(__file__).resolve().parents[2] / "ontology" / "artprof.ttl")
    value = g.value(AP.pickingUpFootball, AP.graspForceN)
    assert value is not None
    return float(value)


@pytest.fixture
def redbot() -> Iterator[Executor]:
    yield from executor_on_file(SCENE)


at = object_at


def two_arm(force_n: float) -> GraspParams:
    return GraspParams(approach="side", arms=2, opening_m=0.12, grasp_force_n=force_n)


def test_the_redbot_has_two_arms_and_takes_a_two_arm_grasp(redbot: Executor) -> None:
    assert redbot.robot.arms == 2
    assert len(redbot.world.ids.arms) == 2


def test_a_watermelon_is_held_at_the_football_operators_force_and_drops_at_a_quarter_of_it(
    redbot: Executor,
) -> None:
    w = redbot.world
    force = football_force_n()
    melon = at(w, "watermelon_1")
    assert redbot.navigate_to(position_m=melon).success
    held = redbot.pick_up(melon, two_arm(force), BALL_SIZE_M, hold_s=2.0)
    assert held.success, held.reason
    assert held.details["arms"] == 2
    assert w.held_object() == "watermelon_1", "held between the two hands after 2 s"
    assert w.object_position_m("watermelon_1")[2] > melon[2] + 0.05
    assert w.held_eq() is None, "no constraint: friction alone"
    put = redbot.put_down(position_m=(melon[0], melon[1], 0.38))
    assert put.success, put.reason
    assert w.held_object() is None
    assert w.object_position_m("watermelon_1")[2] == pytest.approx(melon[2], abs=0.01)
    # a quarter of the force: 2 x 1.5 x 5 N = 15 N of friction against its 29 N
    redbot.reset(0)
    w = redbot.world
    melon = at(w, "watermelon_1")
    assert redbot.navigate_to(position_m=melon).success
    weak = redbot.pick_up(melon, two_arm(force / 4), BALL_SIZE_M, hold_s=2.0)
    assert not weak.success and weak.code == "slipped", weak.reason
    assert w.object_position_m("watermelon_1")[2] < melon[2] + 0.02


def test_the_light_football_is_held_at_the_same_quarter_force(redbot: Executor) -> None:
    """What decides is force against weight: 15 N of friction carries the 0.43 kg football."""
    w = redbot.world
    ball = at(w, "football_1")
    assert redbot.navigate_to(position_m=ball).success
    res = redbot.pick_up(ball, two_arm(football_force_n() / 4), BALL_SIZE_M, hold_s=1.0)
    assert res.success, res.reason
    assert w.held_object() == "football_1"


def test_hands_closing_where_nothing_is_grasp_nothing(redbot: Executor) -> None:
    w = redbot.world
    ball = at(w, "football_1")
    assert redbot.navigate_to(position_m=ball).success
    # 20 cm nearer the robot than the ball: bare table top
    bx, by, _ = redbot.robot.base_pose()
    d = math.hypot(bx - ball[0], by - ball[1])
    empty = (ball[0] + 0.2 * (bx - ball[0]) / d, ball[1] + 0.2 * (by - ball[1]) / d, ball[2])
    res = redbot.pick_up(empty, two_arm(20.0), BALL_SIZE_M)
    assert not res.success and res.code == "nothing_grasped", res.reason
    assert w.held_object() is None


def test_a_cup_is_taken_from_the_side_by_the_six_joint_arm_and_set_down_upright(
    redbot: Executor,
) -> None:
    w = redbot.world
    cup = at(w, "cup_1")
    assert redbot.navigate_to(position_m=cup).success
    res = redbot.pick_up(
        cup,
        GraspParams(approach="side", opening_m=0.12, grasp_force_n=15.0),
        (0.06, 0.06, 0.15),
        hold_s=2.0,
    )
    assert res.success, res.reason
    assert w.held_object() == "cup_1"
    put = redbot.put_down("table_1")
    assert put.success, put.reason
    z_axis = w.data.xmat[w.ids.object_body["cup_1"]].reshape(3, 3)[:, 2]
    assert math.degrees(math.acos(min(1.0, float(z_axis[2])))) < 5.0


def test_an_orange_pinch_cannot_hold_a_football_on_the_redbot_either(redbot: Executor) -> None:
    """One hand's pinch sized for an orange on a 20 cm ball: the pads close on its cap (seed 0:
    it slips out during the lift at the orange's 10 N) or on nothing; it is never lifted."""
    w = redbot.world
    ball = at(w, "football_1")
    assert redbot.navigate_to(position_m=ball).success
    pinch = GraspParams(approach="top", opening_m=0.10, grasp_force_n=10.0)
    res = redbot.pick_up(ball, pinch, BALL_SIZE_M)
    assert not res.success, res.reason
    assert res.code in ("nothing_grasped", "slipped"), res.code  # physics, not a refusal
    assert w.held_object() is None
    assert w.object_position_m("football_1")[2] < ball[2] + 0.02


def test_a_cup_is_set_down_straight_ahead_of_the_right_shoulder(redbot: Executor) -> None:
    """A level hand drawn back 15 cm from a point 0.30 m straight ahead of the right shoulder
    would fold the arm past its elbow's limit; it draws back less (bench/grasp found this at
    seed 118: the cup stayed in the hand, and every later object of the run failed)."""
    w = redbot.world
    cup = at(w, "cup_1")
    assert redbot.navigate_to(position_m=cup).success
    side = GraspParams(approach="side", opening_m=0.12, grasp_force_n=15.0)
    assert redbot.pick_up(cup, side, (0.06, 0.06, 0.15)).success
    bx, by, yaw = redbot.robot.base_pose()
    ax, ay = redbot.robot.kin.axis_base_m
    fx, fy = ax + 0.30, ay
    spot = (
        bx + fx * math.cos(yaw) - fy * math.sin(yaw),
        by + fx * math.sin(yaw) + fy * math.cos(yaw),
    )
    put = redbot.put_down(position_m=(spot[0], spot[1], 0.38))
    assert put.success, put.reason
    assert w.held_object() is None


def test_a_two_arm_hold_is_set_down_far_ahead_from_its_high_carry_pose(redbot: Executor) -> None:
    """From the carry pose (0.78 m up) the hands go straight to 10 cm above the spot: at the
    carry pose's height a spot 0.70 m ahead is out of reach (bench/grasp at seeds 200-219: 8
    watermelons stayed in the hands)."""
    w = redbot.world
    melon = at(w, "watermelon_1")
    assert redbot.navigate_to(position_m=melon).success
    assert redbot.pick_up(melon, two_arm(football_force_n()), BALL_SIZE_M).success
    bx, by, yaw = redbot.robot.base_pose()
    spot = (bx + 0.70 * math.cos(yaw), by + 0.70 * math.sin(yaw), 0.38)
    put = redbot.put_down(position_m=spot)
    assert put.success, put.reason
    assert w.held_object() is None
