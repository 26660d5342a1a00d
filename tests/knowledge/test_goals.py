"""Goal conditions in the knowledge base: whether they hold, what is refused, the task for each."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from schemas.knowledge_planning import GoalError, parse_goal
from services.knowledge.prolog import KnowledgeError
from tests.helpers.kb import KB
from tests.helpers.kb_world import SCENE_MAP, batch, detection, seen, state


@pytest.fixture()
def world(kb: KB) -> KB:
    kb("map", SCENE_MAP)
    kb("state", state())
    return kb


def goal(kb: KB, *texts: str, achieve: int | None = None) -> dict[str, Any]:
    import msgspec

    conditions = [msgspec.to_builtins(parse_goal(t)) for t in texts]
    request: dict[str, Any] = {"conditions": conditions}
    if achieve is not None:
        request["achieve"] = achieve
    return kb("goal", request)


def holds(reply: dict[str, Any]) -> list[bool]:
    return [c["holds"] for c in reply["conditions"]]


def test_goal_text_parses_into_conditions_and_bad_text_says_how_to_write_it() -> None:
    c = parse_goal("every Apple in box_1")
    assert (c.relation, c.subject, c.place, c.every) == ("in", "Apple", "box_1", True)
    assert c.text() == "every Apple in box_1"
    assert parse_goal("drawer_1 closed").place is None
    for bad in ("", "apple_1", "apple_1 under plate_1", "every box_1", "apple_1 on"):
        with pytest.raises(GoalError, match="does not parse"):
            parse_goal(bad)


def test_an_apple_put_on_the_plate_holds_there_and_not_on_the_table(world: KB) -> None:
    seen(world, batch(detection("Apple", (1.0, 0.1, 0.45))))
    reply = goal(world, "apple_1 on plate_1", "Apple on table_1", "apple_1 on Table")
    assert holds(reply) == [False, True, True]
    assert reply["holds"] is False
    assert reply["conditions"][0]["pending"] == ["apple_1"]
    assert "apple_1 is not on plate_1 (it is on table_1)" in reply["conditions"][0]["reason"]
    pick, put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    world("outcome", {"action": pick["id"], "success": True})
    assert holds(goal(world, "apple_1 on table_1")) == [False]  # held: on nothing
    world("outcome", {"action": put["id"], "success": True})
    assert holds(goal(world, "apple_1 on plate_1", "Apple in Plate", "apple_1 on table_1")) == [
        True,
        True,
        False,
    ]


def test_every_apple_holds_only_once_none_is_elsewhere_and_nowhere_is_left_to_look(
    world: KB,
) -> None:
    seen(world, batch(detection("Apple", (1.0, 0.1, 0.45))))
    reply = goal(world, "every Apple on plate_1")["conditions"][0]
    assert (reply["holds"], reply["pending"]) == (False, ["apple_1"])
    assert reply["reason"] == "not on plate_1 yet: apple_1"
    pick, put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    world("outcome", {"action": pick["id"], "success": True})
    world("outcome", {"action": put["id"], "success": True})
    reply = goal(world, "every Apple on plate_1")["conditions"][0]
    # apples are kept in boxes and drawers: until those were searched, there may be more
    assert (reply["holds"], reply["pending"], reply["searched"]) == (False, [], False)
    assert "left to search for more: " in reply["reason"]
    assert "box_1" in reply["reason"]


def test_a_container_state_condition_reads_the_containers_state(world: KB) -> None:
    assert holds(goal(world, "box_1 closed", "drawer_1 open", "every Drawer closed")) == [
        True,
        False,
        True,
    ]
    world("state", state(drawer_1=1.0))
    reply = goal(world, "drawer_1 open", "Drawer closed")
    assert holds(reply) == [True, False]
    assert reply["conditions"][1]["reason"] == "not closed: drawer_1"


def test_a_condition_naming_something_unknown_or_impossible_is_refused(world: KB) -> None:
    with pytest.raises(KnowledgeError, match=r"unknown_name.*apple_9") as info:
        goal(world, "apple_9 on plate_1")
    assert "known object classes" in info.value.hint
    with pytest.raises(KnowledgeError, match="Spaceship"):
        goal(world, "Apple on Spaceship")
    with pytest.raises(KnowledgeError, match="table_1 is nothing that opens or closes") as info:
        goal(world, "table_1 closed")
    assert "box_1" in info.value.hint
    with pytest.raises(KnowledgeError, match="`every` takes a class"):
        goal(world, "every box_1 closed")
    with pytest.raises(KnowledgeError, match="cannot"):  # the youBot cannot lift a watermelon
        goal(world, "Watermelon on plate_1")


def test_the_task_for_an_on_condition_takes_the_object_to_the_place(world: KB) -> None:
    world("ingest", batch(detection("Apple", (1.0, 0.1, 0.45))))
    task = goal(world, "apple_1 on plate_1", achieve=0)["task"]
    assert task["task_class"] == "PuttingSomethingSomewhere"
    assert (task["object_acted_on"], task["to_location"]) == ("apple_1", "plate_1")
    assert [a["class"] for a in task["actions"]] == ["PickingUpAnObject", "PuttingDownAnObject"]
    # `every`: the nearest instance not there yet; none known: the class, which searches
    assert goal(world, "every Apple on plate_1", achieve=0)["task"]["object_acted_on"] == "apple_1"
    orange = goal(world, "every Orange on plate_1", achieve=0)["task"]
    assert orange["object_acted_on"] == "Orange"


def test_a_closed_destination_is_opened_before_the_pick_since_opening_needs_a_free_hand(
    world: KB,
) -> None:
    world("ingest", batch(detection("Apple", (1.0, 0.1, 0.45))))
    task = goal(world, "apple_1 in box_1", achieve=0)["task"]
    assert [(a["class"], a["object_acted_on"], a["to_location"]) for a in task["actions"]] == [
        ("OpeningABox", "box_1", None),
        ("PickingUpAnObject", "apple_1", None),
        ("PuttingDownAnObject", "apple_1", "box_1"),
    ]
    world("state", state(box_1=1.0))  # open already: nothing to do first
    task = goal(world, "apple_1 in box_1", achieve=0)["task"]
    assert [a["class"] for a in task["actions"]] == ["PickingUpAnObject", "PuttingDownAnObject"]


def test_the_task_for_an_open_condition_is_the_opening_action(world: KB) -> None:
    task = goal(world, "box_1 open", achieve=0)["task"]
    assert task["task_class"] == "AchievingAGoal"
    assert [(a["class"], a["object_acted_on"]) for a in task["actions"]] == [
        ("OpeningABox", "box_1")
    ]
    assert task["actions"][0]["service_name"] == "executor/action/open_box"


def test_no_task_comes_for_a_state_no_action_brings_about(world: KB) -> None:
    """A chest told to the knowledge base as a plain Container, open: no closing action has an
    operator for a Container that is neither a box, a drawer nor a storage place."""
    triples = [
        {"s": "ap:chest_1", "p": "rdf:type", "o": "ap:Container"},
        {"s": "ap:chest_1", "p": "ap:containerState", "o": "ap:OpenState"},
    ]
    world("tell", {"triples": triples})
    reply = goal(world, "chest_1 closed", achieve=0)
    assert holds(reply) == [False]
    assert reply["task"] is None
    with pytest.raises(KnowledgeError, match="0 to 0"):
        goal(world, "chest_1 closed", achieve=3)


def test_a_box_left_open_is_closed_by_the_closing_a_box_action(world: KB) -> None:
    world("state", state(box_1=1.0))
    reply = goal(world, "box_1 closed", achieve=0)
    assert holds(reply) == [False]
    (action,) = reply["task"]["actions"]
    assert action["class"] == "ClosingABox" and action["object_acted_on"] == "box_1"


def set_down_target(world: KB, *more: str) -> str:
    """Where the knowledge base would set the held apple down to free the hand for the box, with
    the goal `box_1 open` and `more` conditions."""
    opening = goal(world, "box_1 open", *more, achieve=0)["task"]["actions"][0]["id"]
    alts = world("alternatives", {"action": opening})
    puts = [a for seq in alts["sequences"] for a in seq if a["class"] == "PuttingDownAnObject"]
    return str(puts[0]["to_location"])


def test_a_set_down_keeps_off_a_place_found_full_and_a_goals_place(world: KB) -> None:
    seen(world, batch(detection("Apple", (1.0, 0.1, 0.45))))
    pick, put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    world("outcome", {"action": pick["id"], "success": True})
    world("state", state(x=-2.55, y=2.0, holding=True))  # by the plate on table_2
    assert set_down_target(world) == "plate_1"
    failed = {"action": put["id"], "success": False, "code": "not_placed", "reason": "no room"}
    world("outcome", failed)  # no free spot on the plate
    assert set_down_target(world) == "table_2"
    # a goal wants something else on table_2: the apple set down there would be in the way
    assert set_down_target(world, "Orange on table_2") not in {"plate_1", "table_2"}
    # but table_2 is where a goal wants the apple itself: it may go there
    assert set_down_target(world, "Apple on table_2") == "table_2"


def test_a_task_class_can_be_a_goal_in_owl(world: KB) -> None:
    task = world("task", {"task": "ServeTheFruit"})
    assert (task["task"], task["actions"], task["goals"]) == ("", [], ["every Fruit on Plate"])
    assert holds(goal(world, *task["goals"])) == [False]  # fruit is kept in boxes: search first
    with pytest.raises(KnowledgeError, match="takes no object or place"):
        world("task", {"task": "ServeTheFruit", "object": "Apple"})
    assert world("task", {"task": "TakeAnAppleToPlate"})["goals"] == []


def test_a_second_object_for_the_plate_is_set_down_beside_the_first(world: KB) -> None:
    """The apple already stands on the plate (a put-down put it there): the orange's put-down
    gets a free spot on the plate beside it (resolve's toLocation `spot_xy_m`), 2 cm clear of
    the apple, inside the plate's rim, on the robot's side; the first put-down gets none."""
    sized = copy.deepcopy(SCENE_MAP)
    plate = next(e for e in sized["entities"] if e["id"] == "plate_1")
    plate["size_m"] = [0.22, 0.22, 0.036]
    world("map", sized)
    world(
        "ingest",
        batch(detection("Apple", (1.0, 0.1, 0.45)), detection("Orange", (1.1, -0.1, 0.45))),
    )
    pick, put = world(
        "task", {"task": "PuttingSomethingSomewhere", "object": "apple_1", "place": "plate_1"}
    )["actions"]
    assert "spot_xy_m" not in world("resolve", {"action": put["id"]})["roles"]["toLocation"]
    world("outcome", {"action": pick["id"], "success": True})
    world("outcome", {"action": put["id"], "success": True})
    world("state", state(x=-2.55, y=2.0))  # by the plate on table_2
    world("ingest", batch(detection("Apple", (-2.0, 2.0, 0.45)), stamp=3.0))
    pick2, put2 = world(
        "task", {"task": "PuttingSomethingSomewhere", "object": "orange_1", "place": "plate_1"}
    )["actions"]
    world("outcome", {"action": pick2["id"], "success": True})
    spot = world("resolve", {"action": put2["id"]})["roles"]["toLocation"]["spot_xy_m"]
    apple = world("resolve", {"action": put["id"]})["roles"]["objectActedOn"]["position_m"]
    gap = ((spot[0] - apple[0]) ** 2 + (spot[1] - apple[1]) ** 2) ** 0.5
    assert gap - 0.04 - 0.04 >= 0.02
    assert ((spot[0] + 2.0) ** 2 + (spot[1] - 2.0) ** 2) ** 0.5 <= 0.11 - 0.01 + 1e-9
    assert spot[0] < apple[0], "on the robot's side of the apple"
