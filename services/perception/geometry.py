"""RGB-D geometry: a detection's box and the depth image give its world position and L x W x H.

Depth inside the box is back-projected with the frame's intrinsics and moved to the world frame
(`world_T_camera`, OpenCV optical axes). The support surface is the lowest well-populated
horizontal layer next to the object; the object's points are those above it. A primitive fit per
shape corrects for the side the camera cannot see: a sphere's centre and radius, an upright
cylinder's axis and radius (its bottom is the support), the oriented footprint of anything else
with its height above the support.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from services.perception.labels import Shape

FloatArray = npt.NDArray[np.float64]

MAX_DEPTH_M = 8.0
"""Depth beyond this (the far plane, the sky) is no measurement."""
ABOVE_SUPPORT_M = 0.004
"""Points this far above the support belong to the object."""
SEEN_THROUGH_SHARE = 0.08
"""Fewer object points than this share of the box's depth pixels: depth saw through it."""
HORIZONTAL_NZ = 0.9
"""|normal z| above this is a horizontal surface (a support candidate)."""
MIN_POINTS = 12
SUPPORT_LAYER_M = 0.0075
"""Points this close to the support's height belong to its layer (1.5 of its 5 mm bins)."""
RANSAC_ITERATIONS = 40
OUTLINE_OVER_PLANE = 2.0
"""Depth in a sphere's box lies on the outline's sphere (its median distance from it) at most
this many times as far as from a plane through it: the sphere is seen (an apple in an open
drawer, its top level with the front's edge), not looked through. Domes under the camera
model's noise measured 0.4-1.3, a table seen through a glass ball 2.8 and more."""


@dataclass(frozen=True)
class Camera:
    """Pinhole intrinsics (pixels) and the optical frame's pose in the world."""

    fx: float
    fy: float
    cx: float
    cy: float
    world_T_camera: FloatArray
    """4 x 4; x right, y down, z forward."""


@dataclass(frozen=True)
class Measurement:
    """Where an object is and how big, from depth."""

    position_m: tuple[float, float, float]
    """Centre, world frame."""
    size_m: tuple[float, float, float]
    """Length (larger horizontal extent), width, height."""
    support_z_m: float | None
    """Height of the surface it stands on, when one was seen."""
    points: int
    """Depth points the estimate rests on."""


Box = tuple[float, float, float, float]
"""An image box: x0, y0, x1, y1 in pixels."""


def box_iou(a: Box, b: Box) -> float:
    """Intersection over union of two image boxes."""
    w = max(min(a[2], b[2]) - max(a[0], b[0]), 0.0)
    h = max(min(a[3], b[3]) - max(a[1], b[1]), 0.0)
    inter = w * h
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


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


def normals_z(world: FloatArray, valid: npt.NDArray[np.bool_]) -> FloatArray:
    """|z| of the unit surface normal per pixel (0 where neighbours are missing)."""
    du = np.zeros_like(world)
    dv = np.zeros_like(world)
    du[:, 1:-1] = world[:, 2:] - world[:, :-2]
    dv[1:-1] = world[2:] - world[:-2]
    n = np.cross(du, dv)
    norm = np.linalg.norm(n, axis=-1)
    ok = valid & (norm > 1e-12)
    ok[:, [0, -1]] = False
    ok[[0, -1]] = False
    # a depth jump (an object edge) is no surface
    step = np.maximum(np.linalg.norm(du, axis=-1), np.linalg.norm(dv, axis=-1))
    ok &= step < 0.05
    out = np.zeros(world.shape[:2])
    out[ok] = np.abs(n[ok][:, 2]) / norm[ok]
    return out


