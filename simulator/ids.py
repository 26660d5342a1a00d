"""MuJoCo ids of everything the simulator and the executor touch, resolved from names.py and the
scene once per load (`resolve_ids`): the robot's joints, actuators and bodies, the cameras, the
objects' bodies and grasp constraints, and each lid's or drawer's joint (`Articulation`), with
the walk from a body to the scene entity it belongs to (`entity_of_body`)."""

from __future__ import annotations

from dataclasses import dataclass, field

import mujoco

from simulator import kinematics, names
from simulator.compose import ComposedScene


@dataclass(frozen=True)
class Articulation:
    """A box lid hinge or a drawer slide, resolved to ids."""

    container_id: str
    kind: str
    """`lid` or `drawer`."""
    qpos_adr: int
    dof_adr: int
    range_min: float
    range_max: float
    moving_body: int
    handle_geom: int
    handle_site: int
    eq_id: int

    def qpos_at(self, fraction: float) -> float:
        """The joint position `fraction` of the way open (0 closed, 1 fully open)."""
        return self.range_min + fraction * (self.range_max - self.range_min)


@dataclass(frozen=True)
class ArmIds:
    """One arm's joints, actuators, fingers and grasp site (`kinematics.ArmNames`)."""

    qpos: list[int]
    dof: list[int]
    act: list[int]
    finger_qpos: list[int]
    finger_act: list[int]
    finger_geoms: list[int]
    gripper_body: int
    grasp_site: int


@dataclass
class Ids:
    """MuJoCo ids of everything the executor touches, resolved once per load."""

    base_qpos: list[int]
    base_dof: list[int]
    base_act: list[int]
    base_body: int
    arm_qpos: list[int]
    arm_dof: list[int]
    arm_act: list[int]
    finger_qpos: list[int]
    finger_act: list[int]
    finger_geoms: list[int]
    gripper_body: int
    grasp_site: int
    chassis_geom: int
    cameras: dict[str, int]
    object_body: dict[str, int]
    object_qpos: dict[str, int]
    articulations: dict[str, Articulation]
    robot_bodies: set[int] = field(default_factory=set)
    arms: list[ArmIds] = field(default_factory=list)
    """Every arm, the primary one first (the `arm_*`, `finger_*`, `gripper_body` and
    `grasp_site` fields above are the primary arm's)."""


def _id(model: mujoco.MjModel, obj: mujoco.mjtObj, name: str) -> int:
    i = int(mujoco.mj_name2id(model, obj, name))
    if i < 0:
        raise KeyError(f"MuJoCo model has no {obj.name} named {name!r}")
    return i


def resolve_ids(model: mujoco.MjModel, composed: ComposedScene) -> Ids:
    """Resolve every name of names.py and of the scene to ids."""
    j = mujoco.mjtObj.mjOBJ_JOINT
    a = mujoco.mjtObj.mjOBJ_ACTUATOR
    g = mujoco.mjtObj.mjOBJ_GEOM
    b = mujoco.mjtObj.mjOBJ_BODY
    s = mujoco.mjtObj.mjOBJ_SITE
    e = mujoco.mjtObj.mjOBJ_EQUALITY

    def qadr(name: str) -> int:
        return int(model.jnt_qposadr[_id(model, j, name)])

    def dadr(name: str) -> int:
        return int(model.jnt_dofadr[_id(model, j, name)])

    arts: dict[str, Articulation] = {}
    for ent_id, placed in composed.furniture.items():
        if placed.template.has_lid:
            jid = _id(model, j, names.lid_hinge(ent_id))
            moving = _id(model, b, names.lid_body(ent_id))
            kind = "lid"
        elif placed.template.is_drawer:
            jid = _id(model, j, names.drawer_slide(ent_id))
            moving = _id(model, b, ent_id)
            kind = "drawer"
        else:
            continue
        arts[ent_id] = Articulation(
            container_id=ent_id,
            kind=kind,
            qpos_adr=int(model.jnt_qposadr[jid]),
            dof_adr=int(model.jnt_dofadr[jid]),
            range_min=float(model.jnt_range[jid][0]),
            range_max=float(model.jnt_range[jid][1]),
            moving_body=moving,
            handle_geom=_id(model, g, names.handle_geom(ent_id)),
            handle_site=_id(model, s, names.handle_site(ent_id)),
            eq_id=_id(model, e, names.grasp_eq(ent_id)),
        )
    base_body = _id(model, b, names.BASE_BODY)
    robot_bodies = {
        i
        for i in range(model.nbody)
        if int(model.body_rootid[i]) == int(model.body_rootid[base_body])
    }
    arms = [
        ArmIds(
            qpos=[qadr(n) for n in k.names.joints],
            dof=[dadr(n) for n in k.names.joints],
            act=[_id(model, a, n) for n in k.names.actuators],
            finger_qpos=[qadr(n) for n in k.names.finger_joints],
            finger_act=[_id(model, a, n) for n in k.names.finger_actuators],
            finger_geoms=[_id(model, g, n) for n in k.names.finger_geoms],
            gripper_body=_id(model, b, k.names.gripper_body),
            grasp_site=_id(model, s, k.names.grasp_site),
        )
        for k in kinematics.for_model(composed.scene.robot.model).arms
    ]
    primary = arms[0]
    return Ids(
        base_qpos=[qadr(n) for n in names.BASE_JOINTS],
        base_dof=[dadr(n) for n in names.BASE_JOINTS],
        base_act=[_id(model, a, n) for n in names.BASE_ACTUATORS],
        base_body=base_body,
        arm_qpos=primary.qpos,
        arm_dof=primary.dof,
        arm_act=primary.act,
        finger_qpos=primary.finger_qpos,
        finger_act=primary.finger_act,
        finger_geoms=primary.finger_geoms,
        gripper_body=primary.gripper_body,
        grasp_site=primary.grasp_site,
        chassis_geom=_id(model, g, names.BASE_CHASSIS_GEOM),
        cameras={c: _id(model, mujoco.mjtObj.mjOBJ_CAMERA, c) for c in names.CAMERAS},
        object_body={o: _id(model, b, o) for o in composed.objects},
        object_qpos={o: qadr(names.free_joint(o)) for o in composed.objects},
        articulations=arts,
        robot_bodies=robot_bodies,
        arms=arms,
    )


def entity_of_body(model: mujoco.MjModel, composed: ComposedScene, body: int) -> str | None:
    """The scene entity (furniture or object id) a body belongs to: the body or its nearest
    ancestor named by an entity (a lid counts as its box's); None for the world body, the robot
    and strays."""
    lids = {names.lid_body(cid): cid for cid in composed.furniture}
    while body > 0:
        name = str(mujoco.mj_id2name(model, mujoco.mjtObj.mjOBJ_BODY, body))
        if name in composed.furniture or name in composed.objects:
            return name
        if name in lids:
            return lids[name]
        body = int(model.body_parentid[body])
    return None
