"""The simulated world: load a scene, reset it for a seed, step physics, render RGB-D, read state.

Reset is the only place that sets object poses (it recompiles the scene for the seed). Everything
after that moves through physics. Ground-truth readers (`object_position_m`, ...) are for the
actions' own checks of the world and for evaluation; they never move anything.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt

from services.executor import arm, names
from services.executor.errors import UnknownNameError
from services.executor.layout import check_layout
from services.executor.scene import ComposedScene, SceneFile, compose, load_scene

FloatArray = npt.NDArray[np.float64]

CONTROL_STEPS = 5
"""Physics steps per control tick (2 ms steps: 100 Hz control)."""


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
    object_eq: dict[str, int]
    articulations: dict[str, Articulation]
    robot_bodies: set[int] = field(default_factory=set)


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
        if placed.spec.template == "box":
            jid = _id(model, j, names.lid_hinge(ent_id))
            moving = _id(model, b, names.lid_body(ent_id))
            kind = "lid"
        elif placed.spec.template == "drawer":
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
    return Ids(
        base_qpos=[qadr(n) for n in names.BASE_JOINTS],
        base_dof=[dadr(n) for n in names.BASE_JOINTS],
        base_act=[_id(model, a, n) for n in names.BASE_ACTUATORS],
        base_body=base_body,
        arm_qpos=[qadr(n) for n in names.ARM_JOINTS],
        arm_dof=[dadr(n) for n in names.ARM_JOINTS],
        arm_act=[_id(model, a, n) for n in names.ARM_ACTUATORS],
        finger_qpos=[qadr(n) for n in names.FINGER_JOINTS],
        finger_act=[_id(model, a, n) for n in names.FINGER_ACTUATORS],
        finger_geoms=[_id(model, g, n) for n in names.FINGER_GEOMS],
        gripper_body=_id(model, b, names.GRIPPER_BODY),
        grasp_site=_id(model, s, names.GRASP_SITE),
        chassis_geom=_id(model, g, names.BASE_CHASSIS_GEOM),
        cameras={c: _id(model, mujoco.mjtObj.mjOBJ_CAMERA, c) for c in names.CAMERAS},
        object_body={o: _id(model, b, o) for o in composed.objects},
        object_qpos={o: qadr(names.free_joint(o)) for o in composed.objects},
        object_eq={o: _id(model, e, names.grasp_eq(o)) for o in composed.objects},
        articulations=arts,
        robot_bodies=robot_bodies,
    )


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of a rendered image, pixels (square pixels, centred principal point)."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int


@dataclass(frozen=True)
class Frame:
    """One RGB-D frame of a camera."""

    camera: str
    stamp_s: float
    rgb: npt.NDArray[np.uint8]
    """H x W x 3."""
    depth_m: npt.NDArray[np.float32]
    """H x W, metres along the optical axis."""
    intrinsics: Intrinsics
    world_T_camera: FloatArray
    """4 x 4, OpenCV optical frame (x right, y down, z forward) in the world."""


Observer = Callable[["World"], None]


class World:
    """A scene in MuJoCo: reset, step, render, read."""

    def __init__(self, scene: SceneFile | Path | str, seed: int | None = 0, realtime: bool = False):
        self.scene = scene if isinstance(scene, SceneFile) else load_scene(Path(scene))
        self.realtime = realtime
        """Pace stepping so sim time follows the wall clock (default: as fast as it goes)."""
        self._observers: list[tuple[float, list[float], Observer]] = []
        self._renderers: dict[tuple[int, int, bool], mujoco.Renderer] = {}
        self._pace_origin: tuple[float, float] | None = None
        self.reset(seed)

    # ----------------------------------------------------------------- lifecycle

    def reset(self, seed: int | None = None) -> None:
        """Rebuild the scene for `seed`: the one place that sets object and furniture poses."""
        self.seed = seed
        self.composed = compose(self.scene, seed)
        check_layout(self.composed)
        self.model = mujoco.MjModel.from_xml_string(self.composed.xml)
        self.data = mujoco.MjData(self.model)
        self.ids = resolve_ids(self.model, self.composed)
        self.close_renderers()
        x, y, yaw = self.composed.robot_start
        qb = self.ids.base_qpos
        self.data.qpos[qb[0]], self.data.qpos[qb[1]], self.data.qpos[qb[2]] = x, y, yaw
        for i, act in enumerate(self.ids.base_act):
            self.data.ctrl[act] = self.data.qpos[qb[i]]
        home = arm.carry_q()
        for i, q in enumerate(home):
            self.data.qpos[self.ids.arm_qpos[i]] = q
            self.data.ctrl[self.ids.arm_act[i]] = q
        for qa, act in zip(self.ids.finger_qpos, self.ids.finger_act, strict=True):
            self.data.qpos[qa] = 0.03
            self.data.ctrl[act] = 0.03
        mujoco.mj_forward(self.model, self.data)
        closed = {
            c: self.data.xpos[a.moving_body].copy() for c, a in self.ids.articulations.items()
        }
        for cid, frac in self.composed.open_fractions.items():
            art = self.ids.articulations[cid]
            self.data.qpos[art.qpos_adr] = art.range_min + frac * (art.range_max - art.range_min)
        mujoco.mj_forward(self.model, self.data)
        # an object whose scene parent is a drawer the scene opens starts inside the opened
        # drawer: it moves with the drawer's displacement (a box's lid moves nothing inside)
        for oid, placed in self.composed.objects.items():
            parent = placed.spec.parent
            holder = self.composed.furniture.get(parent) if parent is not None else None
            if parent is None or holder is None or holder.spec.template != "drawer":
                continue
            moved = self.data.xpos[self.ids.articulations[parent].moving_body] - closed[parent]
            q = self.ids.object_qpos[oid]
            self.data.qpos[q] += moved[0]
            self.data.qpos[q + 1] += moved[1]
        mujoco.mj_forward(self.model, self.data)
        for obs in self._observers:
            obs[1][0] = 0.0
        self._pace_origin = None
        # let objects settle onto their supports before anybody looks
        self.step(int(0.3 / self.model.opt.timestep))

    def close_renderers(self) -> None:
        for r in self._renderers.values():
            r.close()
        self._renderers.clear()

    def close(self) -> None:
        self.close_renderers()

    # ----------------------------------------------------------------- time

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    @property
    def timestep_s(self) -> float:
        return float(self.model.opt.timestep)

    def set_realtime(self, enabled: bool) -> None:
        """Pace stepping to the wall clock from now on (or stop pacing)."""
        self.realtime = enabled
        self._pace_origin = None

    def add_observer(self, period_s: float, observer: Observer) -> None:
        """Call `observer(world)` every `period_s` of sim time (checked after each step chunk)."""
        self._observers.append((period_s, [self.time_s], observer))

    def clear_observers(self) -> None:
        self._observers.clear()

    def step(self, n: int = 1) -> None:
        """Advance physics by `n` steps, then call the observers that are due."""
        mujoco.mj_step(self.model, self.data, nstep=n)
        for period, due, obs in self._observers:
            if self.data.time + 1e-9 >= due[0]:
                due[0] = max(due[0] + period, self.data.time)
                obs(self)
        if self.realtime:
            self._pace()

    def _pace(self) -> None:
        now = time.monotonic()
        if self._pace_origin is None:
            self._pace_origin = (now, self.time_s)
            return
        wall0, sim0 = self._pace_origin
        ahead = (self.time_s - sim0) - (now - wall0)
        if ahead > 0:
            time.sleep(ahead)
        elif ahead < -0.5:  # fell behind (slow renders): do not try to catch up in a burst
            self._pace_origin = (now, self.time_s)

    # ----------------------------------------------------------------- reading the world

    def base_pose(self) -> tuple[float, float, float]:
        """x_m, y_m, yaw_rad of the base, from its joints."""
        q = self.data.qpos
        b = self.ids.base_qpos
        return float(q[b[0]]), float(q[b[1]]), float(q[b[2]])

    def arm_q(self) -> FloatArray:
        return np.array([self.data.qpos[a] for a in self.ids.arm_qpos])

    def gripper_opening_m(self) -> float:
        """Distance between the finger pads."""
        return float(sum(self.data.qpos[a] for a in self.ids.finger_qpos))

    def grasp_site_m(self) -> FloatArray:
        return np.array(self.data.site_xpos[self.ids.grasp_site])

    def object_ids(self) -> list[str]:
        return sorted(self.ids.object_body)

    def object_position_m(self, object_id: str) -> FloatArray:
        """Ground truth (for checks and evaluation): an object's centre in the world."""
        body = self.ids.object_body.get(object_id)
        if body is None:
            raise UnknownNameError("object", object_id, list(self.ids.object_body))
        return np.array(self.data.xpos[body])

    def xpos_z(self, body: int) -> float:
        return float(self.data.xpos[body][2])

    def object_speed_m_s(self, object_id: str) -> float:
        adr = self.model.jnt_dofadr[self.model.body_jntadr[self.ids.object_body[object_id]]]
        return float(np.linalg.norm(self.data.qvel[adr : adr + 3]))

    def articulation_fraction(self, container_id: str) -> float:
        """Opening of a lid or drawer as a fraction of its joint range."""
        art = self.ids.articulations.get(container_id)
        if art is None:
            raise UnknownNameError("container", container_id, list(self.ids.articulations))
        q = float(self.data.qpos[art.qpos_adr])
        return (q - art.range_min) / (art.range_max - art.range_min)

    def articulation_fractions(self) -> dict[str, float]:
        return {cid: self.articulation_fraction(cid) for cid in sorted(self.ids.articulations)}

    def held_eq(self) -> int | None:
        """The active grasp constraint, if any."""
        for eq in range(self.model.neq):
            if self.data.eq_active[eq]:
                return eq
        return None

    def held_object(self) -> str | None:
        """Which object the grasp weld holds (ground truth, for checks)."""
        eq = self.held_eq()
        for oid, oeq in self.ids.object_eq.items():
            if oeq == eq:
                return oid
        return None

    def finger_contacts(self) -> tuple[set[int], set[int]]:
        """Geoms touched by the left and by the right finger."""
        left: set[int] = set()
        right: set[int] = set()
        fl, fr = self.ids.finger_geoms
        for k in range(self.data.ncon):
            c = self.data.contact[k]
            g1, g2 = int(c.geom1), int(c.geom2)
            if g1 == fl:
                left.add(g2)
            elif g2 == fl:
                left.add(g1)
            if g1 == fr:
                right.add(g2)
            elif g2 == fr:
                right.add(g1)
        return left, right

    def geoms_of_body(self, body: int) -> set[int]:
        return {g for g in range(self.model.ngeom) if int(self.model.geom_bodyid[g]) == body}

    def gripper_holding(self) -> bool:
        """True while a grasp constraint is engaged or both fingers touch the same foreign body."""
        if self.held_eq() is not None:
            return True
        left, right = self.finger_contacts()
        robot = self.ids.robot_bodies
        lb = {int(self.model.geom_bodyid[g]) for g in left} - robot
        rb = {int(self.model.geom_bodyid[g]) for g in right} - robot
        return bool(lb & rb)

    def contacts_of_body(self, body: int) -> set[int]:
        """Bodies in contact with `body`."""
        out: set[int] = set()
        gb = self.model.geom_bodyid
        for k in range(self.data.ncon):
            c = self.data.contact[k]
            b1, b2 = int(gb[c.geom1]), int(gb[c.geom2])
            if b1 == body:
                out.add(b2)
            elif b2 == body:
                out.add(b1)
        return out

    def body_name(self, body: int) -> str:
        return str(mujoco.mj_id2name(self.model, mujoco.mjtObj.mjOBJ_BODY, body))

    def owner_of_body(self, body: int) -> str | None:
        """`robot`, the scene entity a body belongs to, or None (the world body, strays)."""
        if body in self.ids.robot_bodies:
            return "robot"
        return self.entity_of_body(body) if body > 0 else None

    def entity_of_body(self, body: int) -> str | None:
        """The scene entity (furniture or object id) a body belongs to."""
        lids = {names.lid_body(cid): cid for cid in self.composed.furniture}
        while body > 0:
            name = self.body_name(body)
            if name in self.composed.furniture or name in self.composed.objects:
                return name
            if name in lids:
                return lids[name]
            body = int(self.model.body_parentid[body])
        return None

    # ----------------------------------------------------------------- cameras

    def intrinsics(self, camera: str, width: int, height: int) -> Intrinsics:
        cam = self._camera_id(camera)
        fovy = math.radians(float(self.model.cam_fovy[cam]))
        fy = (height / 2.0) / math.tan(fovy / 2.0)
        return Intrinsics(fx=fy, fy=fy, cx=width / 2.0, cy=height / 2.0, width=width, height=height)

    def world_T_camera(self, camera: str) -> FloatArray:  # noqa: N802
        """Pose of the camera's OpenCV optical frame in the world."""
        cam = self._camera_id(camera)
        rot = np.array(self.data.cam_xmat[cam]).reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
        out = np.eye(4)
        out[:3, :3] = rot
        out[:3, 3] = self.data.cam_xpos[cam]
        return out

    def _camera_id(self, camera: str) -> int:
        cam = self.ids.cameras.get(camera)
        if cam is None:
            raise UnknownNameError("camera", camera, list(self.ids.cameras))
        return cam

    def _renderer(self, width: int, height: int, segmentation: bool) -> mujoco.Renderer:
        key = (width, height, segmentation)
        r = self._renderers.get(key)
        if r is None:
            r = mujoco.Renderer(self.model, height, width)
            if segmentation:
                r.enable_segmentation_rendering()
            self._renderers[key] = r
        return r

    def render_segmentation(
        self, camera: str, width: int = 320, height: int = 240
    ) -> tuple[npt.NDArray[np.int32], list[str]]:
        """Per-pixel labels for training data and evaluation (ground truth: never for detection).

        Returns (labels H x W, names): `names[label]` is `background`, `floor`, `robot`, or the
        scene entity a pixel shows (`table_1`, `box_1`, `drawer_1`, `apple_1`, ...).
        """
        cam = self._camera_id(camera)
        r = self._renderer(width, height, segmentation=True)
        r.update_scene(self.data, camera=cam)
        seg = r.render()
        names = ["background", "floor", "robot"]
        index = {n: i for i, n in enumerate(names)}
        geom_label = np.zeros(self.model.ngeom + 1, dtype=np.int32)
        for g in range(self.model.ngeom):
            body = int(self.model.geom_bodyid[g])
            name = "floor" if body == 0 else self.owner_of_body(body) or "background"
            if name not in index:
                index[name] = len(names)
                names.append(name)
            geom_label[g] = index[name]
        objid, objtype = seg[:, :, 0], seg[:, :, 1]
        is_geom = objtype == int(mujoco.mjtObj.mjOBJ_GEOM)
        labels = np.where(is_geom, geom_label[np.clip(objid, 0, self.model.ngeom)], 0)
        return labels.astype(np.int32), names

    def render(self, camera: str, width: int = 320, height: int = 240, depth: bool = True) -> Frame:
        """Render one RGB(-D) frame with its intrinsics and camera pose."""
        cam = self._camera_id(camera)
        r = self._renderer(width, height, segmentation=False)
        r.update_scene(self.data, camera=cam)
        if depth:
            rgb, dep = _render_rgbd(r, self.model)
        else:
            rgb = np.array(r.render(), dtype=np.uint8)
            dep = np.zeros((height, width), dtype=np.float32)
        return Frame(
            camera=camera,
            stamp_s=self.time_s,
            rgb=rgb,
            depth_m=dep,
            intrinsics=self.intrinsics(camera, width, height),
            world_T_camera=self.world_T_camera(camera),
        )


