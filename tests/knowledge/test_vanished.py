"""An object the robot saw and then no longer finds anywhere it looks: the failure says where it
was last seen, when it was missed, and every place looked at since (issue 27: someone took it)."""

from __future__ import annotations

from tests.helpers.kb import KB
from tests.helpers.kb_world import SCENE_MAP, batch, detection, seen, state
from tests.knowledge.test_rules import _camera_looking_down, seq_names


def test_an_apple_taken_away_is_nowhere_last_seen_on_its_table(kb: KB) -> None:
    kb("map", SCENE_MAP)
    kb("state", state(box_1=1.0, drawer_1=1.0))  # open: a look covers their insides
    above_table = _camera_looking_down(1.0, 0.0, 1.6)
    kb("ingest", batch(detection("Apple", (1.0, 0.05, 0.64)), **above_table))
    pick, _ = kb("task", {"task": "TakeAnAppleToPlate"})["actions"]
    # then it is gone: two frames of the table without it, then the box and the drawer
    kb("ingest", batch(stamp=3.0, **above_table))
    kb("ingest", batch(stamp=4.0, **above_table))
    kb("ingest", batch(stamp=5.0, observed_places=["box_1", "drawer_1", "table_2"]))
    alts = kb("alternatives", {"action": pick["id"]})
    assert alts["sequences"] == []
    text = alts["explanation"]
    assert (
        "no visible instance of Apple: apple_1 is nowhere the robot looked: last seen on "
        "table_1 at 2.0 s, missed there at 4.0 s; looked at since: table_1, "
    ) in text, text
    since = text.split("looked at since: ")[1]
    assert {"box_1", "drawer_1", "table_2"} <= set(
        since.replace(")", ";").split(";")[0].split(", ")
    )


def test_an_apple_seen_in_the_box_that_someone_then_shut_is_taken_after_opening_it(kb: KB) -> None:
    kb("map", SCENE_MAP)
    kb("state", state(box_1=1.0))
    box = next(e for e in SCENE_MAP["entities"] if e["id"] == "box_1")
    bx, by, bz = box["position_m"]
    seen(kb, batch(detection("Apple", (bx, by, bz))))
    pick, _ = kb("task", {"task": "TakeAnAppleToPlate"})["actions"]
    accessible = [
        c for c in kb("preconditions", {"action": pick["id"]})["conditions"]
        if c["condition"] == "ObjectAccessible"
    ]  # fmt: skip
    assert accessible and accessible[0]["holds"] is True
    kb("state", state(box_1=0.0))  # shut; nothing the camera saw says the apple left
    # frames that look at the shut box do not show the apple: its lid hides it, none is a miss
    above_box = _camera_looking_down(bx, by, bz + 1.0)
    kb("ingest", batch(stamp=3.0, **above_box))
    kb("ingest", batch(stamp=4.0, **above_box))
    assert [i["id"] for i in kb("instances", {"class": "Apple"})["instances"]] == ["apple_1"]
    (status,) = [
        c for c in kb("preconditions", {"action": pick["id"]})["conditions"]
        if c["condition"] == "ObjectAccessible"
    ]  # fmt: skip
    assert status["holds"] is False
    assert status["reason"] == "apple_1 lies in box_1, which is closed"
    alts = kb("alternatives", {"action": pick["id"]})
    assert seq_names(alts["sequences"][0])[-1] == (
        "OpeningABox", "box_1",
    )  # fmt: skip


def test_once_an_object_vanished_the_search_starts_again_from_places_looked_at_before(
    kb: KB,
) -> None:
    kb("map", SCENE_MAP)
    kb("state", state(box_1=1.0, drawer_1=1.0))
    kb("ingest", batch(stamp=1.0, observed_places=["box_1", "drawer_1", "table_2"]))
    above_table = _camera_looking_down(1.0, 0.0, 1.6)
    kb("ingest", batch(detection("Apple", (1.0, 0.05, 0.64)), **above_table))
    pick, _ = kb("task", {"task": "TakeAnAppleToPlate"})["actions"]
    assert kb("alternatives", {"action": pick["id"]})["sequences"] != []  # it is in view
    kb("ingest", batch(stamp=3.0, **above_table))
    kb("ingest", batch(stamp=4.0, **above_table))  # gone from the table at 4 s
    looks = {seq_names(s)[-1] for s in kb("alternatives", {"action": pick["id"]})["sequences"]}
    # looked at before it vanished, so looked at again; the table, covered since, is not
    assert looks == {("LookingAt", "box_1"), ("LookingAt", "drawer_1"), ("LookingAt", "table_2")}
