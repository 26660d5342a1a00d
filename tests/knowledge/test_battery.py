"""The battery as knowledge: its charge from the state, what actions cost from the map, and
charging planned as Algorithm 1's pre-action when an action would leave too little to get back."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from tests.helpers.kb import KB
from tests.helpers.kb_world import SCENE_MAP, batch, detection, state

CHARGER = {"id": "dock_1", "class": "Place", "position_m": [0.0, -2.0, 0.0], "charger": True}
BATTERY = {"use_pct_per_m": 4.0, "use_pct_per_action": {"pick_up": 2.0, "detect": 0.5}}


def battery_map(**battery: Any) -> dict[str, Any]:
    m = copy.deepcopy(SCENE_MAP)
    m["entities"].append(CHARGER)
    m["battery"] = {**BATTERY, **battery}
    return m


@pytest.fixture()
def world(kb: KB) -> KB:
    kb("map", battery_map())
    return kb


def battery_status(kb: KB, action: str) -> dict[str, Any]:
    reply = kb("preconditions", {"action": action})
    (status,) = [c for c in reply["conditions"] if c["condition"] == "BatterySuffices"]
    return status


def pick_of_apple_on_table(kb: KB, pct: float) -> str:
    kb("state", {**state(x=0.4, y=0.0), "battery_pct": pct})
    kb("ingest", batch(detection("Apple", (1.0, 0.1, 0.45))))
    pick, _ = kb("task", {"task": "TakeAnAppleToPlate"})["actions"]
    return str(pick["id"])


def test_an_action_that_leaves_enough_to_reach_the_charger_may_run(world: KB) -> None:
    # at (0.4, 0): the pick costs 2 % + 2 readings x 0.5 %; the dock is 2.04 m away:
    # 4 %/m x 1.5 (detour) x 2.04 m = 12.2 %; with the 10 % reserve 25.2 % is needed
    pick = pick_of_apple_on_table(world, 26.0)
    assert battery_status(world, pick)["holds"] is True
    world("state", {**state(x=0.4, y=0.0), "battery_pct": 24.0})
    status = battery_status(world, pick)
    assert status["holds"] is False
    assert "the battery (24.0 %) would not last" in status["reason"]
    assert "to the charger dock_1" in status["reason"]


def test_charging_is_the_alternative_a_drive_to_the_charger_first(world: KB) -> None:
    pick = pick_of_apple_on_table(world, 20.0)
    alts = world("alternatives", {"action": pick})
    (first, *_) = alts["sequences"]
    assert [(a["class"], a["to_location"]) for a in first] == [
        ("NavigatingTo", "dock_1"),
        ("ChargingTheBattery", "dock_1"),
    ]
    assert first[-1]["service_name"] == "executor/action/charge"
    # a drive that ends at the charger needs only its own use, no reserve, no way back
    drive = first[0]["id"]
    assert battery_status(world, drive)["holds"] is True
    world("state", {**state(x=0.4, y=0.0), "battery_pct": 12.0})
    assert battery_status(world, drive)["holds"] is False
    # charging is done once the battery is full
    charge = first[1]["id"]
    world("state", {**state(x=0.0, y=-1.6), "battery_pct": 100.0})
    assert world("preconditions", {"action": charge})["achieved"] is True


def test_without_a_charge_in_the_state_or_a_battery_model_nothing_is_judged(kb: KB) -> None:
    kb("map", SCENE_MAP)
    pick = pick_of_apple_on_table(kb, 1.0)  # a charge, but no model: it holds
    assert battery_status(kb, pick)["holds"] is True
    kb("map", battery_map())
    kb("state", state(x=0.4, y=0.0))  # a model, but no charge in the state
    kb("ingest", batch(detection("Apple", (1.0, 0.1, 0.45))))
    pick, _ = kb("task", {"task": "TakeAnAppleToPlate"})["actions"]
    assert battery_status(kb, pick["id"])["holds"] is True


def test_the_way_back_to_the_charger_is_measured_through_the_door_between_the_rooms(
    kb: KB,
) -> None:
    # the table is in the east room, the dock in the west one; the one door is at (3, -1)
    m = battery_map()
    for e in m["entities"]:
        e["room"] = "west" if e["id"] == "dock_1" else "east"
    m["entities"] += [
        {"id": "east", "class": "Room", "position_m": [1.0, 0.0, 0.0]},
        {"id": "west", "class": "Room", "position_m": [0.0, -2.0, 0.0]},
        {"id": "door_1", "class": "Door", "position_m": [3.0, -1.0, 0.0], "state": "open",
         "connects": ["east", "west"]},
    ]  # fmt: skip
    kb("map", m)
    pick = pick_of_apple_on_table(kb, 40.0)
    kb("state", {**state(x=0.4, y=0.0), "room": "east", "battery_pct": 40.0})
    # from (0.4, 0) through the door to (0, -2): 2.79 m + 3.16 m = 5.95 m, x 1.5 x 4 %/m =
    # 35.7 %; the straight line (2.04 m) would have said 12.2 %, and 40 % enough
    status = battery_status(kb, pick)
    assert status["holds"] is False
    assert "35.7 % from there to the charger dock_1" in status["reason"]
    kb("state", {**state(x=0.4, y=0.0), "room": "east", "battery_pct": 50.0})
    assert battery_status(kb, pick)["holds"] is True
    # within one room the way is the straight line
    kb("state", {**state(x=0.4, y=0.0), "room": "west", "battery_pct": 26.0})
    assert battery_status(kb, pick)["holds"] is True


def robot_status(kb: KB) -> str:
    (solution,) = kb("ask", {"goal": "rdf(_, ap:robotStatus, S), iri_name(S, N)"})["solutions"]
    return str(solution["N"])


def test_the_robot_status_is_knowledge_working_charging_shut_down_or_idle(world: KB) -> None:
    world("state", {**state(), "battery_pct": 80.0})
    assert robot_status(world) == "IdleStatus"
    world("state", {**state(), "busy": True, "current_action": "navigate_to", "battery_pct": 70.0})
    assert robot_status(world) == "WorkingStatus"
    world("state", {**state(), "busy": True, "current_action": "charge", "battery_pct": 75.0})
    assert robot_status(world) == "ChargingStatus"
    world("state", {**state(), "battery_pct": 0.0})
    assert robot_status(world) == "ShutdownStatus"
    kinds = world("ask", {"goal": "rdf(S, rdf:type, ap:'Status'), iri_name(S, N)"})["solutions"]
    assert sorted(k["N"] for k in kinds) == [
        "ChargingStatus", "IdleStatus", "ShutdownStatus", "WorkingStatus",
    ]  # fmt: skip
