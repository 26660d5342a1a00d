"""Geometry on analytic depth: spheres, cylinders and boxes on a table plane."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from services.perception import geometry, pinhole
from tests.helpers import raycast as rc

TABLE_Z = 0.40
EYE = (-0.25, -0.1, 1.05)


@pytest.mark.parametrize(("r", "x"), [(0.04, 0.55), (0.10, 0.7), (0.03, 0.45)])
def test_sphere_on_a_table(r: float, x: float) -> None:
    cam = rc.look_at(EYE, (0.6, 0.0, TABLE_Z))
    centre = (x, 0.05, TABLE_Z + r)
    depth, mask = rc.scene(rc.plane(cam, TABLE_Z), rc.sphere(cam, centre, r))
    m = geometry.measure(depth, cam, rc.box_of(mask), "sphere")
    assert m is not None
    np.testing.assert_allclose(m.size_m, (2 * r,) * 3, atol=0.004)
    np.testing.assert_allclose(m.position_m, centre, atol=0.004)
    assert m.support_z_m == pytest.approx(TABLE_Z, abs=0.002)


def test_upright_cylinder_height_comes_from_the_support() -> None:
    cam = rc.look_at(EYE, (0.6, 0.0, TABLE_Z))
    r, h = 0.03, 0.20
    depth, mask = rc.scene(
        rc.plane(cam, TABLE_Z), rc.cylinder(cam, (0.55, -0.05), r, TABLE_Z, TABLE_Z + h)
    )
    m = geometry.measure(depth, cam, rc.box_of(mask), "cylinder")
    assert m is not None
    np.testing.assert_allclose(m.size_m, (2 * r, 2 * r, h), atol=0.005)
    np.testing.assert_allclose(m.position_m, (0.55, -0.05, TABLE_Z + h / 2), atol=0.005)


def test_box_extents_length_is_the_larger_side() -> None:
    cam = rc.look_at(EYE, (0.6, 0.0, 0.0))
    lo, hi = (0.45, -0.15, 0.0), (0.68, 0.12, 0.17)
    depth, mask = rc.scene(rc.plane(cam, 0.0), rc.box(cam, lo, hi))
    m = geometry.measure(depth, cam, rc.box_of(mask), "extent")
    assert m is not None
    np.testing.assert_allclose(m.size_m, (0.27, 0.23, 0.17), atol=0.01)
    np.testing.assert_allclose(m.position_m, (0.565, -0.015, 0.085), atol=0.01)


def test_an_object_on_another_is_left_out_of_its_extents() -> None:
    cam = rc.look_at(EYE, (0.6, 0.0, TABLE_Z))
    plate = rc.box(cam, (0.5, -0.1, TABLE_Z), (0.7, 0.1, TABLE_Z + 0.015))
    apple = rc.sphere(cam, (0.6, 0.0, TABLE_Z + 0.055), 0.04)
    depth, _ = rc.scene(rc.plane(cam, TABLE_Z), plate, apple)
    _, plate_mask = rc.scene(rc.plane(cam, TABLE_Z), plate)
    _, apple_mask = rc.scene(np.minimum(rc.plane(cam, TABLE_Z), plate), apple)
    m = geometry.measure(
        depth, cam, rc.box_of(plate_mask), "extent", exclude_px=[rc.box_of(apple_mask)]
    )
    assert m is not None
    assert m.size_m[2] == pytest.approx(0.015, abs=0.004)


def test_no_depth_gives_no_measurement() -> None:
    cam = rc.look_at(EYE, (0.6, 0.0, TABLE_Z))
    depth = np.zeros((rc.HEIGHT, rc.WIDTH), np.float32)
    assert geometry.measure(depth, cam, (100, 100, 140, 130), "sphere") is None
    assert geometry.measure(depth, cam, (100, 100, 100.5, 130), "extent") is None


def test_backprojection_inverts_the_pinhole() -> None:
    cam = rc.look_at(EYE, (0.6, 0.0, TABLE_Z))
    depth, _ = rc.scene(rc.plane(cam, TABLE_Z), rc.plane(cam, -1.0))
    world, valid = pinhole.backproject(depth, cam, 0, 0)
    assert valid.mean() > 0.5  # the rest looks past the far limit
    np.testing.assert_allclose(world[..., 2][valid], TABLE_Z, atol=1e-5)


def test_a_bottle_depth_looks_through_is_fitted_to_its_box_on_the_support() -> None:
    """A transparent bottle writes no depth: its box and the support plane still measure it."""
    cam = rc.look_at(EYE, (0.6, 0.0, TABLE_Z))
    r, h = 0.03, 0.20
    table = rc.plane(cam, TABLE_Z)
    _, mask = rc.scene(table, rc.cylinder(cam, (0.5, -0.25), r, TABLE_Z, TABLE_Z + h))
    depth, _ = rc.scene(table, table)  # the table seen through the bottle
    m = geometry.measure(depth, cam, rc.box_of(mask), "cylinder")
    assert m is not None and m.points == 0
    np.testing.assert_allclose(m.size_m, (2 * r, 2 * r, h), atol=0.006)
    np.testing.assert_allclose(m.position_m, (0.5, -0.25, TABLE_Z + h / 2), atol=0.006)


def test_a_bottle_with_a_melon_behind_it_is_measured_where_it_stands() -> None:
    """Depth through a clear bottle shows what stands behind it: with a 20 cm sphere there, the
    points in the bottle's box are the sphere's. A see-through class is measured by its box
    standing on the support seen around it; measured by its box's depth it was put where the
    sphere is (Table 4 scene: 22 cm off)."""
    cam = rc.look_at(EYE, (0.6, 0.0, TABLE_Z))
    r, h = 0.03, 0.20
    bottle_xy = (0.5, -0.25)
    # the melon on the line of sight through the bottle, 25 cm behind it
    ray = np.subtract((*bottle_xy, TABLE_Z + 0.1), EYE)
    ray_xy = ray[:2] / np.linalg.norm(ray[:2])
    melon = (bottle_xy[0] + 0.25 * ray_xy[0], bottle_xy[1] + 0.25 * ray_xy[1], TABLE_Z + 0.1)
    table = rc.plane(cam, TABLE_Z)
    behind, _ = rc.scene(table, rc.sphere(cam, melon, 0.1))
    _, mask = rc.scene(behind, rc.cylinder(cam, bottle_xy, r, TABLE_Z, TABLE_Z + h))
    box = rc.box_of(mask)
    m = geometry.measure(behind, cam, box, "cylinder", see_through=True)
    assert m is not None
    np.testing.assert_allclose(m.size_m, (2 * r, 2 * r, h), atol=0.006)
    np.testing.assert_allclose(m.position_m, (*bottle_xy, TABLE_Z + h / 2), atol=0.006)
    by_depth = geometry.measure(behind, cam, box, "cylinder")
    assert by_depth is not None
    assert float(np.hypot(*np.subtract(by_depth.position_m[:2], bottle_xy))) > 0.1


def test_refine_box_outlines_the_object_by_colour() -> None:
    rgb = np.zeros((rc.HEIGHT, rc.WIDTH, 3), np.uint8)
    rgb[:] = (140, 90, 50)  # a wooden table
    rgb[40:82, 198:222] = (70, 150, 230)  # a blue bottle
    refined = geometry.refine_box(rgb, (201.0, 43.0, 219.0, 79.0))  # the detector's, a bit tight
    np.testing.assert_allclose(refined, (198, 40, 222, 82), atol=1.0)


def test_a_sphere_seen_over_a_wall_is_fitted_despite_the_wall_in_its_box() -> None:
    """An apple in a box: its box holds the front wall's top too; the fit must ignore it."""
    cam = rc.look_at(EYE, (0.6, 0.0, 0.0))
    centre = (0.6, 0.0, 0.056)
    wall = rc.box(cam, (0.5, -0.15, 0.0), (0.512, 0.15, 0.085))
    apple = rc.sphere(cam, centre, 0.04)
    depth, _ = rc.scene(rc.plane(cam, 0.016), wall, apple)
    _, apple_mask = rc.scene(np.minimum(rc.plane(cam, 0.016), wall), apple)
    x0, y0, x1, y1 = rc.box_of(apple_mask)
    m = geometry.measure(depth, cam, (x0, y0, x1, y1 + 3), "sphere")  # 3 rows of wall included
    assert m is not None
    np.testing.assert_allclose(m.position_m, centre, atol=0.004)
    np.testing.assert_allclose(m.size_m, (0.08,) * 3, atol=0.004)


