"""`Executor`: the one object that runs the primitive actions on a `World`, one at a time.

It owns what every action shares: its world's layout check (`layout.check_layout`: a room the
robot cannot work in is refused at load and at every reset), the busy guard (a second request
while one runs raises `BusyError`), armed and scene faults, the stow after an action, the
queries (snapshot, ground truth, semantic map) and the lookup of map ids (`UnknownNameError`
lists the known ones). Each action's motion lives in its own module of this package: it gets an
`ActionContext` and returns an `Outcome`, and the Executor keeps what the outcome says is held.
"""

from __future__ import annotations

import contextlib
import dataclasses
import math
from collections.abc import Callable
from typing import Any

import msgspec

from core.frames import RGBD
from schemas.events import Event, EventError, check_shape
from schemas.executor import (
    ActionResult,
    GraspParams,
    GroundTruth,
    ObjectTruth,
    WorldState,
)
from schemas.knowledge import SemanticMap
from services import backend
from services.backend import ArmedFaults
from services.events import EventSchedule
from services.executor import prior_map, workspace
from services.executor.actions import navigate, open_container, pick, put_down
from services.executor.actions.common import ActionFailed, HeldBelief
from services.executor.actions.context import ActionContext, Outcome, SceneFaults
from services.executor.battery import Battery
from services.executor.errors import BusyError, ExecutorError
from services.executor.events import WorldEvents, check_events
from services.executor.layout import check_layout
from services.executor.robot import MotionTimeoutError, Robot
from simulator import names
from simulator.catalog import TemplateSpec
from simulator.compose import Placed
from simulator.errors import UnknownNameError
from simulator.world import World

EVENT_CHECK_S = 0.05
"""How often, in simulated seconds, timed events (`at_s`) are checked while physics steps."""
CHARGER_REACH_M = 0.6
"""The robot charges when its base centre is within this of the charger's footprint (its
stand-off is closer)."""


