"""The search for what nobody has seen (issue 27, part 5): where a look goes, in what order."""

from __future__ import annotations

from typing import Any

import pytest

from tests.helpers.kb import KB
from tests.helpers.kb_world import SCENE_MAP, batch, detection, state
from tests.knowledge.test_rules import _camera_looking_down


@pytest.fixture()
def world(kb: KB) -> KB:
    kb("map", SCENE_MAP)
    kb("state", state())
    return kb


def _look_at(world: KB, place: str) -> dict[str, Any]:
    """The resolved toLocation of the search's look at `place`."""
    task = world("task", {"task": "TakeAnAppleToPlate"})
    alts = world("alternatives", {"action": task["actions"][0]["id"]})
    for seq in alts["sequences"]:
        if [(a["class"], a["to_location"]) for a in seq] == [("LookingAt", place)]:
            binding: dict[str, Any] = world("resolve", {"action": seq[0]["id"]})["roles"]
            return binding["toLocation"]
    raise AssertionError(f"no look at {place} among {alts['sequences']}")


def test_a_look_at_a_table_seen_in_part_goes_to_see_the_rest(world: KB) -> None:
    # table_1: top 0.8 x 0.6 m around (1.0, 0.0), cells of 3 x 2. From x = 0.6 the frame covers
    # the near two thirds: the next look is to see the far third, centred at x 1.25
    assert _look_at(world, "table_1")["view_xy_m"] == [1.0, 0.0]  # nothing seen yet: the whole
    world("ingest", batch(**_camera_looking_down(0.6, 0.0, 1.6)))
    view = _look_at(world, "table_1")["view_xy_m"]
    assert view == pytest.approx([1.0 + 0.37 * 2 / 3, 0.0], abs=1e-6)
    world("ingest", batch(stamp=3.0, **_camera_looking_down(1.4, 0.0, 1.6)))
    tasks = world("task", {"task": "TakeAnAppleToPlate"})
    alts = world("alternatives", {"action": tasks["actions"][0]["id"]})
    looks = [a["to_location"] for seq in alts["sequences"] for a in seq]
    assert "table_1" not in looks  # covered whole: no look at it is left


def _mask(world: KB, place: str) -> int | None:
    sols = world("ask", {"goal": f"rdf(ap:{place}, ap:coveredCellsMask, L), literal_value(L, M)"})
    return int(sols["solutions"][0]["M"]) if sols["solutions"] else None


def test_once_something_vanished_a_surface_is_covered_again_from_nothing(world: KB) -> None:
    near, far = _camera_looking_down(0.6, 0.0, 1.6), _camera_looking_down(1.4, 0.0, 1.6)
    world("ingest", batch(detection("Apple", (0.8, 0.0, 0.61)), **near))
    world("ingest", batch(detection("Apple", (0.8, 0.0, 0.61)), stamp=2.5, **near))
    world("ingest", batch(stamp=3.0, **far))
    assert _mask(world, "table_1") == 0b111111  # every cell, over the two views
    # the apple is not where it lay: missed twice in view, so it vanished; what was covered
    # before it vanished no longer counts, and the frame that missed it covers anew
    world("ingest", batch(stamp=4.0, **near))
    world("ingest", batch(stamp=5.0, **near))
    assert _mask(world, "table_1") == 0b001111  # the near two thirds only


def test_a_search_that_found_nothing_starts_over_once(world: KB) -> None:
    """Every place covered and no apple ever seen: in a world others change, it may have been
    put where the robot looked before, so the search starts over once; then it ends."""
    pick = world("task", {"task": "TakeAnAppleToPlate"})["actions"][0]
    everywhere = ["box_1", "drawer_1", "table_1", "table_2", "plate_1"]
    world("state", state(box_1=1.0, drawer_1=1.0))
    world("ingest", batch(observed_places=everywhere, stamp=3.0))
    world("ingest", batch(observed_places=["box_1"], stamp=4.0))  # where the robot stands now
    again = world("alternatives", {"action": pick["id"]})["sequences"]
    looked = {a["to_location"] or a["object_acted_on"] for seq in again for a in seq}
    assert looked >= {"table_1", "table_2", "drawer_1"} and "box_1" not in looked
    world("state", {**state(box_1=1.0, drawer_1=1.0), "stamp_s": 5.0})
    world("ingest", batch(observed_places=everywhere, stamp=6.0))
    assert world("alternatives", {"action": pick["id"]})["sequences"] == []


def _observed_at(world: KB, place: str) -> float:
    goal = f"number_of(ap:'{place}', ap:observedAtS, S)"
    (row,) = world("ask", {"goal": goal})["solutions"]
    return float(row["S"])


def test_a_frame_from_the_way_ingested_late_leaves_the_newer_reading_of_a_place(
    world: KB,
) -> None:
    """The frames a drive left come in after the newest frame: an older reading of a place
    does not make it look covered earlier than it was (the search counts readings since)."""
    world("ingest", batch(stamp=5.0, **_camera_looking_down(1.0, 0.0, 1.6)))
    assert _observed_at(world, "table_1") == 5.0
    world("ingest", batch(stamp=3.0, **_camera_looking_down(1.0, 0.0, 1.6)))
    assert _observed_at(world, "table_1") == 5.0
    world("ingest", batch(stamp=6.0, **_camera_looking_down(1.0, 0.0, 1.6)))
    assert _observed_at(world, "table_1") == 6.0


def test_a_drawer_a_pull_left_partly_out_is_reached_from_as_far_back_as_it_is_out(kb: KB) -> None:
    """The executor works a drawer that is out but not open from that much farther back (its
    handle came nearer): the reach to it counts what it is out (its sensed fraction times its
    slide, 0.3 m here), so the drive it made is not asked for again."""
    entities = [
        {**e, "open_offset_m": [-0.3, 0.0, 0.0]} if e["id"] == "drawer_1" else e
        for e in SCENE_MAP["entities"]
    ]
    kb("map", {**SCENE_MAP, "entities": entities})

    def drawer_steps() -> list[tuple[str, str]]:
        task = kb("task", {"task": "TakeAnAppleToPlate"})
        alts = kb("alternatives", {"action": task["actions"][0]["id"]})["sequences"]
        steps = [[(a["class"], a["object_acted_on"] or a["to_location"]) for a in s] for s in alts]
        return next(s for s in steps if s[-1] == ("OpeningADrawer", "drawer_1"))

    kb("state", {**state(x=1.0, y=-2.0), "base_yaw_rad": 0.0})  # 1.2 m from drawer_1's centre
    assert drawer_steps() == [("NavigatingTo", "drawer_1"), ("OpeningADrawer", "drawer_1")]
    kb("state", {**state(x=1.0, y=-2.0, drawer_1=0.6), "stamp_s": 2.0})  # 0.18 m out, not open
    assert drawer_steps() == [("OpeningADrawer", "drawer_1")]
