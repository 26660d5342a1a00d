"""Frames on the way, end to end: the executor keeps frames of the robot's camera while it drives,
and perception detects in each of them, oldest first, for the knowledge base's detect."""

from __future__ import annotations

from pathlib import Path

import pytest

from core import zenoh_helper as zh
from schemas import executor as ex
from schemas.common import full_key
from schemas.perception import DETECT_WAY_KEY, DetectWayReply, DetectWayRequest
from tests.helpers.processes import running

pytestmark = [pytest.mark.integration, pytest.mark.slow]


def test_perception_detects_in_the_frames_a_drive_left_each_once(tmp_path: Path) -> None:
    with running(tmp_path, ["executor", "perception"], {"executor": ["--scene", "4"]}) as up:
        assert up.session is not None

        def call(suffix: str, request: object, reply: type[object], timeout_s: float) -> object:
            return zh.call(up.session, full_key("artprof", suffix), request, reply, timeout_s)

        before = call(DETECT_WAY_KEY, DetectWayRequest(), DetectWayReply, 20.0)
        assert isinstance(before, DetectWayReply) and before.batches == []  # no drive yet
        drive = call(
            ex.NAVIGATE_TO_KEY, ex.NavigateToRequest(target="box_1"), ex.ActionResult, 60.0
        )
        assert isinstance(drive, ex.ActionResult) and drive.success, drive
        way = call(DETECT_WAY_KEY, DetectWayRequest(after_seq=0), DetectWayReply, 20.0)
        assert isinstance(way, DetectWayReply)
        assert len(way.batches) >= 2 and way.last_seq == len(way.batches)
        stamps = [b.stamp_s for b in way.batches]
        assert stamps == sorted(stamps) and stamps[-1] < drive.stamp_s
        assert all(b.world_T_camera is not None for b in way.batches)
        # the box came into view as the robot turned and drove to it
        assert any(d.label == "Box" for b in way.batches for d in b.detections)
        again = call(DETECT_WAY_KEY, DetectWayRequest(after_seq=way.last_seq), DetectWayReply, 20.0)
        assert isinstance(again, DetectWayReply) and again.batches == []