class Executor:
    """The primitive actions on one `World`."""

    def __init__(
        self,
        world: World,
        busy: backend.BusyGuard | None = None,
        events: list[Event] | None = None,
    ) -> None:
        """`busy`: the guard of the service that admits this executor's actions (one guard for
        the queryables and the library); a fresh one when the executor is used on its own.
        `events`: what someone does to the world while the robot works, besides the scene
        file's own `[[events]]` (raises `EventError` for one that names what the world lacks)."""
        world.set_check(check_layout)  # a room the robot cannot work in is refused, every reset
        self.world = world
        self.robot = Robot(world)
        self._busy = busy if busy is not None else backend.BusyGuard()
        self._faults = ArmedFaults(UnknownNameError)
        self._scene_faults = SceneFaults([])
        self.held: HeldBelief | None = None
        """What the robot knows of the object in its hand (an action's `Outcome`: set by a
        pick-up, cleared when the gripper opens to set it down)."""
        self.battery: Battery | None = None
        """The scene's battery model (`[robot.battery]`); None: the robot never runs down."""
        self.looked_from: dict[str, list[tuple[float, float, float]]] = {}
        """The base poses each surface was looked at from since the reset (viewing's order)."""
        self._extra_events = list(events or [])
        self.events = EventSchedule([])
        self._world_events = WorldEvents(world, world.seed)
        self._load_scene_faults()
        world.add_observer(EVENT_CHECK_S, lambda w: self.events.at_time(w.time_s, self._event))

    # ----------------------------------------------------------------- bookkeeping

    def _load_scene_faults(self) -> None:
        self._scene_faults = SceneFaults(self.world.scene.faults)
        spec = self.world.scene.robot.battery
        self.battery = Battery(spec) if spec is not None else None
        where = f"scene {self.world.scene.name}"
        try:
            own = [msgspec.convert(e, Event) for e in self.world.scene.events]
        except msgspec.ValidationError as exc:
            raise EventError(f"{where}: [[events]]: {exc}") from exc
        events = own + self._extra_events
        check_shape(events, where)
        check_events(events, self.world, where)
        self.events = EventSchedule(events)
        self._world_events = WorldEvents(self.world, self.world.seed)
        self.events.at_time(self.world.time_s, self._event)

    def _event(self, e: Event) -> tuple[bool, str]:
        return self._world_events.apply(e)

    @property
    def workspace(self) -> workspace.Workspace:
        """The robot's primary arm and its workspace table (the one model of reach)."""
        return workspace.for_model(self.world.scene.robot.model)

    @property
    def busy(self) -> bool:
        return self._busy.current != ""

    @property
    def current_action(self) -> str:
        return self._busy.current

    def reset(self, seed: int | None = None) -> None:
        """Rebuild the scene for `seed` (faults re-armed from the scene file, injected ones
        cleared)."""
        with self._busy.hold("reset", BusyError):
            self.world.reset(seed if seed is not None else self.world.seed)
            self.robot = Robot(self.world)
            self.held = None
            self.looked_from = {}
            self._faults.clear()
            self._load_scene_faults()

    def _run(self, name: str, action: Callable[[ActionContext], Outcome]) -> ActionResult:
        """Run one action exclusively on what it needs of the executor, timing it, keeping
        what it changed and turning failures into results."""

        def guarded() -> tuple[str, dict[str, Any]]:
            self.events.before_action(name, self.world.time_s, self._event)
            if self.battery is not None and self.battery.empty and name != "charge":
                raise ActionFailed("out_of_battery", f"the battery is empty: cannot {name}")
            try:
                if self.robot.stowed:  # every action starts from the carry pose
                    self.robot.go_carry()
                context = ActionContext(
                    self.world,
                    self.robot,
                    self.workspace,
                    self.held,
                    self._scene_faults,
                    self.looked_from,
                )
                outcome = action(context)
                self.held = outcome.held
                if outcome.failure is not None:
                    raise outcome.failure
                message, details = outcome.message, outcome.details
            except MotionTimeoutError as exc:  # a motion that did not converge: blocked
                self._recover()
                self._stow()
                raise ActionFailed("timeout", str(exc)) from exc
            except ActionFailed:
                self._stow()
                raise
            details["arm_stowed"] = self._stow()
            return message, details

        with self._busy.hold(name, BusyError):
            result = backend.run_action(name, guarded, self._faults, lambda: self.world.time_s)
        if self.battery is not None and result.code != "out_of_battery":
            result.details["battery_used_pct"] = self.battery.spend(name, result.details)
            result.details["battery_pct"] = self.battery.level_pct
        return result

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
        x, y, yaw = self.robot.base_pose()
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
            current_action=self._busy.current,
            battery_pct=self.battery.level_pct if self.battery is not None else None,
        )

    def sense(self, camera: str, width: int = 320, height: int = 240) -> RGBD:
        """A frame as the robot's sensors deliver it: the scene's camera model on the render
        (`[sensor.camera]`) and, for the robot's own camera, the pose the robot believes it at
        (its odometry's base pose and its calibrated mount, `[sensor.pose]`). The overview
        camera is fixed in the room and surveyed: only its images are noisy. The robot's camera
        comes with its self-filter's mask (where it sees its own arm and base)."""
        frame = self.world.render(camera, width, height)
        spec = self.world.scene.sensor
        noise = self.robot.sensor_noise
        depth = spec.camera.apply_depth(frame.depth_m, frame.rgb, noise)
        rgb = spec.camera.apply_rgb(frame.rgb, noise)
        pose = frame.world_T_camera
        self_mask = None
        if camera == names.ROBOT_CAMERA:
            # the robot's self-filter: its own links drawn at its joint states into its camera
            self_mask = self.world.render_self_mask(camera, width, height)
            if spec.pose.enabled:
                pose = self.robot.pose.believed_T_true() @ pose @ spec.pose.extrinsic_error()
        return dataclasses.replace(
            frame, rgb=rgb, depth_m=depth, world_T_camera=pose, self_mask=self_mask
        )

    def ground_truth(self) -> GroundTruth:
        """Where every object really is (for tests and evaluation, never for the planner)."""
        w = self.world
        held = w.held_object()
        objects = {}
        for oid, body in w.ids.object_body.items():
            if oid in self._world_events.removed:
                continue  # taken away by an event: no longer in the world
            p = w.object_position_m(oid)
            touching = sorted({e for e in map(w.entity_of_body, w.contacts_of_body(body)) if e})
            objects[oid] = ObjectTruth(
                position_m=(float(p[0]), float(p[1]), float(p[2])),
                held=held == oid,
                touching=[t for t in touching if t != oid],
            )
        raw = {c: float(w.data.qpos[a.qpos_adr]) for c, a in w.ids.articulations.items()}
        ranges = {c: (a.range_min, a.range_max) for c, a in w.ids.articulations.items()}
        return GroundTruth(
            w.time_s,
            objects,
            raw,
            ranges,
            events=list(self.events.applied),
            moved_furniture_m=dict(self._world_events.moved_dishes),
        )

    def semantic_map(self) -> SemanticMap:
        """The scene's furniture, containers and plate (prior knowledge; objects excluded) and
        the robot's class."""
        return prior_map.semantic_map(
            self.world, self.battery.model() if self.battery is not None else None
        )

    def furniture(
        self,
        entity_id: str,
        kind: str = "map entity",
        role: Callable[[TemplateSpec], bool] | None = None,
    ) -> Placed:
        """The piece of furniture `entity_id`, one whose template has `role` when given (an
        unknown one names the `kind` asked for and lists those there are)."""
        furn = self.world.composed.furniture
        candidates = {k: v for k, v in furn.items() if role is None or role(v.template)}
        if entity_id not in candidates:
            raise UnknownNameError(kind, entity_id, list(candidates))
        return candidates[entity_id]

    def _check_destination(
        self, action: str, target: str | None, position_m: tuple[float, float, float] | None
    ) -> None:
        """Exactly one of a map entity `target` (which must exist) or a `position_m`."""
        if (target is None) == (position_m is None):
            raise ExecutorError(f"{action} needs exactly one of target or position_m")
        if target is not None:
            self.furniture(target)

    # ----------------------------------------------------------------- navigate_to

    def navigate_to(
        self,
        target: str | None = None,
        position_m: tuple[float, float, float] | None = None,
        view_xy_m: tuple[float, float] | None = None,
    ) -> ActionResult:
        """Drive to a stand-off pose near `target` (map id) or `position_m`; with `view_xy_m`
        and a surface `target`, at the side of it nearest that point."""
        self._check_destination("navigate_to", target, position_m)
        if view_xy_m is not None and target is None:
            raise ExecutorError("navigate_to takes view_xy_m only with a target")
        return self._run(
            "navigate_to", lambda c: navigate.navigate(c, target, position_m, view_xy_m)
        )

    # ----------------------------------------------------------------- pick_up

    def pick_up(
        self,
        position_m: tuple[float, float, float],
        grasp: GraspParams | None = None,
        object_size_m: tuple[float, float, float] | None = None,
        hold_s: float = 0.0,
    ) -> ActionResult:
        """Grasp whatever is at `position_m` (perception's estimate) the way `grasp` says and
        lift it, holding it there `hold_s`; `object_size_m` (perception's) is remembered for
        setting it down."""
        params = grasp or GraspParams()
        return self._run(
            "pick_up", lambda c: pick.pick_up(c, position_m, params, object_size_m, hold_s)
        )

    # ----------------------------------------------------------------- put_down

    def put_down(
        self,
        target: str | None = None,
        position_m: tuple[float, float, float] | None = None,
        spot_xy_m: tuple[float, float] | None = None,
    ) -> ActionResult:
        """Set the held object down on/in `target` (at `spot_xy_m` on it, when given) or at
        the surface point `position_m`."""
        self._check_destination("put_down", target, position_m)
        if spot_xy_m is not None and target is None:
            raise ExecutorError("put_down's spot_xy_m is a point on its target: give a target")
        return self._run("put_down", lambda c: put_down.put_down(c, target, position_m, spot_xy_m))

    # ----------------------------------------------------------------- open box / drawer

    def open_box(self, box_id: str) -> ActionResult:
        """Lift the lid of `box_id` by its handle along the hinge arc, past vertical."""
        self.furniture(box_id, "box", lambda t: t.has_lid)
        return self._run("open_box", lambda c: open_container.open_container(c, box_id))

    def open_drawer(self, drawer_id: str) -> ActionResult:
        """Pull `drawer_id` out by its handle along its slide."""
        self.furniture(drawer_id, "drawer", lambda t: t.is_drawer)
        return self._run("open_drawer", lambda c: open_container.open_container(c, drawer_id))

    def open(self, place_id: str) -> ActionResult:
        """Open the box or drawer `place_id`: the backend-neutral `executor/action/open`."""
        self.furniture(place_id, "box/drawer", lambda t: t.opens)
        return self._run("open", lambda c: open_container.open_container(c, place_id))

    def charge(self, place_id: str) -> ActionResult:
        """Charge the battery to full at the charger `place_id` (`executor/action/charge`); the
        robot stands at its stand-off, and simulated time passes at the scene's rate."""
        chargers = [f for f, p in self.world.composed.furniture.items() if p.spec.charger]
        if place_id not in chargers:
            raise UnknownNameError("charger", place_id, chargers)
        if self.battery is None:
            raise ExecutorError("this robot has no battery ([robot.battery] in the scene)")
        battery = self.battery

        def body(context: ActionContext) -> Outcome:
            placed = self.world.composed.furniture[place_id]
            x, y, _ = self.robot.base_pose()
            hx, hy, _ = placed.half_size_m
            gap = math.hypot(x - placed.x_m, y - placed.y_m) - math.hypot(hx, hy)
            if gap > CHARGER_REACH_M:
                raise ActionFailed(
                    "not_reachable",
                    f"the robot stands {gap:.2f} m from the charger {place_id}; navigate there "
                    "first",
                )
            before = battery.level_pct
            self.robot.wait(battery.charge_s())
            battery.level_pct = 100.0
            return context.unchanged(f"charged at {place_id}", {"battery_before_pct": before})

        return self._run("charge", body)

    def close(self, place_id: str) -> ActionResult:
        """Close the box or drawer `place_id` (`executor/action/close`): the lid lowered by its
        handle back onto the rim, the drawer pushed in along its slide."""
        self.furniture(place_id, "box/drawer", lambda t: t.opens)
        return self._run("close", lambda c: open_container.close_container(c, place_id))
