"""A plate someone carried off (issue 27, part 2): the map's plate, missed where the map puts it,
is searched for and believed where a detection of its class shows one."""

from __future__ import annotations

from typing import Any

import pytest

from tests.helpers.kb import KB
from tests.helpers.kb_world import SCENE_MAP, batch, camera, detection, seen, state
from tests.knowledge.test_rules import conditions, ids, seq_names

PLATE_SIZE = (0.22, 0.22, 0.02)


@pytest.fixture()
def world(kb: KB) -> KB:
    kb("map", SCENE_MAP)
    kb("state", state())
    return kb


def _camera_at_table_2(x: float = -1.0) -> dict[str, Any]:
    """A camera at (x, 2, 0.8) looking along -x: plate_1 (-2, 2, 0.41) projects inside it."""
    return camera([0, 0, -1, x, 1, 0, 0, 2.0, 0, -1, 0, 0.8, 0, 0, 0, 1])


def _holding_the_apple(world: KB) -> str:
    """An apple picked up; the id of the put-down that is to take it to the plate."""
    seen(world, batch(detection("Apple", (0.5, 0.0, 0.45))))
    pick, put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    world("outcome", {"action": pick["id"], "success": True})
    world("state", state(x=-2.6, y=2.0, holding=True))
    return str(put["id"])


def _plate(world: KB) -> dict[str, Any]:
    (plate,) = world("instances", {"class": "Plate", "include_hidden": True})["instances"]
    return dict(plate)


def test_a_plate_missed_where_the_map_puts_it_is_searched_for_then_believed_where_seen(
    world: KB,
) -> None:
    put = _holding_the_apple(world)
    assert conditions(world, put)["TargetWithinReach"] == (True, "plate_1")
    # a frame from 1.1 m shows table_2 without its plate: at close range one frame tells
    world("ingest", batch(stamp=3.5, **_camera_at_table_2()))
    assert _plate(world)["visible"] is False
    reply = world("preconditions", {"action": put})
    reach = next(c for c in reply["conditions"] if c["condition"] == "TargetWithinReach")
    assert not reach["holds"]
    assert "plate_1 was not where it was believed (missed there at 3.5 s)" in reach["reason"]
    # the way to reach it again is a search for a plate: a look at a table it may be on now
    alts = world("alternatives", {"action": put})["sequences"]
    assert seq_names(alts[0]) == [("LookingAt", "table_1")]
    # seen on table_1: the map's plate is there now, addressed by where it was seen
    seen(world, batch(detection("Plate", (1.1, 0.1, 0.41), PLATE_SIZE), stamp=5.0))
    plate = _plate(world)
    assert (plate["id"], plate["visible"]) == ("plate_1", True)
    assert plate["position_m"] == pytest.approx([1.1, 0.1, 0.41])
    assert conditions(world, put)["TargetWithinReach"] == (False, "plate_1")
    (nav,) = world("alternatives", {"action": put})["sequences"]
    assert seq_names(nav) == [("NavigatingTo", "plate_1")]
    target = world("resolve", {"action": nav[0]["id"]})["roles"]["toLocation"]
    assert (target["entity"], target["source"]) == ("plate_1", "perception")
    assert target["position_m"] == pytest.approx([1.1, 0.1, 0.41])


def test_a_plate_seen_elsewhere_before_its_map_place_was_looked_at_becomes_the_maps_plate(
    world: KB,
) -> None:
    put = _holding_the_apple(world)
    seen(world, batch(detection("Plate", (1.1, 0.1, 0.41), PLATE_SIZE), stamp=3.0))
    assert ids(world("instances", {"class": "Plate"})) == ["plate_1", "plate_2"]
    for stamp in (4.0, 4.5):  # then the map's place of it shows none
        world("ingest", batch(stamp=stamp, **_camera_at_table_2()))
    plate = _plate(world)
    assert (plate["id"], plate["visible"]) == ("plate_1", True)
    assert plate["position_m"] == pytest.approx([1.1, 0.1, 0.41])
    assert conditions(world, put)["TargetWithinReach"] == (False, "plate_1")
    (nav,) = world("alternatives", {"action": put})["sequences"]
    target = world("resolve", {"action": nav[0]["id"]})["roles"]["toLocation"]
    assert (target["entity"], target["source"]) == ("plate_1", "perception")


def test_from_afar_two_frames_must_miss_the_plate(world: KB) -> None:
    world("ingest", batch(stamp=3.0, **_camera_at_table_2(x=1.0)))  # 3 m away
    assert _plate(world)["visible"] is True
    world("ingest", batch(stamp=3.5, **_camera_at_table_2(x=1.0)))
    assert _plate(world)["visible"] is False


def test_a_plate_seen_again_where_the_map_puts_it_stays_the_maps(world: KB) -> None:
    """One frame that missed it (an arm in the way) and then frames that show it: nothing
    moved, and the plate keeps its map id and pose."""
    put = _holding_the_apple(world)
    for stamp in (3.0, 3.5):
        world("ingest", batch(stamp=stamp, **_camera_at_table_2()))
    seen(world, batch(detection("Plate", (-2.02, 2.01, 0.41), PLATE_SIZE), stamp=4.0))
    plate = _plate(world)
    assert (plate["visible"], plate["position_m"]) == (True, [-2.0, 2.0, 0.41])
    assert conditions(world, put)["TargetWithinReach"] == (True, "plate_1")
    target = world("resolve", {"action": put})["roles"]["toLocation"]
    assert target["source"] == "map"