DRAWER_FRAMES = Path(__file__).resolve().parents[1] / "data" / "drawer_apple_frames.npz"
"""Twelve frames of scene 4's robot camera (seed 0) through the camera model, just after the
drawer was opened, cropped to the apple's neighbourhood: depth in the z16 stream's millimetres,
the believed camera poses, the detector's apple boxes, and where the apple really was
(`tests/data/make_drawer_apple_frames.py` writes them)."""


def test_a_sphere_in_an_open_drawer_whose_front_is_level_with_its_top() -> None:
    """The drawer's front hides its floor, and the front's top edge is as high as the apple's
    top: under depth noise that edge and the apple's cap make one layer, seen around the box,
    that looks like a support with nothing on it. Depth in the box is a sphere of the outline's
    size, so the apple is measured, not stood on the edge (as it was in half of these frames,
    7 cm in front of and 6 cm above itself)."""
    data = np.load(DRAWER_FRAMES)
    fx, fy, cx, cy = data["intrinsics"]
    apple = data["apple_m"]
    for depth_mm, pose, box in zip(
        data["depth_mm"], data["world_T_camera"], data["box_px"], strict=True
    ):
        cam = pinhole.Camera(fx, fy, cx, cy, pose)
        m = geometry.measure(depth_mm.astype(np.float32) / 1000, cam, tuple(box), "sphere")
        assert m is not None
        assert np.linalg.norm(np.subtract(m.position_m, apple)) < 0.025, m
        assert m.size_m[0] == pytest.approx(0.08, abs=0.02), m


