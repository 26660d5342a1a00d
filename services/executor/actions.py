"""The primitive actions, run through physics and checked in the world afterwards.

`Executor` is the sim core's whole API: navigate_to, pick_up, put_down, open_box, open_drawer,
inject_fault, snapshot and reset. One action runs at a time; a second request while one runs
raises `BusyError`. An unknown id raises `UnknownNameError` listing the known ids. Everything
else, failures in the world included, comes back as an `ActionResult`.
"""

from __future__ import annotations

import contextlib
import math
import threading
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from schemas.executor import (
    ActionResult,
    GraspParams,
    GroundTruth,
    ObjectTruth,
    WorldState,
)
from schemas.knowledge import MapEntity, SemanticMap
from services import backend
from services.backend import ArmedFaults
from services.executor import arm, navigation, workspace
from services.executor.errors import BusyError, ExecutorError, UnknownNameError
from services.executor.robot import MotionTimeoutError, Robot, Waypoint
from services.executor.scene import Placed
from services.executor.world import World

OPEN_SUCCESS_FRACTION = 0.9
"""A lid or drawer counts as open past this fraction of its joint range."""
LIFT_SUCCESS_M = 0.03
"""A pick-up counts when the object is this far above where it rested, in the gripper."""
LID_TARGET_RAD = 1.70
"""The arm lifts the lid's handle to this angle (past vertical), then lets go; the lid rests on
its stop."""
DRAWER_TARGET_FRACTION = 0.98
HANDLE_PRE_M = 0.06
"""The gripper comes at a handle horizontally from this far in front of it."""
SLIP_AT_LIFT_FRACTION = 0.4
"""Scene slip faults strike at this fraction of the lift."""
FINGER_MAX_EACH_M = 0.07
"""Each finger's travel limit (14 cm between the pads at most)."""
GRASP_CORRECTION_M = 0.03
"""How far a pick-up shifts its grasp point when a fingertip lands on something."""
MAX_GRASP_CORRECTIONS = 2
DESCENT_BLOCKED_M = 0.012
"""A descent counts as held up when the grasp point lags its setpoint by this much."""
FINGERTIP_ZONE_M = 0.18
"""Contacts farther than this from the wrist along the gripper are on the fingertips (the pads
end at 0.19 m)."""
NAV_GOAL_TOL_M = 0.03
NAV_GOAL_TOL_RAD = math.radians(3.0)
NAV_SPEED_M_S = 0.5


@dataclass(frozen=True)
class _Touch:
    surface: bool
    direction: np.ndarray


@dataclass(frozen=True)
class _PickPlan:
    pre: Waypoint
    transit: list[tuple[float, ...]]
    down: list[tuple[float, ...]]
    lift: list[tuple[float, ...]]
    back: list[tuple[float, ...]]


class ActionFailed(ExecutorError, backend.ActionFailed):  # noqa: N818 (a result, not a bug)
    """Raised inside an action to end it with a failure result."""


@dataclass
class _SceneFault:
    action: str
    kind: str
    object: str | None
    remaining: int


