"""Perception leaves the robot's own body out: a detection mostly on it is dropped, and its
pixels count as no depth in every measurement."""

from __future__ import annotations

import dataclasses

import numpy as np

from services.executor.actions import Executor
from services.executor.frames import camera_frame
from services.perception.detector import Box2D
from services.perception.pipeline import Perceiver, decode_frame, occluded_boxes
from simulator import names
from tests.helpers.executors import make_executor


class _NoDetector:
    labels = ["Orange"]

    def detect(self, rgb: np.ndarray, score_threshold: float) -> list[Box2D]:
        return []


def _box_on_the_robot(mask: np.ndarray, side_px: int = 12) -> tuple[float, float, float, float]:
    """A square box wholly on the robot's pixels (the arm's home pose crosses the view)."""
    h, w = mask.shape
    for y in range(0, h - side_px, 2):
        for x in range(0, w - side_px, 2):
            if mask[y : y + side_px, x : x + side_px].all():
                return (float(x), float(y), float(x + side_px), float(y + side_px))
    raise AssertionError("no patch of the robot in view")


def test_a_detection_on_the_robot_is_dropped_and_measured_without_the_filter() -> None:
    ex: Executor = make_executor(1)
    try:
        frame = decode_frame(camera_frame(ex.sense(names.ROBOT_CAMERA)))
    finally:
        ex.world.close()
    assert frame.self_mask is not None
    box = Box2D("Orange", 0.9, _box_on_the_robot(frame.self_mask))
    perceiver = Perceiver(_NoDetector())  # type: ignore[arg-type]
    assert perceiver.measure(frame, [box]).detections == []
    unfiltered = perceiver.measure(dataclasses.replace(frame, self_mask=None), [box])
    (orange,) = unfiltered.detections
    assert orange.position_m is not None  # the arm's own depth would have placed an "orange"


def test_the_mask_reaches_the_knowledge_base_as_boxes_of_the_cells_it_fills() -> None:
    mask = np.zeros((240, 320), bool)
    mask[100:140, 20:200] = True  # an arm across the view
    mask[0:3, 300:320] = True  # a sliver: 3/16 of its cells, under a quarter
    # 16 px cells: rows 96..144 (12, 16 and 12 of 16 rows), columns 16..208 (12 of the first
    # column's 16, 8 of the last's): every cell at least a quarter robot, one box per row
    assert occluded_boxes(mask) == [
        (16.0, 96.0, 208.0, 112.0),
        (16.0, 112.0, 208.0, 128.0),
        (16.0, 128.0, 208.0, 144.0),
    ]
