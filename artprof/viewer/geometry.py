"""The world as Rerun draws it: MuJoCo geoms as Rerun shapes, and depth as a coloured point cloud.

The executor describes its bodies once (`schemas.viz.SceneGeometry`) and streams the poses
of the moving ones (`BodyPoses`); each body becomes one entity whose `Transform3D` follows its
pose, with its geoms batched per shape in the body's frame.
"""

from __future__ import annotations

from collections import defaultdict
from typing import Any

import numpy as np
import numpy.typing as npt
import rerun as rr

from schemas.viz import BodyPoses, SceneGeometry, VizBody, VizGeom

SCENE_ROOT = "world/scene"
PLANE_HALF_EXTENT_M = 5.0
"""How far an infinite MuJoCo plane (size 0) is drawn."""
PLANE_HALF_THICKNESS_M = 0.001


def body_path(body: VizBody) -> str:
    """The entity of one body: `world/scene/<entity>/<body>`."""
    return f"{SCENE_ROOT}/{_part(body.entity)}/{_part(body.name)}"


def _part(name: str) -> str:
    return str(rr.escape_entity_path_part(name))


def _xyzw(wxyz: list[float] | npt.NDArray[np.float64]) -> list[float]:
    w, x, y, z = (float(v) for v in wxyz)
    return [x, y, z, w]


