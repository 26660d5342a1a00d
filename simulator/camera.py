"""The cameras of a loaded world: intrinsics, optical-frame poses and rendering (RGB, metric
depth from one pass, and segmentation labels for training and evaluation only). The world owns
one `Cameras`; it renders, it never moves anything."""

from __future__ import annotations

import math
from collections.abc import Callable

import mujoco
import numpy as np
import numpy.typing as npt

from core.frames import RGBD, Intrinsics
from simulator.errors import UnknownNameError

FloatArray = npt.NDArray[np.float64]


class Cameras:
    """Renders the named cameras of one model and data; renderers are made on first use."""

    def __init__(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        cameras: dict[str, int],
        owner_of_body: Callable[[int], str | None],
    ) -> None:
        self._model, self._data = model, data
        self._cameras = cameras
        self._owner_of_body = owner_of_body
        self._renderers: dict[tuple[int, int, bool], mujoco.Renderer] = {}
        self._robot_geom: npt.NDArray[np.bool_] | None = None

    def close(self) -> None:
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()

    def intrinsics(self, camera: str, width: int, height: int) -> Intrinsics:
        cam = self.camera_id(camera)
        fovy = math.radians(float(self._model.cam_fovy[cam]))
        fy = (height / 2.0) / math.tan(fovy / 2.0)
        return Intrinsics(fx=fy, fy=fy, cx=width / 2.0, cy=height / 2.0, width=width, height=height)

    def world_T_camera(self, camera: str) -> FloatArray:  # noqa: N802
        """Pose of the camera's OpenCV optical frame in the world."""
        cam = self.camera_id(camera)
        rot = np.array(self._data.cam_xmat[cam]).reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
        out = np.eye(4)
        out[:3, :3] = rot
        out[:3, 3] = self._data.cam_xpos[cam]
        return out

    def camera_id(self, camera: str) -> int:
        cam = self._cameras.get(camera)
        if cam is None:
            raise UnknownNameError("camera", camera, list(self._cameras))
        return cam

    def _renderer(self, width: int, height: int, segmentation: bool) -> mujoco.Renderer:
        key = (width, height, segmentation)
        r = self._renderers.get(key)
        if r is None:
            r = mujoco.Renderer(self._model, height, width)
            if segmentation:
                r.enable_segmentation_rendering()
            self._renderers[key] = r
        return r

    def render_segmentation(
        self, camera: str, width: int = 320, height: int = 240
    ) -> tuple[npt.NDArray[np.int32], list[str]]:
        """Per-pixel labels for training data and evaluation (ground truth: never for detection).

        Returns (labels H x W, names): `names[label]` is `background`, `floor`, `robot`, or the
        scene entity a pixel shows (`table_1`, `box_1`, `drawer_1`, `apple_1`, ...).
        """
        cam = self.camera_id(camera)
        r = self._renderer(width, height, segmentation=True)
        r.update_scene(self._data, camera=cam)
        seg = r.render()
        names = ["background", "floor", "robot"]
        index = {n: i for i, n in enumerate(names)}
        geom_label = np.zeros(self._model.ngeom + 1, dtype=np.int32)
        for g in range(self._model.ngeom):
            body = int(self._model.geom_bodyid[g])
            name = "floor" if body == 0 else self._owner_of_body(body) or "background"
            if name not in index:
                index[name] = len(names)
                names.append(name)
            geom_label[g] = index[name]
        objid, objtype = seg[:, :, 0], seg[:, :, 1]
        is_geom = objtype == int(mujoco.mjtObj.mjOBJ_GEOM)
        labels = np.where(is_geom, geom_label[np.clip(objid, 0, self._model.ngeom)], 0)
        return labels.astype(np.int32), names

    def render_self_mask(
        self, camera: str, width: int = 320, height: int = 240, pad_px: int = 1
    ) -> npt.NDArray[np.bool_]:
        """Where the robot's own links are in the image, grown by `pad_px`: what a robot's
        self-filter computes by drawing its model at its joint states into its camera (the
        robot's knowledge of its own body, not of the world; nothing else is labelled)."""
        cam = self.camera_id(camera)
        if self._robot_geom is None:
            robot = np.zeros(self._model.ngeom + 1, dtype=bool)
            for g in range(self._model.ngeom):
                robot[g] = self._owner_of_body(int(self._model.geom_bodyid[g])) == "robot"
            self._robot_geom = robot
        r = self._renderer(width, height, segmentation=True)
        r.update_scene(self._data, camera=cam)
        seg = r.render()
        objid, objtype = seg[:, :, 0], seg[:, :, 1]
        mask = (objtype == int(mujoco.mjtObj.mjOBJ_GEOM)) & self._robot_geom[
            np.clip(objid, 0, self._model.ngeom)
        ]
        for _ in range(pad_px):
            grown = mask.copy()
            grown[1:] |= mask[:-1]
            grown[:-1] |= mask[1:]
            grown[:, 1:] |= mask[:, :-1]
            grown[:, :-1] |= mask[:, 1:]
            mask = grown
        return np.asarray(mask, dtype=bool)

    def render(self, camera: str, width: int = 320, height: int = 240, depth: bool = True) -> RGBD:
        """Render one RGB(-D) frame with its intrinsics and camera pose."""
        cam = self.camera_id(camera)
        r = self._renderer(width, height, segmentation=False)
        r.update_scene(self._data, camera=cam)
        if depth:
            rgb, dep = render_rgbd(r, self._model)
        else:
            rgb = np.array(r.render(), dtype=np.uint8)
            dep = np.zeros((height, width), dtype=np.float32)
        return RGBD(
            camera=camera,
            stamp_s=float(self._data.time),
            rgb=rgb,
            depth_m=dep,
            intrinsics=self.intrinsics(camera, width, height),
            world_T_camera=self.world_T_camera(camera),
        )


def render_rgbd(
    renderer: mujoco.Renderer, model: mujoco.MjModel
) -> tuple[npt.NDArray[np.uint8], npt.NDArray[np.float32]]:
    """RGB and metric depth from ONE render pass (mujoco.Renderer renders twice for both).

    Reads the colour and depth buffers of the same `mjr_render` and undoes the reversed-Z
    perspective projection exactly as `mujoco.Renderer.render` does for depth; halves the cost of
    every streamed frame. Uses the renderer's GL context and scene (private attributes of
    mujoco's classic Renderer).
    """
    height, width = renderer.height, renderer.width
    rgb = np.empty((height, width, 3), dtype=np.uint8)
    raw = np.empty((height, width), dtype=np.float32)
    gl = renderer._gl_context
    if gl:
        gl.make_current()
    mujoco.mjr_render(renderer._rect, renderer._scene, renderer._mjr_context)
    mujoco.mjr_readPixels(rgb, raw, renderer._rect, renderer._mjr_context)
    extent = model.stat.extent
    znear = np.float32(model.vis.map.znear * extent)
    zfar = np.float32(model.vis.map.zfar * extent)
    c_coef = -(zfar + znear) / (zfar - znear)
    d_coef = -(np.float32(2) * zfar * znear) / (zfar - znear)
    c_coef = np.float32(-0.5) * c_coef - np.float32(0.5)
    d_coef = np.float32(-0.5) * d_coef
    depth = (d_coef / (raw.astype(np.float64) + c_coef)).astype(np.float32)
    if gl:
        rgb = np.flipud(rgb)
        depth = np.flipud(depth)
    return np.ascontiguousarray(rgb), np.ascontiguousarray(depth)
