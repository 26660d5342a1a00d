"""The whole system on the paper's four scenes: real processes, pixels to actions, one recording.

Each run starts the embedded router and the four services, runs TakeAnAppleToPlate, and checks
the exact action sequence of DESIGN.md, the world at the end (ground truth, read only here to
measure what happened) and what the Rerun recording holds.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import zenoh

from artprof.system.runner import RunOptions
from core import zenoh_helper as zh
from schemas import knowledge as kn
from schemas.common import full_key
from schemas.executor import GroundTruth
from tests.helpers.processes import recording_rows, run_and_read_back
from tests.helpers.sequences import EXPECTED, subject_of

pytestmark = [pytest.mark.integration, pytest.mark.slow]

DATA = Path(__file__).resolve().parents[1] / "data"


def executed(summary: dict[str, Any]) -> list[tuple[str, str, str]]:
    return [
        (a["class"], subject_of(a["class"], a["object"], a["target"]), a["result"].split(":")[0])
        for a in summary["actions"]
    ]


BELIEVED_APPLES: dict[tuple[int, int], list[kn.Instance]] = {}
"""Every Apple instance the knowledge base holds at the end of a run (hidden ones included)."""


def run_scene(
    tmp_path: Path, scene: int, seed: int, record: bool
) -> tuple[dict[str, Any], GroundTruth]:
    def read_apples(session: zenoh.Session) -> None:
        apples = zh.call(
            session,
            full_key("artprof", kn.INSTANCES_KEY),
            kn.InstancesRequest(cls="Apple", include_hidden=True),
            kn.InstancesReply,
            timeout_s=30,
        )
        BELIEVED_APPLES[(scene, seed)] = apples.instances

    record_to = tmp_path / "run.rrd" if record else None
    options = RunOptions(scene=scene, seed=seed, record=record_to)
    return run_and_read_back(tmp_path, options, read_apples)


def assert_apple_on_plate(truth: GroundTruth) -> None:
    apple = truth.objects["apple_1"]
    assert not apple.held
    assert "plate_1" in apple.touching, apple


def assert_one_apple_believed_where_it_is(scene: int, seed: int, truth: GroundTruth) -> None:
    """One physical apple, one ABox instance (a slip or a put-down re-anchors, never
    duplicates), and the knowledge base believes it where it really is."""
    apples = BELIEVED_APPLES[(scene, seed)]
    assert len(apples) == 1, [(a.id, a.visible, a.position_m) for a in apples]
    believed = apples[0].position_m
    assert believed is not None
    real = truth.objects["apple_1"].position_m
    assert math.dist(believed[:2], real[:2]) < 0.12, (believed, real)


@pytest.mark.parametrize("scene", [1, 2, 3, 4])
def test_scene_produces_the_paper_sequence(tmp_path: Path, scene: int) -> None:
    summary, truth = run_scene(tmp_path, scene, seed=0, record=scene == 4)
    assert executed(summary) == EXPECTED[scene], summary
    assert summary["success"] is True
    assert_apple_on_plate(truth)
    assert_one_apple_believed_where_it_is(scene, 0, truth)
    if scene == 4:
        rows = recording_rows(tmp_path / "run.rrd")
        kinds = {key.split("|")[1] for key in rows}
        assert {
            "EncodedImage",  # RGB as JPEG
            "DepthImage",
            "Pinhole",
            "Boxes2D",
            "Boxes3D",
            "Transform3D",
            "TextLog",
        } <= kinds
        assert rows["/world/cameras/robot_cam/rgb|EncodedImage"] > 10
        assert rows["/world/cameras/overview_cam/rgb|EncodedImage"] > 10
        assert rows["/world/cameras/robot_cam/rgb/detections|Boxes2D"] > 0
        assert rows["/world/detections|Boxes3D"] > 0
        # the robot drawn as its links, moving over time; the furniture and the apple as shapes
        for link in ("base", "arm_link1", "arm_link2", "gripper", "finger_left"):
            assert rows[f"/world/scene/robot/{link}|Transform3D"] > 10, link
        assert rows["/world/scene/drawer_1/drawer_1|Transform3D"] > 10
        assert rows["/world/scene/box_1/box_1_lid|Transform3D"] > 10
        assert rows["/world/scene/apple_1/apple_1/ellipsoids|Ellipsoids3D"] == 1
        assert rows["/world/scene/table_1/table_1/boxes|Boxes3D"] == 1
        assert rows["/world/points/robot_cam|Points3D"] > 10
        assert rows["/world/map|Boxes3D"] == 1
        # one page per planned action, re-logged as its events arrive
        assert rows["/plan/step|TextDocument"] >= 2 * len(EXPECTED[4])
        assert rows["/plan/events|TextLog"] >= len(EXPECTED[4])
        assert rows["/plan/action_results|TextLog"] == len(EXPECTED[4])
        assert rows["/knowledge/changes|TextLog"] > 0


@pytest.mark.parametrize("scene", [3, 4])
def test_other_seeds_give_the_same_sequence(tmp_path: Path, scene: int) -> None:
    summary, truth = run_scene(tmp_path, scene, seed=7, record=False)
    assert executed(summary) == EXPECTED[scene], summary
    assert_apple_on_plate(truth)


def test_an_apple_on_a_table_out_of_view_is_found_by_looking(tmp_path: Path) -> None:
    options = RunOptions(scene_file=DATA / "scene_apple_elsewhere.toml")
    summary, truth = run_and_read_back(tmp_path, options)
    assert summary["success"] is True, summary["reason"]
    done = executed(summary)
    # where apples are kept first (the box, the drawer: empty), then the tables not yet seen
    assert [cls for cls, _, _ in done[:4]] == [
        "NavigatingTo",
        "OpeningABox",
        "NavigatingTo",
        "OpeningADrawer",
    ]
    pick = [cls for cls, _, _ in done].index("PickingUpAnObject")
    looked = [a["target"] for a in summary["actions"][4:pick] if a["class"] == "LookingAt"]
    assert looked and looked[-1] == "table_3", summary["actions"]
    assert len(set(looked)) == len(looked)
    assert_apple_on_plate(truth)


def artprof(*args: str, timeout_s: float = 600) -> subprocess.CompletedProcess[str]:
    exe = Path(sys.executable).parent / "artprof"
    return subprocess.run(
        [str(exe), *args], capture_output=True, text=True, timeout=timeout_s, check=False
    )


def test_an_apple_in_neither_container_fails_cleanly_and_exits_non_zero() -> None:
    proc = artprof("run", "--scene-file", str(DATA / "scene_no_apple.toml"), "--json")
    assert proc.returncode == 1, proc.stderr[-3000:]
    summary = json.loads(proc.stdout)
    assert summary["success"] is False
    assert "PickingUpAnObject" in summary["reason"]
    assert "no visible instance of Apple" in summary["reason"]
    assert (
        "OpeningABox(box_1)" in summary["reason"]
        and "OpeningADrawer(drawer_1)" in summary["reason"]
    )
    # the search opens where apples are kept, then looks at every table the camera has not
    # covered yet; having found nothing, it starts over once (someone may have put one where
    # it looked before: it looks again, the containers being open now), then stops and says
    # where it looked
    classes = [a["class"] for a in summary["actions"]]
    assert classes[:4] == ["NavigatingTo", "OpeningABox", "NavigatingTo", "OpeningADrawer"]
    looks = [a["target"] for a in summary["actions"][4:]]
    assert all(a["class"] == "LookingAt" for a in summary["actions"][4:])
    first = looks[: next(i for i, t in enumerate(looks) if not t.startswith("table_"))]
    assert first and all(t.startswith("table_") for t in first)
    assert all(looks.count(t) <= 2 for t in looks)
    looked = summary["reason"].split("places looked at: ")[1]
    assert {"box_1", "drawer_1", "table_1", "table_2"} <= set(looked.split(")")[0].split(", "))


def refused_in_scene1(obj: str) -> dict[str, Any]:
    """`artprof run` of PuttingSomethingSomewhere obj -> plate_1 in scene 1, which must exit 1
    having done nothing; its summary."""
    proc = artprof(
        "run",
        "--scene",
        "1",
        "--task",
        "PuttingSomethingSomewhere",
        "--object",
        obj,
        "--place",
        "plate_1",
        "--json",
    )
    assert proc.returncode == 1
    summary: dict[str, Any] = json.loads(proc.stdout)
    assert summary["actions"] == []
    return summary


def test_a_task_on_an_unknown_object_is_refused_with_the_known_names() -> None:
    summary = refused_in_scene1("Unicorn")
    assert "Unicorn" in summary["reason"]
    assert "Apple" in summary["reason"] and "Watermelon" in summary["reason"]


def test_a_cup_is_put_on_the_plate_with_a_side_grasp(tmp_path: Path) -> None:
    """Any graspable Table 4 object in a task: the cup gets the cup's operator, a level hand
    takes it from the side and sets it down upright on the plate (issue 12, item 6)."""
    options = RunOptions(
        scene_file=DATA / "scene1_cup.toml",
        task="PuttingSomethingSomewhere",
        object="Cup",
        place="Plate",
    )
    summary, truth = run_and_read_back(tmp_path, options)
    assert summary["success"] is True, summary["reason"]
    assert [(a["class"], a["operator"]) for a in summary["actions"]] == [
        ("PickingUpAnObject", "pickingUpCup"),
        ("NavigatingTo", "navigatingToObject"),
        ("PuttingDownAnObject", "puttingDownObject"),
    ]
    cup = truth.objects["cup_1"]
    assert not cup.held and "plate_1" in cup.touching, cup
    # upright: its centre half its 15 cm above the plate's top (0.38 + 0.018)
    assert cup.position_m[2] == pytest.approx(0.398 + 0.075, abs=0.01)


def test_a_watermelon_task_on_the_youbot_is_refused_with_its_payload() -> None:
    summary = refused_in_scene1("Watermelon")
    payload = "a Watermelon weighs 3.00 kg; the YouBot's arm lifts at most 0.50 kg"
    assert payload in summary["reason"]


def test_the_dual_arm_redbot_carries_a_football_between_its_hands_to_the_plate(
    tmp_path: Path,
) -> None:
    """Issue 12, item 6 on the RedBot: the football's operator holds it with both arms; the
    robot drives across the room holding it by friction and sets it down on the plate."""
    options = RunOptions(
        scene_file=Path(__file__).resolve().parents[2]
        / "simulator"
        / "scenes"
        / "redbot_table4_room.toml",
        task="PuttingSomethingSomewhere",
        object="Football",
        place="Plate",
    )
    summary, truth = run_and_read_back(tmp_path, options)
    assert summary["success"] is True, summary["reason"]
    done = [
        (a["class"], a["operator"])
        for a in summary["actions"]
        if a["result"].startswith("succeeded")
    ]
    assert ("PickingUpAnObject", "pickingUpFootball") in done
    assert done[-1] == ("PuttingDownAnObject", "puttingDownObject")
    ball = truth.objects["football_1"]
    assert not ball.held and "plate_1" in ball.touching, ball
