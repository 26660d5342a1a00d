"""Algorithm 1 against the real knowledge rules and a small symbolic robot (no MuJoCo, no network).

The symbolic robot keeps where the apple really is and what the camera could see, drives, opens
and grasps by changing that, and reports to the knowledge base only what a robot would sense:
its pose, its containers' joints, and the detections of what is in view.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Any

import msgspec
import pytest

from schemas import knowledge_planning as kp
from schemas.executor import ActionResult
from schemas.planner import PlanEvent, RunRequest
from services.knowledge.prolog import KnowledgeError, PrologWorker
from services.planner.planner import DynamicPlanner, PlanningError
from tests.helpers.kb_world import SCENE_MAP
from tests.helpers.sequences import EXPECTED, executed_steps

POSITIONS = {e["id"]: tuple(e["position_m"]) for e in SCENE_MAP["entities"]}
VIEW_RANGE_M = 1.2


@dataclass
class SymbolicWorld:
    apple_in: str  # "table_1", "box_1", "drawer_1" or "nowhere"
    slip_first_grasp: bool = False
    robot_xy: tuple[float, float] = (0.0, 0.0)
    opened: set[str] = field(default_factory=set)
    holding: bool = False
    grasps: int = 0
    calls: list[tuple[str, dict[str, Any]]] = field(default_factory=list)

    def apple_position(self) -> tuple[float, float, float] | None:
        if self.apple_in == "nowhere" or self.holding:
            return None
        x, y, z = POSITIONS[self.apple_in]
        return (x - 0.1, y, z + 0.05)

    def visible_detections(self) -> list[dict[str, Any]]:
        pos = self.apple_position()
        if pos is None:
            return []
        hidden = self.apple_in in {"box_1", "drawer_1"} and self.apple_in not in self.opened
        near = math.dist(self.robot_xy, pos[:2]) <= VIEW_RANGE_M
        if hidden or not near:
            return []
        return [
            {
                "label": "Apple",
                "score": 0.9,
                "box_px": [1, 1, 5, 5],
                "position_m": list(pos),
                "size_m": [0.08, 0.08, 0.08],
            }
        ]

    def observed_places(self) -> list[str]:
        """The places whose surface or inside the camera covers from here (closed lids hide)."""
        return [
            place
            for place, pos in POSITIONS.items()
            if math.dist(self.robot_xy, pos[:2]) <= VIEW_RANGE_M
            and not (place in {"box_1", "drawer_1"} and place not in self.opened)
        ]

    def state(self) -> dict[str, Any]:
        return {
            "stamp_s": 1.0,
            "base_x_m": self.robot_xy[0],
            "base_y_m": self.robot_xy[1],
            "base_yaw_rad": 0.0,
            "gripper_holding": self.holding,
            "articulations": {c: (1.0 if c in self.opened else 0.0) for c in ("box_1", "drawer_1")},
        }


class SymbolicKnowledge:
    """The Knowledge protocol over a PrologWorker; a precondition check 'detects' first."""

    def __init__(self, worker: PrologWorker, world: SymbolicWorld) -> None:
        self.worker = worker
        self.world = world

    def sense(self) -> None:
        self.worker.call("state", self.world.state())
        self.worker.call(
            "ingest",
            {
                "stamp_s": 1.0,
                "camera": "robot",
                "detections": self.world.visible_detections(),
                "observed_places": self.world.observed_places(),
            },
        )

    def task(self, request: kp.TaskRequest) -> kp.TaskReply:
        try:
            return msgspec.convert(self.worker.call("task", request), kp.TaskReply)
        except KnowledgeError as exc:
            raise PlanningError(f"task refused: {exc.message} ({exc.hint})") from exc

    def preconditions(self, action: str, look: bool = True) -> kp.PreconditionsReply:
        if look:
            self.sense()
        return msgspec.convert(
            self.worker.call("preconditions", {"action": action}), kp.PreconditionsReply
        )

    def alternatives(self, action: str) -> kp.AlternativesReply:
        return msgspec.convert(
            self.worker.call("alternatives", {"action": action}), kp.AlternativesReply
        )

    def resolve(self, action: str) -> kp.ResolveReply:
        return msgspec.convert(self.worker.call("resolve", {"action": action}), kp.ResolveReply)

    def outcome(self, request: kp.OutcomeRequest) -> kp.OutcomeReply:
        reply = self.worker.call("outcome", msgspec.to_builtins(request))
        return msgspec.convert(reply, kp.OutcomeReply)


class SymbolicRobot:
    def __init__(self, world: SymbolicWorld) -> None:
        self.world = world

    def perform(self, service_name: str, request: dict[str, Any]) -> ActionResult:
        w = self.world
        action = service_name.rsplit("/", 1)[-1]
        w.calls.append((action, request))
        if action == "navigate_to":
            x, y = (POSITIONS[request["target"]] if "target" in request else request["position_m"])[
                :2
            ]
            w.robot_xy = (x - 0.4, y)
        elif action in {"open_box", "open_drawer"}:
            w.opened.add(request.get("box_id") or request["drawer_id"])
        elif action == "close":
            w.opened.discard(request["place_id"])
        elif action == "pick_up":
            w.grasps += 1
            if w.slip_first_grasp and w.grasps == 1:
                return ActionResult(
                    action=action, success=False, code="slipped", reason="grasp slipped"
                )
            w.holding = True
        elif action == "put_down":
            w.holding = False
            w.apple_in = request["target"]
        return ActionResult(action=action, success=True)


def run_scene(
    worker: PrologWorker,
    world: SymbolicWorld,
    knowledge_type: type[SymbolicKnowledge] = SymbolicKnowledge,
    **request: Any,
) -> tuple[Any, list[PlanEvent]]:
    worker.call("map", SCENE_MAP)
    knowledge = knowledge_type(worker, world)
    knowledge.sense()
    events: list[PlanEvent] = []
    planner = DynamicPlanner(knowledge, SymbolicRobot(world), events.append)
    return planner.run(RunRequest(**request)), events


def sequence(reply: Any) -> list[tuple[str, str | None, bool]]:
    return [
        (
            a.cls,
            a.target if a.cls in {"NavigatingTo", "PuttingDownAnObject"} else a.object,
            a.success,
        )
        for a in reply.actions
    ]


@pytest.mark.parametrize(
    ("scene", "world_args"),
    [
        pytest.param(1, {"apple_in": "table_1", "robot_xy": (0.6, 0.0)}, id="1"),
        pytest.param(
            2,
            {"apple_in": "table_1", "robot_xy": (0.6, 0.0), "slip_first_grasp": True},
            id="2_a_slipped_grasp_is_repeated",
        ),
        pytest.param(3, {"apple_in": "box_1"}, id="3_apple_in_the_box"),
        pytest.param(4, {"apple_in": "drawer_1"}, id="4_apple_in_the_drawer"),
    ],
)
def test_scene(worker: PrologWorker, scene: int, world_args: dict[str, Any]) -> None:
    """The paper's sequence of each scene, the one the end-to-end runs are held to."""
    world = SymbolicWorld(**world_args)
    reply, _ = run_scene(worker, world)
    assert reply.success, reply.reason
    assert executed_steps(reply) == EXPECTED[scene]
    assert {a.object for a in reply.actions if a.cls == "PickingUpAnObject"} == {"apple_1"}
    assert world.apple_in == "plate_1"
    assert reply.knowledge_s > 0


