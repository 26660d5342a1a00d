"""The executor senses as a robot does: frames through the scene's camera model with the pose the
robot believes its camera at, and actions planned in the frame its odometry believes in."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from services.executor.actions import Executor
from simulator import names
from simulator.scene import scene_path
from simulator.world import World


def scene1_with(tmp_path: Path, sensor_toml: str) -> Executor:
    text = scene_path(1).read_text() + "\n" + sensor_toml
    path = tmp_path / "scene1_sensor.toml"
    path.write_text(text)
    return Executor(World(path, seed=0))


def test_the_robot_camera_frame_is_noisy_and_posed_as_the_robot_believes(
    scene1: Executor,
) -> None:
    ex = scene1
    exact = ex.world.render(names.ROBOT_CAMERA)
    sensed = ex.sense(names.ROBOT_CAMERA)
    valid = (sensed.depth_m > 0) & (exact.depth_m > 0)
    assert 0.9 < valid.mean() < 1.0  # some dropouts, most pixels kept
    diff = (sensed.depth_m - exact.depth_m)[valid]
    assert 0.001 < float(np.std(diff)) < 0.05
    assert not np.array_equal(sensed.rgb, exact.rgb)
    # at the start the base is localised exactly: only the mount's calibration error remains
    offset = np.linalg.inv(exact.world_T_camera) @ sensed.world_T_camera
    assert 0 < float(np.linalg.norm(offset[:3, 3])) < 0.01
    assert np.allclose(offset, ex.world.scene.sensor.pose.extrinsic_error())
    # the overview camera stands surveyed in the room: noisy images, its true pose
    overview = ex.sense(names.OVERVIEW_CAMERA)
    assert np.array_equal(
        overview.world_T_camera, ex.world.render(names.OVERVIEW_CAMERA).world_T_camera
    )


def test_a_scene_can_turn_the_camera_model_and_the_pose_error_off(tmp_path: Path) -> None:
    ex = scene1_with(tmp_path, "[sensor.camera]\nenabled = false\n[sensor.pose]\nenabled = false\n")
    try:
        exact = ex.world.render(names.ROBOT_CAMERA)
        sensed = ex.sense(names.ROBOT_CAMERA)
        assert np.array_equal(sensed.depth_m, exact.depth_m)
        assert np.array_equal(sensed.rgb, exact.rgb)
        assert np.array_equal(sensed.world_T_camera, exact.world_T_camera)
    finally:
        ex.world.close()


def test_navigation_arrives_in_truth_though_odometry_drifts_ten_times_as_much(
    tmp_path: Path,
) -> None:
    """With odometry ten times worse than the default, the drive to the plate drifts by
    centimetres; the localisation fixes on arrival and the correcting drives still put the base
    at its goal, and what the robot believes agrees with where it is."""
    ex = scene1_with(
        tmp_path,
        "[sensor.pose]\nodometry_xy_per_sqrt_m = 0.1\nodometry_yaw_per_sqrt_m_rad = 0.05\n",
    )
    try:
        result = ex.navigate_to("plate_1")
        assert result.success, result.reason
        goal = result.details["goal"]
        true_x, true_y, true_yaw = ex.world.base_pose()
        believed = ex.robot.base_pose()
        assert math.hypot(true_x - goal[0], true_y - goal[1]) < 0.04
        assert math.hypot(believed[0] - true_x, believed[1] - true_y) < 0.025
        assert abs(believed[2] - true_yaw) < math.radians(1.5)
    finally:
        ex.world.close()


def test_the_state_reports_the_believed_base_pose(scene1: Executor) -> None:
    ex = scene1
    assert ex.navigate_to("plate_1").success
    state = ex.snapshot()
    assert (state.base_x_m, state.base_y_m, state.base_yaw_rad) == ex.robot.base_pose()
    assert (state.base_x_m, state.base_y_m) != ex.world.base_pose()[:2]


def test_the_robot_camera_frame_carries_its_self_filter_mask(scene1: Executor) -> None:
    """The mask is the robot's own links, a pixel wider, and nothing of the world."""
    from services.executor.frames import camera_frame
    from services.perception.pipeline import decode_frame

    ex = scene1
    sensed = ex.sense(names.ROBOT_CAMERA)
    assert sensed.self_mask is not None
    labels, label_names = ex.world.render_segmentation(names.ROBOT_CAMERA)
    robot = labels == label_names.index("robot")
    assert robot.any()  # the arm and the base are in the mast camera's view
    assert sensed.self_mask[robot].all()
    grown = robot.copy()
    grown[1:] |= robot[:-1]
    grown[:-1] |= robot[1:]
    grown[:, 1:] |= robot[:, :-1]
    grown[:, :-1] |= robot[:, 1:]
    assert not (sensed.self_mask & ~grown).any()
    # on the wire: packed bits that decode to the same mask
    decoded = decode_frame(camera_frame(sensed))
    assert decoded.self_mask is not None
    assert np.array_equal(decoded.self_mask, sensed.self_mask)
    # the overview camera is the room's: no self-filter
    assert ex.sense(names.OVERVIEW_CAMERA).self_mask is None
