"""Executor, perception and knowledge as real processes: the paper's Figure 8 and Experiment 1
reproduced from rendered pixels and depth, in both communication modes, plus bad input."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path
from typing import Any, TypeVar

import msgspec
import numpy as np
import pytest

from artprof.system.launcher import Launcher
from core import zenoh_helper as zh
from schemas import knowledge as kn
from schemas.common import full_key
from schemas.executor import (
    GROUND_TRUTH_KEY,
    CameraFrame,
    GroundTruth,
    GroundTruthRequest,
    frame_key,
)
from schemas.perception import DETECT_KEY, DetectionBatch, DetectRequest
from tests.helpers.processes import running, wait_for

pytestmark = pytest.mark.integration

SCENES = Path(__file__).resolve().parents[2] / "services" / "perception" / "scenes"
PREFIX = "artprof"
T = TypeVar("T")

TOLERANCE_M = 0.015
"""Every Table 4 object's measured width and height, the water bottle included: MuJoCo writes no
depth for that transparent bottle, so it is outlined by colour and an upright cylinder on the
table is fitted to the outline."""
TABLE4 = {
    # object id -> (class, operator the knowledge base must pick, diameter/width m, height m)
    "orange_1": ("Orange", "pickingUpOrange", 0.08, 0.08),
    "cup_1": ("Cup", "pickingUpCup", 0.06, 0.156),
    "football_1": ("Football", "pickingUpFootball", 0.20, 0.20),
    "apple_1": ("Apple", "pickingUpOrange", 0.08, 0.08),
    "water_bottle_1": ("WaterBottle", "pickingUpCup", 0.06, 0.206),
    "watermelon_1": ("Watermelon", "pickingUpFootball", 0.20, 0.20),
}


def call(launcher: Launcher, suffix: str, request: Any, reply_type: type[T]) -> T:
    assert launcher.session is not None
    return zh.call(launcher.session, full_key(PREFIX, suffix), request, reply_type, timeout_s=15)


def instances(launcher: Launcher, cls: str, detect: bool = False) -> kn.InstancesReply:
    return call(
        launcher, kn.INSTANCES_KEY, kn.InstancesRequest(cls=cls, detect=detect), kn.InstancesReply
    )


def truth(launcher: Launcher) -> GroundTruth:
    return call(launcher, GROUND_TRUTH_KEY, GroundTruthRequest(), GroundTruth)


def system(tmp: Path, scene: str, stream_rate_hz: float, frames: str) -> Iterator[Launcher]:
    args = {
        "executor": ["--scene-file", str(SCENES / scene), "--frame-rate-hz", "5", "--ground-truth"],
        "perception": ["--stream-rate-hz", str(stream_rate_hz), "--frames", frames],
        "knowledge": ["--journal-path", str(tmp / "abox.jsonl")],
    }
    with running(tmp, ["executor", "perception", "knowledge"], args, prefix=PREFIX) as launcher:
        yield launcher


@pytest.fixture(scope="module")
def figure8(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Launcher]:
    """Synchronous mode only: nothing is perceived until somebody asks. Perception takes the
    frames the executor streams (`--frames stream`), the way a robot that only publishes them
    is served."""
    yield from system(tmp_path_factory.mktemp("figure8"), "figure8.toml", 0.0, "stream")


@pytest.fixture(scope="module")
def table4(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Launcher]:
    """Asynchronous mode: perception publishes detections, knowledge listens. Perception asks
    the executor for each frame it perceives (`--frames request`, the default)."""
    yield from system(tmp_path_factory.mktemp("table4"), "table4.toml", 2.0, "request")


# ----------------------------------------------------------------------------- Figure 8


def test_figure8_fruit_apple_and_box_instances_come_from_a_synchronous_detect(
    figure8: Launcher,
) -> None:
    assert instances(figure8, "Fruit").instances == []  # no stream: nothing seen yet
    fruit = instances(figure8, "Fruit", detect=True)
    assert fruit.detect == "ok"
    assert sorted(i.cls for i in fruit.instances) == ["Apple", "Banana"]
    apples = instances(figure8, "Apple", detect=True).instances
    assert len(apples) == 1  # the same apple again, tracked, not a second one
    boxes = [
        i for i in instances(figure8, "Box", detect=True).instances if i.source == "perception"
    ]
    assert len(boxes) == 1
    gt = truth(figure8).objects
    (apple,) = apples
    assert apple.position_m is not None and apple.size_m is not None
    assert np.linalg.norm(np.subtract(apple.position_m, gt["apple_1"].position_m)) < 0.02
    np.testing.assert_allclose(apple.size_m, (0.08, 0.08, 0.08), atol=0.01)


def test_detect_filters_by_class_and_fills_the_view(figure8: Launcher) -> None:
    batch = call(figure8, DETECT_KEY, DetectRequest(class_filter="Banana"), DetectionBatch)
    assert [d.label for d in batch.detections] == ["Banana"]
    assert (batch.width_px, batch.height_px) == (320, 240)
    assert batch.intrinsics is not None and batch.world_T_camera is not None
    banana = batch.detections[0]
    assert banana.size_m is not None and banana.position_m is not None
    length, width, _ = banana.size_m
    assert 0.14 < length < 0.25 and width < 0.6 * length  # two capsules end to end: elongated
    gt = truth(figure8).objects["banana_1"].position_m
    assert np.linalg.norm(np.subtract(banana.position_m[:2], gt[:2])) < 0.03


@pytest.mark.parametrize(
    ("payload", "code", "says"),
    [
        (b"{not json", "bad_request", "fields: class_filter, camera, fresh"),
        (b'{"class_filter": 3}', "bad_request", "class_filter"),
        (b'{"camera": "robot", "colour": true}', "bad_request", "colour"),
        (b'{"class_filter": "Fruit"}', "unknown_name", "Apple"),
        (b'{"camera": "wrist_cam"}', "unknown_name", "robot_cam"),
    ],
)
def test_bad_detect_requests_get_an_error_that_says_why(
    figure8: Launcher, payload: bytes, code: str, says: str
) -> None:
    assert figure8.session is not None
    ok, raw = zh.call_raw(figure8.session, full_key(PREFIX, DETECT_KEY), payload, timeout_s=10)
    assert not ok
    error = json.loads(raw)
    assert error["code"] == code
    assert says in error["message"] + error["hint"]


def test_bad_frames_on_the_stream_are_dropped_and_perception_keeps_serving(
    figure8: Launcher, tmp_path: Path
) -> None:
    assert figure8.session is not None
    publisher = figure8.session.declare_publisher(full_key(PREFIX, frame_key("robot_cam")))
    bad = CameraFrame("robot_cam", 0.0, 320, 240, 1, 1, 1, 1, [0.0] * 16, b"\x00" * 10, b"")
    publisher.put(msgspec.msgpack.encode(bad))
    publisher.put(b"\x93not a frame")
    publisher.undeclare()
    batch = call(figure8, DETECT_KEY, DetectRequest(fresh=True), DetectionBatch)
    assert {d.label for d in batch.detections} >= {"Apple", "Banana", "Box"}
    log = (figure8.config.log_dir or tmp_path) / "perception.log"
    assert wait_for(lambda: "dropped frame" in log.read_text(), 5.0, poll_s=0.2)


# ----------------------------------------------------------------------------- Experiment 1


def test_experiment1_operators_of_table4_objects_from_perceived_sizes(table4: Launcher) -> None:
    """The stream fills the ABox by itself; each perceived object's operator is the paper's."""
    wanted = sorted(c for c, *_ in TABLE4.values())

    def perceived() -> list[kn.Instance]:
        found = [i for c in set(wanted) for i in instances(table4, c).instances]
        return found if sorted(i.cls for i in found) == wanted else []

    found = wait_for(perceived, 40.0, poll_s=0.2)
    assert sorted(i.cls for i in found) == wanted, "the stream did not bring all six objects"
    gt = truth(table4).objects
    by_class = {i.cls: i for i in found}
    for object_id, (cls, operator, width_m, height_m) in TABLE4.items():
        inst = by_class[cls]
        assert inst.source == "perception"
        assert inst.size_m is not None and inst.position_m is not None
        length, width, height = inst.size_m
        assert length >= width
        assert width == pytest.approx(width_m, abs=TOLERANCE_M), f"{cls} width {width}"
        assert height == pytest.approx(height_m, abs=TOLERANCE_M), f"{cls} height {height}"
        err = np.linalg.norm(np.subtract(inst.position_m, gt[object_id].position_m))
        assert err < 0.03, f"{cls} is {err:.3f} m off"
        op = call(
            table4,
            kn.OPERATOR_KEY,
            kn.OperatorRequest("PickingUpAnObject", inst.id),
            kn.OperatorReply,
        )
        assert op.operator == operator, f"{cls}: {op.operator} (candidates {op.candidates})"
        assert op.exact == (cls in ("Orange", "Cup", "Football"))


def test_synchronous_detect_sees_the_same_six_objects(table4: Launcher) -> None:
    batch = call(table4, DETECT_KEY, DetectRequest(camera="robot", fresh=True), DetectionBatch)
    assert sorted(d.label for d in batch.detections) == sorted(c for c, *_ in TABLE4.values())
    assert all(d.position_m is not None and d.size_m is not None for d in batch.detections)
    assert batch.camera == "robot_cam"