def test_scene_1_events_and_requests(worker: PrologWorker) -> None:
    world = SymbolicWorld(apple_in="table_1", robot_xy=(0.6, 0.0))
    _, events = run_scene(worker, world)
    kinds = [e.kind for e in events]
    assert kinds[0] == "task_started" and kinds[-1] == "task_done"
    assert "precondition_unmet" in kinds and "alternative_chosen" in kinds
    pick_request = world.calls[0][1]
    assert pick_request["position_m"] == pytest.approx([0.9, 0.0, 0.45])
    assert pick_request["grasp"]["opening_m"] == pytest.approx(0.10)
    assert world.calls[2][1]["target"] == "plate_1"


class PhantomKnowledge(SymbolicKnowledge):
    """The first resolve of the pick finds its apple gone (a detection of one frame that the
    check saw and the next frame did not)."""

    vanished = 0

    def resolve(self, action: str) -> kp.ResolveReply:
        reply = super().resolve(action)
        obj = reply.roles.get("objectActedOn")
        if obj is not None and reply.cls == "PickingUpAnObject" and not PhantomKnowledge.vanished:
            PhantomKnowledge.vanished += 1
            reply.roles["objectActedOn"] = kp.Binding(value=obj.value, entity=None)
        return reply


def test_an_object_that_vanished_between_its_check_and_the_pick_is_checked_again(
    worker: PrologWorker,
) -> None:
    world = SymbolicWorld(apple_in="table_1", robot_xy=(0.6, 0.0))
    reply, events = run_scene(worker, world, knowledge_type=PhantomKnowledge)
    assert reply.success, reply.reason
    assert PhantomKnowledge.vanished == 1
    assert [e.kind for e in events].count("target_vanished") == 1
    assert world.apple_in == "plate_1"


