"""The goals benchmark's cases: a world (a PyRoboSim world changed from a shipped one, or a
MuJoCo scene) and a goal; `EVENT_CASES` add what someone does meanwhile (docs/events.md)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

ROSCON = "roscon_2024_workshop_world.yaml"
BATTERY = (("navigate", 1.5), ("pick", 2.0), ("place", 2.0), ("open", 2.0), ("close", 2.0))


@dataclass(frozen=True)
class Case:
    name: str
    goals: tuple[str, ...]
    world: str = ""
    """A PyRoboSim world PyRoboSim ships, changed by `changes` (services/pyrobosim/variants.py)."""
    changes: dict[str, Any] = field(default_factory=dict)
    scene_file: str = ""
    """A MuJoCo scene file, relative to the repository."""
    events: tuple[dict[str, Any], ...] = ()
    """What someone does meanwhile (`[[events]]` tables, docs/events.md); the oracle plans in the
    world without them."""


CASES = [
    Case(
        "every apple into the closed can, the can closed; a door shut; pick/place/open/close 0.8",
        ("every Apple in trash_top", "trash_top closed"),
        world="test_world.yaml",
        changes={
            "close": ("kitchen-bedroom",),
            "success": (("pick", 0.8), ("place", 0.8), ("open", 0.8), ("close", 0.8)),
        },
    ),
    Case(
        "bread and butter to the table, fridge and pantry left closed; battery at 60 %",
        (
            "Bread on table_tabletop",
            "Butter on table_tabletop",
            "fridge_storage closed",
            "pantry_storage closed",
        ),
        world=ROSCON,
        changes={
            "shut": ("fridge", "pantry"),
            "battery": BATTERY,
            "battery_pct": 60.0,
            "success": (("pick", 0.8), ("place", 0.8)),
        },
    ),
    Case(
        "all the waste to the closed dumpster behind a shut door, dumpster closed; battery 50 %",
        ("every Waste in dumpster_disposal", "dumpster_disposal closed"),
        world=ROSCON,
        changes={
            "shut": ("dumpster",),
            "close": ("dining-trash",),
            "battery": BATTERY,
            "battery_pct": 50.0,
        },
    ),
    Case(
        "MuJoCo: the apple (closed box) and the orange on the plate, the box closed",
        ("Apple on Plate", "Orange on Plate", "box_1 closed"),
        scene_file="bench/goals/scenes/apple_orange_box.toml",
    ),
    Case(
        "MuJoCo: the apple from the drawer (scene 4), the drawer closed at the end",
        ("Apple on Plate", "drawer_1 closed"),
        scene_file="simulator/scenes/scene4.toml",
    ),
    Case(
        "MuJoCo: scene 4 on a battery at 45 % (6 %/m), a charger at table_1; the drawer closed",
        ("Apple on Plate", "drawer_1 closed"),
        scene_file="bench/goals/scenes/scene4_battery.toml",
    ),
]
QUICK = {0, 4}


EVENT_CASES = [
    Case(
        "the one banana carried from the kitchen table to the desk before the grasp",
        ("Banana on counter0_right",),
        world="test_world.yaml",
        changes={"remove": (("banana", "counter0"),)},
        events=({"before": "pick_up", "move": "banana0", "onto": "my_desk_desktop"},),
    ),
    Case(
        "bread and butter to the table; someone shuts the fridge before the second grasp",
        ("Bread on table_tabletop", "Butter on table_tabletop", "fridge_storage closed"),
        world=ROSCON,
        changes={"shut": ("fridge", "pantry")},
        events=({"before": "pick_up", "nth": 2, "close": "fridge_storage"},),
    ),
    Case(
        "all the waste to the dumpster; someone shuts it before the first put-down",
        ("every Waste in dumpster_disposal", "dumpster_disposal closed"),
        world=ROSCON,
        changes={"shut": ("dumpster",)},
        events=({"before": "put_down", "close": "dumpster_disposal"},),
    ),
    Case(
        "MuJoCo: scene 4, the apple carried from the drawer to table_1 before the grasp",
        ("Apple on Plate", "drawer_1 closed"),
        scene_file="simulator/scenes/scene4.toml",
        events=({"before": "pick_up", "move": "apple_1", "onto": "table_1"},),
    ),
    Case(
        "MuJoCo: the apple and the orange on the plate; someone shuts the box before the grasp",
        ("Apple on Plate", "Orange on Plate", "box_1 closed"),
        scene_file="bench/goals/scenes/apple_orange_box.toml",
        events=({"before": "pick_up", "close": "box_1"},),
    ),
]
