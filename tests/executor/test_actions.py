"""The primitive actions through physics, checked against the simulator's ground truth.

Pick-up gets the apple's position from the simulator as a stand-in for perception's estimate;
everything else the actions decide from the world and the map.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from schemas.executor import ActionResult, GraspParams
from services.executor.actions import Executor
from services.executor.errors import BusyError, ExecutorError
from simulator.errors import UnknownNameError
from simulator.world import World
from tests.helpers.executors import make_executor, object_at

PLATE_RADIUS_M = 0.11


def apple_at(w: World) -> tuple[float, float, float]:
    """Stand-in for perception: the apple's centre from the simulator."""
    return object_at(w, "apple_1")


def assert_ok(result: ActionResult) -> None:
    assert result.success, f"{result.action}: {result.code}: {result.reason} {result.details}"


def touching(w: World, obj: str) -> set[str]:
    return {
        e for e in (w.entity_of_body(b) for b in w.contacts_of_body(w.ids.object_body[obj])) if e
    }


def assert_held_and_lifted(ex: Executor, rest_z: float) -> None:
    w = ex.world
    assert w.held_object() == "apple_1"
    left, right = ex.robot.touching(w.geoms_of_body(w.ids.object_body["apple_1"]))
    assert left and right, "both fingers touch the apple"
    assert w.object_position_m("apple_1")[2] > rest_z + 0.03


def assert_on_plate(ex: Executor) -> None:
    w = ex.world
    plate = w.composed.furniture["plate_1"]
    pos = w.object_position_m("apple_1")
    assert w.held_object() is None and not w.gripper_holding()
    assert "plate_1" in touching(w, "apple_1")
    assert math.hypot(pos[0] - plate.x_m, pos[1] - plate.y_m) < PLATE_RADIUS_M
    assert pos[2] == pytest.approx(plate.support_z_m + 0.04, abs=0.01)
    assert w.object_speed_m_s("apple_1") < 0.02


def assert_apple_visible(w: World) -> None:
    """The robot camera sees the apple: its centre projects onto a red pixel whose depth is the
    apple's near surface."""
    frame = w.render("robot_cam", 320, 240)
    k = frame.intrinsics
    in_cam = np.linalg.inv(frame.world_T_camera) @ np.append(w.object_position_m("apple_1"), 1.0)
    u = int(k.fx * in_cam[0] / in_cam[2] + k.cx)
    v = int(k.fy * in_cam[1] / in_cam[2] + k.cy)
    assert 0 <= u < k.width and 0 <= v < k.height, "the apple is in the image"
    r, g, b = (int(c) for c in frame.rgb[v, u])
    assert r > 150 and g < 80 and b < 80, f"the apple's pixel is red, got {(r, g, b)}"
    assert frame.depth_m[v, u] == pytest.approx(in_cam[2] - 0.04, abs=0.02)


def test_scene1_pick_navigate_put(scene1: Executor) -> None:
    w = scene1.world
    rest_z = apple_at(w)[2]
    assert "table_1" in touching(w, "apple_1")
    assert_apple_visible(w)
    pick = scene1.pick_up(apple_at(w))
    assert_ok(pick)
    assert pick.sim_time_s > 1.0 and pick.details["object"] == "apple_1"
    assert_held_and_lifted(scene1, rest_z)

    # plate out of reach: the put-down fails, says why, and moves nothing
    base0, apple0 = w.base_pose(), apple_at(w)
    far = scene1.put_down("plate_1")
    assert not far.success and far.code == "not_reachable"
    assert "reach" in far.reason
    assert np.allclose(w.base_pose(), base0, atol=1e-3)
    assert np.allclose(apple_at(w), apple0, atol=1e-3)
    assert w.held_object() == "apple_1"

    nav = scene1.navigate_to("plate_1")
    assert_ok(nav)
    goal = nav.details["goal"]
    assert math.hypot(w.base_pose()[0] - goal[0], w.base_pose()[1] - goal[1]) < 0.03
    assert w.held_object() == "apple_1", "carried while driving"
    assert_ok(scene1.put_down("plate_1"))
    assert_on_plate(scene1)