class LateFrameKnowledge(SymbolicKnowledge):
    """The check after the box opened comes before the frame that shows the apple in it; the
    frame arrives before the alternatives are asked (as the stream's frames do)."""

    late = 0

    def preconditions(self, action: str, look: bool = True) -> kp.PreconditionsReply:
        if "box_1" in self.world.opened and not LateFrameKnowledge.late:
            LateFrameKnowledge.late += 1
            reply = self.worker.call("preconditions", {"action": action})
            return msgspec.convert(reply, kp.PreconditionsReply)
        return super().preconditions(action)

    def alternatives(self, action: str) -> kp.AlternativesReply:
        self.sense()
        return super().alternatives(action)


def test_preconditions_that_came_to_hold_before_the_alternatives_let_the_action_run(
    worker: PrologWorker,
) -> None:
    world = SymbolicWorld(apple_in="box_1")
    reply, _ = run_scene(worker, world, knowledge_type=LateFrameKnowledge)
    assert LateFrameKnowledge.late == 1
    assert reply.success, reply.reason
    assert world.apple_in == "plate_1"


class SlowDetectKnowledge(SymbolicKnowledge):
    """A precondition check that waits on a detect, as the knowledge service does (detect=True)."""

    DETECT_S = 0.02

    def preconditions(self, action: str, look: bool = True) -> kp.PreconditionsReply:
        t0 = time.perf_counter()
        time.sleep(self.DETECT_S)
        reply = super().preconditions(action)
        reply.detect_s = time.perf_counter() - t0
        return reply


def test_the_time_in_knowledge_counts_the_detects_it_waited_for(worker: PrologWorker) -> None:
    worker.call("map", SCENE_MAP)
    world = SymbolicWorld(apple_in="drawer_1")
    knowledge = SlowDetectKnowledge(worker, world)
    knowledge.sense()
    reply = DynamicPlanner(knowledge, SymbolicRobot(world), lambda _e: None).run(RunRequest())
    assert reply.success, reply.reason
    # at least one precondition check, with its detect, before each executed action
    assert reply.perception_s >= len(reply.actions) * SlowDetectKnowledge.DETECT_S
    # the detects are inside the time in knowledge, and that inside the time spent deciding
    assert reply.knowledge_s >= reply.perception_s
    assert reply.decision_s >= reply.knowledge_s
    assert reply.decision_s == pytest.approx(reply.wall_s - reply.executor_s, abs=1e-6)