def _render_rgbd(
    renderer: mujoco.Renderer, model: mujoco.MjModel
) -> tuple[npt.NDArray[np.uint8], npt.NDArray[np.float32]]:
    """RGB and metric depth from ONE render pass (mujoco.Renderer renders twice for both).

    Reads the colour and depth buffers of the same `mjr_render` and undoes the reversed-Z
    perspective projection exactly as `mujoco.Renderer.render` does for depth; halves the cost of
    every streamed frame. Uses the renderer's GL context and scene (private attributes of
    mujoco's classic Renderer).
    """
    height, width = renderer.height, renderer.width
    rgb = np.empty((height, width, 3), dtype=np.uint8)
    raw = np.empty((height, width), dtype=np.float32)
    gl = renderer._gl_context
    if gl:
        gl.make_current()
    mujoco.mjr_render(renderer._rect, renderer._scene, renderer._mjr_context)
    mujoco.mjr_readPixels(rgb, raw, renderer._rect, renderer._mjr_context)
    extent = model.stat.extent
    znear = np.float32(model.vis.map.znear * extent)
    zfar = np.float32(model.vis.map.zfar * extent)
    c_coef = -(zfar + znear) / (zfar - znear)
    d_coef = -(np.float32(2) * zfar * znear) / (zfar - znear)
    c_coef = np.float32(-0.5) * c_coef - np.float32(0.5)
    d_coef = np.float32(-0.5) * d_coef
    depth = (d_coef / (raw.astype(np.float64) + c_coef)).astype(np.float32)
    if gl:
        rgb = np.flipud(rgb)
        depth = np.flipud(depth)
    return np.ascontiguousarray(rgb), np.ascontiguousarray(depth)
