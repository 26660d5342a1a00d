"""Goals through Algorithm 1: the real knowledge rules, the symbolic robot of the planner tests."""

from __future__ import annotations

from typing import Any

import msgspec
import pytest

from schemas import knowledge_planning as kp
from schemas.planner import PlanEvent, RunReply, RunRequest
from services.knowledge.prolog import KnowledgeError, PrologWorker
from services.planner.planner import DynamicPlanner, PlanningError
from tests.helpers.kb_world import SCENE_MAP
from tests.planner.test_planner import (
    SymbolicKnowledge,
    SymbolicRobot,
    SymbolicWorld,
    run_scene,
    sequence,
)


class GoalKnowledge(SymbolicKnowledge):
    def goal(self, request: kp.GoalRequest) -> kp.GoalReply:
        self.sense()
        try:
            reply = self.worker.call("goal", msgspec.to_builtins(request))
        except KnowledgeError as exc:
            raise PlanningError(f"goal refused: {exc.message} ({exc.hint})") from exc
        return msgspec.convert(reply, kp.GoalReply)


def run_goal(
    worker: PrologWorker, world: SymbolicWorld, *goals: str, **request: Any
) -> tuple[RunReply, list[PlanEvent]]:
    reply, events = run_scene(
        worker, world, knowledge_type=GoalKnowledge, goals=list(goals), **request
    )
    return reply, events


def test_an_object_on_a_place_is_a_goal_the_task_knowledge_achieves(worker: PrologWorker) -> None:
    world = SymbolicWorld(apple_in="table_1", robot_xy=(0.6, 0.0))
    reply, events = run_goal(worker, world, "Apple on plate_1")
    assert reply.success, reply.reason
    assert world.apple_in == "plate_1"
    assert [o.condition for o in reply.goals] == ["Apple on plate_1"]
    assert reply.goals[0].holds is True
    assert reply.goals[0].actions == [a.action for a in reply.actions]
    assert reply.task.startswith("PuttingSomethingSomewhere_")
    kinds = [e.kind for e in events]
    assert kinds[0] == "task_started" and kinds[-1] == "task_done"
    assert kinds.count("goal_pursued") == 1


def test_every_apple_means_searching_every_place_apples_are_kept(worker: PrologWorker) -> None:
    """The apple is in the drawer: fetched as in scene 4; then the box, where apples are kept
    too, is opened and looked into; nothing there, nowhere left to look: every apple is on the
    plate. The apple already on the plate is never taken off it again."""
    world = SymbolicWorld(apple_in="drawer_1")
    reply, _ = run_goal(worker, world, "every Apple on plate_1")
    assert reply.success, reply.reason
    assert world.apple_in == "plate_1"
    assert [a.cls for a in reply.actions].count("PickingUpAnObject") == 1
    assert "box_1" in world.opened and "drawer_1" in world.opened
    assert reply.goals[0].holds


def test_conditions_on_places_come_before_opening_whatever_their_order(
    worker: PrologWorker,
) -> None:
    world = SymbolicWorld(apple_in="table_1", robot_xy=(0.6, 0.0))
    reply, events = run_goal(worker, world, "box_1 open", "Apple on plate_1")
    assert reply.success, reply.reason
    pursued = [e.message for e in events if e.kind == "goal_pursued"]
    assert pursued == ["Apple on plate_1", "box_1 open"]
    assert sequence(reply)[-1] == ("OpeningABox", "box_1", True)
    assert [o.holds for o in reply.goals] == [True, True]


def test_the_drawer_the_apple_came_out_of_is_closed_after_the_apple_is_on_the_plate(
    worker: PrologWorker,
) -> None:
    """Closing comes after the object condition, whatever the order given: the robot drives back
    to the drawer it opened and closes it; both conditions hold at the end."""
    world = SymbolicWorld(apple_in="drawer_1")
    reply, _ = run_goal(worker, world, "drawer_1 closed", "Apple on plate_1")
    assert reply.success, reply.reason
    assert world.apple_in == "plate_1" and "drawer_1" not in world.opened
    assert sequence(reply)[-2:] == [
        ("NavigatingTo", "drawer_1", True),
        ("ClosingADrawer", "drawer_1", True),
    ]
    assert [o.holds for o in reply.goals] == [True, True]


def test_a_condition_no_action_brings_about_fails_the_run_and_says_so(
    worker: PrologWorker,
) -> None:
    """A chest the knowledge base was told of as a plain open Container: no closing action has
    an operator for it, so the run says which condition fails and why; the other holds."""
    world = SymbolicWorld(apple_in="table_1", robot_xy=(0.6, 0.0))
    triples = [
        {"s": "ap:chest_1", "p": "rdf:type", "o": "ap:Container"},
        {"s": "ap:chest_1", "p": "ap:containerState", "o": "ap:OpenState"},
    ]

    class ToldKnowledge(GoalKnowledge):
        def sense(self) -> None:
            super().sense()
            self.worker.call("tell", {"triples": triples})

    reply, _ = run_scene(
        worker,
        world,
        knowledge_type=ToldKnowledge,
        goals=["Apple on plate_1", "chest_1 closed"],
    )
    assert reply.success is False
    apple, chest = reply.goals
    assert apple.holds and not chest.holds
    assert "no action the robot knows makes it hold (not closed: chest_1)" in chest.reason
    assert "`chest_1 closed`" in reply.reason


@pytest.mark.parametrize(
    ("goals", "request_args", "match"),
    [
        (["apple_1 beside plate_1"], {}, "does not parse"),
        (["Apple on plate_9"], {}, "plate_9"),
        (["Apple on plate_1"], {"task": "TakeAnAppleToPlate"}, "either goals or a task"),
    ],
)
def test_a_goal_that_cannot_be_meant_is_refused_before_anything_moves(
    worker: PrologWorker, goals: list[str], request_args: dict[str, Any], match: str
) -> None:
    world = SymbolicWorld(apple_in="table_1", robot_xy=(0.6, 0.0))
    with pytest.raises(PlanningError, match=match):
        run_goal(worker, world, *goals, **request_args)
    assert world.calls == []


def test_a_task_class_given_as_a_goal_in_a_user_ontology_runs_as_that_goal(
    worker: PrologWorker, tmp_path: Any
) -> None:
    """A SetTheTable-like task is data: a user's ontology names the state it leaves the world
    in, and `--task` runs it."""
    ttl = tmp_path / "serve.ttl"
    ttl.write_text(
        "@prefix ap: <http://artprof.org/ontology#> .\n"
        "@prefix owl: <http://www.w3.org/2002/07/owl#> .\n"
        "@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .\n"
        "ap:ServeTheApplesAndOpenTheBox a owl:Class ; rdfs:subClassOf ap:GoalTask ;\n"
        '    ap:goalCondition "every Apple on plate_1" , "box_1 open" .\n'
    )
    worker.call("load_ontology", {"path": str(ttl)})
    world = SymbolicWorld(apple_in="table_1", robot_xy=(0.6, 0.0))
    worker.call("map", SCENE_MAP)
    knowledge = GoalKnowledge(worker, world)
    knowledge.sense()
    planner = DynamicPlanner(knowledge, SymbolicRobot(world))
    reply = planner.run(RunRequest(task="ServeTheApplesAndOpenTheBox"))
    assert reply.success, reply.reason
    assert world.apple_in == "plate_1" and "box_1" in world.opened
    assert sorted(o.condition for o in reply.goals) == ["box_1 open", "every Apple on plate_1"]
