"""What a viewer needs of the world: the static geometry of every body, and the moving bodies'
poses. Read from the MuJoCo model and state; it never changes either."""

from __future__ import annotations

import mujoco
import numpy as np

from schemas.viz import BodyPoses, SceneGeometry, VizBody, VizGeom
from simulator.world import World

_SHAPES = {
    int(mujoco.mjtGeom.mjGEOM_PLANE): "plane",
    int(mujoco.mjtGeom.mjGEOM_SPHERE): "sphere",
    int(mujoco.mjtGeom.mjGEOM_CAPSULE): "capsule",
    int(mujoco.mjtGeom.mjGEOM_ELLIPSOID): "ellipsoid",
    int(mujoco.mjtGeom.mjGEOM_CYLINDER): "cylinder",
    int(mujoco.mjtGeom.mjGEOM_BOX): "box",
    int(mujoco.mjtGeom.mjGEOM_MESH): "mesh",
}
VISIBLE_GROUPS = (0, 1, 2)
"""The geom groups MuJoCo's own viewer shows by default."""


def _pose(pos: np.ndarray, quat: np.ndarray) -> list[float]:
    return [float(v) for v in pos] + [float(v) for v in quat]


def _material_rgba(model: mujoco.MjModel, mat: int) -> np.ndarray:
    """A material's colour, times the mean colour of its RGB texture when it has one."""
    rgba = np.array(model.mat_rgba[mat], dtype=np.float64)
    texid = np.atleast_1d(model.mat_texid[mat])
    role = int(mujoco.mjtTextureRole.mjTEXROLE_RGB)
    tex = int(texid[role]) if len(texid) > role else int(texid[0])
    if tex >= 0:
        channels = int(model.tex_nchannel[tex])
        start = int(model.tex_adr[tex])
        count = int(model.tex_height[tex]) * int(model.tex_width[tex]) * channels
        pixels = model.tex_data[start : start + count].reshape(-1, channels)
        rgba[: min(3, channels)] *= pixels[:, :3].mean(axis=0) / 255.0
    return rgba


def _geom(model: mujoco.MjModel, g: int) -> VizGeom | None:
    shape = _SHAPES.get(int(model.geom_type[g]))
    rgba = model.geom_rgba[g]
    mat = int(model.geom_matid[g])
    if mat >= 0:
        rgba = _material_rgba(model, mat)
    if shape is None or rgba[3] <= 0 or int(model.geom_group[g]) not in VISIBLE_GROUPS:
        return None
    name = mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_GEOM, g) or f"geom{g}"
    out = VizGeom(
        name=name,
        shape=shape,
        size_m=[float(v) for v in model.geom_size[g]],
        body_T_geom=_pose(model.geom_pos[g], model.geom_quat[g]),
        rgba=[float(v) for v in rgba],
    )
    if shape == "mesh":
        mesh = int(model.geom_dataid[g])
        v0, nv = int(model.mesh_vertadr[mesh]), int(model.mesh_vertnum[mesh])
        f0, nf = int(model.mesh_faceadr[mesh]), int(model.mesh_facenum[mesh])
        out.vertices_m = model.mesh_vert[v0 : v0 + nv].astype(float).tolist()
        out.faces = model.mesh_face[f0 : f0 + nf].astype(int).tolist()
    return out


def moving_bodies(world: World) -> list[int]:
    """Bodies with a joint between them and the world (the robot, lids, drawers, objects)."""
    model = world.model
    return [b for b in range(1, model.nbody) if int(model.body_weldid[b]) != 0]


def scene_geometry(world: World, generation: int) -> SceneGeometry:
    """Every body with visible geoms, its pose now, and whether it moves."""
    model, data = world.model, world.data
    moving = set(moving_bodies(world))
    bodies: list[VizBody] = []
    for b in range(model.nbody):
        first, count = int(model.body_geomadr[b]), int(model.body_geomnum[b])
        geoms = [geom for g in range(first, first + count) if (geom := _geom(model, g))]
        if not geoms:
            continue
        bodies.append(
            VizBody(
                name=world.body_name(b),
                entity=world.owner_of_body(b) or "world",
                moving=b in moving,
                world_T_body=_pose(data.xpos[b], data.xquat[b]),
                geoms=geoms,
            )
        )
    return SceneGeometry(
        scene=world.scene.name, generation=generation, stamp_s=world.time_s, bodies=bodies
    )


def body_poses(world: World, generation: int, bodies: list[int]) -> BodyPoses:
    """The poses of `bodies` now."""
    data = world.data
    return BodyPoses(
        stamp_s=world.time_s,
        generation=generation,
        names=[world.body_name(b) for b in bodies],
        world_T_body=[_pose(data.xpos[b], data.xquat[b]) for b in bodies],
    )