def _rotate(wxyz: npt.NDArray[np.float64], v: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
    """Rotate vector `v` by the unit quaternion `wxyz`."""
    w, q = wxyz[0], wxyz[1:]
    t = 2.0 * np.cross(q, v)
    return np.asarray(v + w * t + np.cross(q, t), dtype=np.float64)


def transform(pose: list[float]) -> rr.Transform3D:
    """`x, y, z, qw, qx, qy, qz` as a Rerun transform."""
    return rr.Transform3D(translation=pose[:3], quaternion=rr.Quaternion(xyzw=_xyzw(pose[3:7])))


def _colour(geom: VizGeom) -> list[int]:
    return [round(255 * min(max(c, 0.0), 1.0)) for c in geom.rgba]


def _placed(geoms: list[VizGeom]) -> dict[str, Any]:
    """What every shape batch shares: each geom's rotation in the body frame, colour, solid."""
    return {
        "quaternions": [rr.Quaternion(xyzw=_xyzw(g.body_T_geom[3:])) for g in geoms],
        "colors": [_colour(g) for g in geoms],
        "fill_mode": rr.components.FillMode.Solid,
    }


def geom_archetypes(body: VizBody) -> list[tuple[str, Any]]:
    """(sub-path, archetype) pairs drawing a body's geoms in its frame, one batch per shape."""
    groups: dict[str, list[VizGeom]] = defaultdict(list)
    out: list[tuple[str, Any]] = []
    for geom in body.geoms:
        if geom.shape == "mesh":
            out.append((f"mesh/{_part(geom.name)}", _mesh(geom)))
        else:
            groups[geom.shape].append(geom)
    boxes = groups["box"] + groups["plane"]
    if boxes:
        out.append(
            (
                "boxes",
                rr.Boxes3D(
                    half_sizes=[_box_half_size(g) for g in boxes],
                    centers=[_plane_centre(g) for g in boxes],
                    **_placed(boxes),
                ),
            )
        )
    round_ = groups["sphere"] + groups["ellipsoid"]
    if round_:
        out.append(
            (
                "ellipsoids",
                rr.Ellipsoids3D(
                    half_sizes=[
                        [g.size_m[0]] * 3 if g.shape == "sphere" else g.size_m[:3] for g in round_
                    ],
                    centers=[g.body_T_geom[:3] for g in round_],
                    **_placed(round_),
                ),
            )
        )
    cylinders = groups["cylinder"]
    if cylinders:
        out.append(
            (
                "cylinders",
                rr.Cylinders3D(
                    lengths=[2 * g.size_m[1] for g in cylinders],
                    radii=[g.size_m[0] for g in cylinders],
                    centers=[g.body_T_geom[:3] for g in cylinders],
                    **_placed(cylinders),
                ),
            )
        )
    capsules = groups["capsule"]
    if capsules:
        # Rerun's capsule runs from its origin along +z; MuJoCo's is centred on the geom
        starts = [
            np.asarray(g.body_T_geom[:3])
            + _rotate(np.asarray(g.body_T_geom[3:]), np.array([0.0, 0.0, -g.size_m[1]]))
            for g in capsules
        ]
        out.append(
            (
                "capsules",
                rr.Capsules3D(
                    lengths=[2 * g.size_m[1] for g in capsules],
                    radii=[g.size_m[0] for g in capsules],
                    translations=starts,
                    **_placed(capsules),
                ),
            )
        )
    return out


def _box_half_size(geom: VizGeom) -> list[float]:
    if geom.shape == "plane":
        sx, sy = (s if s > 0 else PLANE_HALF_EXTENT_M for s in geom.size_m[:2])
        return [sx, sy, PLANE_HALF_THICKNESS_M]
    return geom.size_m[:3]


def _plane_centre(geom: VizGeom) -> list[float]:
    """A plane is drawn as a thin box whose top is the plane."""
    if geom.shape != "plane":
        return geom.body_T_geom[:3]
    down = _rotate(np.asarray(geom.body_T_geom[3:]), np.array([0.0, 0.0, -PLANE_HALF_THICKNESS_M]))
    return list(np.asarray(geom.body_T_geom[:3]) + down)


def _mesh(geom: VizGeom) -> rr.Mesh3D:
    rotation = np.asarray(geom.body_T_geom[3:])
    vertices = np.array(
        [_rotate(rotation, np.asarray(v)) for v in geom.vertices_m], dtype=np.float64
    ).reshape(-1, 3) + np.asarray(geom.body_T_geom[:3])
    return rr.Mesh3D(
        vertex_positions=vertices,
        triangle_indices=np.asarray(geom.faces, dtype=np.uint32).reshape(-1, 3),
        albedo_factor=_colour(geom),
    )


def log_geometry(rec: rr.RecordingStream, geometry: SceneGeometry) -> dict[str, str]:
    """Log every body's shapes (static) and its pose now; returns body name -> entity path.

    A static body's pose is static; a moving body's pose is logged on the timeline, since Rerun
    lets static data override every later temporal value.
    """
    paths: dict[str, str] = {}
    for body in geometry.bodies:
        path = body_path(body)
        paths[body.name] = path
        rec.log(path, transform(body.world_T_body), static=not body.moving)
        for sub, archetype in geom_archetypes(body):
            rec.log(f"{path}/{sub}", archetype, static=True)
    return paths


def log_poses(rec: rr.RecordingStream, poses: BodyPoses, paths: dict[str, str]) -> int:
    """Move each known body to its pose; returns how many moved."""
    moved = 0
    for name, pose in zip(poses.names, poses.world_T_body, strict=False):
        path = paths.get(name)
        if path is not None:
            rec.log(path, transform(pose))
            moved += 1
    return moved


def depth_points(
    depth_m: npt.NDArray[np.float32],
    rgb: npt.NDArray[np.uint8],
    intrinsics: tuple[float, float, float, float],
    world_T_camera: npt.NDArray[np.float64],
    stride: int = 2,
    max_depth_m: float = 8.0,
) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.uint8]]:
    """Back-project every `stride`-th pixel with valid depth into the world, with its colour.

    `intrinsics` is (fx, fy, cx, cy) of the OpenCV optical frame that `world_T_camera` places.
    """
    fx, fy, cx, cy = intrinsics
    z = depth_m[::stride, ::stride].astype(np.float64)
    v, u = np.mgrid[0 : depth_m.shape[0] : stride, 0 : depth_m.shape[1] : stride]
    valid = np.isfinite(z) & (z > 0.0) & (z < max_depth_m)
    z, u, v = z[valid], u[valid] + 0.5, v[valid] + 0.5
    camera_xyz = np.stack([(u - cx) * z / fx, (v - cy) * z / fy, z], axis=1)
    world_xyz = camera_xyz @ world_T_camera[:3, :3].T + world_T_camera[:3, 3]
    colours = rgb[::stride, ::stride][valid]
    return world_xyz.astype(np.float32), np.ascontiguousarray(colours, dtype=np.uint8)
