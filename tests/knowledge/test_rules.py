"""The knowledge rules without a network: instances, tracking, tasks, conditions, alternatives."""

from __future__ import annotations

import math
from typing import Any

import pytest

from services.knowledge.prolog import KnowledgeError
from tests.helpers.kb import KB
from tests.helpers.kb_world import SCENE_MAP, batch, camera, detection, seen, state


@pytest.fixture()
def world(kb: KB) -> KB:
    kb("map", SCENE_MAP)
    kb("state", state())
    return kb


def ids(reply: dict[str, Any]) -> list[str]:
    return sorted(i["id"] for i in reply["instances"])


def seq_names(seq: list[dict[str, Any]]) -> list[tuple[str, str]]:
    return [(a["class"], a["object_acted_on"] or a["to_location"]) for a in seq]


# ---------------------------------------------------------------------------- instances (Fig. 8)


def test_fruit_query_returns_apples_and_bananas_not_the_plate(world: KB) -> None:
    world(
        "ingest",
        batch(
            detection("Apple", (1.0, 0.0, 0.45)),
            detection("Banana", (1.0, 0.3, 0.45), (0.18, 0.04, 0.04)),
            detection("Plate", (1.0, -0.3, 0.41), (0.22, 0.22, 0.02)),
        ),
    )
    assert ids(world("instances", {"class": "Fruit"})) == ["apple_1", "banana_1"]
    assert ids(world("instances", {"class": "Apple"})) == ["apple_1"]
    assert ids(world("instances", {"class": "Box"})) == ["box_1"]
    apple = world("instances", {"class": "Apple"})["instances"][0]
    assert apple["source"] == "perception"
    assert apple["material"] == "FruitMaterial"
    assert apple["shape"] == "Sphere"
    assert apple["size_m"] == pytest.approx([0.08, 0.08, 0.08])
    assert apple["latest_detection"] == "apple_1_det_1"


def test_unknown_labels_are_counted_not_asserted(world: KB) -> None:
    summary = world("ingest", batch(detection("Spaceship", (1.0, 0.0, 0.5))))
    assert summary["unknown_labels"] == ["Spaceship"]
    assert summary["created"] == 0


def test_the_same_apple_stays_one_instance_with_timestamped_perceptions(world: KB) -> None:
    for k in range(12):
        world("ingest", batch(detection("Apple", (1.0 + 0.01 * k, 0.0, 0.45)), stamp=2.0 + k))
    apples = world("instances", {"class": "Apple"})["instances"]
    assert [a["id"] for a in apples] == ["apple_1"]
    assert apples[0]["latest_detection"] == "apple_1_det_2"  # slot of the 12th of ten
    latest = world(
        "ask", {"goal": "rdf(ap:apple_1_det_2, ap:detectionNumber, L), literal_value(L, N)"}
    )
    assert latest["solutions"][0]["N"] == 12
    assert apples[0]["stamp_s"] == 13.0
    # a resting object is where the median of its last five detections puts it (1.07..1.11)
    assert apples[0]["position_m"][0] == pytest.approx(1.09)
    kept = world(
        "ask", {"goal": "findall(P, rdf(P, ap:perceptionOf, ap:apple_1), Ps), length(Ps, N)"}
    )
    assert kept["solutions"][0]["N"] == 10


def test_two_apples_far_apart_are_two_instances(world: KB) -> None:
    world(
        "ingest", batch(detection("Apple", (1.0, 0.0, 0.45)), detection("Apple", (1.0, 0.5, 0.45)))
    )
    assert ids(world("instances", {"class": "Apple"})) == ["apple_1", "apple_2"]


def _camera_looking_down_x() -> dict[str, Any]:
    # camera at (0, 0, 1) looking along +x: camera z = world x, camera x = -world y, y = -world z
    return camera([0, 0, 1, 0, -1, 0, 0, 0, 0, -1, 0, 1, 0, 0, 0, 1])


def test_an_object_no_longer_seen_is_marked_not_deleted(world: KB) -> None:
    cam = _camera_looking_down_x()
    world("ingest", batch(detection("Apple", (1.5, 0.0, 0.9)), **cam))
    world("ingest", batch(stamp=3.0, **cam))
    assert ids(world("instances", {"class": "Apple"})) == ["apple_1"]  # one miss is tolerated
    world("ingest", batch(stamp=4.0, **cam))
    assert ids(world("instances", {"class": "Apple"})) == []
    hidden = world("instances", {"class": "Apple", "include_hidden": True})["instances"]
    assert [(h["id"], h["visible"]) for h in hidden] == [("apple_1", False)]
    # seen again nearby: the same instance comes back
    world("ingest", batch(detection("Apple", (1.6, 0.1, 0.9)), stamp=5.0, **cam))
    assert ids(world("instances", {"class": "Apple"})) == ["apple_1"]


def _camera_looking_down(x: float, y: float, z: float) -> dict[str, Any]:
    # camera x = world -y, camera y = world -x, camera z (forward) = world -z
    return camera([0, -1, 0, x, -1, 0, 0, y, 0, 0, -1, z, 0, 0, 0, 1])


def observed(world: KB, place: str) -> bool:
    goal = f"rdf(ap:{place}, ap:observedAtS, _)"
    return bool(world("ask", {"goal": goal})["solutions"])


def test_a_table_counts_as_observed_only_once_its_whole_top_was_in_view(world: KB) -> None:
    # table_1: top 0.8 x 0.6 m at z 0.6 around (1.0, 0.0). One metre above the top the frame
    # spans 1.2 m along x: from x = 0.6 it covers the top's near two thirds, centre included
    world("ingest", batch(**_camera_looking_down(0.6, 0.0, 1.6)))
    assert not observed(world, "table_1")
    alts = world(
        "alternatives",
        {"action": world("task", {"task": "TakeAnAppleToPlate"})["actions"][0]["id"]},
    )
    assert [("LookingAt", "table_1")] in [seq_names(s) for s in alts["sequences"]]
    # a second frame covers the far third: every cell was covered, so the table was observed
    world("ingest", batch(stamp=3.0, **_camera_looking_down(1.4, 0.0, 1.6)))
    assert observed(world, "table_1")
    assert not observed(world, "table_2")


