"""Viewer channels of the executor: the scene's geometry once, then the poses of the bodies
that move. For viewers and recorders only (the simulator's own picture of the world): no
service plans with them, and the deployment's access control lets no service login read them
(docs/deploy.md). Keys are suffixes under the prefix, like `schemas.executor`'s.
"""

from __future__ import annotations

from typing import Final

import msgspec

VIZ_GEOMETRY_KEY: Final = "executor/viz/geometry"
"""Query `VizGeometryRequest` (empty) -> `SceneGeometry`; also published once per scene load or
reset. For viewers and recorders only: it is the simulator's own picture of the world, so the
deployment's access control lets no service login read it (docs/deploy.md)."""
VIZ_POSES_KEY: Final = "executor/viz/poses"
"""Publication: `BodyPoses` of every body that can move, at the executor's `viz_rate_hz`. For
viewers and recorders only, like `VIZ_GEOMETRY_KEY`."""


class VizGeometryRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Empty."""


class VizGeom(msgspec.Struct):
    """One MuJoCo geom as a viewer draws it, in its body's frame."""

    name: str
    """The geom's MuJoCo name, or `geom<id>` when it has none."""
    shape: str
    """`box`, `sphere`, `cylinder`, `capsule`, `ellipsoid`, `plane` or `mesh`."""
    size_m: list[float]
    """MuJoCo's `geom_size`: box and ellipsoid half-extents; sphere radius; cylinder and capsule
    radius, half-length (along the geom's z); plane half-extents in x, y (0: infinite)."""
    body_T_geom: list[float]
    """Pose in the body frame: x, y, z (m), then the quaternion w, x, y, z."""
    rgba: list[float]
    """Colour, 0-1 (the material's colour when the geom has a material)."""
    vertices_m: list[list[float]] = []
    """Mesh only: vertices in the geom frame."""
    faces: list[list[int]] = []
    """Mesh only: triangles as vertex indices."""


class VizBody(msgspec.Struct):
    """A MuJoCo body and its visible geoms."""

    name: str
    entity: str
    """What it belongs to: `robot`, a scene entity (`table_1`, `box_1`, `apple_1`) or `world`."""
    moving: bool
    """It has a joint between it and the world: its pose comes in `BodyPoses`."""
    world_T_body: list[float]
    """Pose at the time of `SceneGeometry.stamp_s`: x, y, z (m), quaternion w, x, y, z."""
    geoms: list[VizGeom]


class SceneGeometry(msgspec.Struct):
    """Everything a viewer needs to draw the world once; poses then come in `BodyPoses`."""

    scene: str
    generation: int
    """Counts scene loads and resets; `BodyPoses` of another generation belong to another world."""
    stamp_s: float
    bodies: list[VizBody]


class BodyPoses(msgspec.Struct):
    """Poses of the bodies that can move, in the order of `names`."""

    stamp_s: float
    """Simulation time, seconds."""
    generation: int
    names: list[str]
    world_T_body: list[list[float]]
    """Per body: x, y, z (m), quaternion w, x, y, z."""
