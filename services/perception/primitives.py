"""The primitives an object's depth points are fitted with, and the `Measurement` they give.

A sphere (centre and radius; resting on the support when one was seen, or from its outline and
the depth of its front when the visible cap is too noisy), an upright cylinder (axis and radius
from its side, its bottom the support) and, for anything else, the oriented footprint with the
height above the support. Every fit is robust to a wall's or a neighbour's points in the box
(RANSAC, then least squares on the inliers; Tukey's biweight on the support) and deterministic.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from services.perception.pinhole import Camera, FloatArray, ray

MIN_POINTS = 12
"""Fewest depth points a fit (or a support layer) rests on."""
RANSAC_ITERATIONS = 40
OUTLINE_OVER_PLANE = 2.0
"""Depth in a sphere's box lies on the outline's sphere (its median distance from it) at most
this many times as far as from a plane through it: the sphere is seen (an apple in an open
drawer, its top level with the front's edge), not looked through. Domes under the camera
model's noise measured 0.4-1.3, a table seen through a glass ball 2.8 and more."""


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


def sphere_from_outline(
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

    across = angle(ray(camera, bx0, vc), ray(camera, bx1, vc))
    down = angle(ray(camera, uc, by0), ray(camera, uc, by1))
    sin_a = math.sin(max(across, down) / 2)
    origin = camera.world_T_camera[:3, 3]
    through_centre = ray(camera, (bx0 + bx1) / 2, (by0 + by1) / 2)
    through_centre = through_centre / np.linalg.norm(through_centre)
    near = float(np.median(np.linalg.norm(front - origin, axis=1)))
    radius = near * sin_a / (1 - sin_a)
    return origin + through_centre * (near + radius), radius


def seen_sphere(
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
    outline = sphere_from_outline(camera, box_px, front if len(front) else pts)
    if outline is None or outline[1] <= 0.005:
        return None
    centre, radius = outline
    on_outline = float(np.median(np.abs(np.linalg.norm(pts - centre, axis=1) - radius)))
    if on_outline > OUTLINE_OVER_PLANE * _plane_residual(pts):
        return None
    return measure_sphere(pts, None, outline)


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


def measure_sphere(
    pts: FloatArray,
    support: float | None,
    outline: tuple[FloatArray, float] | None = None,
) -> Measurement | None:
    """The sphere through `pts` (resting on `support` when one was seen); the outline's sphere
    instead when the points scatter about the fit and its radius disagrees with the outline's."""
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


def measure_cylinder(pts: FloatArray, nz: FloatArray, support: float | None) -> Measurement | None:
    """An upright cylinder: its axis and radius from the side points (normal z `nz` under
    0.5), its bottom the support (or the lowest points), its top the highest."""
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


def measure_extent(pts: FloatArray, support: float | None, pixel_m: float) -> Measurement | None:
    """The oriented footprint of the points (each standing for a pixel `pixel_m` wide) and
    their height above the support (or above their lowest)."""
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