@pytest.mark.parametrize(("r", "x"), [(0.04, 0.55), (0.10, 0.7), (0.03, 0.45)])
def test_a_sphere_depth_looks_through_under_noise_stands_on_the_table(r: float, x: float) -> None:
    """A sphere's box over nothing but table depth (a glass ball): a plane, never taken for the
    sphere itself, whatever the camera model's noise draws."""
    from simulator.sensor import SensorModel

    cam = rc.look_at(EYE, (0.6, 0.0, TABLE_Z))
    table = rc.plane(cam, TABLE_Z)
    _, mask = rc.scene(table, rc.sphere(cam, (x, 0.05, TABLE_Z + r), r))
    depth, _ = rc.scene(table, table)
    rgb = np.full((rc.HEIGHT, rc.WIDTH, 3), 128, np.uint8)
    for seed in range(6):
        noisy = SensorModel().apply_depth(
            depth.astype(np.float32), rgb, np.random.default_rng(seed)
        )
        m = geometry.measure(noisy, cam, rc.box_of(mask), "sphere")
        assert m is not None and m.points == 0, (seed, m)  # stood on the support from its box
        np.testing.assert_allclose(m.position_m, (x, 0.05, TABLE_Z + r), atol=0.006)


def test_refine_box_keeps_a_box_that_leaves_no_background_around_it() -> None:
    """A box that fills the frame (an object right in front of the camera) grows past every
    edge: GrabCut has no background to learn from and raised (evaluation seed 13000 with the
    stage-3 weights); the box is kept as the detector gave it."""
    rng = np.random.default_rng(0)
    rgb = rng.integers(0, 255, (240, 320, 3), dtype=np.uint8)
    for box in ((0.0, 0.0, 320.0, 240.0), (2.0, 1.0, 318.0, 239.0)):
        assert geometry.refine_box(rgb, box) == box
