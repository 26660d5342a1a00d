"""The pinhole camera a depth frame was seen through: intrinsics, pose, rays and back-projection.

Pixel (u, v) with depth z lies at ((u - cx) z / fx, (v - cy) z / fy, z) in the optical frame
(OpenCV axes: x right, y down, z forward); `world_T_camera` moves it to the world. Pixel centres
are at half-integer coordinates.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

MAX_DEPTH_M = 8.0
"""Depth beyond this (the far plane, the sky) is no measurement."""


@dataclass(frozen=True)
class Camera:
    """Pinhole intrinsics (pixels) and the optical frame's pose in the world."""

    fx: float
    fy: float
    cx: float
    cy: float
    world_T_camera: FloatArray
    """4 x 4; x right, y down, z forward."""


def ray(camera: Camera, u: float, v: float) -> FloatArray:
    """World direction of the ray through pixel (u, v), scaled to unit depth."""
    d = np.array([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0])
    out: FloatArray = camera.world_T_camera[:3, :3] @ d
    return out


def backproject(
    depth_m: npt.NDArray[np.float32], camera: Camera, x0: int, y0: int
) -> tuple[FloatArray, npt.NDArray[np.bool_]]:
    """World points (h, w, 3) of a depth window whose top-left pixel is (x0, y0), and validity."""
    h, w = depth_m.shape
    us, vs = np.meshgrid(np.arange(x0, x0 + w) + 0.5, np.arange(y0, y0 + h) + 0.5)
    z = depth_m.astype(np.float64)
    cam = np.stack([(us - camera.cx) * z / camera.fx, (vs - camera.cy) * z / camera.fy, z], -1)
    rot, t = camera.world_T_camera[:3, :3], camera.world_T_camera[:3, 3]
    world = cam @ rot.T + t
    valid = (z > 0.02) & (z < MAX_DEPTH_M)
    return world, valid