def test_a_table_farther_than_the_cameras_detection_range_is_not_observed(world: KB) -> None:
    goal = "rdf(ap:youBotCamera, ap:detectionRangeM, L), literal_value(L, R)"
    range_m = world("ask", {"goal": goal})["solutions"][0]["R"]
    assert range_m == pytest.approx(1.5)  # the camera's detectionRangeM in the ontology
    # straight above table_1, the whole top in the frame, the corners 2.0 m away
    far = _camera_looking_down(1.0, 0.0, 2.6)
    far["intrinsics"] = [100.0, 100.0, 160.0, 120.0]
    world("ingest", batch(**far))
    assert not observed(world, "table_1")
    world("ingest", batch(stamp=3.0, **_camera_looking_down(1.0, 0.0, 1.6)))
    assert observed(world, "table_1")
    # an open box's inside: its centre in view counts, within the range only
    world("state", state(box_1=1.0))
    world("ingest", batch(stamp=4.0, **_camera_looking_down(2.5, 2.0, 2.1)))
    assert not observed(world, "box_1")  # 1.6 m above its centre
    world("ingest", batch(stamp=5.0, **_camera_looking_down(2.5, 2.0, 1.9)))
    assert observed(world, "box_1")


def test_an_open_drawer_is_observed_where_it_slid_to_not_where_it_was(kb: KB) -> None:
    # drawer_1 slides 0.3 m towards -x when open (its open_offset_m in the map)
    entities = [
        {**e, "state": "open", "open_offset_m": [-0.3, 0.0, 0.0]} if e["id"] == "drawer_1" else e
        for e in SCENE_MAP["entities"]
    ]
    kb("map", {**SCENE_MAP, "entities": entities})
    kb("state", state(drawer_1=1.0))
    # 0.4 m above the closed drawer the frame spans x 1.96-2.44: the slid-out inside at 1.9 is
    # not in it
    kb("ingest", batch(**_camera_looking_down(2.2, -2.0, 0.9)))
    assert not observed(kb, "drawer_1")
    kb("ingest", batch(stamp=3.0, **_camera_looking_down(1.9, -2.0, 0.9)))
    assert observed(kb, "drawer_1")


def test_an_object_outside_the_view_is_not_marked_unseen(world: KB) -> None:
    cam = _camera_looking_down_x()
    world("ingest", batch(detection("Apple", (-1.5, 0.0, 0.9)), **cam))  # behind the camera
    world("ingest", batch(stamp=3.0, **cam))
    world("ingest", batch(stamp=4.0, **cam))
    assert ids(world("instances", {"class": "Apple"})) == ["apple_1"]


def test_an_object_behind_the_robots_own_arm_is_not_marked_unseen(world: KB) -> None:
    """The apple at (1.5, 0, 0.9) projects to (160, 133) px; the self-filter's
    boxes cover it in the next frames: hidden by the arm, not missed. Uncovered, it is missed."""
    cam = _camera_looking_down_x()
    world("ingest", batch(detection("Apple", (1.5, 0.0, 0.9)), **cam))
    arm = {"occluded_px": [[144.0, 128.0, 176.0, 144.0]]}
    world("ingest", batch(stamp=3.0, **cam, **arm))
    world("ingest", batch(stamp=4.0, **cam, **arm))
    assert ids(world("instances", {"class": "Apple"})) == ["apple_1"]
    aside = {"occluded_px": [[0.0, 0.0, 32.0, 16.0]]}
    world("ingest", batch(stamp=5.0, **cam, **aside))
    world("ingest", batch(stamp=6.0, **cam, **aside))
    assert ids(world("instances", {"class": "Apple"})) == []


def test_an_apple_that_moved_in_view_is_re_anchored_not_duplicated(world: KB) -> None:
    cam = _camera_looking_down_x()
    world("ingest", batch(detection("Apple", (1.5, 0.0, 0.9)), **cam))
    # a slip: the apple rolled 0.4 m; the camera sees where it was and does not see it there
    world("ingest", batch(detection("Apple", (1.5, 0.4, 0.9)), stamp=3.0, **cam))
    apples = world("instances", {"class": "Apple", "include_hidden": True})["instances"]
    assert [(a["id"], a["visible"]) for a in apples] == [("apple_1", True)]
    assert apples[0]["position_m"][1] == pytest.approx(0.4)


def test_a_second_apple_in_view_is_not_taken_for_the_first(world: KB) -> None:
    cam = _camera_looking_down_x()
    world("ingest", batch(detection("Apple", (1.5, 0.0, 0.9)), **cam))
    # both seen: the first where it was, another 0.4 m away
    world(
        "ingest",
        batch(
            detection("Apple", (1.5, 0.4, 0.9)),
            detection("Apple", (1.51, 0.0, 0.9)),
            stamp=3.0,
            **cam,
        ),
    )
    assert ids(world("instances", {"class": "Apple"})) == ["apple_1", "apple_2"]
    first = world("instances", {"class": "Apple"})["instances"][0]
    assert first["position_m"][0] == pytest.approx(1.505)  # the median of 1.5 and 1.51


def test_one_frame_that_puts_a_resting_apple_centimetres_off_does_not_move_it(world: KB) -> None:
    """A stereo camera's noisy frame (a cap fitted to the wrong sphere) is outvoted by the
    frames around it; an apple that really moved is followed a frame or two late."""
    for k in range(4):
        world("ingest", batch(detection("Apple", (1.0, 0.0, 0.45)), stamp=2.0 + k))
    world("ingest", batch(detection("Apple", (0.93, 0.01, 0.52)), stamp=6.0))
    apple = world("instances", {"class": "Apple"})["instances"][0]
    assert apple["position_m"] == pytest.approx([1.0, 0.0, 0.45])
    # pushed 15 cm along the table: followed once most of the last five frames show it there
    for k in range(3):
        world("ingest", batch(detection("Apple", (1.15, 0.0, 0.45)), stamp=7.0 + k))
    pushed = world("instances", {"class": "Apple"})["instances"]
    assert [a["id"] for a in pushed] == ["apple_1"]
    assert pushed[0]["position_m"] == pytest.approx([1.15, 0.0, 0.45])


