"""The camera model and the robot's pose estimate (`simulator/sensor.py`): depth noise that grows
with the square of distance, quantisation, dropouts, RGB noise, odometry drift, localisation
fixes and the mount's calibration error."""

from __future__ import annotations

import math
from pathlib import Path

import msgspec
import numpy as np
import pytest

from simulator.errors import SceneError
from simulator.scene import load_scene
from simulator.sensor import PoseEstimate, PoseModel, SensorModel

GREY = np.full((120, 160, 3), 128, dtype=np.uint8)


def flat(z_m: float) -> np.ndarray:
    return np.full((120, 160), z_m, dtype=np.float32)


@pytest.mark.parametrize("z_m", [0.5, 1.0, 2.0])
def test_depth_noise_grows_with_the_square_of_distance(z_m: float) -> None:
    model = SensorModel(random_dropout_p=0.0)
    rng = np.random.default_rng(1)
    samples = np.stack([model.apply_depth(flat(z_m), GREY, rng) for _ in range(20)])
    valid = samples[samples > 0]
    expected = model.depth_sigma_at_1m_m * z_m * z_m
    # quantisation adds a little (a 1 mm unit, a disparity step of 0.16 mm at 0.5 m, 2.6 mm at 2 m)
    assert float(np.std(valid)) == pytest.approx(expected, rel=0.2)
    assert abs(float(np.mean(valid)) - z_m) < 0.2 * expected + 0.002


def test_depth_is_quantised_to_the_stream_unit_and_the_disparity_step() -> None:
    model = SensorModel(depth_sigma_at_1m_m=0.0, random_dropout_p=0.0)
    out = model.apply_depth(
        np.linspace(1.0, 3.0, 160 * 120, dtype=np.float32).reshape(120, 160),
        GREY,
        np.random.default_rng(0),
    )
    mm = out / 0.001
    assert np.allclose(mm, np.rint(mm), atol=1e-3)
    # at 3 m one disparity step is z^2 * 0.08 / (385 * 0.05) = 3.7 cm: few distinct depths
    far = out[-1]
    assert len(np.unique(far)) <= 3


def test_dropouts_at_edges_on_dark_and_shiny_surfaces_and_out_of_range() -> None:
    model = SensorModel(
        random_dropout_p=0.0, edge_dropout_p=1.0, dark_dropout_p=1.0, bright_dropout_p=1.0
    )
    depth = flat(1.0)
    depth[:, 80:] = 1.5  # a step: an edge down the middle
    depth[:10, :] = 0.1  # closer than the minimum range
    rgb = GREY.copy()
    rgb[100:, :40] = 0  # dark
    rgb[100:, 120:] = 255  # a specular highlight
    out = model.apply_depth(depth, rgb, np.random.default_rng(0))
    assert (out[:10] == 0).all()
    assert (out[20:90, 79:81] == 0).all()
    assert (out[100:, :40] == 0).all()
    assert (out[100:, 120:] == 0).all()
    assert (out[20:90, 10:70] > 0).all()


def test_a_disabled_model_renders_exact() -> None:
    model = SensorModel(enabled=False)
    rng = np.random.default_rng(0)
    depth = flat(1.234)
    assert model.apply_depth(depth, GREY, rng) is depth
    assert model.apply_rgb(GREY, rng) is GREY


def test_rgb_gets_noise_and_an_exposure_per_frame() -> None:
    model = SensorModel()
    rng = np.random.default_rng(3)
    frames = [model.apply_rgb(GREY, rng).astype(np.float64) for _ in range(8)]
    assert all(float(np.std(f - f.mean())) == pytest.approx(2.0, rel=0.2) for f in frames)
    means = [f.mean() for f in frames]
    assert float(np.std(means)) > 3.0  # exposure: ~8 % of 128 between frames


def drive(
    est: PoseEstimate, start: tuple[float, float, float], length_m: float, steps: int
) -> None:
    x, y, yaw = start
    for i in range(1, steps + 1):
        d = length_m * i / steps
        est.update((x + d * math.cos(yaw), y + d * math.sin(yaw), yaw))


