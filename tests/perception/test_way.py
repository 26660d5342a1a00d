"""Way frames perceived while the robot drives (services/perception/way.py): a detect_way after
the prefetch perceives nothing again and answers the same batches; a frame it has no batch of,
a number reused with another stamp and an executor that restarted are perceived anew."""

from __future__ import annotations

import numpy as np

from core.frames import RGBD
from schemas.executor import CameraFrame, WayFrame, WayFrames
from schemas.perception import DetectionBatch
from services.perception.way import WayFrameBatches


def _frame(stamp_s: float) -> CameraFrame:
    return CameraFrame(
        "robot_cam",
        stamp_s,
        4,
        3,
        10.0,
        10.0,
        2.0,
        1.5,
        list(np.eye(4).reshape(-1)),
        b"\x07" * 36,
        np.full((3, 4), 1.25, "<f4").tobytes(),
    )


class _Executor:
    """Keeps way frames numbered on (`kept` of them, like the executor's buffer)."""

    def __init__(self) -> None:
        self.frames: list[WayFrame] = []
        self.last_seq = 0

    def keep(self, stamp_s: float) -> None:
        self.last_seq += 1
        self.frames.append(WayFrame(self.last_seq, _frame(stamp_s)))

    def restart(self) -> None:
        self.frames, self.last_seq = [], 0

    def fetch(self, camera: str, after_seq: int) -> WayFrames:
        assert camera == "robot_cam"
        return WayFrames([f for f in self.frames if f.seq > after_seq], self.last_seq)


class _Perceiver:
    def __init__(self) -> None:
        self.perceived: list[tuple[int, float]] = []

    def __call__(self, frame: RGBD) -> DetectionBatch:
        self.perceived.append((frame.frame_id, frame.stamp_s))
        return DetectionBatch(camera=frame.camera, stamp_s=frame.stamp_s, frame_id=frame.frame_id)


def test_frames_perceived_during_the_drive_are_not_perceived_again() -> None:
    ex, perceiver = _Executor(), _Perceiver()
    way = WayFrameBatches(ex.fetch, perceiver)
    assert way.prefetch("robot_cam") == 0  # the first call learns where the executor is
    ex.keep(1.0)
    ex.keep(2.0)
    assert way.prefetch("robot_cam") == 2
    ex.keep(3.0)  # kept after the last prefetch: the detect perceives it
    reply = way.detect_way("robot_cam", 0)
    assert [b.stamp_s for b in reply.batches] == [1.0, 2.0, 3.0]
    assert reply.last_seq == 3
    assert perceiver.perceived == [(1, 1.0), (2, 2.0), (3, 3.0)]
    assert way.prefetch("robot_cam") == 0  # nothing new since
    assert way.detect_way("robot_cam", 2).batches[0].stamp_s == 3.0
    assert len(perceiver.perceived) == 3
    assert way.prefetched == 2


def test_frames_kept_before_perception_started_wait_for_a_detect() -> None:
    """A perception restarted mid-run does not perceive the whole backlog at once: only the
    frames a detect asks for, and those kept from then on."""
    ex, perceiver = _Executor(), _Perceiver()
    for stamp in (1.0, 2.0, 3.0):
        ex.keep(stamp)
    way = WayFrameBatches(ex.fetch, perceiver)
    assert way.prefetch("robot_cam") == 0
    assert perceiver.perceived == []
    ex.keep(4.0)
    assert way.prefetch("robot_cam") == 1
    assert [b.stamp_s for b in way.detect_way("robot_cam", 2).batches] == [3.0, 4.0]
    assert perceiver.perceived == [(4, 4.0), (3, 3.0)]


def test_an_executor_that_restarted_has_its_frames_perceived_anew() -> None:
    ex, perceiver = _Executor(), _Perceiver()
    way = WayFrameBatches(ex.fetch, perceiver)
    way.prefetch("robot_cam")
    for stamp in (1.0, 2.0, 3.0):
        ex.keep(stamp)
    way.prefetch("robot_cam")
    ex.restart()
    ex.keep(0.5)  # number 1 again, another frame
    assert way.prefetch("robot_cam") == 1
    ex.restart()
    ex.keep(0.7)  # number 1 once more: a batch is used only with its frame's stamp
    assert [b.stamp_s for b in way.detect_way("robot_cam", 0).batches] == [0.7]
    assert perceiver.perceived[3:] == [(1, 0.5), (1, 0.7)]


def test_only_the_newest_batches_are_kept() -> None:
    ex, perceiver = _Executor(), _Perceiver()
    way = WayFrameBatches(ex.fetch, perceiver, keep=2)
    way.prefetch("robot_cam")
    for stamp in (1.0, 2.0, 3.0):
        ex.keep(stamp)
    way.prefetch("robot_cam")
    way.detect_way("robot_cam", 1)  # the newest two: kept
    assert len(perceiver.perceived) == 3
    way.detect_way("robot_cam", 0)  # the first one's batch was let go: perceived again
    assert perceiver.perceived[3] == (1, 1.0)