def test_an_apple_out_of_view_is_not_re_anchored_to_one_in_view(world: KB) -> None:
    cam = _camera_looking_down_x()
    world("ingest", batch(detection("Apple", (0.6, 1.0, 0.9))))  # seen by another camera
    # this camera does not cover (0.6, 1.0); an apple 0.57 m from it in view is another one
    world("ingest", batch(detection("Apple", (1.0, 0.6, 0.9)), stamp=3.0, **cam))
    assert ids(world("instances", {"class": "Apple"})) == ["apple_1", "apple_2"]


def test_a_cup_taken_for_a_plate_in_one_frame_is_the_cup_seen_not_a_new_plate(world: KB) -> None:
    world("ingest", batch(detection("Cup", (1.0, 0.2, 0.45), (0.08, 0.08, 0.1))))
    summary = world(
        "ingest",
        batch(detection("Plate", (0.98, 0.21, 0.49), (0.12, 0.1, 0.03)), stamp=3.0),
    )
    assert (summary["created"], summary["updated"]) == (0, 1)
    assert ids(world("instances", {"class": "Plate"})) == ["plate_1"]
    cup = world("instances", {"class": "Cup"})["instances"][0]
    assert cup["position_m"] == pytest.approx([1.0, 0.2, 0.45])
    assert cup["visible"] is True


def test_an_apple_on_a_perceived_plate_is_an_apple_not_the_plate_mislabelled(world: KB) -> None:
    world("ingest", batch(detection("Plate", (1.0, -0.3, 0.41), (0.22, 0.22, 0.02))))
    summary = world("ingest", batch(detection("Apple", (1.0, -0.3, 0.46)), stamp=3.0))
    assert summary["created"] == 1
    assert ids(world("instances", {"class": "Apple"})) == ["apple_1"]


def holding_the_apple(world: KB) -> dict[str, Any]:
    """The apple seen on table_1 and picked up; the task's put-down action."""
    seen(world, batch(detection("Apple", (0.9, 0.0, 0.45))))
    pick, put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    world("state", state(x=0.6, y=0.0, holding=True))
    world("outcome", {"action": pick["id"], "success": True})
    return put


def held_objects(world: KB) -> list[str]:
    held = world("ask", {"goal": "rdf(R, ap:holdsObject, O)"})["solutions"]
    return [s["O"].rsplit("#", 1)[1] for s in held]


def stamped(stamp_s: float, **kwargs: Any) -> dict[str, Any]:
    return {**state(**kwargs), "stamp_s": stamp_s}


def test_a_state_sent_before_the_picks_end_does_not_release_the_apple(world: KB) -> None:
    """After a stalled link the pick's outcome can arrive before the states the executor sent
    while the fingers were closing ("empty"); those are older than the outcome and lose."""
    seen(world, batch(detection("Apple", (0.9, 0.0, 0.45))))
    pick, _put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    world("state", stamped(10.0, x=0.6))
    world("outcome", {"action": pick["id"], "success": True, "stamp_s": 12.0})
    assert held_objects(world) == ["apple_1"]
    world("state", stamped(11.0, x=0.6))  # sent at 11 s, before the grasp ended at 12 s
    world("state", stamped(11.9, x=0.6))
    assert held_objects(world) == ["apple_1"]
    world("state", stamped(12.0, x=0.6, holding=True))  # the end state
    world("state", stamped(13.0, x=0.7))  # then the fingers really are empty: let go
    assert held_objects(world) == []


def test_a_clock_that_goes_back_is_a_new_world_whose_states_count(world: KB) -> None:
    """After a reset the executor's clock starts again: its states are not older than the
    outcome of the world before."""
    world("ingest", batch(detection("Apple", (0.9, 0.0, 0.45))))
    pick, _put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    world("state", stamped(40.0, x=0.6, holding=True))
    world("outcome", {"action": pick["id"], "success": True, "stamp_s": 40.0})
    world("state", stamped(0.1))  # reset: the clock went back, the hand is empty
    assert held_objects(world) == []
    world("state", stamped(0.2, x=1.0))
    pose = world("ask", {"goal": "rdf(ap:robot_1, ap:positionXM, X)"})["solutions"]
    assert pose[0]["X"] == pytest.approx(1.0)


def test_an_apple_put_down_is_believed_on_the_plate_and_seen_there_as_itself(world: KB) -> None:
    put = holding_the_apple(world)
    world("state", state(x=-1.6, y=1.7, holding=False))
    world("outcome", {"action": put["id"], "success": True})
    apple = world("instances", {"class": "Apple"})["instances"][0]
    assert apple["position_m"][:2] == pytest.approx([-2.0, 2.0])  # the plate's centre
    # perception then sees it 8 cm off the plate's centre: the same apple, and where it was
    # seen, not the median with the detections on the table from before the pick
    world("ingest", batch(detection("Apple", (-1.92, 2.0, 0.46)), stamp=5.0))
    assert ids(world("instances", {"class": "Apple"})) == ["apple_1"]
    apple = world("instances", {"class": "Apple"})["instances"][0]
    assert apple["position_m"] == pytest.approx([-1.92, 2.0, 0.46])


def test_an_apple_let_go_of_and_seen_before_the_outcome_is_still_itself(world: KB) -> None:
    put = holding_the_apple(world)
    # the gripper opens over the plate; perception sees the apple there before the put-down's
    # outcome arrives: the released apple, not a new one
    world("state", state(x=-1.6, y=1.7, holding=False))
    world("ingest", batch(detection("Apple", (-1.92, 2.0, 0.46)), stamp=5.0))
    world("outcome", {"action": put["id"], "success": True})
    apples = world("instances", {"class": "Apple", "include_hidden": True})["instances"]
    assert [a["id"] for a in apples] == ["apple_1"]
    on = world("ask", {"goal": "rdf(ap:apple_1, ap:standsOn, P)"})["solutions"]
    assert on == [{"P": "http://artprof.org/ontology#plate_1"}]


# ---------------------------------------------------------------------------- tasks