def measure(
    depth_m: npt.NDArray[np.float32],
    camera: Camera,
    box_px: tuple[float, float, float, float],
    shape: Shape,
    exclude_px: list[tuple[float, float, float, float]] | None = None,
    rgb: npt.NDArray[np.uint8] | None = None,
    self_px: npt.NDArray[np.bool_] | None = None,
    see_through: bool = False,
) -> Measurement | None:
    """Position and size of the object in `box_px`; None when depth does not support one.

    `exclude_px` are boxes of other objects in front of or on this one (an apple on the plate):
    their pixels are left out of the object, not of the support. `rgb` (the frame) lets an
    object that depth does not see be outlined by colour instead. `self_px` (H x W, the
    robot's self-filter) marks pixels of the robot's own body: they count as no depth.
    `see_through`: the object's class writes no depth of its own (`labels.SEE_THROUGH`); its
    box stands on the support seen around it, whatever depth inside the box shows.
    """
    height, width = depth_m.shape
    bx0, by0, bx1, by1 = box_px
    bw, bh = bx1 - bx0, by1 - by0
    if bw < 2 or bh < 2:
        return None
    mx, my = 0.2 * bw + 3, 0.2 * bh + 3
    x0, y0 = max(int(bx0 - mx), 0), max(int(by0 - my), 0)
    x1, y1 = min(math.ceil(bx1 + mx), width), min(math.ceil(by1 + my), height)
    if x1 - x0 < 3 or y1 - y0 < 3:
        return None
    world, valid = backproject(depth_m[y0:y1, x0:x1], camera, x0, y0)
    if self_px is not None:
        valid &= ~self_px[y0:y1, x0:x1]
    nz = normals_z(world, valid)
    # the box itself inside the window, and its centre region
    ix0, iy0 = max(int(bx0) - x0, 0), max(int(by0) - y0, 0)
    ix1, iy1 = min(math.ceil(bx1) - x0, x1 - x0), min(math.ceil(by1) - y0, y1 - y0)
    in_box = np.zeros_like(valid)
    in_box[iy0:iy1, ix0:ix1] = True
    cx0, cx1 = int(ix0 + 0.35 * (ix1 - ix0)), math.ceil(ix0 + 0.65 * (ix1 - ix0))
    cy0, cy1 = int(iy0 + 0.35 * (iy1 - iy0)), math.ceil(iy0 + 0.65 * (iy1 - iy0))
    centre = np.zeros_like(valid)
    centre[cy0 : max(cy1, cy0 + 1), cx0 : max(cx1, cx0 + 1)] = True
    centre &= valid
    if centre.sum() == 0:
        return None
    seed = np.median(world[centre], axis=0)
    seed_depth = float(np.median(depth_m[y0:y1, x0:x1][centre]))
    extent_m = max(bw / camera.fx, bh / camera.fy) * seed_depth
    gate_m = 0.6 * extent_m + 0.05
    horiz = np.hypot(world[..., 0] - seed[0], world[..., 1] - seed[1])
    near = valid & (horiz <= gate_m)

    flat = near & (nz > HORIZONTAL_NZ)
    support = _support_z(world[..., 2][flat], float(seed[2]))
    if support is not None and not _seen_around(world[..., 2], flat & ~in_box, support):
        # a layer only inside the box is the object's own top (an apple's cap over a box's
        # wall); what it stands on is the layer seen around it, if any
        support = _support_z(world[..., 2][flat & ~in_box], float(seed[2]))
    obj = near & in_box
    around = near & ~in_box
    if support is not None:
        # above the support by more than its own depth noise (the scatter of the support's
        # points about it): noisy points of the table top are not an object
        obj &= world[..., 2] > support + max(
            ABOVE_SUPPORT_M, 2.5 * _scatter(world, around, support)
        )
    for ex0, ey0, ex1, ey1 in exclude_px or []:
        obj[
            max(int(ey0) - y0, 0) : max(math.ceil(ey1) - y0, 0),
            max(int(ex0) - x0, 0) : max(math.ceil(ex1) - x0, 0),
        ] = False
    pts = world[obj]
    seen = int((valid & in_box).sum())
    if see_through:
        # depth inside the box is whatever stands behind it; the support is the layer seen
        # around the box (the table), not a surface behind the object
        around_support = _support_z(world[..., 2][flat & ~in_box], float(seed[2]))
        support = around_support if around_support is not None else support
        if support is None:
            return None
        outline = refine_box(rgb, box_px) if rgb is not None else box_px
        return on_support(camera, outline, support, shape)
    if len(pts) < max(MIN_POINTS // 2, SEEN_THROUGH_SHARE * seen):
        # nothing above the support where the detector sees an object, or no more than noise
        # puts there: depth looked through it (a transparent bottle writes no depth); stand its
        # box on the support instead. Unless the "support" is a wall's edge level with a
        # sphere's top and depth in the box is that sphere
        if shape == "sphere":
            boxed = near & in_box
            for ex0, ey0, ex1, ey1 in exclude_px or []:
                boxed[
                    max(int(ey0) - y0, 0) : max(math.ceil(ey1) - y0, 0),
                    max(int(ex0) - x0, 0) : max(math.ceil(ex1) - x0, 0),
                ] = False
            sphere = _seen_sphere(camera, box_px, world[boxed], world[boxed & centre])
            if sphere is not None:
                return sphere
        if support is None:
            return None
        outline = refine_box(rgb, box_px) if rgb is not None else box_px
        return on_support(camera, outline, support, shape)
    if shape == "sphere":
        near_pts = world[obj & centre]
        outline_fit = _sphere_from_outline(camera, box_px, near_pts if len(near_pts) else pts)
        result = _sphere(pts, support, outline_fit)
    elif shape == "cylinder":
        result = _cylinder(pts, nz[obj], support)
    else:
        # each depth sample stands for one pixel's footprint: the outline lies half a pixel out
        pixel_m = float(np.median(depth_m[y0:y1, x0:x1][obj])) / camera.fx
        result = _extent(pts, support, pixel_m)
    return result


def _scatter(world: FloatArray, around: npt.NDArray[np.bool_], support: float) -> float:
    """The depth noise on the support, measured: the robust standard deviation (1.48 MAD) of
    the heights of the points around the box within 3 cm of it (0 on exact depth)."""
    z = world[..., 2][around]
    z = z[np.abs(z - support) < 0.03]
    if len(z) < MIN_POINTS:
        return 0.0
    return 1.4826 * float(np.median(np.abs(z - np.median(z))))


def _ray(camera: Camera, u: float, v: float) -> FloatArray:
    """World direction of the ray through pixel (u, v), scaled to unit depth."""
    d = np.array([(u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0])
    out: FloatArray = camera.world_T_camera[:3, :3] @ d
    return out


def refine_box(
    rgb: npt.NDArray[np.uint8], box_px: tuple[float, float, float, float]
) -> tuple[float, float, float, float]:
    """The object's outline by colour (GrabCut started from the box grown by 15 %), as a box.

    A detector's box is a few pixels off; fitting a primitive to it turns that into centimetres
    when depth cannot help. Returns the box itself when the segmentation does not agree with it.
    """
    height, width = rgb.shape[:2]
    x0, y0, x1, y1 = box_px
    bw, bh = x1 - x0, y1 - y0
    wx0, wy0 = int(max(x0 - 0.3 * bw - 4, 0)), int(max(y0 - 0.3 * bh - 4, 0))
    wx1, wy1 = int(min(x1 + 0.3 * bw + 4, width)), int(min(y1 + 0.3 * bh + 4, height))
    roi = np.ascontiguousarray(rgb[wy0:wy1, wx0:wx1])
    rx, ry = max(int(x0 - 0.15 * bw) - 1 - wx0, 0), max(int(y0 - 0.15 * bh) - 1 - wy0, 0)
    rw, rh = min(int(1.3 * bw) + 2, roi.shape[1] - rx), min(int(1.3 * bh) + 2, roi.shape[0] - ry)
    if rw < 3 or rh < 3:
        return box_px
    if rx == 0 and ry == 0 and rw >= roi.shape[1] and rh >= roi.shape[0]:
        return box_px  # the grown box fills the window (at the image's edges): no background
    mask = np.zeros(roi.shape[:2], np.uint8)
    bg, fg = np.zeros((1, 65)), np.zeros((1, 65))
    try:
        cv2.grabCut(roi, mask, (rx, ry, rw, rh), bg, fg, 3, cv2.GC_INIT_WITH_RECT)
    except cv2.error:
        return box_px  # no colour samples on one side (a flat window): nothing to refine by
    ys, xs = np.nonzero((mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD))
    if len(xs) < 6:
        return box_px
    out = (
        float(xs.min() + wx0),
        float(ys.min() + wy0),
        float(xs.max() + 1 + wx0),
        float(ys.max() + 1 + wy0),
    )
    return out if box_iou(out, box_px) >= 0.5 else box_px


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
    down = _ray(camera, (x0 + x1) / 2, y1 - 0.5)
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


def _seen_around(z: FloatArray, around: npt.NDArray[np.bool_], support_z: float) -> bool:
    """Whether the support layer shows outside the object's box too."""
    return int((around & (np.abs(z - support_z) <= SUPPORT_LAYER_M)).sum()) >= MIN_POINTS // 2


def _support_z(zs: FloatArray, seed_z: float) -> float | None:
    """The lowest horizontal layer with enough points, not above the object's centre region."""
    zs = zs[zs <= seed_z + 0.01]
    if len(zs) < 8:
        return None
    bin_m = 0.005
    lo = float(zs.min())
    hist = np.bincount(((zs - lo) / bin_m).astype(int))
    need = max(8, int(0.05 * len(zs)))

    def window(i: int) -> int:
        return int(hist[max(i - 1, 0) : i + 2].sum())

    for i, count in enumerate(hist):
        if count > 0 and window(i) >= need:
            # climb to the layer's peak: under depth noise the lowest bins that pass are the
            # layer's lower tail, a centimetre under the surface
            peak = i
            while peak + 1 < len(hist) and window(peak + 1) > window(peak):
                peak += 1
            centre = lo + (peak + 0.5) * bin_m
            layer = zs[np.abs(zs - centre) <= SUPPORT_LAYER_M]
            return float(np.median(layer))
    return None


def fit_sphere(pts: FloatArray) -> tuple[FloatArray, float]:
    """Least-squares sphere through points: centre, radius."""
    return _fit_hypersphere(pts)


def fit_circle(xy: FloatArray) -> tuple[FloatArray, float]:
    """Least-squares circle through 2D points: centre, radius."""
    return _fit_hypersphere(xy)


def _fit_hypersphere(pts: FloatArray) -> tuple[FloatArray, float]:
    """Least-squares sphere in as many dimensions as `pts` has columns: |p|^2 = 2 p.c + k,
    linear in the centre c and k = r^2 - |c|^2."""
    dims = pts.shape[1]
    a = np.concatenate([2 * pts, np.ones((len(pts), 1))], axis=1)
    b = (pts**2).sum(axis=1)
    sol, *_ = np.linalg.lstsq(a, b, rcond=None)
    centre = sol[:dims]
    radius = math.sqrt(max(float(sol[dims] + centre @ centre), 0.0))
    return centre, radius


def _robust(fit: str, pts: FloatArray) -> tuple[FloatArray, float]:
    """RANSAC over minimal samples, then least squares on the inliers (refit twice).

    A wall edge or a neighbour inside the box can be a tenth of the points; a plain least-squares
    fit on a small visible cap bends towards them, the consensus of minimal samples does not.
    """
    fit_fn = fit_sphere if fit == "sphere" else fit_circle
    k = 4 if fit == "sphere" else 3
    best_centre, best_radius = fit_fn(pts)
    if len(pts) > k:
        # all minimal samples at once: |p|^2 = 2 c.p + (r^2 - |c|^2), k equations, k unknowns
        rng = np.random.default_rng(0)  # deterministic: same frame, same answer
        sample = pts[rng.integers(0, len(pts), size=(RANSAC_ITERATIONS, k))]  # (n, k, dim)
        # repeated points make a singular sample, dropped below; count on at most 300 points
        probe = pts[:: max(len(pts) // 300, 1)]
        a = np.concatenate([2 * sample, np.ones((*sample.shape[:2], 1))], axis=2)
        b = (sample**2).sum(axis=2)
        ok = np.abs(np.linalg.det(a)) > 1e-12
        if ok.any():
            sol = np.linalg.solve(a[ok], b[ok][..., None])[..., 0]
            centres = sol[:, :-1]
            radii = np.sqrt(np.maximum(sol[:, -1] + (centres**2).sum(axis=1), 0.0))
            dist = np.linalg.norm(probe[None] - centres[:, None], axis=2)
            counts = (np.abs(dist - radii[:, None]) < 0.003).sum(axis=1)
            counts[(radii <= 0.003) | (radii >= 0.6)] = -1
            best = int(np.argmax(counts))
            if counts[best] > 0:
                best_centre, best_radius = centres[best], float(radii[best])
    centre, radius = best_centre, best_radius
    for _ in range(2):
        resid = np.abs(np.linalg.norm(pts - centre, axis=1) - radius)
        inliers = pts[resid <= 0.004]
        if len(inliers) < max(k + 1, MIN_POINTS // 2):
            break
        centre, radius = fit_fn(inliers)
    return centre, radius


OUTLINE_RESIDUAL_M = 0.0015
"""A sphere fit whose points scatter more than this about it (median absolute distance: a wall
in the box does not count) is of a noisy cap ..."""
OUTLINE_AGREES = 0.15
"""... and when its radius is further than this share from the outline's, the outline's sphere
is taken instead."""


def _sphere_from_outline(
    camera: Camera, box_px: tuple[float, float, float, float], front: FloatArray
) -> tuple[FloatArray, float] | None:
    """A sphere from its outline and the depth of its front: the box's larger side is the
    sphere's angular diameter (a wall or a neighbour may cut one side, never widen it), the
    median range of `front` (points of the box's central region) is the distance to its near
    surface. r = d sin(a) / (1 - sin(a)) for near-surface range d and angular radius a; the
    centre lies r behind the surface on the ray through the box centre. Depth noise averages out
    in the median where a least-squares fit of a small cap bends with it."""
    if len(front) == 0:
        return None
    bx0, by0, bx1, by1 = box_px
    uc, vc = (bx0 + bx1) / 2, (by0 + by1) / 2

    def angle(a: FloatArray, b: FloatArray) -> float:
        c = float(a @ b) / float(np.linalg.norm(a) * np.linalg.norm(b))
        return math.acos(min(1.0, max(-1.0, c)))

    across = angle(_ray(camera, bx0, vc), _ray(camera, bx1, vc))
    down = angle(_ray(camera, uc, by0), _ray(camera, uc, by1))
    sin_a = math.sin(max(across, down) / 2)
    origin = camera.world_T_camera[:3, 3]
    ray = _ray(camera, (bx0 + bx1) / 2, (by0 + by1) / 2)
    ray = ray / np.linalg.norm(ray)
    near = float(np.median(np.linalg.norm(front - origin, axis=1)))
    radius = near * sin_a / (1 - sin_a)
    return origin + ray * (near + radius), radius


def _seen_sphere(
    camera: Camera,
    box_px: tuple[float, float, float, float],
    pts: FloatArray,
    front: FloatArray,
) -> Measurement | None:
    """The sphere the box's depth shows, when its points lie on the outline's sphere nearly as
    well as on a plane (`OUTLINE_OVER_PLANE`); None when they are a plane behind it (a table
    seen through a transparent object)."""
    if len(pts) < MIN_POINTS:
        return None
    outline = _sphere_from_outline(camera, box_px, front if len(front) else pts)
    if outline is None or outline[1] <= 0.005:
        return None
    centre, radius = outline
    on_outline = float(np.median(np.abs(np.linalg.norm(pts - centre, axis=1) - radius)))
    if on_outline > OUTLINE_OVER_PLANE * _plane_residual(pts):
        return None
    return _sphere(pts, None, outline)


def _plane_residual(pts: FloatArray) -> float:
    """Median distance of the points from their plane (total least squares, refitted twice on
    the points within 2.5 median distances)."""
    inliers = pts
    dist = np.zeros(len(pts))
    for _ in range(3):
        c = inliers.mean(axis=0)
        normal = np.linalg.svd(inliers - c, full_matrices=False)[2][2]
        dist = np.abs((pts - c) @ normal)
        inliers = pts[dist <= 2.5 * float(np.median(dist)) + 1e-6]
        if len(inliers) < 3:
            break
    return float(np.median(dist))


def _sphere(
    pts: FloatArray,
    support: float | None,
    outline: tuple[FloatArray, float] | None = None,
) -> Measurement | None:
    centre, radius = _robust("sphere", pts)
    if support is not None:
        centre, radius = _sphere_on_support(pts, support, centre, radius, outline)
    if outline is not None and outline[1] > 0.005:
        resid = float(np.median(np.abs(np.linalg.norm(pts - centre, axis=1) - radius)))
        if resid > OUTLINE_RESIDUAL_M and abs(radius - outline[1]) > OUTLINE_AGREES * outline[1]:
            centre, radius = outline
    if not 0.005 < radius < 0.6:
        return None
    if support is not None and abs(centre[2] - radius - support) > max(0.3 * radius, 0.015):
        # a cap too small to fit well: the object rests on the support
        radius = float(np.clip((centre[2] - support + radius) / 2, 0.005, 0.6))
        centre = np.array([centre[0], centre[1], support + radius])
    d = 2 * radius
    return Measurement(_t3(centre), (d, d, d), support, len(pts))


def _sphere_on_support(
    pts: FloatArray,
    support: float,
    centre: FloatArray,
    radius: float,
    outline: tuple[FloatArray, float] | None,
) -> tuple[FloatArray, float]:
    """The sphere resting on the support through `pts`: three unknowns (x, y, r; the centre is
    r above the support) fitted by iteratively reweighted least squares (Tukey's biweight at 4.685
    robust sigmas of the residuals, so a wall's or a neighbour's points weigh nothing).

    Under a real camera's depth noise (a centimetre at a metre) an unconstrained fit of the
    visible cap comes out several millimetres small: the cap is a thin shell the noise is as
    thick as. Resting on the support, the sphere's bottom is known and only its top and sides
    are measured, which the noise cannot bend. Starts from the free fit, or from the outline's
    sphere where the free fit is out of range."""
    if not 0.005 < radius < 0.6 and outline is not None:
        centre, radius = outline
    x = np.array([centre[0], centre[1], float(np.clip(radius, 0.005, 0.6))])
    for _ in range(20):
        c = np.array([x[0], x[1], support + x[2]])
        d = pts - c
        n = np.linalg.norm(d, axis=1) + 1e-9
        res = n - x[2]
        sigma = max(1.4826 * float(np.median(np.abs(res - np.median(res)))), 0.001)
        w = np.clip(1.0 - (res / (4.685 * sigma)) ** 2, 0.0, None) ** 2
        u = d / n[:, None]
        jac = np.stack([-u[:, 0], -u[:, 1], -u[:, 2] - 1.0], axis=1)
        step = np.linalg.solve(jac.T @ (jac * w[:, None]) + 1e-9 * np.eye(3), -jac.T @ (w * res))
        x = x + step
        x[2] = float(np.clip(x[2], 0.003, 0.6))
        if np.abs(step).max() < 1e-5:
            break
    return np.array([x[0], x[1], support + x[2]]), float(x[2])


def _cylinder(pts: FloatArray, nz: FloatArray, support: float | None) -> Measurement | None:
    side = pts[nz < 0.5]
    if len(side) < MIN_POINTS // 2:
        side = pts
    centre, radius = _robust("circle", side[:, :2])
    if not 0.005 < radius < 0.6:
        return None
    top = float(np.percentile(pts[:, 2], 99))
    bottom = support if support is not None else float(np.percentile(pts[:, 2], 1))
    h = max(top - bottom, 0.0)
    d = 2 * radius
    return Measurement(
        (float(centre[0]), float(centre[1]), bottom + h / 2), (d, d, h), support, len(pts)
    )


def _extent(pts: FloatArray, support: float | None, pixel_m: float) -> Measurement | None:
    xy = pts[:, :2].astype(np.float32)
    (rx, ry), (sw, sh), _angle = cv2.minAreaRect(xy)
    top = float(np.percentile(pts[:, 2], 99.5))
    bottom = support if support is not None else float(np.percentile(pts[:, 2], 0.5))
    h = max(top - bottom, 0.0)
    length, width = max(sw, sh) + pixel_m, min(sw, sh) + pixel_m
    return Measurement(
        (float(rx), float(ry), bottom + h / 2), (float(length), float(width), h), support, len(pts)
    )


def _t3(v: FloatArray) -> tuple[float, float, float]:
    return (float(v[0]), float(v[1]), float(v[2]))
