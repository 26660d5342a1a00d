"""An instance is acted on only once it is confirmed (issue 27, part 2): seen in two frames, or by
a place-level sensor. A one-frame phantom is never the target."""

from __future__ import annotations

from typing import Any

import pytest

from tests.helpers.kb import KB
from tests.helpers.kb_world import SCENE_MAP, batch, detection, seen, state


@pytest.fixture()
def world(kb: KB) -> KB:
    kb("map", SCENE_MAP)
    kb("state", state())
    return kb


def _pick(world: KB) -> dict[str, Any]:
    pick: dict[str, Any] = world("task", {"task": "TakeAnAppleToPlate"})["actions"][0]
    return pick


def _perceived(world: KB, action: str) -> dict[str, Any]:
    conds = world("preconditions", {"action": action})["conditions"]
    out: dict[str, Any] = next(c for c in conds if c["condition"] == "ObjectPerceived")
    return out


def test_an_apple_seen_in_one_frame_is_not_acted_on_until_a_second_frame_shows_it(
    world: KB,
) -> None:
    world("ingest", batch(detection("Apple", (1.0, 0.0, 0.45))))
    pick = _pick(world)
    perceived = _perceived(world, pick["id"])
    assert not perceived["holds"] and perceived["subject"] is None
    assert "apple_1 was seen in one frame only" in perceived["reason"]
    # the first way to make it hold: go where it was seen, and look again from there
    first = world("alternatives", {"action": pick["id"]})["sequences"][0]
    assert [(a["class"], a["to_location"]) for a in first] == [("NavigatingTo", "apple_1")]
    world("ingest", batch(detection("Apple", (1.01, 0.0, 0.45)), stamp=3.0))
    perceived = _perceived(world, pick["id"])
    assert perceived["holds"] and perceived["subject"] == "apple_1"


def test_a_place_level_sensor_confirms_in_one_reading(world: KB) -> None:
    world("ingest", batch(detection("Apple", (1.0, 0.0, 0.45)), observed_places=["table_1"]))
    perceived = _perceived(world, _pick(world)["id"])
    assert perceived["holds"] and perceived["subject"] == "apple_1"


def test_a_grasp_that_closed_on_nothing_makes_the_object_missed_there(world: KB) -> None:
    """The hand felt nothing where the apple was believed (someone took it meanwhile): the
    apple is believed there no more, so the pick's preconditions fail at once and the search
    starts again; a frame that shows it there again brings it back."""
    seen(world, batch(detection("Apple", (1.0, 0.0, 0.45))))
    pick = _pick(world)
    assert _perceived(world, pick["id"])["holds"]
    world("state", state(x=0.6))
    reply = world(
        "outcome",
        {"action": pick["id"], "success": False, "code": "nothing_grasped", "reason": "nothing"},
    )
    assert reply["failure_kind"] != "ChanceFailure"
    perceived = _perceived(world, pick["id"])
    assert not perceived["holds"] and "apple_1 is nowhere the robot looked" in perceived["reason"]
    seen(world, batch(detection("Apple", (1.0, 0.0, 0.45)), stamp=6.0))
    assert _perceived(world, pick["id"])["subject"] == "apple_1"