def test_scene2_first_grasp_slips_second_succeeds() -> None:
    ex = make_executor(2)
    w = ex.world
    rest_z = apple_at(w)[2]
    first = ex.pick_up(apple_at(w))
    assert not first.success and first.code == "slipped"
    assert first.details["injected"] is True
    ex.robot.wait(0.5)
    assert w.held_object() is None
    assert "table_1" in touching(w, "apple_1"), "the apple fell back on the table"
    assert apple_at(w)[2] == pytest.approx(rest_z, abs=0.005)
    second = ex.pick_up(apple_at(w))
    assert_ok(second)
    assert_held_and_lifted(ex, rest_z)


def test_scene3_open_box_then_take_the_apple() -> None:
    ex = make_executor(3, seed=2)
    w = ex.world
    # from the start the box is out of reach: opening fails honestly and moves nothing
    early = ex.open_box("box_1")
    assert not early.success and early.code == "not_reachable"
    assert w.articulation_fraction("box_1") < 0.01
    assert_ok(ex.navigate_to("box_1"))
    opened = ex.open_box("box_1")
    assert_ok(opened)
    assert_apple_visible(w)
    art = w.ids.articulations["box_1"]
    hinge = float(w.data.qpos[art.qpos_adr])
    assert hinge >= art.range_min + 0.9 * (art.range_max - art.range_min)
    assert w.held_eq() is None, "the gripper let go of the lid"
    rest_z = apple_at(w)[2]
    assert "box_1" in touching(w, "apple_1")
    assert_ok(ex.pick_up(apple_at(w)))
    assert_held_and_lifted(ex, rest_z)
    assert_ok(ex.navigate_to("plate_1"))
    assert_ok(ex.put_down("plate_1"))
    assert_on_plate(ex)


def test_scene4_box_then_drawer_then_apple() -> None:
    ex = make_executor(4, seed=1)
    w = ex.world
    assert_ok(ex.navigate_to("box_1"))
    assert_ok(ex.open_box("box_1"))
    assert "drawer_1" in touching(w, "apple_1"), "the box was empty; the apple is in the drawer"
    assert_ok(ex.navigate_to("drawer_1"))
    assert_ok(ex.open("drawer_1"))  # the backend-neutral open: a drawer is pulled out
    art = w.ids.articulations["drawer_1"]
    slide = float(w.data.qpos[art.qpos_adr])
    assert slide >= art.range_min + 0.9 * (art.range_max - art.range_min)
    assert "drawer_1" in touching(w, "apple_1"), "the apple rode out with the drawer"
    assert_apple_visible(w)
    rest_z = apple_at(w)[2]
    assert_ok(ex.pick_up(apple_at(w)))
    assert_held_and_lifted(ex, rest_z)
    assert_ok(ex.navigate_to("plate_1"))
    assert_ok(ex.put_down("plate_1"))
    assert_on_plate(ex)


def test_closing_retraces_the_opening_of_a_lid_and_a_drawer() -> None:
    """The lid comes back down onto the rim and the drawer goes in along its slide, both by the
    arm through the handle's constraint, which lets go; closing what is closed moves nothing;
    closing needs a free hand and the robot in front of the container."""
    ex = make_executor(4, seed=1)
    w = ex.world
    far = ex.close("drawer_1")
    assert far.success and w.articulation_fraction("drawer_1") < 0.01, "already closed"
    for cid in ("box_1", "drawer_1"):
        assert_ok(ex.navigate_to(cid))
        assert_ok(ex.open(cid))
        assert w.articulation_fraction(cid) > 0.9
        shut = ex.close(cid)
        assert_ok(shut)
        assert w.articulation_fraction(cid) < 0.05
        assert shut.details["fraction_before"] > 0.9
        assert w.held_eq() is None, "the gripper let go of the handle"
    assert "drawer_1" in touching(w, "apple_1"), "the apple rode back in with the drawer"
    assert_ok(ex.open("drawer_1"))
    assert_ok(ex.pick_up(apple_at(w)))
    full = ex.close("drawer_1")
    assert not full.success and full.code == "hands_full"
    assert_ok(ex.navigate_to("box_1"))
    assert not ex.close("drawer_1").success
    assert w.articulation_fraction("drawer_1") > 0.9, "a refused close moves nothing"


