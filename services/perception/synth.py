"""Domain-randomised training and evaluation renders of the executor's MuJoCo world.

Each sample is a random scene composed with the executor's own templates (tables, plate, box with
lid, cabinet with drawer, the Table 4 objects and the milk bottle), seen from the robot's mast
camera with the robot placed near a random piece of furniture. Object colours (small hue jitter
around the class colour), furniture and floor colours (anything), lights, the camera pose and
static distractor primitives are randomised. Labels come from MuJoCo's segmentation rendering;
ground-truth position and size come from the geoms. Ground truth is for training and evaluation
only: the service never imports this module. This module renders (`SceneRenderer`, `generate`);
the random layouts are `synth_layout.py`'s, the labels `synth_labels.py`'s.
"""

from __future__ import annotations

import math
import random

import mujoco
import numpy as np

from schemas.executor import CAMERA_NAMES
from services.executor import arm, names
from services.executor.scene import Catalog, compose
from services.perception.synth_labels import Instance, Sample, ground_truth, instances
from services.perception.synth_layout import (
    distractors_xml,
    random_rgba,
    random_scene,
    training_catalog,
)

__all__ = ["Instance", "Sample", "SceneRenderer", "generate", "random_scene", "training_catalog"]

WIDTH_PX = 320
HEIGHT_PX = 240
ROBOT_CAMERA = CAMERA_NAMES[0]


# --------------------------------------------------------------------------- rendering


