"""Frames on the way: the executor keeps a frame of the robot's camera each metre of a drive or
each turn, numbered on, and hands out those after a number (services/executor/frames.py)."""

from __future__ import annotations

import math

from schemas.executor import CameraFrame, WayFramesRequest
from services.executor.frames import WayFrameBuffer, WayFrameConfig


def _frame(stamp: float) -> CameraFrame:
    return CameraFrame("robot_cam", stamp, 1, 1, 1.0, 1.0, 0.5, 0.5, [0.0] * 16, b"\0" * 3, b"")


class _Drive:
    """A base pose moved by hand and a clock, for the buffer to sample."""

    def __init__(self) -> None:
        self.pose = (0.0, 0.0, 0.0)
        self.t = 0.0

    def buffer(self, kept: int = 24) -> WayFrameBuffer:
        return WayFrameBuffer(
            "robot_cam",
            WayFrameConfig(spacing_m=1.0, turn_rad=0.8, kept=kept),
            lambda: _frame(self.t),
            lambda: self.pose,
        )

    def go(self, buf: WayFrameBuffer, x: float, yaw: float = 0.0) -> None:
        self.t += 1.0
        self.pose = (x, 0.0, yaw)
        buf.observe()


def test_a_frame_each_metre_or_turn_of_a_drive_and_none_between_drives() -> None:
    d = _Drive()
    buf = d.buffer()
    d.go(buf, 0.5)  # not driving: nothing
    assert buf.after(WayFramesRequest()).frames == []
    buf.start_drive()  # from x = 0.5
    for x in (1.0, 1.4, 1.6, 2.2, 2.6):  # frames at 1.6 (1.1 m on) and at 2.6 (1.0 m on)
        d.go(buf, x)
    d.go(buf, 2.6, yaw=math.pi / 3)  # a turn of 1.05 rad
    buf.end_drive()
    d.go(buf, 9.0)
    got = buf.after(WayFramesRequest())
    assert [(f.seq, f.frame.stamp_s) for f in got.frames] == [(1, 4.0), (2, 6.0), (3, 7.0)]
    assert got.last_seq == 3
    assert buf.after(WayFramesRequest(after_seq=1)).frames == got.frames[1:]


def test_only_the_newest_are_kept_and_a_new_world_clears_them_not_the_count() -> None:
    d = _Drive()
    buf = d.buffer(kept=2)
    buf.start_drive()
    for x in (1.0, 2.0, 3.0):
        d.go(buf, x)
    assert [f.seq for f in buf.after(WayFramesRequest()).frames] == [2, 3]
    buf.clear()
    assert buf.after(WayFramesRequest()).frames == []
    buf.start_drive()
    d.go(buf, 4.5)
    assert [f.seq for f in buf.after(WayFramesRequest(after_seq=3)).frames] == [4]