@pytest.mark.parametrize("error_m", [(0.015, 0.02, 0.02), (-0.015, -0.02, -0.015)])
def test_pick_up_tolerates_perception_error_on_the_table(
    scene1: Executor, error_m: tuple[float, float, float]
) -> None:
    x, y, z = apple_at(scene1.world)
    res = scene1.pick_up((x + error_m[0], y + error_m[1], z + error_m[2]))
    assert_ok(res)
    assert scene1.world.held_object() == "apple_1"


def test_pick_up_corrects_by_touch_when_a_fingertip_lands_on_the_apple() -> None:
    ex = make_executor(3)
    assert_ok(ex.navigate_to("box_1"))
    assert_ok(ex.open_box("box_1"))
    x, y, z = apple_at(ex.world)
    # 4.5 cm off along the fingers' closing axis (world y here): one fingertip lands on the apple
    res = ex.pick_up((x - 0.016, y + 0.045, z + 0.03), GraspParams(opening_m=0.12))
    assert_ok(res)
    assert res.details["corrections_m"], "the grasp point was shifted by touch"
    assert ex.world.held_object() == "apple_1"


def test_pick_up_where_nothing_is(scene1: Executor) -> None:
    x, y, z = apple_at(scene1.world)
    res = scene1.pick_up((x, y - 0.2, z))
    assert not res.success and res.code == "nothing_grasped"
    assert scene1.world.held_object() is None


def test_pick_up_out_of_reach(scene1: Executor) -> None:
    res = scene1.pick_up((0.3, 2.2, 0.43))
    assert not res.success and res.code == "not_reachable"


def test_put_down_needs_something_held(scene1: Executor) -> None:
    res = scene1.put_down("table_1")
    assert not res.success and res.code == "not_holding"


def test_injected_fault_fails_the_next_call_once(scene1: Executor) -> None:
    scene1.inject_fault("pick_up", "test says so")
    first = scene1.pick_up(apple_at(scene1.world))
    assert not first.success and first.code == "injected" and "test says so" in first.reason
    assert scene1.world.held_object() is None
    assert_ok(scene1.pick_up(apple_at(scene1.world)))
    scene1.inject_fault("any")
    assert scene1.navigate_to("table_2").code == "injected"
    with pytest.raises(UnknownNameError, match=r"known: .*navigate_to"):
        scene1.inject_fault("fly")


def test_unknown_ids_list_the_known_ones(scene1: Executor) -> None:
    with pytest.raises(UnknownNameError, match=r"known: box_1$"):
        scene1.open_box("box_7")
    with pytest.raises(UnknownNameError, match=r"known: drawer_1$"):
        scene1.open_drawer("box_1")
    with pytest.raises(UnknownNameError, match=r"known: box_1, drawer_1$"):
        scene1.open("plate_1")
    with pytest.raises(UnknownNameError, match="plate_1"):
        scene1.navigate_to("plate_9")
    with pytest.raises(ExecutorError, match="exactly one"):
        scene1.navigate_to()


def test_a_second_action_while_one_runs_is_refused(scene1: Executor) -> None:
    refused: list[str] = []

    def meddle() -> None:
        if not refused:
            try:
                scene1.open_box("box_1")
            except BusyError as exc:
                refused.append(str(exc))

    scene1.robot.on_tick.append(meddle)
    res = scene1.navigate_to("table_2")
    scene1.robot.on_tick.clear()
    assert_ok(res)
    assert refused and "navigate_to is running" in refused[0]
    assert not scene1.busy