def test_the_events_carry_the_reasoning_a_recording_shows(worker: PrologWorker) -> None:
    world = SymbolicWorld(apple_in="drawer_1")
    reply, events = run_scene(worker, world)
    assert reply.success, reply.reason
    first_unmet = next(e for e in events if e.kind == "precondition_unmet")
    checked = {c["condition"]: c for c in first_unmet.details["conditions"]}
    assert checked["ObjectPerceived"]["holds"] is False
    assert "no visible instance of Apple" in checked["ObjectPerceived"]["reason"]
    ranked = next(e for e in events if e.kind == "alternatives_ranked")
    assert ranked.action == first_unmet.action
    box, drawer, *looks = ranked.details["alternatives"]
    assert (box["rank"], drawer["rank"]) == (1, 2)
    # table_1 is in view from the start; table_2 nobody has looked at
    assert [a["sequence"] for a in looks] == ["LookingAt(table_2)"]
    assert box["sequence"] == "NavigatingTo(box_1) -> OpeningABox(box_1)"
    assert box["score"]["habit_likelihood"] > drawer["score"]["habit_likelihood"]
    assert box["score"]["addresses"] == "perceived" and box["score"]["distance_m"] > 0
    chosen = next(e for e in events if e.kind == "alternative_chosen")
    assert chosen.message == box["sequence"]
    started = [e for e in events if e.kind == "action_started"]
    assert all(all(c["holds"] for c in e.details["conditions"]) for e in started)
    assert all(e.details["conditions"] for e in started if e.cls == "PickingUpAnObject")


def test_apple_in_neither_container_fails_with_an_explanation(worker: PrologWorker) -> None:
    world = SymbolicWorld(apple_in="nowhere")
    reply, events = run_scene(worker, world)
    assert not reply.success
    assert "PickingUpAnObject" in reply.reason
    assert "no visible instance of Apple" in reply.reason
    assert "OpeningABox(box_1)" in reply.reason and "OpeningADrawer(drawer_1)" in reply.reason
    assert events[-1].kind == "task_failed"
    # a search opens where apples are kept, then looks at the table nobody has seen, then stops
    assert [(a.cls, a.target or a.object) for a in reply.actions] == [
        ("NavigatingTo", "box_1"),
        ("OpeningABox", "box_1"),
        ("NavigatingTo", "drawer_1"),
        ("OpeningADrawer", "drawer_1"),
        ("LookingAt", "table_2"),
    ]
    assert "places looked at: " in reply.reason and "table_2" in reply.reason


def test_depth_zero_forbids_pre_actions(worker: PrologWorker) -> None:
    world = SymbolicWorld(apple_in="box_1")
    reply, _ = run_scene(worker, world, max_depth=0)
    assert not reply.success
    assert "depth limit of 0" in reply.reason
    assert reply.actions == []


def test_an_unknown_object_is_refused_with_the_known_names(worker: PrologWorker) -> None:
    world = SymbolicWorld(apple_in="table_1")
    with pytest.raises(PlanningError) as err:
        run_scene(
            worker, world, task="PuttingSomethingSomewhere", object="Unicorn", place="plate_1"
        )
    message = str(err.value)
    assert "Unicorn" in message and "Apple" in message and "WaterBottle" in message


def test_a_repeatedly_failing_action_stops_after_max_attempts(worker: PrologWorker) -> None:
    class Butterfingers(SymbolicRobot):
        def perform(self, service_name: str, request: dict[str, Any]) -> ActionResult:
            if service_name.endswith("pick_up"):
                return ActionResult(action="pick_up", success=False, reason="grasp slipped")
            return super().perform(service_name, request)

    world = SymbolicWorld(apple_in="table_1", robot_xy=(0.6, 0.0))
    worker.call("map", SCENE_MAP)
    knowledge = SymbolicKnowledge(worker, world)
    reply = DynamicPlanner(knowledge, Butterfingers(world)).run(RunRequest(max_attempts=3))
    assert not reply.success
    assert [a.success for a in reply.actions] == [False, False, False]
    assert "failed 3 times" in reply.reason


class FailsByChance(SymbolicRobot):
    """A robot whose first `failures` picks fail with `code` (PyRoboSim's simulated failures are
    `chance`)."""

    def __init__(self, world: SymbolicWorld, failures: int, code: str = "chance") -> None:
        super().__init__(world)
        self.failures, self.code = failures, code

    def perform(self, service_name: str, request: dict[str, Any]) -> ActionResult:
        if service_name.endswith("pick_up") and self.failures > 0:
            self.failures -= 1
            reason = "Simulated pick failure."
            return ActionResult(action="pick_up", success=False, code=self.code, reason=reason)
        return super().perform(service_name, request)


