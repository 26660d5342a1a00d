"""Analytic depth images of primitives standing on a plane, for geometry tests without MuJoCo."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from services.perception.pinhole import Camera

WIDTH, HEIGHT = 320, 240
F_PX = (HEIGHT / 2) / math.tan(math.radians(35))


def look_at(eye: tuple[float, float, float], target: tuple[float, float, float]) -> Camera:
    """A camera at `eye` looking at `target` (OpenCV axes, world z up)."""
    e, t = np.array(eye, float), np.array(target, float)
    z = (t - e) / np.linalg.norm(t - e)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    pose = np.eye(4)
    pose[:3, :3] = np.stack([x, y, z], axis=1)
    pose[:3, 3] = e
    return Camera(F_PX, F_PX, WIDTH / 2, HEIGHT / 2, pose)


def rays(camera: Camera) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    """Origin (3,) and world directions (H, W, 3) scaled so the ray parameter is the depth."""
    us, vs = np.meshgrid(np.arange(WIDTH) + 0.5, np.arange(HEIGHT) + 0.5)
    cam = np.stack(
        [(us - camera.cx) / camera.fx, (vs - camera.cy) / camera.fy, np.ones_like(us)], -1
    )
    return camera.world_T_camera[:3, 3], cam @ camera.world_T_camera[:3, :3].T


def plane(camera: Camera, z: float = 0.0) -> npt.NDArray[np.float64]:
    o, d = rays(camera)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (z - o[2]) / d[..., 2]
    return np.where(t > 0, t, np.inf)


def sphere(camera: Camera, centre: tuple[float, float, float], r: float) -> npt.NDArray[np.float64]:
    o, d = rays(camera)
    oc = o - np.array(centre)
    a = (d * d).sum(-1)
    b = 2 * (d @ oc)
    c = oc @ oc - r * r
    disc = b * b - 4 * a * c
    t = (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a)
    return np.where((disc >= 0) & (t > 0), t, np.inf)


def box(
    camera: Camera, lo: tuple[float, float, float], hi: tuple[float, float, float]
) -> npt.NDArray[np.float64]:
    o, d = rays(camera)
    with np.errstate(divide="ignore", invalid="ignore"):
        t1 = (np.array(lo) - o) / d
        t2 = (np.array(hi) - o) / d
    tmin = np.nanmax(np.minimum(t1, t2), -1)
    tmax = np.nanmin(np.maximum(t1, t2), -1)
    return np.where((tmax >= tmin) & (tmin > 0), tmin, np.inf)


def cylinder(
    camera: Camera, centre_xy: tuple[float, float], r: float, z0: float, z1: float
) -> npt.NDArray[np.float64]:
    o, d = rays(camera)
    ox, oy = o[0] - centre_xy[0], o[1] - centre_xy[1]
    a = d[..., 0] ** 2 + d[..., 1] ** 2
    b = 2 * (d[..., 0] * ox + d[..., 1] * oy)
    c = ox * ox + oy * oy - r * r
    disc = b * b - 4 * a * c
    t_side = (-b - np.sqrt(np.maximum(disc, 0))) / (2 * a)
    z_side = o[2] + t_side * d[..., 2]
    side = np.where((disc >= 0) & (t_side > 0) & (z_side >= z0) & (z_side <= z1), t_side, np.inf)
    with np.errstate(divide="ignore", invalid="ignore"):
        t_top = (z1 - o[2]) / d[..., 2]
    px, py = ox + t_top * d[..., 0], oy + t_top * d[..., 1]
    top = np.where((t_top > 0) & (px * px + py * py <= r * r), t_top, np.inf)
    return np.minimum(side, top)


def scene(
    *layers: npt.NDArray[np.float64],
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.bool_]]:
    """Depth of the nearest surface, and the mask where the object (all layers after the first
    one, the support) is nearest."""
    stack = np.stack(layers)
    depth = stack.min(0)
    obj = stack[1:].min(0) < stack[0]
    return np.where(np.isfinite(depth), depth, 0).astype(np.float32), obj


def box_of(mask: npt.NDArray[np.bool_]) -> tuple[float, float, float, float]:
    ys, xs = np.nonzero(mask)
    return float(xs.min()), float(ys.min()), float(xs.max() + 1), float(ys.max() + 1)