def test_furniture_nobody_carries_is_never_missed(world: KB) -> None:
    """A table the frames do not show where the map puts it (a detector that does not know
    tables) stays where the map puts it."""
    for stamp in (3.0, 3.5, 4.0):
        world("ingest", batch(stamp=stamp, **_camera_at_table_2()))
    tables = world("instances", {"class": "Table", "include_hidden": True})["instances"]
    assert all(t["visible"] for t in tables)


def test_a_plate_seen_in_one_frame_only_does_not_move_the_maps_plate(world: KB) -> None:
    """A one-frame phantom (a banana taken for a plate) never carries the map's plate off: it
    becomes the plate seen elsewhere only once a second frame confirms it."""
    put = _holding_the_apple(world)
    world("ingest", batch(stamp=3.5, **_camera_at_table_2()))  # table_2 shows no plate
    world("ingest", batch(detection("Plate", (1.1, 0.1, 0.41), PLATE_SIZE), stamp=4.0))
    plate_1 = next(
        p
        for p in world("instances", {"class": "Plate", "include_hidden": True})["instances"]
        if p["id"] == "plate_1"
    )
    assert (plate_1["visible"], plate_1["position_m"]) == (False, [-2.0, 2.0, 0.41])
    assert not conditions(world, put)["TargetWithinReach"][0]
    world("ingest", batch(detection("Plate", (1.1, 0.1, 0.41), PLATE_SIZE), stamp=4.5))
    plate = _plate(world)
    assert (plate["id"], plate["visible"]) == ("plate_1", True)
    assert plate["position_m"] == pytest.approx([1.1, 0.1, 0.41])


def test_the_plate_seen_elsewhere_follows_its_new_detections_not_those_from_before(
    world: KB,
) -> None:
    """The map's plate was seen on table_2 before it was carried off: once it is found
    elsewhere, only the detections since say where it is (a median over the old ones as well
    would pull it back to table_2)."""
    put = _holding_the_apple(world)
    for stamp in (2.2, 2.4, 2.6):  # seen where the map puts it
        world("ingest", batch(detection("Plate", (-2.0, 2.0, 0.41), PLATE_SIZE), stamp=stamp))
    world("ingest", batch(stamp=3.5, **_camera_at_table_2()))  # then gone from there
    seen(world, batch(detection("Plate", (1.1, 0.1, 0.41), PLATE_SIZE), stamp=4.0))
    for stamp in (5.0, 5.5, 6.0):
        world("ingest", batch(detection("Plate", (1.12, 0.1, 0.41), PLATE_SIZE), stamp=stamp))
    plate = _plate(world)
    assert plate["id"] == "plate_1"
    assert plate["position_m"][:2] == pytest.approx([1.12, 0.1], abs=0.02)
    assert conditions(world, put)["TargetWithinReach"] == (False, "plate_1")


def test_a_cabinet_seen_where_the_map_has_none_makes_no_phantom_that_swallows_the_plate(
    world: KB,
) -> None:
    """Furniture never moves off the map: a detection of a cabinet 1.5 m from the map's one (a
    table taken for a cabinet from an odd angle) is a misdetection. Were it an instance, the
    plate later seen on that table would lie inside it and count as the cabinet mislabelled."""
    put = _holding_the_apple(world)
    seen(world, batch(detection("Cabinet", (1.0, 0.0, 0.3), (0.8, 0.6, 0.6)), stamp=2.5))
    assert ids(world("instances", {"class": "Cabinet"})) == ["cabinet_1"]
    seen(world, batch(detection("Box", (1.1, 0.1, 0.3), (0.3, 0.3, 0.3)), stamp=2.7))
    assert ids(world("instances", {"class": "Box"})) == ["box_1"]
    world("ingest", batch(stamp=3.5, **_camera_at_table_2()))  # the plate gone from table_2
    seen(world, batch(detection("Plate", (1.05, 0.05, 0.41), PLATE_SIZE), stamp=4.0))
    plate = _plate(world)
    assert (plate["id"], plate["visible"]) == ("plate_1", True)
    assert plate["position_m"][:2] == pytest.approx([1.05, 0.05])
    assert conditions(world, put)["TargetWithinReach"] == (False, "plate_1")


def test_a_frame_that_shows_the_plates_centre_but_hides_its_rim_does_not_miss_it(
    world: KB,
) -> None:
    """The robot's arm, lifting something, passed in front of the plate: the frame shows the
    plate's centre (the image's middle column here) and hides the rest of it behind the arm
    (occluded_px, the self-filter's boxes): that is no frame that looked at the plate and did not
    show it. A frame that shows all of it and no plate misses it."""
    put = _holding_the_apple(world)
    arm = {"occluded_px": [[163.0, 0.0, 320.0, 240.0]]}  # everything right of the centre column
    world("ingest", batch(stamp=3.5, **_camera_at_table_2(), **arm))
    assert _plate(world)["visible"] is True
    assert conditions(world, put)["TargetWithinReach"] == (True, "plate_1")
    world("ingest", batch(stamp=3.6, **_camera_at_table_2()))
    assert _plate(world)["visible"] is False