@pytest.mark.parametrize(
    ("failures", "code", "request_args", "success", "tries"),
    [
        pytest.param(6, "chance", {}, True, 7, id="chance_gets_7_tries_by_default"),
        pytest.param(7, "chance", {}, False, 7, id="and_no_more"),
        pytest.param(3, "chance", {"max_chance_attempts": 2}, False, 3, id="never_fewer_than_max"),
        pytest.param(3, "slipped", {}, True, 4, id="a_slip_is_chance_too"),
        pytest.param(3, "nothing_grasped", {}, False, 3, id="other_failures_get_max_attempts"),
        pytest.param(1, "hands_full", {}, False, 1, id="a_failure_saying_why_is_not_repeated"),
    ],
)
def test_how_often_a_failed_action_is_tried_comes_from_what_its_failure_says(
    worker: PrologWorker,
    failures: int,
    code: str,
    request_args: dict[str, Any],
    success: bool,
    tries: int,
) -> None:
    world = SymbolicWorld(apple_in="table_1", robot_xy=(0.6, 0.0))
    worker.call("map", SCENE_MAP)
    knowledge = SymbolicKnowledge(worker, world)
    robot = FailsByChance(world, failures, code)
    reply = DynamicPlanner(knowledge, robot).run(RunRequest(**request_args))
    assert reply.success is success, reply.reason
    picks = [a.success for a in reply.actions if a.cls == "PickingUpAnObject"]
    assert len(picks) == tries
    if code == "hands_full":
        assert "preconditions still hold: nothing else to try" in reply.reason


class FailsFromThere(SymbolicRobot):
    """A robot whose `action` fails with `code` while it stands at `at_xy`, as the real
    executor does when the arm cannot do it from there."""

    def __init__(
        self, world: SymbolicWorld, action: str, at_xy: tuple[float, float], code: str
    ) -> None:
        super().__init__(world)
        self.action, self.at_xy, self.code = action, at_xy, code

    def perform(self, service_name: str, request: dict[str, Any]) -> ActionResult:
        if service_name.endswith(self.action) and self.world.robot_xy == self.at_xy:
            reason = f"{self.action} failed ({self.code}) from {self.at_xy}"
            return ActionResult(action=self.action, success=False, code=self.code, reason=reason)
        return super().perform(service_name, request)


def test_an_object_the_arm_cannot_reach_makes_the_robot_drive_closer(worker: PrologWorker) -> None:
    """The first pick-up is out of the real arm's reach from the start pose."""
    world = SymbolicWorld(apple_in="table_1", robot_xy=(0.6, 0.0))
    worker.call("map", SCENE_MAP)
    knowledge = SymbolicKnowledge(worker, world)
    knowledge.sense()
    robot = FailsFromThere(world, "pick_up", (0.6, 0.0), "not_reachable")
    reply = DynamicPlanner(knowledge, robot).run(RunRequest())
    assert reply.success, reply.reason
    assert sequence(reply) == [
        ("PickingUpAnObject", "apple_1", False),
        ("NavigatingTo", "apple_1", True),
        ("PickingUpAnObject", "apple_1", True),
        ("NavigatingTo", "plate_1", True),
        ("PuttingDownAnObject", "plate_1", True),
    ]


def test_a_box_opening_blocked_from_where_the_robot_stands_drives_to_its_front_first(
    worker: PrologWorker,
) -> None:
    """Near enough for the knowledge base's reach radius, but the arm's motion is blocked from
    there (the executor answers `timeout`): a retry from the same spot would meet the same
    obstacle, so the robot drives to the box's front and opens it from there."""

    start = (1.8, 2.3)  # 0.76 m from box_1, inside ContainerWithinReach's 1.05 m

    world = SymbolicWorld(apple_in="box_1", robot_xy=start)
    worker.call("map", SCENE_MAP)
    knowledge = SymbolicKnowledge(worker, world)
    knowledge.sense()
    robot = FailsFromThere(world, "open_box", start, "timeout")
    reply = DynamicPlanner(knowledge, robot).run(RunRequest())
    assert reply.success, reply.reason
    assert sequence(reply)[:3] == [
        ("OpeningABox", "box_1", False),
        ("NavigatingTo", "box_1", True),
        ("OpeningABox", "box_1", True),
    ]