class SceneRenderer:
    """One composed random scene; renders many randomised robot-camera views of it."""

    def __init__(self, rng: random.Random, catalog: Catalog) -> None:
        self.rng = rng
        self.scene = random_scene(rng, catalog)
        composed = compose(self.scene, seed=None, catalog=catalog)
        xml = composed.xml.replace(
            "  </worldbody>", distractors_xml(rng, self.scene) + "\n  </worldbody>", 1
        )
        self.composed = composed
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.camera = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, ROBOT_CAMERA))
        self.cam_pos0 = m.cam_pos[self.camera].copy()
        self.cam_quat0 = m.cam_quat[self.camera].copy()
        self.rgba0 = m.geom_rgba.copy()
        self.entity_of_geom = self._entities()
        self.base_qpos = [
            int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)])
            for j in names.BASE_JOINTS
        ]
        self.arm_qpos = [
            int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)])
            for j in names.ARM_JOINTS
        ]
        for cid, frac in composed.open_fractions.items():
            jname = names.lid_hinge(cid) if cid.startswith("box") else names.drawer_slide(cid)
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, jname)
            lo, hi = m.jnt_range[jid]
            self.data.qpos[m.jnt_qposadr[jid]] = lo + frac * (hi - lo)
        self.renderer = mujoco.Renderer(m, HEIGHT_PX, WIDTH_PX)

    def close(self) -> None:
        self.renderer.close()

    def _entities(self) -> dict[int, tuple[str, str]]:
        """geom id -> (entity id, class) for every labelled entity."""
        m = self.model
        labelled = {
            **{k: p.spec.cls for k, p in self.composed.objects.items()},
            **{k: p.spec.cls for k, p in self.composed.furniture.items() if p.spec.cls != "Table"},
        }
        out: dict[int, tuple[str, str]] = {}
        for g in range(m.ngeom):
            body = int(m.geom_bodyid[g])
            while body > 0:
                name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, body) or ""
                if name.endswith("_lid"):
                    name = name[:-4]
                if name in labelled:
                    out[g] = (name, labelled[name])
                    break
                if name in self.composed.furniture:  # a table: not labelled
                    break
                body = int(m.body_parentid[body])
        return out

    def randomise(self) -> None:
        """New lights, colours, camera pose and robot pose; the layout stays."""
        rng, m = self.rng, self.model
        m.geom_rgba[:] = self.rgba0
        for g in range(m.ngeom):
            if g in self.entity_of_geom:
                label = self.entity_of_geom[g][1]
                if label in ("Cabinet", "Drawer", "Box"):
                    m.geom_rgba[g, :3] = np.clip(m.geom_rgba[g, :3] * rng.uniform(0.8, 1.2), 0, 1)
                continue
        for mat in range(m.nmat):
            m.mat_rgba[mat, :3] = random_rgba(rng)[:3] if rng.random() < 0.7 else (1, 1, 1)
        m.vis.headlight.ambient[:] = rng.uniform(0.2, 0.6)
        m.vis.headlight.diffuse[:] = rng.uniform(0.2, 0.7)
        for li in range(m.nlight):
            m.light_diffuse[li] = rng.uniform(0.2, 0.8)
            d = np.array([rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), -1.0])
            m.light_dir[li] = d / np.linalg.norm(d)
        # camera pose jitter around the mast camera
        m.cam_pos[self.camera] = self.cam_pos0 + np.array(
            [rng.uniform(-0.04, 0.04), rng.uniform(-0.04, 0.04), rng.uniform(-0.12, 0.1)]
        )
        jitter = np.zeros(4)
        axis = np.array(
            [rng.uniform(-0.14, 0.14), rng.uniform(-0.14, 0.14), rng.uniform(-0.05, 0.05)]
        )
        mujoco.mju_axisAngle2Quat(
            jitter, axis / (np.linalg.norm(axis) + 1e-9), np.linalg.norm(axis)
        )
        q = np.zeros(4)
        mujoco.mju_mulQuat(q, self.cam_quat0, jitter)
        m.cam_quat[self.camera] = q
        self._place_robot()

    def _place_robot(self) -> None:
        rng, d = self.rng, self.data
        targets = [p for p in self.composed.furniture.values() if p.spec.template != "drawer"]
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
        for adr, v in zip(self.base_qpos, (x, y, yaw), strict=True):
            d.qpos[adr] = v
        carry = arm.carry_q()
        spread = 0.15 if rng.random() < 0.7 else 0.8
        for i, adr in enumerate(self.arm_qpos):
            lo, hi = arm.JOINT_LIMITS_RAD[i]
            d.qpos[adr] = float(np.clip(carry[i] + rng.gauss(0.0, spread), lo, hi))
        mujoco.mj_forward(self.model, d)

    def render(self, with_depth: bool = True) -> Sample:
        """Render RGB (and depth) with labels from a segmentation pass."""
        r, m, d = self.renderer, self.model, self.data
        r.update_scene(d, camera=self.camera)
        rgb = np.array(r.render(), dtype=np.uint8)
        depth = np.zeros((HEIGHT_PX, WIDTH_PX), dtype=np.float32)
        if with_depth:
            r.enable_depth_rendering()
            r.update_scene(d, camera=self.camera)
            depth = np.array(r.render(), dtype=np.float32)
            r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        r.update_scene(d, camera=self.camera)
        seg = np.array(r.render())
        r.disable_segmentation_rendering()
        fovy = math.radians(float(m.cam_fovy[self.camera]))
        f = (HEIGHT_PX / 2) / math.tan(fovy / 2)
        rot = np.array(d.cam_xmat[self.camera]).reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
        pose = np.eye(4)
        pose[:3, :3] = rot
        pose[:3, 3] = d.cam_xpos[self.camera]
        sample = Sample(rgb, depth, (f, f, WIDTH_PX / 2, HEIGHT_PX / 2), pose)
        sample.instances = instances(self.model, self.data, self.entity_of_geom, seg)
        return sample

    def ground_truth(
        self, entity: str
    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Centre (world) and L x W x H of an entity's geoms, in its own yaw frame."""
        return ground_truth(self.model, self.data, self.entity_of_geom, entity)


def generate(
    seed: int, count: int, views_per_scene: int = 4, with_depth: bool = True
) -> list[Sample]:
    """`count` samples from seed `seed` (the same seed gives the same renders)."""
    rng = random.Random(seed)
    catalog = training_catalog()
    samples: list[Sample] = []
    while len(samples) < count:
        scene = SceneRenderer(rng, catalog)
        try:
            for _ in range(min(views_per_scene, count - len(samples))):
                scene.randomise()
                samples.append(scene.render(with_depth))
        finally:
            scene.close()
    return samples
