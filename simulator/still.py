"""Still scenes: a composed scene loaded into MuJoCo, posed by hand and never stepped, rendered
from one camera (RGB, depth and segmentation in three passes). Perception's training renders
are made of these.

The caller decides every pose, opening, colour and light; this module is what writes them into
the model and its data: the lids' and drawers' openings (as the scene opens them at load, or
`set_open_fraction`), the camera's offset from its mount (`offset_camera`), the robot's base and
arm joints (`pose_robot`), geom and material colours and the lights. It reads the scene entity
of every geom for labels (`entity_of_geom`).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import mujoco
import numpy as np
import numpy.typing as npt

from core.frames import Intrinsics
from simulator.camera import Cameras
from simulator.compose import ComposedScene
from simulator.errors import UnknownNameError
from simulator.ids import entity_of_body, resolve_ids

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Still:
    """One render of a still scene."""

    rgb: npt.NDArray[np.uint8]
    """H x W x 3."""
    depth_m: npt.NDArray[np.float32]
    """H x W, metres along the optical axis (zeros when rendered without depth)."""
    segmentation: npt.NDArray[np.int32]
    """H x W x 2: MuJoCo's object id and object type of every pixel."""


class StillScene:
    """A composed scene, posed by hand, seen by one camera at one image size."""

    def __init__(self, composed: ComposedScene, camera: str, width: int, height: int) -> None:
        self.composed = composed
        self.model = mujoco.MjModel.from_xml_string(composed.xml)
        self.data = mujoco.MjData(self.model)
        self.ids = resolve_ids(self.model, composed)
        self.width, self.height = width, height
        self._cameras = Cameras(self.model, self.data, self.ids.cameras, self._entity_of_body)
        self.camera_name = camera
        self.camera = self._cameras.camera_id(camera)
        self._mount_pos = self.model.cam_pos[self.camera].copy()
        self._mount_quat = self.model.cam_quat[self.camera].copy()
        self._rgba0 = self.model.geom_rgba.copy()
        for cid, fraction in composed.open_fractions.items():
            self.set_open_fraction(cid, fraction)
        self._renderer = mujoco.Renderer(self.model, height, width)

    def close(self) -> None:
        self._renderer.close()

    # ----------------------------------------------------------------- reading

    def _entity_of_body(self, body: int) -> str | None:
        return entity_of_body(self.model, self.composed, body)

    def entity_of_geom(self) -> dict[int, str]:
        """geom id -> the scene entity it belongs to, for every geom of an entity."""
        out: dict[int, str] = {}
        for g in range(self.model.ngeom):
            entity = self._entity_of_body(int(self.model.geom_bodyid[g]))
            if entity is not None:
                out[g] = entity
        return out

    def intrinsics(self) -> Intrinsics:
        return self._cameras.intrinsics(self.camera_name, self.width, self.height)

    def world_T_camera(self) -> FloatArray:  # noqa: N802
        """Pose of the camera's OpenCV optical frame in the world (after `pose_robot`)."""
        return self._cameras.world_T_camera(self.camera_name)

    # ----------------------------------------------------------------- posing

    def set_open_fraction(self, container_id: str, fraction: float) -> None:
        """Open a lid or drawer `fraction` of its joint's range (seen after `pose_robot`)."""
        art = self.ids.articulations.get(container_id)
        if art is None:
            raise UnknownNameError("container", container_id, list(self.ids.articulations))
        self.data.qpos[art.qpos_adr] = art.qpos_at(fraction)

    def offset_camera(self, shift_m: Sequence[float], rotation_rad: Sequence[float]) -> None:
        """Move the camera from its mount by `shift_m` (its parent body's frame) and turn it by
        the rotation vector `rotation_rad` (its own frame)."""
        m = self.model
        m.cam_pos[self.camera] = self._mount_pos + np.array(shift_m, dtype=np.float64)
        axis = np.array(rotation_rad, dtype=np.float64)
        turn = np.zeros(4)
        mujoco.mju_axisAngle2Quat(turn, axis / (np.linalg.norm(axis) + 1e-9), np.linalg.norm(axis))
        q = np.zeros(4)
        mujoco.mju_mulQuat(q, self._mount_quat, turn)
        m.cam_quat[self.camera] = q

    def pose_robot(
        self,
        base_pose: tuple[float, float, float],
        arm_q: Sequence[float],
        other_arms_q: Sequence[Sequence[float]] = (),
    ) -> None:
        """Put the base at (x_m, y_m, yaw_rad), the primary arm at joint angles `arm_q` and any
        other arm at `other_arms_q`, then update every pose of the scene (camera included)."""
        for adr, v in zip(self.ids.base_qpos, base_pose, strict=True):
            self.data.qpos[adr] = v
        for ids, qs in zip(self.ids.arms, [arm_q, *other_arms_q], strict=False):
            for adr, q in zip(ids.qpos, qs, strict=True):
                self.data.qpos[adr] = q
        mujoco.mj_forward(self.model, self.data)

    # ----------------------------------------------------------------- appearance

    @property
    def robot_base_pose(self) -> tuple[float, float, float]:
        """x_m, y_m, yaw_rad of the robot base as posed."""
        b = self.ids.base_qpos
        q = self.data.qpos
        return float(q[b[0]]), float(q[b[1]]), float(q[b[2]])

    @property
    def material_count(self) -> int:
        return int(self.model.nmat)

    @property
    def light_count(self) -> int:
        return int(self.model.nlight)

    def restore_colours(self) -> None:
        """Every geom's colour as composed."""
        self.model.geom_rgba[:] = self._rgba0

    def scale_geom_rgb(self, geom: int, factor: float) -> None:
        """Brighten or darken one geom's colour (clipped to 0..1)."""
        rgba = self.model.geom_rgba
        rgba[geom, :3] = np.clip(rgba[geom, :3] * factor, 0, 1)

    def set_material_rgb(self, material: int, rgb: Sequence[float]) -> None:
        self.model.mat_rgba[material, :3] = rgb

    def set_headlight(self, ambient: float, diffuse: float) -> None:
        self.model.vis.headlight.ambient[:] = ambient
        self.model.vis.headlight.diffuse[:] = diffuse

    def set_light(self, light: int, diffuse: float, direction: Sequence[float]) -> None:
        """A light's (grey) brightness and its direction (normalised here)."""
        d = np.array(direction, dtype=np.float64)
        self.model.light_diffuse[light] = diffuse
        self.model.light_dir[light] = d / np.linalg.norm(d)

    # ----------------------------------------------------------------- rendering

    def render(self, with_depth: bool = True) -> Still:
        """RGB, then depth (when asked for), then segmentation, each its own pass."""
        r, d, cam = self._renderer, self.data, self.camera
        r.update_scene(d, camera=cam)
        rgb = np.array(r.render(), dtype=np.uint8)
        depth = np.zeros((self.height, self.width), dtype=np.float32)
        if with_depth:
            r.enable_depth_rendering()
            r.update_scene(d, camera=cam)
            depth = np.array(r.render(), dtype=np.float32)
            r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        r.update_scene(d, camera=cam)
        seg = np.array(r.render())
        r.disable_segmentation_rendering()
        return Still(rgb, depth, seg)