class _SettlingKnowledge:
    """Resolves an apple perception placed: far off for the first looks, then where it is."""

    def __init__(self, positions: list[tuple[float, float, float]], held: bool = False) -> None:
        self.positions = positions
        self.held = held
        self.resolves = 0
        self.looks = 0

    def resolve(self, action: str) -> kp.ResolveReply:
        p = self.positions[min(self.resolves, len(self.positions) - 1)]
        self.resolves += 1
        binding = kp.Binding("Apple", "apple_1", position_m=p, source="perception", held=self.held)
        return kp.ResolveReply(action, "PickingUpAnObject", {"objectActedOn": binding})

    def preconditions(self, action: str, look: bool = True) -> kp.PreconditionsReply:
        self.looks += look  # each settling look asks for a new frame (a look that succeeds)
        return kp.PreconditionsReply(action=action, holds=True, conditions=[], detect="ok")


def test_an_action_on_a_perceived_object_waits_until_its_position_settles() -> None:
    """Frames taken while the arm still moved in front of an apple put it 10 cm off; the planner
    looks again until two resolves agree, and acts on where the apple settled."""
    off, there = (1.45, 1.25, 0.40), (1.55, 1.25, 0.34)
    knowledge = _SettlingKnowledge([off, off, off, there, there])
    planner = DynamicPlanner(knowledge, SymbolicRobot(SymbolicWorld("table_1")))  # type: ignore[arg-type]
    resolved = planner.knowledge.resolve_settled("PickingUpAnObject_001")
    assert resolved.roles["objectActedOn"].position_m == there
    assert knowledge.looks == 4
    # a map entity is taken as it is, with no look
    steady = _SettlingKnowledge([off])
    steady_binding = kp.Binding("Plate", "plate_1", position_m=off, source="map")
    steady.resolve = lambda action: kp.ResolveReply(  # type: ignore[method-assign]
        action, "PuttingDownAnObject", {"objectActedOn": steady_binding}
    )
    DynamicPlanner(steady, SymbolicRobot(SymbolicWorld("table_1"))).knowledge.resolve_settled("x")  # type: ignore[arg-type]
    assert steady.looks == 0
    # nor is an apple in the hand: it moves with the hand, wherever it was last seen to rest
    in_hand = _SettlingKnowledge([off, off, off, there, there], held=True)
    DynamicPlanner(in_hand, SymbolicRobot(SymbolicWorld("table_1"))).knowledge.resolve_settled("x")  # type: ignore[arg-type]
    assert in_hand.looks == 0


class PartialLookKnowledge(SymbolicKnowledge):
    """The camera covers only part of table_2 (it is never observed whole), but the part it
    covers shows the apple."""

    def sense(self) -> None:
        self.worker.call("state", self.world.state())
        places = [p for p in self.world.observed_places() if p != "table_2"]
        frame = {"stamp_s": 1.0, "camera": "robot", "observed_places": places}
        self.worker.call("ingest", {**frame, "detections": self.world.visible_detections()})


def test_a_look_that_found_what_it_was_for_is_not_repeated_to_cover_the_rest(
    worker: PrologWorker,
) -> None:
    world = SymbolicWorld(apple_in="table_2")
    reply, events = run_scene(worker, world, knowledge_type=PartialLookKnowledge)
    assert reply.success, reply.reason
    looks = [a for a in reply.actions if a.cls == "LookingAt" and a.target == "table_2"]
    assert len(looks) == 1
    unconfirmed = [e for e in events if e.kind == "effect_unconfirmed"]
    assert [e.details["moot"] for e in unconfirmed] == [True]
    assert world.apple_in == "plate_1"