def test_odometry_drifts_as_a_random_walk_in_the_distance_driven() -> None:
    model = PoseModel()
    errors = []
    for seed in range(200):
        est = PoseEstimate(model, seed)
        est.reset((0.0, 0.0, 0.0), seed)
        drive(est, (0.0, 0.0, 0.0), 4.0, 400)
        x, y, _ = est.base_pose()
        errors.append((x - 4.0, y))
    e = np.array(errors)
    # after 4 m: sqrt(4) * 1 cm from the position random walk, plus the heading's share sideways
    assert float(np.std(e[:, 0])) == pytest.approx(0.02, rel=0.3)
    assert float(np.std(e[:, 1])) > float(np.std(e[:, 0]))
    assert abs(float(np.mean(e[:, 0]))) < 0.01


def test_standing_still_does_not_drift_and_a_fix_bounds_the_error() -> None:
    est = PoseEstimate(PoseModel(), 1)
    est.reset((1.0, 2.0, 0.5), 1)
    for _ in range(100):
        est.update((1.0, 2.0, 0.5))
    assert est.base_pose() == (1.0, 2.0, 0.5)
    drive(est, (1.0, 2.0, 0.5), 6.0, 300)
    truth = (1.0 + 6.0 * math.cos(0.5), 2.0 + 6.0 * math.sin(0.5), 0.5)
    est.localise(truth)
    x, y, yaw = est.base_pose()
    assert math.hypot(x - truth[0], y - truth[1]) < 5 * PoseModel().localisation_xy_m
    assert abs(yaw - 0.5) < 5 * PoseModel().localisation_yaw_rad


def test_believed_and_true_frames_convert_both_ways_and_keep_the_yaw_continuous() -> None:
    est = PoseEstimate(PoseModel(odometry_yaw_per_sqrt_rad_rad=0.05), 2)
    est.reset((0.0, 0.0, 3.0), 2)
    for k in range(1, 50):
        est.update((0.01 * k, 0.0, 3.0 + 0.02 * k))  # turn past pi
    believed = est.base_pose()
    assert believed[2] > math.pi  # never wrapped
    pose = (0.3, -0.2, 3.4)
    back = est.to_believed(est.to_true(pose))
    assert back == pytest.approx(pose, abs=1e-9)
    assert est.to_true(believed) == pytest.approx((0.49, 0.0, 3.98), abs=1e-9)
    p = est.point_to_believed((0.49, 0.0, 0.4))
    assert p[:2] == pytest.approx(believed[:2], abs=1e-9)
    assert p[2] == pytest.approx(0.4)


def test_a_disabled_pose_model_knows_the_truth() -> None:
    model = PoseModel(enabled=False)
    est = PoseEstimate(model, 0)
    est.reset((0.0, 0.0, 0.0), 0)
    drive(est, (0.0, 0.0, 0.0), 5.0, 100)
    assert est.base_pose() == pytest.approx((5.0, 0.0, 0.0), abs=1e-12)
    est.localise((5.0, 0.0, 0.0))
    assert est.base_pose() == (5.0, 0.0, 0.0)
    assert (model.extrinsic_error() == np.eye(4)).all()


def test_the_mount_calibration_error_is_small_and_belongs_to_the_robot() -> None:
    a, b = PoseModel().extrinsic_error(), PoseModel().extrinsic_error()
    assert (a == b).all()
    assert not (a == PoseModel(calibration_seed=8).extrinsic_error()).all()
    assert 0 < float(np.linalg.norm(a[:3, 3])) < 0.01
    angle = math.acos(min(1.0, (float(np.trace(a[:3, :3])) - 1) / 2))
    assert 0 < angle < math.radians(1.0)


def test_a_scene_file_sets_the_sensor_and_rejects_unknown_fields(tmp_path: Path) -> None:
    path = tmp_path / "s.toml"
    path.write_text(
        'name = "s"\n[sensor.camera]\nenabled = false\n'
        "[sensor.pose]\nodometry_xy_per_sqrt_m = 0.0\n"
    )
    scene = load_scene(path)
    assert scene.sensor.camera.enabled is False
    assert scene.sensor.pose.odometry_xy_per_sqrt_m == 0.0
    assert scene.sensor.pose.enabled is True
    assert msgspec.to_builtins(load_scene(tmp_path / "s.toml").sensor.camera)["enabled"] is False
    path.write_text('name = "s"\n[sensor.camera]\nnoise = 1\n')
    with pytest.raises(SceneError, match="noise"):
        load_scene(path)
