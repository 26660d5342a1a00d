"""World core: kinematics against MuJoCo, rendering geometry, grasp-constraint rules."""

from __future__ import annotations

import math
import time
from pathlib import Path

import mujoco
import numpy as np
import pytest

from schemas.executor import GraspParams
from services.executor.actions import Executor
from simulator import arm
from simulator.errors import UnknownNameError
from simulator.world import World
from tests.helpers.executors import make_executor
from tests.helpers.scenes import cabinet_with_drawer


@pytest.mark.parametrize(
    ("point", "pitch"),
    [
        ((0.45, 0.05, 0.44), arm.PITCH_DOWN),
        ((0.62, -0.10, 0.30), arm.PITCH_FORWARD),
        ((0.35, 0.20, 0.60), 2.5),
        (arm.CARRY_POINT_BASE_M, arm.PITCH_DOWN),
    ],
)
def test_ik_matches_mujoco_forward_kinematics(
    scene1: Executor, point: tuple[float, float, float], pitch: float
) -> None:
    w = scene1.world
    sol = arm.solve(point, pitch)
    assert sol is not None
    for adr, q in zip(w.ids.arm_qpos, sol.q, strict=True):
        w.data.qpos[adr] = q
    mujoco.mj_kinematics(w.model, w.data)
    expected_world = np.array(point)
    bx, by, yaw = w.base_pose()
    c, s = math.cos(yaw), math.sin(yaw)
    expected_world = np.array(
        [bx + c * point[0] - s * point[1], by + s * point[0] + c * point[1], point[2]]
    )
    assert np.allclose(w.grasp_site_m(), expected_world, atol=1e-6)
    gripper_z = w.data.xmat[w.ids.gripper_body].reshape(3, 3)[:, 2]
    assert gripper_z[2] == pytest.approx(math.cos(pitch), abs=1e-6)


def test_ik_refuses_points_out_of_reach() -> None:
    assert arm.solve((1.5, 0.0, 0.4), arm.PITCH_DOWN) is None
    assert arm.solve((0.3, 0.0, 1.5), arm.PITCH_DOWN) is None


def test_render_projects_the_apple_where_it_is(scene1: Executor) -> None:
    w = scene1.world
    frame = w.render("robot_cam", 320, 240)
    assert frame.rgb.shape == (240, 320, 3) and frame.depth_m.shape == (240, 320)
    k = frame.intrinsics
    apple = np.append(w.object_position_m("apple_1"), 1.0)
    in_cam = np.linalg.inv(frame.world_T_camera) @ apple
    assert in_cam[2] > 0
    u = int(k.fx * in_cam[0] / in_cam[2] + k.cx)
    v = int(k.fy * in_cam[1] / in_cam[2] + k.cy)
    r, g, b = (int(x) for x in frame.rgb[v, u])
    assert r > 150 and g < 80 and b < 80, "the apple's pixel is red"
    # depth there is the distance to the apple's near surface along the optical axis
    assert frame.depth_m[v, u] == pytest.approx(in_cam[2] - 0.04, abs=0.02)
    overview = w.render("overview_cam", 160, 120, depth=False)
    assert overview.rgb.shape == (120, 160, 3)
    with pytest.raises(UnknownNameError, match="known: overview_cam, robot_cam"):
        w.render("wrist_cam")


def test_no_constraint_holds_an_object_friction_at_the_pads_does(scene1: Executor) -> None:
    w = scene1.world
    apple = w.ids.object_body["apple_1"]
    m = w.model
    welded = [e for e in range(m.neq) if apple in (int(m.eq_obj1id[e]), int(m.eq_obj2id[e]))]
    assert welded == [], "no equality constraint may touch an object"
    res = scene1.pick_up(tuple(float(v) for v in w.object_position_m("apple_1")))  # type: ignore[arg-type]
    assert res.success, res.reason
    assert w.held_eq() is None, "nothing but contacts holds the apple"
    # held for ten seconds at the default force, it does not creep out of the pads
    before = w.object_position_m("apple_1")[2] - w.grasp_site_m()[2]
    scene1.robot.wait(10.0)
    after = w.object_position_m("apple_1")[2] - w.grasp_site_m()[2]
    assert w.held_object() == "apple_1"
    assert abs(after - before) < 0.005


@pytest.mark.parametrize(("force_n", "held"), [(2.0, True), (0.3, False)])
def test_the_grip_force_decides_whether_the_apple_stays_in_the_hand(
    force_n: float, held: bool
) -> None:
    """0.15 kg between pads of friction 1.5 needs 0.15 * 9.81 / (2 * 1.5) = 0.49 N a pad."""
    ex = make_executor(1)
    try:
        w = ex.world
        pos = tuple(float(v) for v in w.object_position_m("apple_1"))
        res = ex.pick_up(pos, GraspParams(grasp_force_n=force_n))  # type: ignore[arg-type]
        assert res.success is held, res.reason
        if not held:
            assert res.code == "slipped"
            assert w.held_object() is None
    finally:
        ex.world.close()


def test_the_object_falls_when_the_gripper_opens(scene1: Executor) -> None:
    w = scene1.world
    res = scene1.pick_up(tuple(float(v) for v in w.object_position_m("apple_1")))  # type: ignore[arg-type]
    assert res.success, res.reason
    assert w.held_object() == "apple_1"
    scene1.robot.open_gripper()
    scene1.robot.wait(1.0)
    assert w.held_object() is None
    assert not w.gripper_holding()
    # it fell: no longer at the carry height
    assert w.object_position_m("apple_1")[2] < 0.45


def test_realtime_mode_follows_the_wall_clock(scene1: Executor) -> None:
    w = scene1.world
    w.set_realtime(True)
    t0 = time.monotonic()
    scene1.robot.wait(0.3)
    elapsed = time.monotonic() - t0
    w.set_realtime(False)
    assert elapsed >= 0.25, "real-time mode does not run ahead of the clock"
    t0 = time.monotonic()
    scene1.robot.wait(0.3)
    assert time.monotonic() - t0 < elapsed, "the default runs faster than real time"


def test_segmentation_labels_the_apple_and_furniture(scene1: Executor) -> None:
    labels, names = scene1.world.render_segmentation("robot_cam", 160, 120)
    assert labels.shape == (120, 160)
    seen = {names[i] for i in np.unique(labels)}
    assert {"apple_1", "table_1", "floor", "robot"} <= seen
    assert 10 < int((labels == names.index("apple_1")).sum()) < 2000


def test_an_object_in_a_drawer_the_scene_opens_starts_inside_it(tmp_path: Path) -> None:
    robot = """name = "drawer_open"
[robot]
x_m = 0.0
y_m = 0.0
"""
    in_drawer = """[[objects]]
id = "apple_1"
class = "Apple"
template = "apple"
parent = "drawer_1"
x_m = 0.03
y_m = -0.05
"""
    offsets = []
    for fraction in (0.0, 1.0):
        path = tmp_path / f"open_{fraction}.toml"
        path.write_text(robot + cabinet_with_drawer(1.2, 0.4, 150.0, fraction) + in_drawer)
        world = World(path, seed=0)
        world.step(int(1.0 / world.model.opt.timestep))  # a second: nothing falls anywhere
        apple = world.data.xpos[world.ids.object_body["apple_1"]]
        drawer = world.data.xpos[world.ids.articulations["drawer_1"].moving_body]
        offsets.append(apple - drawer)
        assert "drawer_1" in Executor(world).ground_truth().objects["apple_1"].touching
        world.close()
    # the apple lies where it lay in the closed drawer, relative to the drawer
    assert offsets[1] == pytest.approx(offsets[0], abs=0.005)