def test_an_apple_seen_being_lifted_before_the_picks_outcome_is_still_itself(world: KB) -> None:
    world("ingest", batch(detection("Apple", (0.9, 0.0, 0.45))))
    # the fingers close on it and the arm swings it up to the carry pose, 0.6 m from where it
    # lay, before the pick's outcome arrives (scene 3 under load): the lifted apple, not a new one
    world("state", state(x=0.6, y=0.0, holding=True))
    world("ingest", batch(detection("Apple", (0.5, 0.3, 0.8)), stamp=3.0))
    apples = world("instances", {"class": "Apple", "include_hidden": True})["instances"]
    assert [a["id"] for a in apples] == ["apple_1"]
    assert apples[0]["position_m"] == pytest.approx([0.5, 0.3, 0.8])


def test_a_pick_reports_about_the_apple_it_was_sent_for_though_the_hand_hid_it(world: KB) -> None:
    cam = _camera_looking_down_x()
    seen(world, batch(detection("Apple", (1.5, 0.0, 0.9)), **cam))
    pick, put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    acted_on = world("resolve", {"action": pick["id"]})["roles"]["objectActedOn"]["entity"]
    assert acted_on == "apple_1"
    # the closing fingers hide it from the camera: two frames in view without it
    world("ingest", batch(stamp=3.0, **cam))
    world("ingest", batch(stamp=4.0, **cam))
    assert ids(world("instances", {"class": "Apple"})) == []  # not a visible apple now
    world("state", state(x=1.2, y=0.0, holding=True))
    reply = world(
        "outcome", {"action": pick["id"], "success": True, "roles": {"objectActedOn": acted_on}}
    )
    assert reply["asserted"] == ["ObjectInGripper"]
    held = world("ask", {"goal": "rdf(R, ap:holdsObject, O)"})["solutions"]
    assert [s["O"] for s in held] == ["http://artprof.org/ontology#apple_1"]
    put_pre = world("preconditions", {"action": put["id"]})["conditions"]
    assert {c["condition"]: c["holds"] for c in put_pre}["ObjectInGripper"]


def test_an_outcome_naming_an_unknown_role_or_entity_is_refused(world: KB) -> None:
    world("ingest", batch(detection("Apple", (0.9, 0.0, 0.45))))
    pick, _ = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    with pytest.raises(KnowledgeError) as err:
        world("outcome", {"action": pick["id"], "success": True, "roles": {"grip": "apple_1"}})
    assert err.value.code == "bad_request" and "objectActedOn" in err.value.hint
    with pytest.raises(KnowledgeError) as err:
        world(
            "outcome", {"action": pick["id"], "success": True, "roles": {"objectActedOn": "pear_9"}}
        )
    assert err.value.code == "unknown_name"
    # nothing of either entered the ABox
    assert world("ask", {"goal": "rdf(R, ap:holdsObject, O)"})["solutions"] == []


def test_with_empty_fingers_an_apple_far_from_the_known_one_is_another(world: KB) -> None:
    world("ingest", batch(detection("Apple", (0.9, 0.0, 0.45))))
    world("state", state(x=0.6, y=0.0, holding=False))
    world("ingest", batch(detection("Apple", (0.5, 0.3, 0.8)), stamp=3.0))
    assert ids(world("instances", {"class": "Apple", "include_hidden": True})) == [
        "apple_1",
        "apple_2",
    ]


def test_take_an_apple_to_plate_is_instantiated_in_causal_order(world: KB) -> None:
    task = world("task", {"task": "TakeAnAppleToPlate"})
    assert task["task"].startswith("TakeAnAppleToPlate_")
    assert task["object_acted_on"] == "Apple"
    assert task["to_location"] == "Plate"
    assert [a["class"] for a in task["actions"]] == ["PickingUpAnObject", "PuttingDownAnObject"]
    pick, put = task["actions"]
    assert pick["object_acted_on"] == "Apple" and pick["to_location"] is None
    assert put["object_acted_on"] == "Apple" and put["to_location"] == "Plate"
    assert pick["operator"] == "pickingUpOrange"
    assert put["operator"] == "puttingDownObject"


def test_generic_task_takes_any_known_object_and_place(world: KB) -> None:
    task = world(
        "task", {"task": "PuttingSomethingSomewhere", "object": "Orange", "place": "plate_1"}
    )
    assert [(a["class"], a["object_acted_on"]) for a in task["actions"]] == [
        ("PickingUpAnObject", "Orange"),
        ("PuttingDownAnObject", "Orange"),
    ]
    assert task["actions"][1]["to_location"] == "plate_1"


def test_task_instances_are_numbered(world: KB) -> None:
    first = world("task", {"task": "TakeAnAppleToPlate"})["task"]
    second = world("task", {"task": "TakeAnAppleToPlate"})["task"]
    assert first == "TakeAnAppleToPlate_001" and second == "TakeAnAppleToPlate_002"


@pytest.mark.parametrize(
    ("request_", "code", "needle"),
    [
        ({"task": "FlyToTheMoon"}, "unknown_name", "known object classes"),
        ({"task": "Apple"}, "unknown_name", "TakeAnAppleToPlate"),
        (
            {"task": "PuttingSomethingSomewhere", "object": "Unicorn", "place": "Plate"},
            "unknown_name",
            "Apple",
        ),
        ({"task": "TakeAnAppleToPlate", "object": "Orange"}, "bad_request", "must be a Apple"),
        ({"task": "PuttingSomethingSomewhere"}, "bad_request", "needs a objectActedOn"),
    ],
)
def test_bad_tasks_are_refused_with_the_names_that_exist(
    world: KB, request_: dict[str, Any], code: str, needle: str
) -> None:
    with pytest.raises(KnowledgeError) as err:
        world("task", request_)
    assert err.value.code == code
    assert needle in err.value.message + err.value.hint


# ---------------------------------------------------------------------------- conditions (scenes)


def conditions(kb: KB, action: str) -> dict[str, tuple[bool, str | None]]:
    reply = kb("preconditions", {"action": action})
    return {c["condition"]: (c["holds"], c["subject"]) for c in reply["conditions"]}


