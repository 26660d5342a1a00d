"""The simulated world: load a scene, reset it for a seed, step physics, read state; its ids
(`ids.py`) and cameras (`camera.py`) are resolved on every reset.

Reset is the only place that sets object poses (it recompiles the scene for the seed). Everything
after that moves through physics. Ground-truth readers (`object_position_m`, ...) are for the
actions' own checks of the world and for evaluation; they never move anything. Whether a robot
can work in the composed room is not the world's to judge: a `check` given to the world (the
executor's layout check) runs on every composition, before it is loaded.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt

from core.frames import RGBD, Intrinsics
from simulator import kinematics
from simulator.camera import Cameras
from simulator.compose import ComposedScene, compose
from simulator.errors import UnknownNameError
from simulator.ids import entity_of_body, resolve_ids
from simulator.scene import SceneFile, load_scene

FloatArray = npt.NDArray[np.float64]

CONTROL_STEPS = 5
"""Physics steps per control tick (2 ms steps: 100 Hz control)."""


Observer = Callable[["World"], None]
SceneCheck = Callable[[ComposedScene], None]
"""Raises (a `SceneError`) for a composition the world must not load."""


class World:
    """A scene in MuJoCo: reset, step, render, read."""

    def __init__(
        self,
        scene: SceneFile | Path | str,
        seed: int | None = 0,
        realtime: bool = False,
        check: SceneCheck | None = None,
    ):
        self.scene = scene if isinstance(scene, SceneFile) else load_scene(Path(scene))
        self.realtime = realtime
        """Pace stepping so sim time follows the wall clock (default: as fast as it goes)."""
        self._check = check
        self._observers: list[tuple[float, list[float], Observer]] = []
        self._cameras: Cameras | None = None
        self._pace_origin: tuple[float, float] | None = None
        self.reset(seed)

    # ----------------------------------------------------------------- lifecycle

    def reset(self, seed: int | None = None) -> None:
        """Rebuild the scene for `seed`: the one place that sets object and furniture poses."""
        self.seed = seed
        self.composed = compose(self.scene, seed)
        if self._check is not None:
            self._check(self.composed)
        self.model = mujoco.MjModel.from_xml_string(self.composed.xml)
        self.data = mujoco.MjData(self.model)
        self.ids = resolve_ids(self.model, self.composed)
        self.kinematics = kinematics.for_model(self.scene.robot.model)
        """The robot's arms (`simulator/kinematics.py`), the primary one first."""
        self.close_renderers()
        self._cameras = Cameras(self.model, self.data, self.ids.cameras, self.owner_of_body)
        x, y, yaw = self.composed.robot_start
        qb = self.ids.base_qpos
        self.data.qpos[qb[0]], self.data.qpos[qb[1]], self.data.qpos[qb[2]] = x, y, yaw
        for i, act in enumerate(self.ids.base_act):
            self.data.ctrl[act] = self.data.qpos[qb[i]]
        # the primary arm starts in its carry pose (unless its robot starts it folded), any
        # other arm folded (stowed)
        for k, (kin, ids) in enumerate(zip(self.kinematics.arms, self.ids.arms, strict=True)):
            home = kin.carry_q() if k == 0 and not kin.start_stowed else kin.stow_q
            for qa, act, q in zip(ids.qpos, ids.act, home, strict=True):
                self.data.qpos[qa] = q
                self.data.ctrl[act] = q
            for qa, act in zip(ids.finger_qpos, ids.finger_act, strict=True):
                self.data.qpos[qa] = 0.03
                self.data.ctrl[act] = 0.03
        mujoco.mj_forward(self.model, self.data)
        closed = {
            c: self.data.xpos[a.moving_body].copy() for c, a in self.ids.articulations.items()
        }
        for cid, frac in self.composed.open_fractions.items():
            art = self.ids.articulations[cid]
            self.data.qpos[art.qpos_adr] = art.qpos_at(frac)
        mujoco.mj_forward(self.model, self.data)
        # an object whose scene parent is a drawer the scene opens starts inside the opened
        # drawer: it moves with the drawer's displacement (a box's lid moves nothing inside)
        for oid, placed in self.composed.objects.items():
            parent = placed.spec.parent
            holder = self.composed.furniture.get(parent) if parent is not None else None
            if parent is None or holder is None or not holder.template.is_drawer:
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

    def set_check(self, check: SceneCheck) -> None:
        """Check every composition from now on with `check`, the current one at once."""
        self._check = check
        check(self.composed)

    def close_renderers(self) -> None:
        if self._cameras is not None:
            self._cameras.close()

    @property
    def cameras(self) -> Cameras:
        """The loaded scene's cameras (camera.py)."""
        assert self._cameras is not None, "reset() loads the cameras"
        return self._cameras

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

    def arm_q(self, arm: int = 0) -> FloatArray:
        return np.array([self.data.qpos[a] for a in self.ids.arms[arm].qpos])

    def gripper_opening_m(self, arm: int = 0) -> float:
        """Distance between the finger pads."""
        return float(sum(self.data.qpos[a] for a in self.ids.arms[arm].finger_qpos))

    def grasp_site_m(self, arm: int = 0) -> FloatArray:
        return np.array(self.data.site_xpos[self.ids.arms[arm].grasp_site])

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
        """The active handle constraint (a lid's or drawer's), if any; objects have none."""
        for eq in range(self.model.neq):
            if self.data.eq_active[eq]:
                return eq
        return None

    def held_object(self) -> str | None:
        """The object both finger pads of a hand touch, or (two-arm holds) a pad of each of two
        hands (ground truth from contacts, for checks): a held object stays in the hand by
        friction alone."""
        gb = self.model.geom_bodyid
        touched: list[set[int]] = []
        for k in range(len(self.ids.arms)):
            left, right = self.finger_contacts(k)
            lb, rb = {int(gb[g]) for g in left}, {int(gb[g]) for g in right}
            touched.append(lb | rb)
            for oid, body in sorted(self.ids.object_body.items()):
                if body in lb & rb:
                    return oid
        if len(touched) > 1:
            both = touched[0] & touched[1]
            for oid, body in sorted(self.ids.object_body.items()):
                if body in both:
                    return oid
        return None

    def hand_busy(self) -> bool:
        """The hand holds an object or a handle."""
        return self.held_eq() is not None or self.held_object() is not None

    def finger_contacts(self, arm: int = 0) -> tuple[set[int], set[int]]:
        """Geoms touched by the left and by the right finger of an arm's hand."""
        left: set[int] = set()
        right: set[int] = set()
        fl, fr = self.ids.arms[arm].finger_geoms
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
        """True while a handle constraint is engaged, both fingers of a hand touch the same
        foreign body, or (a two-arm hold) a pad of each of two hands does."""
        if self.held_eq() is not None:
            return True
        robot = self.ids.robot_bodies
        hands = []
        for k in range(len(self.ids.arms)):
            left, right = self.finger_contacts(k)
            lb = {int(self.model.geom_bodyid[g]) for g in left} - robot
            rb = {int(self.model.geom_bodyid[g]) for g in right} - robot
            if lb & rb:
                return True
            hands.append(lb | rb)
        return len(hands) > 1 and bool(hands[0] & hands[1])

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
        """The scene entity (furniture or object id) a body belongs to (`ids.entity_of_body`)."""
        return entity_of_body(self.model, self.composed, body)

    # ----------------------------------------------------------------- cameras (camera.py)

    def intrinsics(self, camera: str, width: int, height: int) -> Intrinsics:
        return self.cameras.intrinsics(camera, width, height)

    def world_T_camera(self, camera: str) -> FloatArray:  # noqa: N802
        """Pose of the camera's OpenCV optical frame in the world."""
        return self.cameras.world_T_camera(camera)

    def render_segmentation(
        self, camera: str, width: int = 320, height: int = 240
    ) -> tuple[npt.NDArray[np.int32], list[str]]:
        """Per-pixel entity labels (ground truth: never for detection); see `Cameras`."""
        return self.cameras.render_segmentation(camera, width, height)

    def render_self_mask(
        self, camera: str, width: int = 320, height: int = 240
    ) -> npt.NDArray[np.bool_]:
        """Where `camera` sees the robot's own body (`Cameras.render_self_mask`)."""
        return self.cameras.render_self_mask(camera, width, height)

    def render(self, camera: str, width: int = 320, height: int = 240, depth: bool = True) -> RGBD:
        """Render one RGB(-D) frame with its intrinsics and camera pose."""
        return self.cameras.render(camera, width, height, depth)

    def warm_up(self, camera: str, width: int = 320, height: int = 240) -> None:
        """Render `camera` once, colour and depth and its self-mask: the first render builds
        the GL context and the renderers (0.4 s here), which a first frame asked for would
        otherwise wait for. Nothing of the world changes and no noise is drawn."""
        self.render(camera, width, height)
        self.render_self_mask(camera, width, height)
