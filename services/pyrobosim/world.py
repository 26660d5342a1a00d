"""A PyRoboSim world behind the executor's actions and perception's detect (no Zenoh).

Places are PyRoboSim's object spawns (`table0_tabletop`, `trash_top`), hallways (doors) and
rooms, by name. Every action runs PyRoboSim's own action and returns an `ActionResult`: a failure
carries a typed `code` and PyRoboSim's message as the reason. A request that names nothing in the
world raises `UnknownNameError`; one that is malformed raises `PyRoboSimError`. Not thread-safe:
one thread owns an instance.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
from pyrobosim.core import Hallway, ObjectSpawn, Room, WorldYamlLoader
from pyrobosim.planning.actions import ExecutionStatus
from pyrobosim.utils.pose import Pose
from shapely.geometry import Point

from schemas.events import Event
from schemas.executor import (
    ActionResult,
    ChargeRequest,
    CloseRequest,
    GroundTruth,
    NavigateToRequest,
    ObjectTruth,
    OpenRequest,
    PickUpRequest,
    PutDownRequest,
    WorldState,
)
from schemas.knowledge import SemanticMap
from schemas.perception import DetectionBatch, DetectRequest
from services.backend import ActionFailed, ArmedFaults, run_action
from services.events import EventSchedule
from services.pyrobosim.errors import PyRoboSimError, UnknownNameError, WorldFileError
from services.pyrobosim.events import apply_event, check_events
from services.pyrobosim.manipulation import open_or_close_here, pick_nearest, place_held
from services.pyrobosim.mapping import DEFAULT_MAPPING, load_mapping
from services.pyrobosim.navigation import SNAP_RADIUS_M, drivable_path, spawn_at
from services.pyrobosim.outcomes import by_chance, message, seed_action_outcomes
from services.pyrobosim.semantic_map import build_semantic_map, trail_states
from services.pyrobosim.sensing import detected_objects

ROBOT_CLASS = "PyRoboSimRobot"
CAMERA = "pyrobosim"
MANIPULATION_S = 1.0
"""Sim time one pick, place or open takes."""
FULL = (0.0, 1.0)
Point3 = tuple[float, float, float]


class PyRoboSimWorld:
    """One PyRoboSim world and its robot (`robots[0]`), with the executor's actions."""

    def __init__(
        self,
        world_file: Path,
        mapping_file: Path = DEFAULT_MAPPING,
        seed: int = 0,
        events: list[Event] | None = None,
    ):
        """`events`: what someone does to the world while the robot works (`schemas/events.py`;
        `EventError` for one that names what the world lacks)."""
        self.world_file = Path(world_file)
        self.mapping = load_mapping(Path(mapping_file))
        self.seed = seed
        self._events = list(events or [])
        self._faults = ArmedFaults(UnknownNameError)
        self.reset(seed)

    # ----------------------------------------------------------------- loading

    def reset(self, seed: int | None = None) -> None:
        """Reload the world file with `seed` (None keeps the current one); clears faults."""
        if seed is not None:
            self.seed = seed
        np.random.seed(self.seed)  # RRT, grasp choice and placements draw from numpy
        try:
            self.sim = WorldYamlLoader().from_file(self.world_file)
        except FileNotFoundError as exc:
            raise WorldFileError(f"cannot read world file {self.world_file}: {exc}") from exc
        if not self.sim.robots:
            raise WorldFileError(f"world file {self.world_file} has no robot")
        self.close()  # one thread owns the world: no background sensor threads (lidar)
        self.robot = self.sim.robots[0]
        seed_action_outcomes(self.robot, self.seed)
        self.time_s = 0.0
        self.trail: list[WorldState] = []
        self._faults.clear()
        containers = set(self.mapping.containers.categories)
        self._openable = {
            loc.name for loc in self.sim.locations if not loc.is_open or loc.category in containers
        }
        self.spawns: dict[str, ObjectSpawn] = {
            spawn.name: spawn for loc in self.sim.locations for spawn in loc.children
        }
        self.hallways: dict[str, Hallway] = {h.name: h for h in self.sim.hallways}
        self.rooms: dict[str, Room] = {r.name: r for r in self.sim.rooms}
        check_events(self._events, self, str(self.world_file))
        self.events = EventSchedule(self._events)
        self.events.at_time(self.time_s, self._event)

    def _event(self, e: Event) -> tuple[bool, str]:
        return apply_event(self, e)

    def close(self) -> None:
        """Stop the robots' sensor threads (a world file may start them); idempotent."""
        for robot in self.sim.robots:
            for sensor in robot.sensors.values():
                sensor.stop_thread()

    @property
    def scene(self) -> str:
        return str(self.sim.name)

    def openable_places(self) -> list[str]:
        """Spawn ids of openable locations, then hallways."""
        spawns = [n for n, s in self.spawns.items() if s.parent.name in self._openable]
        return sorted(spawns) + sorted(self.hallways)

    def _location(self) -> Any:
        loc = self.robot.location
        return self.sim.get_entity_by_name(loc) if isinstance(loc, str) else loc

    def _location_name(self) -> str:
        loc = self._location()
        return str(loc.name) if loc is not None else ""

    def _spawn_here(self, action: str) -> ObjectSpawn:
        loc = self._location()
        if not isinstance(loc, ObjectSpawn):
            where = loc.name if loc is not None else "no named place"
            raise ActionFailed(
                "not_reachable",
                f"the robot is at {where}, not at a place objects lie on; navigate to one before "
                f"{action}",
                {"location": self._location_name()},
            )
        return loc

    # ----------------------------------------------------------------- faults and timing

    def inject_fault(self, action: str = "any", reason: str = "injected fault") -> dict[str, str]:
        """Make the next call of `action` (or of any action) fail once with `reason`."""
        return self._faults.arm(action, reason)

    def _run(self, name: str, body: Callable[[], tuple[str, dict[str, Any]]]) -> ActionResult:
        def where(details: dict[str, Any]) -> None:
            details.setdefault("location", self._location_name())

        def drained() -> tuple[str, dict[str, Any]]:
            try:
                return body()
            except ActionFailed as exc:
                if self.robot.battery_level <= 0.0:  # PyRoboSim: "Out of battery. Cannot ..."
                    raise ActionFailed("out_of_battery", exc.reason, exc.details) from exc
                raise

        # someone acts first: the events due before this call, or by the clock; those whose
        # time comes while the action runs happen once it is done (PyRoboSim moves in one jump)
        self.events.before_action(name, self.time_s, self._event)
        result = run_action(name, drained, self._faults, lambda: self.time_s, where)
        self.events.at_time(self.time_s, self._event)
        return result

    # ----------------------------------------------------------------- navigate

    def _target_entity(self, target: str) -> Any:
        for table in (self.spawns, self.hallways, self.rooms):
            if target in table:
                return table[target]
        raise UnknownNameError("place", target, [*self.spawns, *self.hallways, *self.rooms])

    def navigate_to(self, req: NavigateToRequest) -> ActionResult:
        """Drive to a spawn, hallway or room by id, or to the spawn at a world point."""
        if (req.target is None) == (req.position_m is None):
            raise PyRoboSimError("navigate_to takes exactly one of target or position_m")
        if req.target is not None:
            goal = self._target_entity(req.target)
        else:
            assert req.position_m is not None
            goal = spawn_at(self.spawns.values(), req.position_m)
        return self._run("navigate_to", lambda: self._navigate(goal, req.position_m))

    def _navigate(self, goal: Any, position_m: Point3 | None) -> tuple[str, dict[str, Any]]:
        start = self._location_name()
        if goal is None:
            assert position_m is not None
            raise ActionFailed(
                "not_reachable",
                f"no place at ({position_m[0]:.2f}, {position_m[1]:.2f}): the point is on no "
                f"surface and none is within {SNAP_RADIUS_M} m",
                {"position_m": list(position_m)},
            )
        path, context = drivable_path(self.robot, self.sim.hallways, goal, start)
        result = self.robot.navigate(path=path, realtime_factor=-1)
        speed = float(getattr(self.robot.path_executor, "linear_velocity", 1.0) or 1.0)
        self._record_trail(path.poses, speed)
        self.time_s += float(path.length) / speed
        context["path_length_m"] = float(path.length)
        if not result.is_success():
            code = "no_path" if result.status == ExecutionStatus.PLANNING_FAILURE else "blocked"
            code = "chance" if by_chance(result) else code
            raise ActionFailed(
                code, f"{message(result, 'navigation failed')} (to {goal.name})", context
            )
        return f"at {self._location_name()}", context

    # ----------------------------------------------------------------- pick, place, open

    def pick_up(self, req: PickUpRequest) -> ActionResult:
        """Pick the object at the current spawn nearest `position_m` in x, y (within 0.25 m),
        of `object_class` when the request names one."""
        result = self._run("pick_up", lambda: self._pick(req.position_m, req.object_class))
        if req.object_id is not None:
            result.details["requested_object"] = req.object_id
        if req.operator is not None:
            result.details["operator"] = req.operator
        return result

    def _pick(self, position_m: Point3, cls: str | None) -> tuple[str, dict[str, Any]]:
        r = self.robot
        if r.manipulated_object is not None:
            result = r.pick_object(None)  # PyRoboSim checks this first and says what is held
            raise ActionFailed("hands_full", message(result, "the gripper already holds something"))
        spawn = self._spawn_here("picking up")
        summary, details = pick_nearest(r, spawn, position_m, cls, self.mapping)
        self.time_s += MANIPULATION_S
        return summary, details

    def put_down(self, req: PutDownRequest) -> ActionResult:
        """Place the held object at the current spawn (`target`), or at a point on it."""
        if (req.target is None) == (req.position_m is None):
            raise PyRoboSimError("put_down takes exactly one of target or position_m")
        if req.target is not None and req.target not in self.spawns:
            raise UnknownNameError("place to put down on", req.target, list(self.spawns))
        return self._run("put_down", lambda: self._place(req.target, req.position_m))

    def _place(self, target: str | None, position_m: Point3 | None) -> tuple[str, dict[str, Any]]:
        r = self.robot
        if r.manipulated_object is None:
            result = r.place_object()  # "No manipulated object. Cannot place."
            raise ActionFailed("not_holding", message(result, "the gripper holds nothing"))
        spawn = self._spawn_here("putting down")
        if target is not None and target != spawn.name:
            raise ActionFailed(
                "not_reachable",
                f"the robot is at {spawn.name}, not at {target}; navigate there first",
                {"target": target},
            )
        summary, details = place_held(r, spawn, position_m)
        self.time_s += MANIPULATION_S
        return summary, details

    def open(self, req: OpenRequest) -> ActionResult:
        """Open the storage spawn or door (hallway) the robot stands at."""
        return self._run("open", self._open_or_close(req.place_id, "open"))

    def close_place(self, req: CloseRequest) -> ActionResult:
        """Close the storage spawn or door (hallway) the robot stands at."""
        return self._run("close", self._open_or_close(req.place_id, "closed"))

    def charge(self, req: ChargeRequest) -> ActionResult:
        """Charge at the charger spawn the robot stands at. PyRoboSim charges a robot that
        arrives at a charger to full; one that used power since it arrived is charged again."""
        chargers = [n for n, sp in self.spawns.items() if sp.parent.is_charger]
        if req.place_id not in chargers:
            raise UnknownNameError("charger", req.place_id, chargers)

        def body() -> tuple[str, dict[str, Any]]:
            here = self._location_name()
            if here != req.place_id:
                raise ActionFailed(
                    "not_reachable",
                    f"the robot is at {here or 'no named place'}, not at the charger "
                    f"{req.place_id}; navigate there first",
                )
            before = float(self.robot.battery_level)
            self.robot.battery_level = 100.0
            self.time_s += MANIPULATION_S
            return f"battery charged at {here}", {"battery_before_pct": before}

        return self._run("charge", body)

    def _open_or_close(self, place: str, state: str) -> Callable[[], tuple[str, dict[str, Any]]]:
        """The body of `open` (state `open`) or `close` (`closed`) for `place`, once the name
        was checked: PyRoboSim's open_location or close_location where the robot stands."""
        verb = "opened" if state == "open" else "closed"
        openable = self.openable_places()
        if place not in openable:
            if place in self.spawns or place in self.rooms:
                raise PyRoboSimError(
                    f"{place} cannot be {verb}; those that can: {', '.join(openable) or '(none)'}"
                )
            raise UnknownNameError(f"place that can be {verb}", place, openable)

        def body() -> tuple[str, dict[str, Any]]:
            here = self._location_name()
            if here != place:
                raise ActionFailed(
                    "not_reachable",
                    f"the robot is at {here or 'no named place'}, not at {place}; navigate there "
                    "first",
                )
            summary, details = open_or_close_here(self.robot, place, state)
            self.time_s += MANIPULATION_S
            return summary, details

        return body

    # ----------------------------------------------------------------- perception

    def detect(self, req: DetectRequest | None = None) -> DetectionBatch:
        """PyRoboSim's detect at the current spawn: every object lying there, by class."""
        class_filter = req.class_filter if req is not None else None
        detections = detected_objects(self.robot, self.mapping, class_filter)
        observed = [self._location_name()] if detections is not None else []
        return DetectionBatch(
            stamp_s=self.time_s,
            camera=CAMERA,
            detections=detections or [],
            observed_places=observed,
        )

    # ----------------------------------------------------------------- state, map, truth

    def _open_fraction(self) -> dict[str, float]:
        out = {
            name: 1.0 if spawn.is_open and spawn.parent.is_open else 0.0
            for name, spawn in sorted(self.spawns.items())
            if spawn.parent.name in self._openable
        }
        out.update({name: 1.0 if h.is_open else 0.0 for name, h in sorted(self.hallways.items())})
        return out

    def room_of(self, x: float, y: float) -> str:
        point = Point(x, y)
        for room in self.sim.rooms:
            if room.polygon.covers(point):  # a door's nav pose lies on the wall line
                return str(room.name)
        return ""

    def _record_trail(self, poses: list[Pose], speed_m_s: float) -> None:
        """Keep the states along the path driven (the service streams them before the end
        state, so a recording shows the route and not a jump)."""
        here = self.state()
        self.trail += trail_states(poses, speed_m_s, here)

    def take_trail(self) -> list[WorldState]:
        """The states along the last navigation, once."""
        trail, self.trail = self.trail, []
        return trail

    def state(self) -> WorldState:
        pose = self.robot.get_pose()
        return WorldState(
            stamp_s=self.time_s,
            base_x_m=float(pose.x),
            base_y_m=float(pose.y),
            base_yaw_rad=float(pose.get_yaw()),
            gripper_holding=self.robot.manipulated_object is not None,
            articulations=self._open_fraction(),
            scene=self.scene,
            location=self._location_name(),
            room=self.room_of(float(pose.x), float(pose.y)),
            battery_pct=float(self.robot.battery_level),
        )

    def semantic_map(self) -> SemanticMap:
        """Spawns (furniture surfaces and storage), rooms and doors; objects are left to
        perception."""
        return build_semantic_map(self.sim, self.mapping, self._openable, ROBOT_CLASS)

    def ground_truth(self) -> GroundTruth:
        """Every object by PyRoboSim name; openings as fractions (0 closed, 1 open)."""
        held = self.robot.manipulated_object
        objects: dict[str, ObjectTruth] = {}
        for obj in self.sim.objects:
            parent = obj.parent
            objects[str(obj.name)] = ObjectTruth(
                position_m=(float(obj.pose.x), float(obj.pose.y), float(obj.pose.z)),
                held=obj is held,
                touching=[str(parent.name)] if isinstance(parent, ObjectSpawn) else [],
            )
        fractions = self._open_fraction()
        return GroundTruth(
            stamp_s=self.time_s,
            objects=objects,
            articulations_rad_or_m=fractions,
            articulation_ranges=dict.fromkeys(fractions, FULL),
            events=list(self.events.applied),
        )