class Executor:
    """The primitive actions on one `World`."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.robot = Robot(world)
        self._lock = threading.Lock()
        self._busy_action = ""
        self._faults = ArmedFaults(UnknownNameError)
        self._scene_faults: list[_SceneFault] = []
        self._load_scene_faults()

    # ----------------------------------------------------------------- bookkeeping

    def _load_scene_faults(self) -> None:
        self._scene_faults = [
            _SceneFault(f.action, f.kind, f.object, f.count) for f in self.world.scene.faults
        ]

    @property
    def busy(self) -> bool:
        return self._lock.locked()

    @property
    def current_action(self) -> str:
        return self._busy_action

    def reset(self, seed: int | None = None) -> None:
        """Rebuild the scene for `seed` (faults re-armed from the scene file, injected ones
        cleared)."""
        with self._exclusive("reset"):
            self.world.reset(seed if seed is not None else self.world.seed)
            self.robot = Robot(self.world)
            self._faults.clear()
            self._load_scene_faults()

    class _Guard:
        def __init__(self, ex: Executor, name: str) -> None:
            self.ex, self.name = ex, name

        def __enter__(self) -> None:
            if not self.ex._lock.acquire(blocking=False):
                raise BusyError(
                    f"cannot start {self.name}: {self.ex._busy_action or 'an action'} is running; "
                    "actions run one at a time"
                )
            self.ex._busy_action = self.name

        def __exit__(self, *exc: object) -> None:
            self.ex._busy_action = ""
            self.ex._lock.release()

    def _exclusive(self, name: str) -> Executor._Guard:
        return Executor._Guard(self, name)

    def _run(self, name: str, body: Callable[[], tuple[str, dict[str, Any]]]) -> ActionResult:
        """Run one action exclusively, timing it and turning failures into results."""

        def guarded() -> tuple[str, dict[str, Any]]:
            try:
                if self.robot.stowed:  # every action starts from the carry pose
                    self.robot.go_carry()
                message, details = body()
            except MotionTimeoutError as exc:  # a motion that did not converge: blocked
                self._recover()
                self._stow()
                raise ActionFailed("timeout", str(exc)) from exc
            except ActionFailed:
                self._stow()
                raise
            details["arm_stowed"] = self._stow()
            return message, details

        with self._exclusive(name):
            return backend.run_action(name, guarded, self._faults, lambda: self.world.time_s)

    def _recover(self) -> None:
        """After a motion that did not converge (blocked): back to the carry pose, keeping
        whatever is held."""
        with contextlib.suppress(MotionTimeoutError):
            self.robot.go_carry()

    def _stow(self) -> bool:
        """After every action, fold the empty arm out of the camera's view, so what the robot
        looks at next is not hidden behind its own arm; the carry pose stays while it holds
        something. A stow that does not converge goes back to carry (the action's own result
        stands)."""
        try:
            return self.robot.go_stow()
        except MotionTimeoutError:
            self._recover()
            return False

    def inject_fault(self, action: str = "any", reason: str = "injected fault") -> dict[str, str]:
        """Make the next call of `action` (or of any action) fail once with `reason`."""
        return self._faults.arm(action, reason)

    # ----------------------------------------------------------------- queries

    def snapshot(self) -> WorldState:
        """The robot's and the articulated furniture's state now."""
        w = self.world
        x, y, yaw = w.base_pose()
        return WorldState(
            stamp_s=w.time_s,
            base_x_m=x,
            base_y_m=y,
            base_yaw_rad=yaw,
            gripper_opening_m=w.gripper_opening_m(),
            gripper_holding=w.gripper_holding(),
            articulations={k: min(max(v, 0.0), 1.0) for k, v in w.articulation_fractions().items()},
            scene=w.scene.name,
            busy=self.busy,
            current_action=self._busy_action,
        )

    def ground_truth(self) -> GroundTruth:
        """Where every object really is (for tests and evaluation, never for the planner)."""
        w = self.world
        held = w.held_object()
        objects = {}
        for oid, body in w.ids.object_body.items():
            p = w.object_position_m(oid)
            touching = sorted({e for e in map(w.entity_of_body, w.contacts_of_body(body)) if e})
            objects[oid] = ObjectTruth(
                position_m=(float(p[0]), float(p[1]), float(p[2])),
                held=held == oid,
                touching=[t for t in touching if t != oid],
            )
        raw = {c: float(w.data.qpos[a.qpos_adr]) for c, a in w.ids.articulations.items()}
        ranges = {c: (a.range_min, a.range_max) for c, a in w.ids.articulations.items()}
        return GroundTruth(w.time_s, objects, raw, ranges)

    def semantic_map(self) -> SemanticMap:
        """The scene's furniture, containers and plate (prior knowledge; objects excluded)."""
        w = self.world
        entities = []
        for fid, p in w.composed.furniture.items():
            hx, hy, h = p.half_size_m
            state = None
            offset = (0.0, 0.0, 0.0)
            art = w.ids.articulations.get(fid)
            if art is not None:
                frac = w.articulation_fraction(fid)
                state = "open" if frac >= OPEN_SUCCESS_FRACTION else "closed"
                if art.kind == "drawer":  # the furniture's own slide, not an object's pose
                    axis = w.data.xaxis[int(w.model.dof_jntid[art.dof_adr])]
                    travel = art.range_max - art.range_min
                    offset = (float(axis[0] * travel), float(axis[1] * travel), 0.0)
            parent = p.spec.parent
            part_of = parent if p.spec.template == "drawer" else None
            on = parent if parent is not None and p.spec.template != "drawer" else None
            z0 = p.z_m  # the origin: the floor, a support's top, a drawer's bottom
            entities.append(
                MapEntity(
                    id=fid,
                    cls=p.spec.cls,
                    position_m=(p.x_m, p.y_m, z0 + h / 2),
                    size_m=(2 * hx, 2 * hy, h),
                    yaw_rad=p.yaw_rad,
                    part_of=part_of,
                    on=on,
                    state=state,
                    open_offset_m=offset,
                )
            )
        return SemanticMap(scene=w.scene.name, entities=entities)

    def _furniture(self, entity_id: str, templates: tuple[str, ...] | None = None) -> Placed:
        furn = self.world.composed.furniture
        candidates = {
            k: v for k, v in furn.items() if templates is None or v.spec.template in templates
        }
        if entity_id not in candidates:
            kind = "/".join(templates) if templates else "map entity"
            raise UnknownNameError(kind, entity_id, list(candidates))
        return candidates[entity_id]

    # ----------------------------------------------------------------- navigate_to

    def navigate_to(
        self, target: str | None = None, position_m: tuple[float, float, float] | None = None
    ) -> ActionResult:
        """Drive to a stand-off pose near `target` (map id) or `position_m`."""
        if (target is None) == (position_m is None):
            raise ExecutorError("navigate_to needs exactly one of target or position_m")
        if target is not None:
            self._furniture(target)
        return self._run("navigate_to", lambda: self._navigate(target, position_m))

    def _navigate(
        self, target: str | None, position_m: tuple[float, float, float] | None
    ) -> tuple[str, dict[str, Any]]:
        w, r = self.world, self.robot
        if target is not None:
            cands = navigation.standoffs_for_entity(w.composed, target)
            what = target
        else:
            assert position_m is not None
            cands = navigation.standoffs_for_point(w.composed, position_m)
            what = f"point ({position_m[0]:.2f}, {position_m[1]:.2f})"
        plan = navigation.FloorPlan(w.composed, self._drawer_open_m())
        start = w.base_pose()
        tried = []
        free = []
        for cand in cands:
            if plan.pose_free(cand.pose):
                free.append(cand)
            else:
                tried.append(f"{cand.note}: pose blocked by {plan.colliding(cand.pose) or 'walls'}")
        # every free stand-off by the quick planner first, then by the pose lattice
        attempts = [(c, False) for c in free] + [(c, True) for c in free]
        for cand, lattice in attempts:
            path = plan.plan(start, cand.pose, lattice=lattice)
            if path is None:
                if lattice:
                    tried.append(f"{cand.note}: no collision-free path")
                continue
            # carry pose first, so the arm stays inside the footprint while driving
            if not r.go_carry():
                raise ActionFailed("timeout", "arm cannot reach its carry pose")
            held = w.held_object()
            r.drive(path[1:], speed_m_s=NAV_SPEED_M_S)
            r.wait(0.6)
            x, y, yaw = w.base_pose()
            err = math.hypot(x - cand.pose[0], y - cand.pose[1])
            yaw_err = abs(navigation._wrap(yaw - cand.pose[2]))
            details: dict[str, Any] = {
                "goal": list(cand.pose),
                "base_pose": [x, y, yaw],
                "path": [list(p) for p in path],
                "position_error_m": err,
                "yaw_error_rad": yaw_err,
                "reach_m": cand.reach_m,
            }
            if held is not None and w.held_object() != held:
                raise ActionFailed("slipped", f"dropped {held} while driving", **details)
            if err > NAV_GOAL_TOL_M or yaw_err > NAV_GOAL_TOL_RAD:
                hits = plan.colliding((x, y, yaw))
                raise ActionFailed(
                    "blocked",
                    f"base stopped {err:.2f} m / {math.degrees(yaw_err):.1f} deg from its goal "
                    f"{cand.note}" + (f" (touching {', '.join(hits)})" if hits else ""),
                    **details,
                )
            return f"at {what} ({cand.note})", details
        raise ActionFailed(
            "no_path", f"no reachable collision-free stand-off pose for {what}", tried=tried
        )

    def _drawer_open_m(self) -> dict[str, float]:
        out = {}
        for cid, art in self.world.ids.articulations.items():
            if art.kind == "drawer":
                out[cid] = float(self.world.data.qpos[art.qpos_adr]) + 0.02
        return out

    # ----------------------------------------------------------------- pick_up

    def pick_up(
        self, position_m: tuple[float, float, float], grasp: GraspParams | None = None
    ) -> ActionResult:
        """Grasp whatever is at `position_m` (perception's estimate) from above and lift it."""
        params = grasp or GraspParams()
        return self._run("pick_up", lambda: self._pick_up(position_m, params))

    def _clear_height_m(self, x: float, y: float) -> float:
        """Height the gripper's fingertips must clear above furniture at (x, y)."""
        top = 0.0
        for p in self.world.composed.furniture.values():
            hx, hy, h = p.half_size_m
            rect = navigation.Rect(p.x_m, p.y_m, hx + 0.05, hy + 0.05, p.yaw_rad)
            if rect.distance_to_point(x, y) == 0.0 and p.spec.template in ("box", "drawer"):
                top = max(top, p.z_m + h)
        return top

    def _pick_up(
        self, position_m: tuple[float, float, float], params: GraspParams
    ) -> tuple[str, dict[str, Any]]:
        w, r = self.world, self.robot
        if w.held_eq() is not None:
            raise ActionFailed("hands_full", f"already holding {w.held_object() or 'a handle'}")
        px, py, pz = position_m
        requested = [px, py, pz]
        gz = pz + params.grasp_height_offset_m
        base_xy = np.array(w.base_pose()[:2])
        horiz = float(np.linalg.norm(np.array([px, py]) - base_xy))
        # the workspace is the one model of reach (the knowledge base's withinReach is the same
        # table); the IK of the whole path below is the backstop
        inside = workspace.reaches_world((px, py, gz), w.base_pose())
        plan = self._plan_pick(px, py, gz, params) if inside else None
        if plan is None:
            raise ActionFailed(
                "not_reachable",
                f"({px:.2f}, {py:.2f}, {pz:.2f}) is out of the arm's reach from here "
                f"({horiz:.2f} m from the base centre)",
                distance_from_base_m=horiz,
            )
        opening_each = min(max(params.opening_m / 2, 0.01), FINGER_MAX_EACH_M)
        r.open_gripper(opening_each)
        corrections: list[list[float]] = []
        if not r.arrive(plan.pre):
            raise MotionTimeoutError("arm did not reach the pre-grasp pose")
        plan = self._plan_pick(px, py, gz, params) or plan  # from where the base stands now
        while True:
            touch = r.follow_until(plan.down, lambda: self._fingertip_touch(gz))
            if touch is None or touch.surface:
                break  # reached the grasp point, or both tips rest on the support: grasp here
            # a fingertip landed on something: the object lies under that finger, not between
            # the fingers; back up and shift the grasp towards that finger (tactile correction)
            if len(corrections) >= MAX_GRASP_CORRECTIONS:
                r.follow(r.plan_path([plan.pre]) or [])
                r.go_carry()
                raise ActionFailed(
                    "nothing_grasped",
                    "a fingertip kept landing on the object: the position estimate is off by more "
                    "than the gripper can correct",
                    requested_position_m=requested,
                    corrections_m=corrections,
                )
            shift = touch.direction * GRASP_CORRECTION_M
            corrections.append([float(v) for v in shift])
            r.follow(r.plan_path([plan.pre]) or [])
            px, py = px + float(shift[0]), py + float(shift[1])
            new_plan = self._plan_pick(px, py, gz, params)
            if new_plan is None:
                r.go_carry()
                raise ActionFailed(
                    "not_reachable",
                    "the corrected grasp point is out of reach",
                    position_m=[px, py, gz],
                )
            plan = new_plan
            if not r.follow(r.plan_path([plan.pre]) or []):
                raise MotionTimeoutError("arm did not reach the corrected pre-grasp pose")
        lift, back = plan.lift, plan.back
        r.close_gripper()
        left, right = w.finger_contacts()
        robot_bodies = w.ids.robot_bodies
        object_bodies = set(w.ids.object_body.values())
        bodies_l = {int(w.model.geom_bodyid[g]) for g in left} - robot_bodies
        bodies_r = {int(w.model.geom_bodyid[g]) for g in right} - robot_bodies
        pinched = (bodies_l & bodies_r) & object_bodies
        if not pinched:
            r.open_gripper()
            r.go_carry()
            touched = sorted({w.entity_of_body(b) or w.body_name(b) for b in bodies_l | bodies_r})
            raise ActionFailed(
                "nothing_grasped",
                f"the fingers closed on nothing graspable at ({px:.3f}, {py:.3f}, {pz:.3f})",
                touched=touched,
                gripper_opening_m=w.gripper_opening_m(),
                requested_position_m=requested,
                grasp_point_m=[px, py, gz],
                corrections_m=corrections,
            )
        body = min(pinched)
        obj = w.entity_of_body(body) or w.body_name(body)
        z_rest = float(w.xpos_z(body))
        if not r.engage(w.ids.object_eq[obj], w.geoms_of_body(body)):
            r.open_gripper()
            r.go_carry()
            raise ActionFailed("nothing_grasped", f"lost contact with {obj} while closing")
        fault = self._take_scene_fault("pick_up", obj)
        struck = {"done": False}

        def during(i: int, n: int) -> None:
            if fault is not None and not struck["done"] and i >= SLIP_AT_LIFT_FRACTION * n:
                struck["done"] = True
                r.release()  # injected slip: the grasp lets go and the pads part a little
                r.set_fingers(w.gripper_opening_m() / 2 + 0.015)

        r.follow(lift, during)
        r.wait(0.3)
        z_now = float(w.xpos_z(body))
        held = w.held_object() == obj and all(r.touching(w.geoms_of_body(body)))
        details: dict[str, Any] = {
            "object": obj,
            "requested_position_m": requested,
            "grasp_point_m": [px, py, gz],
            "corrections_m": corrections,
            "lifted_m": z_now - z_rest,
            "gripper_opening_m": w.gripper_opening_m(),
        }
        if not held or z_now - z_rest < LIFT_SUCCESS_M:
            r.open_gripper()
            r.go_carry()
            r.wait(0.5)
            pos = w.object_position_m(obj)
            details["object_position_m"] = [float(v) for v in pos]
            details["injected"] = fault is not None
            raise ActionFailed(
                "slipped",
                f"{obj} slipped out of the gripper during the lift",
                **details,
            )
        r.follow(back)
        if w.held_object() != obj:
            raise ActionFailed("slipped", f"{obj} slipped out while moving to carry", **details)
        details["lifted_m"] = float(w.xpos_z(body)) - z_rest
        return f"holding {obj}, {details['lifted_m']:.2f} m above where it lay", details

    def _plan_pick(self, px: float, py: float, gz: float, params: GraspParams) -> _PickPlan | None:
        """The whole pick-up path for a grasp point, or None when any of it is out of reach."""
        r = self.robot
        rim = self._clear_height_m(px, py)
        # fingertips (3 cm below the grasp point) clear a container's rim on the way in; the
        # object's bottom (assumed within 5 cm of the grasp point) clears it on the way out
        pre_z = max(gz + params.approach_height_m, rim + 0.05)
        lift_z = max(gz + params.lift_height_m, rim + 0.07)
        grasp_wp = Waypoint((px, py, gz), arm.PITCH_DOWN)
        pre_wp = Waypoint((px, py, pre_z), arm.PITCH_DOWN)
        lift_wp = Waypoint((px, py, lift_z), arm.PITCH_DOWN)
        transit = r.plan_joint(pre_wp)
        down = r.plan_path([grasp_wp], start=pre_wp)
        lift = r.plan_path([lift_wp], start=grasp_wp)
        back = r.plan_joint(r.carry_waypoint(), start_q=lift[-1]) if lift else None
        if transit is None or down is None or lift is None or back is None:
            return None
        return _PickPlan(pre_wp, transit, down, lift, back)

    def _fingertip_touch(self, object_z_m: float) -> _Touch | None:
        """What the fingertips rest on when a descent is held up, from contacts alone (the
        robot's touch).

        Both tips down: a surface (stop and grasp here). One tip on something no higher than the
        object's estimated top: the object lies under that finger (shift towards it). One tip on
        something higher: a rim or a wall (shift away). Contacts on the pads' inner faces (an
        object between the fingers) do not count."""
        w = self.world
        commanded_z = arm.forward(tuple(self.robot.arm_target()))[2]
        if w.grasp_site_m()[2] - commanded_z < DESCENT_BLOCKED_M:
            return None  # still following: a tip sliding down a flank centres the object itself
        rot = w.data.xmat[w.ids.gripper_body].reshape(3, 3)
        origin = w.data.xpos[w.ids.gripper_body]
        robot = w.ids.robot_bodies
        gb = w.model.geom_bodyid
        fl, fr = w.ids.finger_geoms
        tips: dict[float, float] = {}
        for k in range(w.data.ncon):
            c = w.data.contact[k]
            g1, g2 = int(c.geom1), int(c.geom2)
            for finger, sign in ((fl, 1.0), (fr, -1.0)):
                if finger not in (g1, g2):
                    continue
                other = g2 if g1 == finger else g1
                if int(gb[other]) in robot:
                    continue
                local = rot.T @ (np.array(c.pos) - origin)
                if local[2] > FINGERTIP_ZONE_M:
                    tips[sign] = max(tips.get(sign, -1.0), float(c.pos[2]))
        if not tips:
            return None
        if len(tips) == 2:
            return _Touch(surface=True, direction=np.zeros(3))
        sign, z = next(iter(tips.items()))
        y = rot[:, 1] * sign
        y[2] = 0.0
        n = float(np.linalg.norm(y))
        if n < 1e-6:
            return None
        toward = y / n
        return _Touch(surface=False, direction=toward if z <= object_z_m + 0.07 else -toward)

    def _take_scene_fault(self, action: str, obj: str) -> _SceneFault | None:
        for f in self._scene_faults:
            if f.action == action and f.remaining > 0 and f.object in (None, obj):
                f.remaining -= 1
                return f
        return None

    # ----------------------------------------------------------------- put_down

    def _place_point(self, target: str) -> tuple[tuple[float, float, float], Placed]:
        """Surface point to set an object down on/in a map entity."""
        p = self._furniture(target)
        if p.spec.template in ("cabinet",):
            raise ExecutorError(f"cannot put things on {target}; use its drawer")
        if p.spec.template == "table":
            # the point of the table top nearest the arm, 10 cm in from the edge
            bx, by, _ = self.world.base_pose()
            c, s = math.cos(p.yaw_rad), math.sin(p.yaw_rad)
            lx = c * (bx - p.x_m) + s * (by - p.y_m)
            ly = -s * (bx - p.x_m) + c * (by - p.y_m)
            hx, hy, _ = p.half_size_m
            lx = min(max(lx, -hx + 0.1), hx - 0.1)
            ly = min(max(ly, -hy + 0.1), hy - 0.1)
            x, y = p.to_world_xy(lx, ly)
            return (x, y, p.support_z_m), p
        if p.spec.template == "drawer":
            art = self.world.ids.articulations[target]
            out = float(self.world.data.qpos[art.qpos_adr])
            x, y = p.to_world_xy(-out - 0.08, 0.0)
            return (x, y, p.support_z_m), p
        return (p.x_m, p.y_m, p.support_z_m), p

    def put_down(
        self, target: str | None = None, position_m: tuple[float, float, float] | None = None
    ) -> ActionResult:
        """Set the held object down on/in `target` or at the surface point `position_m`."""
        if (target is None) == (position_m is None):
            raise ExecutorError("put_down needs exactly one of target or position_m")
        if target is not None:
            self._furniture(target)
        return self._run("put_down", lambda: self._put_down(target, position_m))

    def _put_down(
        self, target: str | None, position_m: tuple[float, float, float] | None
    ) -> tuple[str, dict[str, Any]]:
        w, r = self.world, self.robot
        obj = w.held_object()
        if obj is None:
            raise ActionFailed("not_holding", "the gripper holds nothing to put down")
        place: Placed | None = None
        if target is not None:
            surface, place = self._place_point(target)
        else:
            assert position_m is not None
            surface = position_m
        body = w.ids.object_body[obj]
        obj_pos = w.object_position_m(obj)
        site = w.grasp_site_m()
        offset = obj_pos - site  # where the weld holds the object relative to the grasp point
        half_h = w.composed.objects[obj].half_size_m[2] / 2
        release_center = np.array([surface[0], surface[1], surface[2] + half_h + 0.012])
        release_site = release_center - offset
        rim = self._clear_height_m(surface[0], surface[1])
        above_z = max(float(release_site[2]) + 0.12, rim + 0.06 + half_h + 0.06)
        above = Waypoint((float(release_site[0]), float(release_site[1]), above_z), arm.PITCH_DOWN)
        down = Waypoint(tuple(float(v) for v in release_site), arm.PITCH_DOWN)  # type: ignore[arg-type]
        approach = _concat(r.plan_joint(above), lambda: r.plan_path([down], start=above))
        up = r.plan_path([above], start=down)
        retreat = _concat(
            up, lambda: r.plan_joint(r.carry_waypoint(), start_q=up[-1]) if up else None
        )
        base_xy = np.array(w.base_pose()[:2])
        horiz = float(np.linalg.norm(np.array(surface[:2]) - base_xy))
        where = target or f"({surface[0]:.2f}, {surface[1]:.2f}, {surface[2]:.2f})"
        judged_at = (surface[0], surface[1], surface[2] + workspace.PLACE_HALF_HEIGHT_M)
        if not workspace.reaches_world(judged_at, w.base_pose()):
            approach = None
        if approach is None or retreat is None:
            raise ActionFailed(
                "not_reachable",
                f"{where} is out of the arm's reach from here ({horiz:.2f} m from the base "
                "centre); nothing was moved",
                distance_from_base_m=horiz,
            )
        if not r.arrive(above) or not r.follow(r.plan_path([down], start=above) or []):
            raise MotionTimeoutError("arm did not reach the release pose")
        r.open_gripper()
        r.wait(0.4)
        r.follow(retreat)
        r.wait(0.5)
        pos = w.object_position_m(obj)
        touching = {w.entity_of_body(b) for b in w.contacts_of_body(body)}
        details: dict[str, Any] = {
            "object": obj,
            "object_position_m": [float(v) for v in pos],
            "touching": sorted(t for t in touching if t),
        }
        if w.held_object() is not None or w.gripper_holding():
            raise ActionFailed("timeout", f"{obj} is still in the gripper", **details)
        if place is not None:
            ok = self._rests_on(obj, place)
        else:
            ok = (
                math.hypot(pos[0] - surface[0], pos[1] - surface[1]) < 0.05
                and abs(pos[2] - (surface[2] + half_h)) < 0.03
            )
        if not ok or w.object_speed_m_s(obj) > 0.05:
            raise ActionFailed("not_placed", f"{obj} did not come to rest on {where}", **details)
        return f"{obj} rests on {where}", details

    def _rests_on(self, obj: str, place: Placed) -> bool:
        """The object touches the place (or what the place is part of) and lies inside its
        footprint."""
        w = self.world
        pos = w.object_position_m(obj)
        touching = {w.entity_of_body(b) for b in w.contacts_of_body(w.ids.object_body[obj])}
        ids = {place.id}
        if place.spec.template == "drawer":
            pass
        if not (touching & ids):
            return False
        hx, hy, _ = place.half_size_m
        rect = navigation.Rect(place.x_m, place.y_m, hx, hy, place.yaw_rad)
        if place.spec.template == "drawer":
            art = w.ids.articulations[place.id]
            out = float(w.data.qpos[art.qpos_adr])
            cx, cy = place.to_world_xy(-out, 0.0)
            rect = navigation.Rect(cx, cy, hx, hy, place.yaw_rad)
        return rect.distance_to_point(float(pos[0]), float(pos[1])) == 0.0

    # ----------------------------------------------------------------- open box / drawer

    def open_box(self, box_id: str) -> ActionResult:
        """Lift the lid of `box_id` by its handle along the hinge arc, past vertical."""
        self._furniture(box_id, ("box",))
        return self._run("open_box", lambda: self._open_container(box_id))

    def open_drawer(self, drawer_id: str) -> ActionResult:
        """Pull `drawer_id` out by its handle along its slide."""
        self._furniture(drawer_id, ("drawer",))
        return self._run("open_drawer", lambda: self._open_container(drawer_id))

    def open(self, place_id: str) -> ActionResult:
        """Open the box or drawer `place_id`: the backend-neutral `executor/action/open`."""
        self._furniture(place_id, ("box", "drawer"))
        return self._run("open", lambda: self._open_container(place_id))

    def _open_container(self, cid: str) -> tuple[str, dict[str, Any]]:
        w, r = self.world, self.robot
        art = w.ids.articulations[cid]
        frac0 = w.articulation_fraction(cid)
        if frac0 >= OPEN_SUCCESS_FRACTION:
            return f"{cid} was already open", {"fraction": frac0}
        if w.held_eq() is not None:
            raise ActionFailed(
                "hands_full", f"cannot open {cid} while holding {w.held_object() or 'something'}"
            )
        jnt = int(w.model.dof_jntid[art.dof_adr])
        anchor = np.array(w.data.xanchor[jnt])
        axis = np.array(w.data.xaxis[jnt])
        handle = np.array(w.data.site_xpos[art.handle_site])
        # the gripper comes horizontally from the robot's side, along the container's +x
        placed = w.composed.furniture[cid]
        yaw = placed.yaw_rad
        if placed.spec.template == "drawer" and placed.spec.parent is not None:
            yaw = w.composed.furniture[placed.spec.parent].yaw_rad
        u = np.array([math.cos(yaw), math.sin(yaw), 0.0])
        pre = Waypoint(tuple(float(v) for v in handle - HANDLE_PRE_M * u), arm.PITCH_FORWARD)  # type: ignore[arg-type]
        at = Waypoint(tuple(float(v) for v in handle), arm.PITCH_FORWARD)  # type: ignore[arg-type]
        q0 = float(w.data.qpos[art.qpos_adr])
        if art.kind == "lid":
            target_q = LID_TARGET_RAD
            pts = _arc_points(handle, anchor, axis, target_q - q0, steps=18)
        else:
            target_q = art.range_min + DRAWER_TARGET_FRACTION * (art.range_max - art.range_min)
            pts = [handle + axis * (target_q - q0) * k / 6 for k in range(1, 7)]
        approach = _concat(r.plan_joint(pre), lambda: r.plan_path([at], start=pre))
        moving, pitches = None, None
        for schedule in (
            (arm.PITCH_FORWARD, arm.PITCH_FORWARD),
            (arm.PITCH_FORWARD, 1.2),
            (arm.PITCH_FORWARD, 2.3),
        ):
            wps = [
                Waypoint(
                    (float(p[0]), float(p[1]), float(p[2])),
                    schedule[0] + (schedule[1] - schedule[0]) * (k + 1) / len(pts),
                )
                for k, p in enumerate(pts)
            ]
            moving = r.plan_path(wps, start=at)
            if moving is not None:
                pitches = schedule
                end = wps[-1]
                break
        dist = float(np.linalg.norm(handle[:2] - np.array(w.base_pose()[:2])))
        if approach is None or moving is None:
            raise ActionFailed(
                "not_reachable",
                f"the handle of {cid} is out of the arm's reach from here ({dist:.2f} m from "
                f"the base centre); navigate to {cid} first",
                distance_from_base_m=dist,
            )
        # let go, then back off: from a lid towards the robot, from a drawer's fin straight up
        retreat_pt = np.array(end.point_m)
        if art.kind == "lid":
            retreat_pt += HANDLE_PRE_M * -u
            retreat_pt[2] += 0.05
        else:
            retreat_pt[2] += 0.08
        retreat_wp = Waypoint(tuple(float(v) for v in retreat_pt), end.pitch_rad)  # type: ignore[arg-type]
        away = r.plan_path([retreat_wp], start=end)
        retreat = _concat(
            away, lambda: r.plan_joint(r.carry_waypoint(), start_q=away[-1]) if away else None
        )
        if retreat is None:
            raise ActionFailed("not_reachable", f"no way back from the handle of {cid}")
        r.open_gripper(0.03)
        if not r.arrive(pre) or not r.follow(r.plan_path([at], start=pre) or []):
            raise MotionTimeoutError(f"arm did not reach the handle of {cid}")
        r.close_gripper()
        handle_geoms = {art.handle_geom}
        if not r.engage(art.eq_id, handle_geoms):
            left, right = r.touching(handle_geoms)
            r.open_gripper()
            r.follow(r.plan_path([pre]) or [])
            r.go_carry()
            raise ActionFailed(
                "handle_missed",
                f"the fingers did not pinch the handle of {cid}",
                left_touching=left,
                right_touching=right,
            )
        r.follow(moving, settle=False)
        r.wait(0.3)
        r.open_gripper(0.03)
        r.follow(retreat)
        r.wait(0.8)
        frac = w.articulation_fraction(cid)
        details = {
            "fraction": frac,
            "fraction_before": frac0,
            "pitch_schedule": list(pitches or ()),
        }
        if frac < OPEN_SUCCESS_FRACTION:
            raise ActionFailed("not_open", f"{cid} is only {100 * frac:.0f} % open", details)
        return f"{cid} is {100 * frac:.0f} % open", details


def _concat(
    first: list[tuple[float, ...]] | None,
    rest: Callable[[], list[tuple[float, ...]] | None],
) -> list[tuple[float, ...]] | None:
    """Two planned paths one after the other, None if either is."""
    if first is None:
        return None
    second = rest()
    return None if second is None else first + second


def _arc_points(
    point: np.ndarray, anchor: np.ndarray, axis: np.ndarray, angle: float, steps: int
) -> list[np.ndarray]:
    """Points of `point` rotated about the axis through `anchor` (Rodrigues), `steps` of them."""
    k = axis / np.linalg.norm(axis)
    v = point - anchor
    out = []
    for i in range(1, steps + 1):
        th = angle * i / steps
        rot = (
            v * math.cos(th) + np.cross(k, v) * math.sin(th) + k * np.dot(k, v) * (1 - math.cos(th))
        )
        out.append(anchor + rot)
    return out
