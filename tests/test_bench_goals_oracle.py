"""The goals benchmark's oracle: the fewest actions that make a goal hold when all is known."""

from __future__ import annotations

import pytest

from bench.goals.oracle import Condition, Layout, expected_tries, holds, shortest_plan

ROOM = Layout(
    places={"table_1": "", "plate_1": "", "box_1": ""},
    objects={"apple_1": ("Apple", "box_1"), "orange_1": ("Orange", "table_1")},
    openable=frozenset({"box_1"}),
    open_at_start=frozenset(),
)


def test_both_fruit_on_the_plate_and_the_box_closed_takes_eleven_actions() -> None:
    goal = [
        Condition("on", "Apple", "plate_1"),
        Condition("on", "Orange", "plate_1"),
        Condition("closed", "box_1"),
    ]
    plan = shortest_plan(ROOM, goal)
    assert plan is not None and len(plan) == 10 + 1  # the box opened and closed again
    assert plan.index("open(box_1)") < plan.index("pick_up(apple_1)") < plan.index("close(box_1)")
    assert plan[-1] == "close(box_1)", "closing comes after the apple is out"
    # with the box left open, two shorter: no drive back to it, no closing
    assert len(shortest_plan(ROOM, goal[:2]) or []) == 9


def test_every_counts_each_object_of_the_class_and_a_door_opens_the_way() -> None:
    rooms = Layout(
        places={"desk": "office", "bin": "office", "dumpster": "yard"},
        objects={"w0": ("Waste", "desk"), "w1": ("Waste", "bin")},
        openable=frozenset({"hall"}),
        open_at_start=frozenset(),
        doors={"hall": ("office", "yard")},
        start_room="office",
    )
    goal = [Condition("on", "Waste", "dumpster", every=True)]
    plan = shortest_plan(rooms, goal)
    assert plan is not None and plan[:2] == ["navigate_to(hall)", "open(hall)"]
    assert plan.count("put_down(dumpster)") == 2
    assert not holds(rooms, goal, {"w0": "dumpster", "w1": "bin"}, frozenset({"hall"}))
    assert holds(rooms, goal, {"w0": "dumpster", "w1": "dumpster"}, frozenset())


def test_chance_makes_each_action_count_one_over_its_success_rate() -> None:
    plan = ["navigate_to(a)", "pick_up(x)", "put_down(a)"]
    assert expected_tries(plan, {"pick_up": 0.5, "put_down": 0.8}) == pytest.approx(1 + 2 + 1.25)
    assert shortest_plan(ROOM, [Condition("on", "Apple", "table_1")], max_actions=3) is None
