"""RGB-D geometry: a detection's box and the depth image give its world position and L x W x H.

Depth inside the box is back-projected with the frame's intrinsics and moved to the world frame
(`pinhole`: `world_T_camera`, OpenCV optical axes). The support surface is the lowest
well-populated horizontal layer next to the object; the object's points are those above it. A
primitive fit per shape (`primitives`) corrects for the side the camera cannot see: a sphere's
centre and radius, an upright cylinder's axis and radius (its bottom is the support), the
oriented footprint of anything else with its height above the support. Where depth shows no
object, its box, outlined by colour, stands on the support (`silhouette`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

from services.perception.labels import Shape
from services.perception.pinhole import Camera, FloatArray, backproject
from services.perception.primitives import (
    MIN_POINTS,
    Measurement,
    measure_cylinder,
    measure_extent,
    measure_sphere,
    seen_sphere,
    sphere_from_outline,
)
from services.perception.silhouette import on_support

BoolArray = npt.NDArray[np.bool_]

ABOVE_SUPPORT_M = 0.004
"""Points this far above the support belong to the object."""
SEEN_THROUGH_SHARE = 0.08
"""Fewer object points than this share of the box's depth pixels: depth saw through it."""
HORIZONTAL_NZ = 0.9
"""|normal z| above this is a horizontal surface (a support candidate)."""
SUPPORT_LAYER_M = 0.0075
"""Points this close to the support's height belong to its layer (1.5 of its 5 mm bins)."""


Box = tuple[float, float, float, float]
"""An image box: x0, y0, x1, y1 in pixels."""


def box_iou(a: Box, b: Box) -> float:
    """Intersection over union of two image boxes."""
    w = max(min(a[2], b[2]) - max(a[0], b[0]), 0.0)
    h = max(min(a[3], b[3]) - max(a[1], b[1]), 0.0)
    inter = w * h
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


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


@dataclass(frozen=True)
class Patch:
    """The depth window around a detection's box (grown by a fifth of its size and 3 pixels a
    side), back-projected to the world: what `measure` works on."""

    x0: int
    y0: int
    """The window's top-left pixel in the frame."""
    depth_m: npt.NDArray[np.float32]
    world: FloatArray
    """(h, w, 3) world points of the window's pixels."""
    valid: BoolArray
    """Pixels with depth (and not the robot's own body)."""
    nz: FloatArray
    """|z| of each pixel's surface normal (`normals_z`)."""
    in_box: BoolArray
    centre: BoolArray
    """Valid pixels of the box's central region (the middle 30 % each way)."""
    near: BoolArray
    """Valid pixels horizontally within reach of the centre's median point (the object's gate)."""
    flat: BoolArray
    """Near pixels of horizontal surfaces: the support's candidates."""
    seed_z_m: float
    """Height of the centre's median point."""

    def without(self, mask: BoolArray, boxes_px: list[Box] | None) -> BoolArray:
        """`mask` with the pixels of `boxes_px` (frame pixels) cleared, in place."""
        for ex0, ey0, ex1, ey1 in boxes_px or []:
            mask[
                max(int(ey0) - self.y0, 0) : max(math.ceil(ey1) - self.y0, 0),
                max(int(ex0) - self.x0, 0) : max(math.ceil(ex1) - self.x0, 0),
            ] = False
        return mask