def test_scene_1_pick_holds_then_put_down_needs_navigation(world: KB) -> None:
    seen(world, batch(detection("Apple", (0.5, 0.0, 0.45))))
    pick, put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    pre = world("preconditions", {"action": pick["id"]})
    assert pre["holds"] is True
    assert conditions(world, pick["id"])["ObjectWithinReach"] == (True, "apple_1")
    assert world("outcome", {"action": pick["id"], "success": True})["asserted"] == [
        "ObjectInGripper"
    ]
    world("state", state(holding=True))
    put_pre = conditions(world, put["id"])
    assert put_pre["ObjectInGripper"] == (True, "apple_1")
    assert put_pre["TargetWithinReach"] == (False, "plate_1")
    reason = next(
        c["reason"]
        for c in world("preconditions", {"action": put["id"]})["conditions"]
        if c["condition"] == "TargetWithinReach"
    )
    assert "beyond the arm's reach" in reason
    alts = world("alternatives", {"action": put["id"]})
    assert [seq_names(s) for s in alts["sequences"]] == [[("NavigatingTo", "plate_1")]]
    nav = alts["sequences"][0][0]
    assert nav["service_name"] == "executor/action/navigate_to"
    assert world("preconditions", {"action": nav["id"]})["holds"] is True
    world("state", state(x=-2.55, y=2.0, holding=True))  # the executor drove there, facing it
    assert world("preconditions", {"action": put["id"]})["holds"] is True
    assert world("outcome", {"action": put["id"], "success": True})["asserted"] == [
        "GripperEmpty",
        "ObjectAtTarget",
    ]
    on = world("ask", {"goal": "rdf(ap:apple_1, ap:standsOn, P)"})["solutions"]
    assert on == [{"P": "http://artprof.org/ontology#plate_1"}]


def test_a_put_down_stays_bound_to_the_plate_it_chose_while_that_plate_is_there(
    world: KB,
) -> None:
    """A class names the place: the put-down keeps the plate it first resolved to (the map's,
    across the room) when perception later reports another plate (a cup taken for one), and
    turns to another one only once the chosen one is no longer a candidate."""
    seen(world, batch(detection("Apple", (0.5, 0.0, 0.45))))
    pick, put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    world("outcome", {"action": pick["id"], "success": True})
    world("state", state(holding=True))
    assert conditions(world, put["id"])["TargetWithinReach"] == (False, "plate_1")
    # a perceived plate in front of the robot, newer than anything the map says
    seen(world, batch(detection("Plate", (1.5, -0.3, 0.9), (0.22, 0.22, 0.02)), stamp=3.0))
    assert "plate_2" in ids(world("instances", {"class": "Plate"}))
    assert conditions(world, put["id"])["TargetWithinReach"] == (False, "plate_1")
    alts = world("alternatives", {"action": put["id"]})
    assert [seq_names(s) for s in alts["sequences"]] == [[("NavigatingTo", "plate_1")]]
    # a fresh put-down of the same task, bound to nothing yet, takes the newest plate seen
    fresh = world("task", {"task": "TakeAnAppleToPlate"})["actions"][1]
    assert conditions(world, fresh["id"])["TargetWithinReach"][1] == "plate_2"
    # the fresh one's plate leaves the view unseen twice: it is no candidate any more
    for stamp in (4.0, 5.0):
        world("ingest", batch(stamp=stamp, **_camera_looking_down_x()))
    assert conditions(world, fresh["id"])["TargetWithinReach"][1] == "plate_1"


def test_scene_2_a_failed_pick_changes_nothing(world: KB) -> None:
    seen(world, batch(detection("Apple", (0.5, 0.0, 0.45))))
    pick, _ = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    assert (
        world("outcome", {"action": pick["id"], "success": False, "reason": "grasp slipped"})[
            "asserted"
        ]
        == []
    )
    assert world("preconditions", {"action": pick["id"]})["holds"] is True  # so it is repeated


def test_an_unseen_apple_is_looked_for_by_expected_cost_over_likelihood(world: KB) -> None:
    pick, _ = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    pre = conditions(world, pick["id"])
    assert pre["ObjectPerceived"] == (False, None)
    alts = world("alternatives", {"action": pick["id"]})
    # the robot at (0, 0): table_1 1 m away, box_1 3.2 m, drawer_1 2.97 m, table_2 2.83 m. A
    # look costs 3 s besides the drive at 0.5 m/s, opening a box 3 + 12 s, a drawer 3 + 10 s;
    # fruit is in a box 0.6, in a drawer 0.4, things on a table 0.3 shared by the two tables
    expected = [  # (sequence, seconds, likelihood): seconds / likelihood rising
        ([("LookingAt", "table_1")], 1.0 / 0.5 + 3, 0.15),  # 33.3
        ([("NavigatingTo", "box_1"), ("OpeningABox", "box_1")], 3.2016 / 0.5 + 15, 0.6),  # 35.7
        ([("NavigatingTo", "drawer_1"), ("OpeningADrawer", "drawer_1")], 2.9732 / 0.5 + 13, 0.4),
        ([("LookingAt", "table_2")], 2.8284 / 0.5 + 3, 0.15),  # 57.7
    ]
    assert [seq_names(s) for s in alts["sequences"]] == [e[0] for e in expected]
    for score, (_, cost_s, likelihood) in zip(alts["scores"], expected, strict=True):
        assert score["cost_s"] == pytest.approx(cost_s, abs=1e-3)
        assert score["habit_likelihood"] == pytest.approx(likelihood)
    assert alts["sequences"][1][1]["service_name"] == "executor/action/open_box"
    assert alts["sequences"][2][1]["service_name"] == "executor/action/open_drawer"
    assert alts["sequences"][0][0]["service_name"] == "executor/action/navigate_to"
    # scene 4: the box is opened (its hinge reports open), the camera covers its inside and it
    # is empty; the tables were in view too
    world("state", state(x=2.0, y=2.0, box_1=1.0))
    world("ingest", batch(observed_places=["box_1", "table_1", "table_2"]))
    alts = world("alternatives", {"action": pick["id"]})
    assert [seq_names(s) for s in alts["sequences"]] == [
        [("NavigatingTo", "drawer_1"), ("OpeningADrawer", "drawer_1")]
    ]
    # every place covered and nothing found: the search starts over once (someone may have put
    # it where the robot looked before), from the places covered before the last reading
    world("state", state(x=2.0, y=2.0, box_1=1.0, drawer_1=1.0))
    world("ingest", batch(observed_places=["drawer_1"], stamp=3.0))
    again = world("alternatives", {"action": pick["id"]})["sequences"]
    assert sorted(seq_names(s)[-1][1] for s in again) == ["box_1", "table_1", "table_2"]
    # covered again, nothing: the search ends, and the reason says where the robot looked
    world("ingest", batch(observed_places=["box_1", "table_1", "table_2"], stamp=4.0))
    assert world("alternatives", {"action": pick["id"]})["sequences"] == []
    reason = next(
        c["reason"]
        for c in world("preconditions", {"action": pick["id"]})["conditions"]
        if c["condition"] == "ObjectPerceived"
    )
    looked = reason.removeprefix("no visible instance of Apple (places looked at: ")
    assert looked.startswith("drawer_1, ")  # in the order they were last covered
    # the plate on table_2 was covered with its table
    assert sorted(looked.rstrip(")").split(", ")) == [
        "box_1",
        "drawer_1",
        "plate_1",
        "table_1",
        "table_2",
    ]


