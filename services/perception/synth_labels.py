"""Labels of the training and evaluation renders, from MuJoCo's segmentation and the geoms:
each instance's tight pixel box, its centre and size (ground truth: for training labels and for
measuring accuracy only, never for answering a query)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import mujoco
import numpy as np
import numpy.typing as npt

MIN_VISIBLE_PX = 30
"""Instances with fewer visible pixels are not labelled (nobody can tell what they are)."""

FloatArray = npt.NDArray[np.float64]


@dataclass
class Instance:
    """One labelled object in a render."""

    label: str
    box_px: tuple[float, float, float, float]
    position_m: tuple[float, float, float]
    size_m: tuple[float, float, float]
    visible_px: int
    entity: str


@dataclass
class Sample:
    """One render with its labels."""

    rgb: npt.NDArray[np.uint8]
    depth_m: npt.NDArray[np.float32]
    intrinsics: tuple[float, float, float, float]
    world_T_camera: npt.NDArray[np.float64]
    """The camera pose the robot believes (the truth when rendered without a pose model)."""
    instances: list[Instance] = field(default_factory=list)
    true_world_T_camera: npt.NDArray[np.float64] | None = None
    """The camera's true pose (for measuring the sensor's share of a position error)."""


def instances(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    entity_of_geom: dict[int, tuple[str, str]],
    seg: npt.NDArray[np.int32],
) -> list[Instance]:
    """The labelled instances of a segmentation render: every entity with enough pixels."""
    geom_ids = np.where(seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seg[..., 0], -1)
    lut = np.full(model.ngeom + 1, -1, dtype=np.int32)
    entities = sorted({e for e, _ in entity_of_geom.values()})
    index = {e: i for i, e in enumerate(entities)}
    for g, (e, _) in entity_of_geom.items():
        lut[g] = index[e]
    ent_map = lut[geom_ids]  # -1 indexes the trailing -1 entry
    out = []
    for e in entities:
        ys, xs = np.nonzero(ent_map == index[e])
        if len(xs) < MIN_VISIBLE_PX:
            continue
        label = next(c for g, (en, c) in entity_of_geom.items() if en == e)
        pos, size = ground_truth(model, data, entity_of_geom, e)
        out.append(
            Instance(
                label=label,
                box_px=(
                    float(xs.min()),
                    float(ys.min()),
                    float(xs.max() + 1),
                    float(ys.max() + 1),
                ),
                position_m=pos,
                size_m=size,
                visible_px=len(xs),
                entity=e,
            )
        )
    return out


def ground_truth(
    model: mujoco.MjModel,
    data: mujoco.MjData,
    entity_of_geom: dict[int, tuple[str, str]],
    entity: str,
) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """Centre (world) and L x W x H of an entity's geoms, in its own yaw frame."""
    m, d = model, data
    geoms = [g for g, (e, _) in entity_of_geom.items() if e == entity]
    root = int(m.geom_bodyid[geoms[0]])
    while int(m.body_parentid[root]) > 0:
        root = int(m.body_parentid[root])
    frame = np.array(d.xmat[root]).reshape(3, 3)
    origin = np.array(d.xpos[root])
    local = np.concatenate([_geom_points(m, d, g, origin, frame) for g in geoms])
    lo, hi = local.min(axis=0), local.max(axis=0)
    centre = origin + frame @ ((lo + hi) / 2)
    ext = hi - lo
    length, width = max(ext[0], ext[1]), min(ext[0], ext[1])
    return (
        (float(centre[0]), float(centre[1]), float(centre[2])),
        (float(length), float(width), float(ext[2])),
    )


def _geom_points(
    m: mujoco.MjModel, d: mujoco.MjData, g: int, origin: FloatArray, frame: FloatArray
) -> FloatArray:
    """Points in the entity frame whose bounding box is the geom's (exact but for ellipsoids)."""
    pos = (np.array(d.geom_xpos[g]) - origin) @ frame
    rot = frame.T @ np.array(d.geom_xmat[g]).reshape(3, 3)
    size = m.geom_size[g]
    kind = int(m.geom_type[g])
    axes = np.concatenate([np.eye(3), -np.eye(3)])
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        sphere: FloatArray = pos + axes * size[0]
        return sphere
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        ends = [pos + rot[:, 2] * size[1], pos - rot[:, 2] * size[1]]
        capsule: FloatArray = np.concatenate([e + axes * size[0] for e in ends])
        return capsule
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        r, h = size[0], size[1]
        ang = np.linspace(0, 2 * math.pi, 72, endpoint=False)
        ring = np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros_like(ang)], axis=1)
        up = np.array([0.0, 0.0, h])
        out: FloatArray = pos + np.concatenate([ring + up, ring - up]) @ rot.T
        return out
    half = size[:3] if kind == mujoco.mjtGeom.mjGEOM_BOX else m.geom_aabb[g][3:]
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    box: FloatArray = pos + corners @ rot.T
    return box