def patch_around(
    depth_m: npt.NDArray[np.float32],
    camera: Camera,
    box_px: Box,
    self_px: BoolArray | None = None,
) -> Patch | None:
    """The window around `box_px`; None for a box or window too small, or no depth at its
    centre. `self_px` (H x W) marks the robot's own body: no depth there."""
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
    window = depth_m[y0:y1, x0:x1]
    return Patch(x0, y0, window, world, valid, nz, in_box, centre, near, flat, float(seed[2]))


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
    patch = patch_around(depth_m, camera, box_px, self_px)
    if patch is None:
        return None
    support = _support_of(patch)
    obj = _object_pixels(patch, support, exclude_px)
    pts = patch.world[obj]
    seen = int((patch.valid & patch.in_box).sum())
    if see_through:
        # depth inside the box is whatever stands behind it; the support is the layer seen
        # around the box (the table), not a surface behind the object
        around_support = _support_z(patch.world[..., 2][patch.flat & ~patch.in_box], patch.seed_z_m)
        support = around_support if around_support is not None else support
        return _standing(camera, box_px, support, shape, rgb)
    if len(pts) < max(MIN_POINTS // 2, SEEN_THROUGH_SHARE * seen):
        return _looked_through(camera, box_px, shape, patch, support, exclude_px, rgb)
    return _fitted(camera, box_px, shape, patch, obj, support)


def _support_of(patch: Patch) -> float | None:
    """Height of the surface the object stands on: the lowest flat layer near it, unless that
    layer shows only inside the box."""
    z = patch.world[..., 2]
    support = _support_z(z[patch.flat], patch.seed_z_m)
    if support is not None and not _seen_around(z, patch.flat & ~patch.in_box, support):
        # a layer only inside the box is the object's own top (an apple's cap over a box's
        # wall); what it stands on is the layer seen around it, if any
        support = _support_z(z[patch.flat & ~patch.in_box], patch.seed_z_m)
    return support


def _object_pixels(patch: Patch, support: float | None, exclude_px: list[Box] | None) -> BoolArray:
    """The box's near pixels above the support, those of the boxes in `exclude_px` left out."""
    world = patch.world
    obj = patch.near & patch.in_box
    around = patch.near & ~patch.in_box
    if support is not None:
        # above the support by more than its own depth noise (the scatter of the support's
        # points about it): noisy points of the table top are not an object
        obj &= world[..., 2] > support + max(
            ABOVE_SUPPORT_M, 2.5 * _scatter(world, around, support)
        )
    return patch.without(obj, exclude_px)


def _looked_through(
    camera: Camera,
    box_px: Box,
    shape: Shape,
    patch: Patch,
    support: float | None,
    exclude_px: list[Box] | None,
    rgb: npt.NDArray[np.uint8] | None,
) -> Measurement | None:
    """Nothing above the support where the detector sees an object, or no more than noise puts
    there: depth looked through it (a transparent bottle writes no depth); its box stands on
    the support instead. Unless the "support" is a wall's edge level with a sphere's top and
    depth in the box is that sphere."""
    if shape == "sphere":
        boxed = patch.without(patch.near & patch.in_box, exclude_px)
        world = patch.world
        sphere = seen_sphere(camera, box_px, world[boxed], world[boxed & patch.centre])
        if sphere is not None:
            return sphere
    return _standing(camera, box_px, support, shape, rgb)


def _standing(
    camera: Camera,
    box_px: Box,
    support: float | None,
    shape: Shape,
    rgb: npt.NDArray[np.uint8] | None,
) -> Measurement | None:
    """The box (outlined by colour when the frame is given) standing on the support; None
    with no support."""
    if support is None:
        return None
    outline = refine_box(rgb, box_px) if rgb is not None else box_px
    return on_support(camera, outline, support, shape)


def _fitted(
    camera: Camera, box_px: Box, shape: Shape, patch: Patch, obj: BoolArray, support: float | None
) -> Measurement | None:
    """The shape's primitive fitted to the object's points `obj`."""
    pts = patch.world[obj]
    if shape == "sphere":
        near_pts = patch.world[obj & patch.centre]
        outline_fit = sphere_from_outline(camera, box_px, near_pts if len(near_pts) else pts)
        return measure_sphere(pts, support, outline_fit)
    if shape == "cylinder":
        return measure_cylinder(pts, patch.nz[obj], support)
    # each depth sample stands for one pixel's footprint: the outline lies half a pixel out
    pixel_m = float(np.median(patch.depth_m[obj])) / camera.fx
    return measure_extent(pts, support, pixel_m)


def _scatter(world: FloatArray, around: npt.NDArray[np.bool_], support: float) -> float:
    """The depth noise on the support, measured: the robust standard deviation (1.48 MAD) of
    the heights of the points around the box within 3 cm of it (0 on exact depth)."""
    z = world[..., 2][around]
    z = z[np.abs(z - support) < 0.03]
    if len(z) < MIN_POINTS:
        return 0.0
    return 1.4826 * float(np.median(np.abs(z - np.median(z))))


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
