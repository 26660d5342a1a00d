"""Frames from the executor are checked before use; a bad one is refused with its reason."""

from __future__ import annotations

import numpy as np
import pytest

from schemas.executor import CameraFrame
from services.perception.pipeline import FrameError, decode_frame


def frame(width: int = 8, height: int = 6, **change: object) -> CameraFrame:
    msg = CameraFrame(
        camera="robot_cam",
        stamp_s=1.5,
        width=width,
        height=height,
        fx=10.0,
        fy=10.0,
        cx=width / 2,
        cy=height / 2,
        world_T_camera=list(np.eye(4).reshape(-1)),
        rgb=np.full((height, width, 3), 7, np.uint8).tobytes(),
        depth_m=np.full((height, width), 1.25, "<f4").tobytes(),
    )
    for k, v in change.items():
        setattr(msg, k, v)
    return msg


def test_a_good_frame_becomes_arrays() -> None:
    f = decode_frame(frame(), frame_id=3)
    assert f.rgb.shape == (6, 8, 3) and f.rgb[0, 0, 0] == 7
    assert f.depth_m.shape == (6, 8) and f.depth_m[2, 2] == pytest.approx(1.25)
    assert f.intrinsics.pinhole == (10.0, 10.0, 4.0, 3.0)
    assert (f.intrinsics.width, f.intrinsics.height) == (8, 6)
    assert f.frame_id == 3


@pytest.mark.parametrize(
    ("change", "says"),
    [
        ({"rgb": b"\x00" * 10}, "rgb has 10 bytes"),
        ({"depth_m": b"\x00" * 12}, "depth has 12 bytes"),
        ({"width": 0}, "frame size"),
        ({"world_T_camera": [1.0, 0.0]}, "world_T_camera has 2"),
        ({"fx": 0.0}, "bad intrinsics"),
    ],
)
def test_a_bad_frame_is_refused_with_its_reason(change: dict[str, object], says: str) -> None:
    with pytest.raises(FrameError, match=says):
        decode_frame(frame(**change))
