"""An object from its 2D box alone, where depth does not show it (a transparent bottle, an
object depth looked through): the upright primitive standing on the support whose projection is
the box.

The primitive is an upright cylinder (x, y, radius, height) or a sphere (x, y, radius) resting
on the support plane; Gauss-Newton on the four box edges fits it. Perspective makes a tall
object's box wider than the object, so the box's width alone is not its diameter.
"""

from __future__ import annotations

import math

import numpy as np

from services.perception.labels import Shape
from services.perception.pinhole import Camera, FloatArray, ray
from services.perception.primitives import Measurement


def on_support(
    camera: Camera, box_px: tuple[float, float, float, float], support_z: float, shape: Shape
) -> Measurement | None:
    """Position and size from the 2D box alone, for an upright object standing on the support.

    The object is an upright cylinder (or a sphere) resting on the support plane; its centre,
    radius and height are fitted so that its projection's bounding box is the detected box
    (Gauss-Newton on the four box edges; perspective makes a tall object's box wider than the
    object, so the box's width alone is not its diameter). Used when depth shows no object.
    """
    eye = camera.world_T_camera[:3, 3]
    if eye[2] <= support_z + 0.02:
        return None
    x0, _, x1, y1 = box_px
    # start: the box's bottom-centre ray meets the support; width from the bottom edge's depth
    down = ray(camera, (x0 + x1) / 2, y1 - 0.5)
    if down[2] >= -1e-6:
        return None
    t = (support_z - eye[2]) / down[2]
    foot = eye + t * down
    r0 = max(0.25 * (x1 - x0) * t / camera.fx, 0.005)
    sphere = shape == "sphere"
    params = np.array([foot[0], foot[1], r0] + ([] if sphere else [4 * r0]))
    target = np.array(box_px)

    cam_T_world = np.asarray(np.linalg.inv(camera.world_T_camera), dtype=np.float64)

    def project(p: FloatArray) -> FloatArray:
        return _primitive_box(camera, cam_T_world, p, support_z, sphere)

    for _ in range(15):
        here = project(params)
        res = here - target
        jac = np.empty((4, len(params)))
        for j in range(len(params)):
            step = np.zeros(len(params))
            step[j] = 1e-4
            jac[:, j] = (project(params + step) - here) / 1e-4
        delta = np.linalg.lstsq(jac.T @ jac + 1e-3 * np.eye(len(params)), -jac.T @ res)[0]
        params = params + delta
        params[2] = max(params[2], 0.003)
        if not sphere:
            params[3] = max(params[3], 0.005)
        if np.abs(delta).max() < 1e-5:
            break
    if np.abs(project(params) - target).max() > 3.0:  # no upright primitive explains the box
        return None
    cx, cy, r = (float(v) for v in params[:3])
    if sphere:
        return Measurement((cx, cy, support_z + r), (2 * r, 2 * r, 2 * r), support_z, 0)
    h = float(params[3])
    return Measurement((cx, cy, support_z + h / 2), (2 * r, 2 * r, h), support_z, 0)


_RING = np.linspace(0.0, 2 * math.pi, 24, endpoint=False)


def _primitive_box(
    camera: Camera, cam_T_world: FloatArray, p: FloatArray, support_z: float, sphere: bool
) -> FloatArray:
    """Image bounding box of an upright cylinder (x, y, r, h) or sphere (x, y, r) on the support."""
    x, y, r = p[0], p[1], p[2]
    if sphere:
        # silhouette samples: rings at several heights of the sphere
        pts = []
        for zf in np.linspace(-1.0, 1.0, 9):
            rr = r * math.sqrt(max(1.0 - zf * zf, 0.0))
            pts.append(
                np.stack(
                    [
                        x + rr * np.cos(_RING),
                        y + rr * np.sin(_RING),
                        np.full(24, support_z + r + zf * r),
                    ],
                    1,
                )
            )
        world = np.concatenate(pts)
    else:
        h = p[3]
        ring = np.stack([x + r * np.cos(_RING), y + r * np.sin(_RING)], 1)
        world = np.concatenate(
            [np.c_[ring, np.full(24, support_z)], np.c_[ring, np.full(24, support_z + h)]]
        )
    c = world @ cam_T_world[:3, :3].T + cam_T_world[:3, 3]
    z = np.maximum(c[:, 2], 1e-3)
    u = camera.fx * c[:, 0] / z + camera.cx
    v = camera.fy * c[:, 1] / z + camera.cy
    return np.array([u.min(), v.min(), u.max(), v.max()])
