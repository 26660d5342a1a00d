"""The support under an object seen from afar: the object's own top is not it."""

from __future__ import annotations

import math
import random

import numpy as np

from bench.perception import containers
from services.perception import geometry, pinhole
from simulator.world import World

APPLE_BOX_PX = (146.0, 74.6, 155.4, 82.7)
"""The shipped detector's box around the apple in this frame (its cap over the front wall,
about 9 x 8 pixels, with the wall's rim in its lower rows)."""


def test_an_apple_cap_over_a_box_wall_is_not_taken_for_its_support() -> None:
    """An apple in an opened box seen from the box's stand-off, 1.4 m away (the ninth room
    `bench/perception/containers.py` draws for a box facing +x). Only the apple's cap shows
    over the front wall; it is the lowest flat layer inside the box and is seen nowhere around
    it, so it is the apple's top: what is left above it would be the wall's rim alone."""
    rng = random.Random(7)
    scene = [containers._room(rng, "box", "west") for _ in range(9)][8]
    w = World(scene, seed=None)
    try:
        f = w.render("robot_cam")
        k = f.intrinsics
        cam = pinhole.Camera(k.fx, k.fy, k.cx, k.cy, f.world_T_camera)
        m = geometry.measure(f.depth_m, cam, APPLE_BOX_PX, "sphere", rgb=f.rgb)
        truth = w.object_position_m("apple_1")
    finally:
        w.close()
    assert m is not None
    assert math.dist(m.position_m, truth) < 0.03, (m.position_m, truth)
    assert m.support_z_m is None or m.support_z_m < float(truth[2]), m.support_z_m
    np.testing.assert_array_less(m.size_m, 0.12)
