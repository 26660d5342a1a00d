"""The world as the recording draws it: the executor's viewer geometry and poses, the shapes they
become in Rerun, and the robot camera's depth as points in the world."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest

from artprof.viewer import geometry as rr_geometry
from schemas.viz import VizBody, VizGeom
from services.executor.actions import Executor
from services.executor.viz import body_poses, moving_bodies, scene_geometry
from simulator.scene import scene_path
from simulator.world import World


@pytest.fixture(scope="module")
def scene1() -> Iterator[Executor]:
    ex = Executor(World(scene_path(1), seed=0))
    yield ex
    ex.world.close()


def test_every_visible_geom_is_described_with_its_body(scene1: Executor) -> None:
    world = scene1.world
    geometry = scene_geometry(world, generation=1)
    bodies = {b.name: b for b in geometry.bodies}
    model = world.model
    visible = sum(1 for g in range(model.ngeom) if model.geom_rgba[g][3] > 0)
    assert sum(len(b.geoms) for b in geometry.bodies) == visible
    # the robot's links are there and move; furniture stands; the apple is a free body
    for link in ("base", "arm_link1", "arm_link2", "gripper", "finger_left", "finger_right"):
        assert bodies[link].entity == "robot" and bodies[link].moving
    assert bodies["table_1"].entity == "table_1" and not bodies["table_1"].moving
    assert bodies["apple_1"].moving
    shapes = {g.shape for b in geometry.bodies for g in b.geoms}
    assert {"box", "cylinder", "sphere", "plane"} <= shapes
    floor = next(g for g in bodies["world"].geoms if g.shape == "plane")
    assert floor.size_m[0] > 1.0
    # the floor's checker texture (0.62/0.52 grey-beige squares) gives its colour, not white
    assert floor.rgba[:3] == pytest.approx([0.57, 0.55, 0.51], abs=0.01)
    assert floor.rgba[3] == 1.0


def test_poses_follow_the_robot_when_it_drives(scene1: Executor) -> None:
    world = scene1.world
    bodies = moving_bodies(world)
    before = body_poses(world, 1, bodies)
    result = scene1.navigate_to(target="plate_1")
    assert result.success, result.reason
    after = body_poses(world, 1, bodies)
    assert before.names == after.names
    moved = {
        name
        for name, p0, p1 in zip(after.names, before.world_T_body, after.world_T_body, strict=True)
        if math.dist(p0[:3], p1[:3]) > 0.05
    }
    assert {"base", "arm_link1", "gripper"} <= moved
    assert "apple_1" not in moved
    bx, by, _ = world.base_pose()
    base = after.world_T_body[after.names.index("base")]
    assert base[:2] == pytest.approx([bx, by], abs=1e-4)


def test_a_capsule_is_drawn_from_its_end_along_its_axis() -> None:
    # a capsule of half-length 0.2 m lying along the body's x axis (z rotated onto x)
    half = math.sqrt(0.5)
    geom = VizGeom(
        name="c",
        shape="capsule",
        size_m=[0.05, 0.2, 0.0],
        body_T_geom=[1.0, 0.0, 0.5, half, 0.0, half, 0.0],
        rgba=[1.0, 0.0, 0.0, 1.0],
    )
    body = VizBody(name="b", entity="robot", moving=True, world_T_body=[0.0] * 7, geoms=[geom])
    ((path, capsules),) = rr_geometry.geom_archetypes(body)
    assert path == "capsules"
    start = capsules.translations.as_arrow_array().to_pylist()[0]
    assert start == pytest.approx([0.8, 0.0, 0.5], abs=1e-6)
    assert capsules.lengths.as_arrow_array().to_pylist() == pytest.approx([0.4])


def test_depth_back_projects_to_a_plane_below_a_camera_looking_down() -> None:
    depth = np.full((6, 8), 2.0, dtype=np.float32)
    depth[0, 0] = 0.0  # a hole: no point
    rgb = np.zeros((6, 8, 3), dtype=np.uint8)
    rgb[..., 0] = 200
    # optical z along world -z, x along world x, y along world -y: looking straight down from 3 m
    world_T_camera = np.eye(4)
    world_T_camera[:3, :3] = np.diag([1.0, -1.0, -1.0])
    world_T_camera[:3, 3] = [1.0, 2.0, 3.0]
    points, colours = rr_geometry.depth_points(
        depth, rgb, (4.0, 4.0, 4.0, 3.0), world_T_camera, stride=1
    )
    assert points.shape == (47, 3) and colours.shape == (47, 3)
    assert np.allclose(points[:, 2], 1.0)
    assert (colours[:, 0] == 200).all()
    # the pixel whose centre is the principal point (4, 3) is straight below the camera
    centre = points[np.argmin(np.linalg.norm(points[:, :2] - [1.0 + 0.25, 2.0 - 0.25], axis=1))]
    assert centre[:2] == pytest.approx([1.0 + 0.5 * 2.0 / 4.0, 2.0 - 0.5 * 2.0 / 4.0])


def test_the_robot_camera_cloud_lies_on_the_room_not_under_the_floor(scene1: Executor) -> None:
    frame = scene1.world.render("robot_cam", 160, 120)
    k = frame.intrinsics
    points, _ = rr_geometry.depth_points(
        frame.depth_m, frame.rgb, (k.fx, k.fy, k.cx, k.cy), frame.world_T_camera
    )
    assert len(points) > 1000
    assert points[:, 2].min() > -0.02
    # most of what the camera sees ahead is the floor or furniture of the room
    assert np.mean(points[:, 2] < 1.5) > 0.9


def test_a_mesh_geom_is_described_and_drawn_in_its_body_frame() -> None:
    import mujoco

    from services.executor.viz import _geom

    model = mujoco.MjModel.from_xml_string(
        """
        <mujoco>
          <asset>
            <mesh name="tetra" vertex="0 0 0  1 0 0  0 1 0  0 0 1"/>
          </asset>
          <worldbody>
            <body name="b" pos="0 0 1">
              <freejoint/>
              <geom name="m" type="mesh" mesh="tetra" pos="0.5 0 0" rgba="0 0.5 1 1"/>
            </body>
          </worldbody>
        </mujoco>
        """
    )
    geom = _geom(model, 0)
    assert geom is not None and geom.shape == "mesh"
    assert len(geom.vertices_m) == 4 and len(geom.faces) == 4
    body = VizBody(name="b", entity="b", moving=True, world_T_body=[0.0] * 7, geoms=[geom])
    ((path, mesh),) = rr_geometry.geom_archetypes(body)
    assert path == "mesh/m"
    vertices = np.asarray(mesh.vertex_positions.as_arrow_array().to_pylist())
    # MuJoCo keeps a mesh's vertices in the geom frame; the geom's pose puts them in the body's
    pos, quat = np.asarray(geom.body_T_geom[:3]), np.asarray(geom.body_T_geom[3:])
    w, q = quat[0], quat[1:]
    expected = []
    for v in np.asarray(geom.vertices_m):
        t = 2.0 * np.cross(q, v)
        expected.append(v + w * t + np.cross(q, t) + pos)
    assert np.allclose(vertices, expected, atol=1e-6)
    # and the body frame holds the tetrahedron where the XML put it: corners 0.5 m along x
    assert vertices.min(axis=0) == pytest.approx([0.5, 0.0, 0.0], abs=1e-6)
    assert vertices.max(axis=0) == pytest.approx([1.5, 1.0, 1.0], abs=1e-6)
    assert mesh.triangle_indices.as_arrow_array().to_pylist() == geom.faces