def test_navigate_fails_honestly_when_no_pose_exists(scene1: Executor) -> None:
    res = scene1.navigate_to(position_m=(20.0, 20.0, 0.0))
    assert not res.success and res.code == "no_path"
    assert np.allclose(
        scene1.world.base_pose()[:2], scene1.world.composed.robot_start[:2], atol=0.02
    )


def test_snapshot_and_semantic_map(scene1: Executor) -> None:
    snap = scene1.snapshot()
    assert snap.scene == "scene1" and not snap.gripper_holding and not snap.busy
    assert set(snap.articulations) == {"box_1", "drawer_1"}
    smap = scene1.semantic_map()
    by_id = {e.id: e for e in smap.entities}
    assert set(by_id) == {"table_1", "table_2", "plate_1", "box_1", "cabinet_1", "drawer_1"}
    assert "apple_1" not in by_id, "objects enter the knowledge base through perception only"
    assert by_id["plate_1"].on == "table_2" and by_id["drawer_1"].part_of == "cabinet_1"
    assert by_id["box_1"].state == "closed" and by_id["table_1"].state is None
    # the drawer's inside slides its catalog travel out of the cabinet's front (-x) when open
    drawer, yaw = scene1.world.composed.furniture["drawer_1"], by_id["cabinet_1"].yaw_rad
    dx, dy, dz = by_id["drawer_1"].open_offset_m
    out = -(dx * math.cos(yaw) + dy * math.sin(yaw))
    assert out == pytest.approx(drawer.template.travel_m, abs=1e-3)
    assert math.hypot(dx, dy) == pytest.approx(out, abs=1e-3) and dz == 0.0
    assert by_id["box_1"].open_offset_m == (0.0, 0.0, 0.0), "a lid moves nothing inside"


def test_reset_restores_the_scene(scene1: Executor) -> None:
    w = scene1.world
    start = apple_at(w)
    assert_ok(scene1.pick_up(start))
    scene1.reset()
    assert w.held_object() is None
    assert np.allclose(apple_at(w), start, atol=1e-4)
    scene1.reset(seed=9)
    assert not np.allclose(apple_at(w), start, atol=1e-3)


def test_put_down_plans_with_what_the_robot_knows_not_the_simulator(scene1: Executor) -> None:
    """The held object's height comes from the pick-up (perception's size, else the fingers'
    gap); nothing reads the object's true pose until the gripper has opened to check it."""
    w = scene1.world
    pick = scene1.pick_up(apple_at(w), object_size_m=(0.08, 0.08, 0.08))
    assert_ok(pick)
    assert pick.details["held_belief"] == {
        "centre_above_grasp_m": 0.0,
        "height_m": 0.08,
        "source": "perception",
        "pitch_rad": math.pi,
        "arms": 1,
        "hand_reach_m": 0.0,
    }
    assert_ok(scene1.navigate_to("plate_1"))
    true_position = w.object_position_m

    def only_after_release(object_id: str) -> np.ndarray:
        # the fingers' setpoints: 0 while they close on it, open once they let go
        opened = all(w.data.ctrl[a] > 0.0 for a in w.ids.finger_act)
        assert opened, "put_down read the object's true pose while planning"
        return true_position(object_id)

    w.object_position_m = only_after_release  # type: ignore[method-assign]
    assert_ok(scene1.put_down("plate_1"))
    w.object_position_m = true_position  # type: ignore[method-assign]
    assert scene1.held is None
    assert_on_plate(scene1)


def test_without_a_size_the_fingers_gap_is_the_held_objects_height(scene1: Executor) -> None:
    pick = scene1.pick_up(apple_at(scene1.world))
    assert_ok(pick)
    belief = pick.details["held_belief"]
    assert belief["source"] == "fingers"
    assert belief["height_m"] == pytest.approx(0.08, abs=0.01)  # the apple's 8 cm