def test_each_alternative_says_what_ranked_it(world: KB) -> None:
    pick, _ = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    alts = world("alternatives", {"action": pick["id"]})
    scores = alts["scores"]
    assert len(scores) == len(alts["sequences"]) == 4
    table, box, drawer, _ = scores  # by expected cost over likelihood (the test above)
    assert table["habit_likelihood"] == pytest.approx(0.3 / 2)  # left on one of two tables
    # the ontology's storage habits: fruit in a box 0.6, in a drawer 0.4; the robot is at 0, 0
    assert (box["addresses"], box["role"], box["steps"]) == ("perceived", "objectActedOn", 2)
    assert box["habit_likelihood"] == pytest.approx(0.6)
    assert drawer["habit_likelihood"] == pytest.approx(0.4)
    assert box["distance_m"] == pytest.approx(math.hypot(2.5, 2.0))
    assert drawer["distance_m"] == pytest.approx(math.hypot(2.2, -2.0))


def test_a_navigation_alternative_has_no_habit_but_a_distance(world: KB) -> None:
    seen(world, batch(detection("Apple", (-2.0, -2.0, 0.45))))
    pick, _ = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    (score,) = world("alternatives", {"action": pick["id"]})["scores"]
    assert score["addresses"] == "withinReach"
    assert score["habit_likelihood"] is None
    assert score["distance_m"] == pytest.approx(math.hypot(2.0, 2.0), abs=0.02)


def test_a_container_within_reach_is_opened_without_driving(world: KB) -> None:
    world("state", state(x=2.3, y=1.8))
    pick, _ = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    first = world("alternatives", {"action": pick["id"]})["sequences"][0]
    assert seq_names(first) == [("OpeningABox", "box_1")]


def test_apple_in_neither_container_has_no_alternatives_and_says_why(world: KB) -> None:
    world("state", state(box_1=1.0, drawer_1=1.0))
    pick, _ = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    # open, but nobody has looked inside yet: a search looks
    alts = world("alternatives", {"action": pick["id"]})
    assert [seq_names(s)[-1] for s in alts["sequences"]][:2] == [
        ("LookingAt", "box_1"),
        ("LookingAt", "drawer_1"),
    ]
    world("ingest", batch(observed_places=["box_1", "drawer_1", "table_1", "table_2"]))
    alts = world("alternatives", {"action": pick["id"]})
    assert alts["sequences"] == []
    assert "no visible instance of Apple" in alts["explanation"]


def test_a_perceived_but_distant_apple_needs_navigation(world: KB) -> None:
    seen(world, batch(detection("Apple", (-2.0, -2.0, 0.45))))
    pick, _ = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    alts = world("alternatives", {"action": pick["id"]})
    assert [seq_names(s) for s in alts["sequences"]] == [[("NavigatingTo", "apple_1")]]


def test_put_down_without_holding_regresses_to_a_pick_up(world: KB) -> None:
    seen(world, batch(detection("Apple", (0.5, 0.0, 0.45))))
    _, put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    world("state", state(x=-1.6, y=1.7))
    first = world("alternatives", {"action": put["id"]})["sequences"][0]
    assert [a["class"] for a in first][-1] == "PickingUpAnObject"


def test_reach_comes_from_the_ontology(world: KB) -> None:
    """withinReach of a pick is the arm's workspace section in the ontology: 1 cm inside its
    outer distance holds, 1 cm beyond does not."""
    rows = world(
        "ask",
        {
            "goal": "class_feature(ap:'YouBot', ap:hasComponent, A), "
            "rdf(S, ap:sectionOf, A), rdf(S, ap:heightM, literal(type(_, '0.4400'))), "
            "rdf(S, ap:maxReachM, literal(type(_, R))), "
            "rdf(A, ap:yawAxisForwardM, literal(type(_, X)))"
        },
    )["solutions"]
    assert len(rows) == 1
    outer = float(rows[0]["R"]) + float(rows[0]["X"])  # from the base centre, straight ahead
    verdicts = []
    for dx in (-0.01, 0.01):
        seen(world, batch(detection("Apple", (outer + dx, 0.0, 0.44)), stamp=3.0 + dx))
        pick, _ = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
        verdicts.append(conditions(world, pick["id"])["ObjectWithinReach"][0])
        world("map", SCENE_MAP)
        world("state", state())
    assert verdicts == [True, False]
    assert 0.4 < outer < 1.0


def test_unknown_action_instance_lists_the_known_ones(world: KB) -> None:
    world("task", {"task": "TakeAnAppleToPlate"})
    with pytest.raises(KnowledgeError) as err:
        world("preconditions", {"action": "PickingUpAnObject_999"})
    assert err.value.code == "unknown_name"
    assert "PickingUpAnObject_001" in err.value.hint


# ---------------------------------------------------------------------------- tell, ontology


def test_tell_asserts_valid_facts_and_refuses_the_rest(world: KB) -> None:
    assert (
        world("tell", {"triples": [{"s": "ap:cup_7", "p": "rdf:type", "o": "ap:Cup"}]})["asserted"]
        == 1
    )
    assert "cup_7" in ids(world("instances", {"class": "Vessel"}))
    with pytest.raises(KnowledgeError, match="not a property"):
        world("tell", {"triples": [{"s": "ap:cup_7", "p": "ap:flavour", "o": "ap:Sweet"}]})
    with pytest.raises(KnowledgeError, match="vocabulary"):
        world(
            "tell", {"triples": [{"s": "ap:Apple", "p": "rdfs:comment", "o": "x", "literal": True}]}
        )
    with pytest.raises(KnowledgeError, match="not a class"):
        world("tell", {"triples": [{"s": "ap:cup_8", "p": "rdf:type", "o": "ap:Cupp"}]})


