"""The detect handler's logic without a network: filters, cameras, empty and missing frames."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pytest

from core import zenoh_helper as zh
from core.frames import RGBD, Intrinsics
from schemas.perception import DetectRequest
from services.perception.detector import Box2D
from services.perception.pipeline import Perceiver
from services.perception.service import PerceptionConfig, PerceptionService
from tests.helpers import raycast as rc


class FakeDetector:
    """Says there is an apple wherever the test put one."""

    labels = ("Apple", "Box")

    def __init__(self, boxes: list[Box2D]) -> None:
        self.boxes = boxes

    def detect(self, rgb: npt.NDArray[np.uint8], score_threshold: float) -> list[Box2D]:
        return [b for b in self.boxes if b.score >= score_threshold]


def service(boxes: list[Box2D]) -> PerceptionService:
    svc = PerceptionService(
        PerceptionConfig(fresh_timeout_s=0.2, frames="stream"), detector=FakeDetector(boxes)
    )
    svc.perceiver = Perceiver(FakeDetector(boxes))
    return svc


def apple_frame() -> tuple[RGBD, tuple[float, float, float, float]]:
    cam = rc.look_at((-0.25, -0.1, 1.05), (0.6, 0.0, 0.4))
    depth, mask = rc.scene(rc.plane(cam, 0.4), rc.sphere(cam, (0.55, 0.05, 0.44), 0.04))
    rgb = np.zeros((rc.HEIGHT, rc.WIDTH, 3), np.uint8)
    k = Intrinsics(cam.fx, cam.fy, cam.cx, cam.cy, rc.WIDTH, rc.HEIGHT)
    frame = RGBD("robot_cam", 2.0, rgb, depth, k, cam.world_T_camera)
    return frame, rc.box_of(mask)


def test_detect_measures_what_the_detector_found() -> None:
    frame, box = apple_frame()
    svc = service([Box2D("Apple", 0.9, box)])
    svc.add_frame(frame)
    batch = svc.on_detect(DetectRequest())
    assert batch.camera == "robot_cam"
    assert (batch.width_px, batch.height_px) == (rc.WIDTH, rc.HEIGHT)
    assert batch.intrinsics == frame.intrinsics.pinhole
    assert batch.world_T_camera is not None and len(batch.world_T_camera) == 16
    (d,) = batch.detections
    assert d.label == "Apple"
    assert d.position_m is not None and d.size_m is not None
    np.testing.assert_allclose(d.position_m, (0.55, 0.05, 0.44), atol=0.005)
    np.testing.assert_allclose(d.size_m, (0.08, 0.08, 0.08), atol=0.005)


def test_a_frame_with_nothing_in_it_is_an_empty_list() -> None:
    frame, _ = apple_frame()
    svc = service([])
    svc.add_frame(frame)
    batch = svc.on_detect(DetectRequest(camera="robot_cam"))
    assert batch.detections == []
    assert batch.frame_id == 1


def test_class_filter_keeps_one_label_and_an_unknown_one_lists_the_labels() -> None:
    frame, box = apple_frame()
    svc = service([Box2D("Apple", 0.9, box)])
    svc.add_frame(frame)
    assert svc.on_detect(DetectRequest(class_filter="Box")).detections == []
    assert len(svc.on_detect(DetectRequest(class_filter="Apple")).detections) == 1
    with pytest.raises(zh.RequestError) as info:
        svc.on_detect(DetectRequest(class_filter="Fruit"))
    assert info.value.error.code == "unknown_name"
    assert "Apple, Box" in info.value.error.hint


def test_unknown_camera_and_missing_frames_are_errors() -> None:
    svc = service([])
    with pytest.raises(zh.RequestError) as info:
        svc.on_detect(DetectRequest(camera="wrist"))
    assert "robot_cam" in info.value.error.hint
    with pytest.raises(zh.RequestError) as info:
        svc.on_detect(DetectRequest())
    assert info.value.error.code == "no_frame"


def test_fresh_waits_for_a_newer_frame_and_says_when_none_came() -> None:
    frame, _ = apple_frame()
    svc = service([])
    svc.add_frame(frame)
    with pytest.raises(zh.RequestError) as info:
        svc.on_detect(DetectRequest(fresh=True))
    assert info.value.error.code == "no_fresh_frame"


def test_configured_labels_limit_what_is_reported() -> None:
    frame, box = apple_frame()
    svc = PerceptionService(PerceptionConfig(labels=["Box"], frames="stream"))
    svc.perceiver = Perceiver(FakeDetector([Box2D("Apple", 0.9, box)]))
    svc.add_frame(frame)
    assert svc.on_detect(DetectRequest()).detections == []
    with pytest.raises(zh.RequestError) as info:
        svc.on_detect(DetectRequest(class_filter="Apple"))
    assert info.value.error.hint == "labels: Box"
