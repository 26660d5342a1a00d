"""Domain-randomised training and evaluation renders of the simulator's MuJoCo world.

Each sample is a random scene composed with the simulator's own templates (tables, plate, box
with lid, cabinet with drawer, the Table 4 objects and the milk bottle), seen from the robot's
mast camera with the robot placed near a random piece of furniture. Object colours (small hue
jitter around the class colour), furniture and floor colours (anything), lights, the camera pose
and static distractor primitives are randomised. Labels come from MuJoCo's segmentation
rendering; ground-truth position and size come from the geoms. Ground truth is for training and
evaluation only: the service never imports this module. This module draws the randomisation and
renders (`SceneRenderer`, `generate`); the simulator's `StillScene` writes it into the world; the
random layouts are `synth_layout.py`'s, the labels `synth_labels.py`'s.
"""

from __future__ import annotations

import math
import random

import msgspec
import numpy as np
import numpy.typing as npt

from services.perception.synth_labels import Instance, Sample, ground_truth, instances
from services.perception.synth_layout import (
    distractors_xml,
    random_rgba,
    random_scene,
    training_catalog,
)
from simulator import kinematics, names
from simulator.catalog import Catalog
from simulator.compose import compose
from simulator.sensor import PoseModel, SensorModel, se2
from simulator.still import StillScene

__all__ = ["Instance", "Sample", "SceneRenderer", "generate", "random_scene", "training_catalog"]

WIDTH_PX = 320
HEIGHT_PX = 240
ROBOT_CAMERA = names.ROBOT_CAMERA


# --------------------------------------------------------------------------- rendering