PEAR_TTL = """\
@prefix ap: <http://artprof.org/ontology#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
ap:Pear a owl:Class ; rdfs:subClassOf ap:Fruit ,
  [ a owl:Restriction ; owl:onProperty ap:shapeOfObject ; owl:hasValue ap:Sphere ] ,
  [ a owl:Restriction ; owl:onProperty ap:typicalLengthCm ; owl:hasValue "8.0"^^xsd:double ] ,
  [ a owl:Restriction ; owl:onProperty ap:typicalWidthCm ; owl:hasValue "8.0"^^xsd:double ] ,
  [ a owl:Restriction ; owl:onProperty ap:typicalHeightCm ; owl:hasValue "10.0"^^xsd:double ] .
"""


def test_a_user_ontology_adds_classes_without_python(kb: KB, tmp_path: Any) -> None:
    owl = tmp_path / "pears.ttl"
    owl.write_text(PEAR_TTL)
    assert kb("load_ontology", {"path": str(owl)})["triples"] > 0
    assert (
        kb("operator", {"action": "PickingUpAnObject", "object": "Pear"})["operator"]
        == "pickingUpOrange"
    )
    kb("map", SCENE_MAP)
    kb("state", state())
    kb("ingest", batch(detection("Pear", (0.5, 0.0, 0.45))))
    assert ids(kb("instances", {"class": "Fruit"})) == ["pear_1"]


QUINCE_TTL = """\
@prefix ap: <http://artprof.org/ontology#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
ap:Quince a owl:Class ; rdfs:subClassOf ap:Fruit ,
  [ a owl:Restriction ; owl:onProperty ap:shapeOfObject ; owl:hasValue ap:Sphere ] .
"""

QUINCE_SIZE_TTL = """\
@prefix ap: <http://artprof.org/ontology#> .
@prefix owl: <http://www.w3.org/2002/07/owl#> .
@prefix rdfs: <http://www.w3.org/2000/01/rdf-schema#> .
@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .
ap:Quince rdfs:subClassOf
  [ a owl:Restriction ; owl:onProperty ap:typicalLengthCm ; owl:hasValue "20.0"^^xsd:double ] ,
  [ a owl:Restriction ; owl:onProperty ap:typicalWidthCm ; owl:hasValue "20.0"^^xsd:double ] ,
  [ a owl:Restriction ; owl:onProperty ap:typicalHeightCm ; owl:hasValue "20.0"^^xsd:double ] .
"""


def test_loading_an_ontology_forgets_what_was_tabled_about_the_tbox(kb: KB, tmp_path: Any) -> None:
    """Class restrictions and class operator choices are tabled; an ontology load abolishes them."""
    shape = {"goal": "class_feature(ap:'Quince', ap:shapeOfObject, S), iri_name(S, N)"}
    assert kb("ask", shape)["solutions"] == []  # tabled for Quince: no restrictions yet
    (tmp_path / "quince.ttl").write_text(QUINCE_TTL)
    kb("load_ontology", {"path": str(tmp_path / "quince.ttl")})
    assert [s["N"] for s in kb("ask", shape)["solutions"]] == ["Sphere"]
    pick = {"action": "PickingUpAnObject", "object": "Quince"}
    unsized = kb("operator", pick)  # tabled: no typical size
    (tmp_path / "quince_size.ttl").write_text(QUINCE_SIZE_TTL)
    kb("load_ontology", {"path": str(tmp_path / "quince_size.ttl")})
    sized = kb("operator", pick)
    fresh = {
        c["object_class"]: kb("similarity", {"a": "Quince", "b": c["object_class"]})["similarity"]
        for c in sized["candidates"]
    }
    assert {c["object_class"]: c["similarity"] for c in sized["candidates"]} == fresh
    assert sized["candidates"] != unsized["candidates"]


def test_malformed_ontology_is_refused(kb: KB, tmp_path: Any) -> None:
    bad = tmp_path / "broken.ttl"
    bad.write_text("@prefix ap: <http://artprof.org/ontology#> .\nap:Thing a a a ;;; .\n")
    with pytest.raises(KnowledgeError) as err:
        kb("load_ontology", {"path": str(bad)})
    assert err.value.code == "bad_ontology"
    with pytest.raises(KnowledgeError, match="no such ontology file"):
        kb("load_ontology", {"path": str(tmp_path / "missing.owl")})


def test_bad_map_entities_are_refused(kb: KB) -> None:
    with pytest.raises(KnowledgeError) as err:
        kb(
            "map",
            {"scene": "x", "entities": [{"id": "t", "class": "Tabel", "position_m": [0, 0, 0]}]},
        )
    assert err.value.code == "unknown_name"
    assert "Table" in err.value.hint


def test_resolve_names_the_entity_its_position_and_the_operator(world: KB) -> None:
    seen(world, batch(detection("Apple", (0.5, 0.0, 0.45))))
    pick, put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    resolved = world("resolve", {"action": pick["id"]})
    apple = resolved["roles"]["objectActedOn"]
    assert (apple["value"], apple["entity"], apple["source"]) == ("Apple", "apple_1", "perception")
    assert apple["class"] == "Apple"
    assert apple["position_m"] == pytest.approx([0.5, 0.0, 0.45])
    assert resolved["operator"]["operator"] == "pickingUpOrange"
    assert resolved["operator"]["parameters"]["opening_m"] == pytest.approx(0.10)
    place = world("resolve", {"action": put["id"]})["roles"]["toLocation"]
    assert (place["value"], place["entity"], place["source"]) == ("Plate", "plate_1", "map")
    assert place["class"] == "Plate"


def test_a_detection_of_a_map_entity_is_that_entity_seen_its_pose_stays_the_maps(world: KB) -> None:
    world("ingest", batch(detection("Plate", (-1.8, 2.1, 0.45), (0.2, 0.2, 0.03))))
    plates = world("instances", {"class": "Plate"})["instances"]
    assert [(p["id"], p["source"]) for p in plates] == [("plate_1", "map")]
    assert plates[0]["position_m"] == pytest.approx([-2.0, 2.0, 0.41])
    assert plates[0]["latest_detection"] == "plate_1_det_1"
    far = world("ingest", batch(detection("Plate", (1.0, 0.0, 0.45), (0.2, 0.2, 0.03))))
    assert far["created"] == 1  # a second plate, elsewhere, is a new object


# ---------------------------------------------------------------- the robot's capability


@pytest.mark.parametrize(
    ("obj", "needle"),
    [
        ("Watermelon", "a Watermelon weighs 3.00 kg; the YouBot's arm lifts at most 0.50 kg"),
        ("Football", "pickingUpFootball holds with 2 arms; a YouBot has 1"),
    ],
)
def test_a_task_the_youbot_cannot_lift_is_refused_before_anything_moves(
    world: KB, obj: str, needle: str
) -> None:
    with pytest.raises(KnowledgeError) as err:
        world("task", {"task": "PuttingSomethingSomewhere", "object": obj, "place": "plate_1"})
    assert err.value.code == "not_capable"
    assert needle in err.value.message


@pytest.mark.parametrize("obj", ["Orange", "Apple", "Cup", "WaterBottle"])
def test_what_the_youbot_can_lift_is_a_task(world: KB, obj: str) -> None:
    task = world("task", {"task": "PuttingSomethingSomewhere", "object": obj, "place": "plate_1"})
    assert task["actions"][0]["class"] == "PickingUpAnObject"


def test_an_operator_carries_its_grasp_strategy(world: KB) -> None:
    ops = {
        name: world("operator", {"action": "PickingUpAnObject", "object": cls})
        for name, cls in [("orange", "Orange"), ("cup", "Cup"), ("football", "Football")]
    }
    assert ops["orange"]["parameters"] == {
        "approach": "top",
        "arms": 1,
        "opening_m": 0.10,
        "grasp_force_n": 10.0,
        "grasp_height_offset_m": 0.0,
    }
    assert ops["cup"]["parameters"]["approach"] == "side"
    assert ops["cup"]["parameters"]["arms"] == 1
    assert ops["football"]["parameters"]["approach"] == "side"
    assert ops["football"]["parameters"]["arms"] == 2
    # what this robot can do with them is part of the answer
    assert ops["orange"]["refusal"] is None and ops["cup"]["refusal"] is None
    assert ops["football"]["refusal"] == "pickingUpFootball holds with 2 arms; a YouBot has 1"
    melon = world("operator", {"action": "PickingUpAnObject", "object": "Watermelon"})
    assert melon["operator"] == "pickingUpFootball"
    assert "weighs 3.00 kg" in melon["refusal"]


def test_the_robot_the_map_names_decides_what_is_refused(kb: KB) -> None:
    """The same task against another robot's description: two arms of 2 kg lift the watermelon
    together, and hold the football from its sides."""
    kb("map", SCENE_MAP | {"robot_class": "RedBot"})
    kb("state", state())
    for obj in ("Watermelon", "Football"):
        task = kb("task", {"task": "PuttingSomethingSomewhere", "object": obj, "place": "plate_1"})
        assert task["actions"][0]["operator"] == "pickingUpFootball"
        reply = kb("operator", {"action": "PickingUpAnObject", "object": obj})
        assert reply["refusal"] is None


def test_a_one_armed_robot_takes_the_most_similar_operator_it_can_carry_out(world: KB) -> None:
    """The banana's most similar operator is the football's, which needs two arms: the youBot
    takes the next most similar one-hand operator instead, and the task is not refused."""
    reply = world("operator", {"action": "PickingUpAnObject", "object": "Banana"})
    assert reply["candidates"][0]["operator"] == "pickingUpFootball"
    assert reply["operator"] == reply["candidates"][1]["operator"]
    assert reply["refusal"] is None and reply["exact"] is False
    task = world(
        "task", {"task": "PuttingSomethingSomewhere", "object": "Banana", "place": "plate_1"}
    )
    assert task["actions"][0]["operator"] == reply["operator"]


def test_fingers_that_lose_touch_for_a_moment_still_hold_what_they_held(world: KB) -> None:
    """A put-down that cannot lower its object (something is in the way) may let the fingers
    lose touch with it for a state or two: the knowledge base lets go of it, and takes it as
    held again when the gripper senses an object within 5 s; later, an object sensed in an
    empty-believed gripper is not taken for the one let go of long ago."""
    seen(world, batch(detection("Apple", (1.0, 0.1, 0.45))))
    pick, put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    world("outcome", {"action": pick["id"], "success": True})
    world("state", {**state(holding=True), "stamp_s": 1.5})
    conditions = world("preconditions", {"action": put["id"]})["conditions"]
    holding = next(c for c in conditions if c["condition"] == "ObjectInGripper")
    assert holding["holds"] is True
    world("state", {**state(holding=False), "stamp_s": 2.0})
    world("state", {**state(holding=True), "stamp_s": 2.5})
    again = world("preconditions", {"action": put["id"]})["conditions"]
    assert next(c for c in again if c["condition"] == "ObjectInGripper")["holds"] is True
    world("state", {**state(holding=False), "stamp_s": 3.0})
    world("state", {**state(holding=True), "stamp_s": 9.0})
    late = world("preconditions", {"action": put["id"]})["conditions"]
    assert next(c for c in late if c["condition"] == "ObjectInGripper")["holds"] is False


def test_a_resolve_says_which_object_the_robot_holds(world: KB) -> None:
    """The put-down's object is in the hand (its binding says held, so the planner does not
    settle where it rests); before the pick the same apple is not."""
    seen(world, batch(detection("Apple", (0.9, 0.0, 0.45))))
    pick, put = world("task", {"task": "TakeAnAppleToPlate"})["actions"]
    assert world("resolve", {"action": pick["id"]})["roles"]["objectActedOn"]["held"] is False
    world("state", state(x=0.6, y=0.0, holding=True))
    world("outcome", {"action": pick["id"], "success": True})
    held = world("resolve", {"action": put["id"]})["roles"]["objectActedOn"]
    assert (held["entity"], held["held"]) == ("apple_1", True)