class SceneRenderer:
    """One composed random scene; renders many randomised robot-camera views of it."""

    def __init__(self, rng: random.Random, catalog: Catalog, robot_model: str = "youbot") -> None:
        """`robot_model`: whose camera looks, with its arms in view (the catalog's robots)."""
        self.rng = rng
        scene = random_scene(rng, catalog)
        if robot_model != scene.robot.model:
            robot = msgspec.structs.replace(scene.robot, model=robot_model)
            scene = msgspec.structs.replace(scene, robot=robot)
        self.scene = scene
        self.kinematics = kinematics.for_model(robot_model)
        extra = distractors_xml(rng, self.scene, catalog)
        composed = compose(self.scene, seed=None, catalog=catalog, extra_worldbody=extra)
        self.composed = composed
        self.still = StillScene(composed, ROBOT_CAMERA, WIDTH_PX, HEIGHT_PX)
        self.model, self.data = self.still.model, self.still.data
        self.entity_of_geom = self._entities()

    def close(self) -> None:
        self.still.close()

    def _entities(self) -> dict[int, tuple[str, str]]:
        """geom id -> (entity id, class) for every labelled entity (tables are not labelled)."""
        labelled = {
            **{k: p.spec.cls for k, p in self.composed.objects.items()},
            **{k: p.spec.cls for k, p in self.composed.furniture.items() if p.spec.cls != "Table"},
        }
        return {
            g: (e, labelled[e]) for g, e in self.still.entity_of_geom().items() if e in labelled
        }

    def randomise(self) -> None:
        """New lights, colours, camera pose and robot pose; the layout stays."""
        rng, still = self.rng, self.still
        still.restore_colours()
        for g in range(self.model.ngeom):
            if g in self.entity_of_geom:
                label = self.entity_of_geom[g][1]
                if label in ("Cabinet", "Drawer", "Box"):
                    still.scale_geom_rgb(g, rng.uniform(0.8, 1.2))
                continue
        for mat in range(still.material_count):
            still.set_material_rgb(mat, random_rgba(rng)[:3] if rng.random() < 0.7 else (1, 1, 1))
        still.set_headlight(rng.uniform(0.2, 0.6), rng.uniform(0.2, 0.7))
        for li in range(still.light_count):
            diffuse = rng.uniform(0.2, 0.8)
            still.set_light(li, diffuse, (rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), -1.0))
        # camera pose jitter around the mast camera
        shift = (rng.uniform(-0.04, 0.04), rng.uniform(-0.04, 0.04), rng.uniform(-0.12, 0.1))
        turn = (rng.uniform(-0.14, 0.14), rng.uniform(-0.14, 0.14), rng.uniform(-0.05, 0.05))
        still.offset_camera(shift, turn)
        self._place_robot()

    def _place_robot(self) -> None:
        rng = self.rng
        targets = [p for p in self.composed.furniture.values() if not p.template.is_drawer]
        targets += list(self.composed.objects.values())
        foot = [
            (p.x_m, p.y_m, math.hypot(p.half_size_m[0], p.half_size_m[1]))
            for p in self.composed.furniture.values()
        ]
        t = targets[0]
        x = y = 0.0
        for _ in range(60):
            t = rng.choice(targets)
            # approach along one of the target's own axes, as the robot parks at furniture
            side = rng.randrange(4)
            half = t.half_size_m[side % 2]
            a = t.yaw_rad + side * math.pi / 2 + rng.uniform(-0.4, 0.4)
            dist = half + rng.uniform(0.28, 0.8)
            x, y = t.x_m + dist * math.cos(a), t.y_m + dist * math.sin(a)
            if all(
                math.hypot(x - fx, y - fy) > 0.7 * fr + 0.3
                for fx, fy, fr in foot
                if (fx, fy) != (t.x_m, t.y_m)
            ):
                break
        # the camera sits right of the base centre: aim the base a little left of the target
        yaw = math.atan2(t.y_m - y, t.x_m - x) + rng.uniform(-0.35, 0.35)
        arms = self.kinematics.arms
        poses = [arms[0].carry_q()]
        if len(arms) > 1:  # a dual-arm robot's arms: either at rest or in its carry pose
            poses = [rng.choice([a.carry_q(), a.stow_q]) for a in arms]
        qs = []
        for kin, home in zip(arms, poses, strict=True):
            spread = 0.15 if rng.random() < 0.7 else 0.8
            qs.append(
                [
                    float(np.clip(q + rng.gauss(0.0, spread), lo, hi))
                    for q, (lo, hi) in zip(home, kin.joint_limits_rad, strict=True)
                ]
            )
        self.still.pose_robot((x, y, yaw), qs[0], qs[1:])

    def render(
        self,
        with_depth: bool = True,
        sensor: SensorModel | None = None,
        pose_model: PoseModel | None = None,
        noise: np.random.Generator | None = None,
    ) -> Sample:
        """Render RGB (and depth) with labels from a segmentation pass.

        With a `sensor`, the images are what that camera delivers (`simulator.sensor`); with a
        `pose_model`, the sample's camera pose is what the robot would believe
        (`believed_camera_pose`), while the labels and `true_world_T_camera` stay the truth.
        `noise` draws both (seeded by the caller)."""
        still = self.still.render(with_depth)
        k = self.still.intrinsics()
        pose = true_pose = self.still.world_T_camera()
        rgb, depth = still.rgb, still.depth_m
        rng = noise if noise is not None else np.random.default_rng()
        if sensor is not None:
            if with_depth:
                depth = sensor.apply_depth(depth, rgb, rng)
            rgb = sensor.apply_rgb(rgb, rng)
        if pose_model is not None and pose_model.enabled:
            pose = believed_camera_pose(pose, self.still.robot_base_pose, pose_model, rng)
        sample = Sample(rgb, depth, (k.fx, k.fy, k.cx, k.cy), pose, true_world_T_camera=true_pose)
        sample.instances = instances(self.model, self.data, self.entity_of_geom, still.segmentation)
        return sample

    def ground_truth(
        self, entity: str
    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Centre (world) and L x W x H of an entity's geoms, in its own yaw frame."""
        return ground_truth(self.model, self.data, self.entity_of_geom, entity)


def believed_camera_pose(
    world_T_camera: npt.NDArray[np.float64],
    base_pose: tuple[float, float, float],
    model: PoseModel,
    rng: np.random.Generator,
) -> npt.NDArray[np.float64]:
    """The camera pose a robot at `base_pose` would believe as it looks around at a stand-off
    pose: its last localisation fix's residual error and its mount's calibration error (the
    executor's `PoseEstimate`, where a fix follows every drive)."""
    exy = rng.normal(0.0, model.localisation_xy_m, 2)
    eyaw = float(rng.normal(0.0, model.localisation_yaw_rad))
    x, y, yaw = base_pose
    c, s = math.cos(yaw), math.sin(yaw)
    believed = se2(x + c * exy[0] - s * exy[1], y + s * exy[0] + c * exy[1], yaw + eyaw)
    out: npt.NDArray[np.float64] = (
        believed @ np.linalg.inv(se2(x, y, yaw)) @ world_T_camera @ model.extrinsic_error()
    )
    return out


def generate(
    seed: int,
    count: int,
    views_per_scene: int = 4,
    with_depth: bool = True,
    sensor: SensorModel | None = None,
    pose_model: PoseModel | None = None,
    robot_model: str = "youbot",
) -> list[Sample]:
    """`count` samples from seed `seed` (the same seed gives the same renders), seen through
    `sensor` and `pose_model` when given (see `SceneRenderer.render`), from `robot_model`'s
    camera."""
    rng = random.Random(seed)
    noise = np.random.default_rng([seed, 5501])
    catalog = training_catalog()
    samples: list[Sample] = []
    while len(samples) < count:
        scene = SceneRenderer(rng, catalog, robot_model)
        try:
            for _ in range(min(views_per_scene, count - len(samples))):
                scene.randomise()
                samples.append(scene.render(with_depth, sensor, pose_model, noise))
        finally:
            scene.close()
    return samples
