"""Write `drawer_apple_frames.npz`: scene 4's robot camera just after the drawer is opened.

    MUJOCO_GL=egl .venv/bin/python tests/data/make_drawer_apple_frames.py

The executor (scene 4, seed 0) drives to the box, opens it, drives to the drawer and opens it;
then twelve frames are sensed through the scene's camera model and the committed detector finds
the apple in each. Kept per frame, cropped to the apple's neighbourhood (the principal point
shifted to match): depth in millimetres (the z16 stream's unit, so exact), the pose the robot
believes its camera at, and the detector's box; and once, where the apple really is (ground
truth, for the test's assertion only).
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import numpy as np

os.environ.setdefault("MUJOCO_GL", "egl")
ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from services.executor.frames import camera_frame  # noqa: E402
from services.perception.detector import TorchDetector  # noqa: E402
from services.perception.pipeline import decode_frame  # noqa: E402
from simulator import names  # noqa: E402
from tests.helpers.executors import make_executor  # noqa: E402

CROP_PX = (96, 28, 170, 102)
"""x0, y0, x1, y1 of the kept window (the apple's box lies well inside it)."""
FRAMES = 12


def main() -> int:
    ex = make_executor(4)
    for step in (
        lambda: ex.navigate_to("box_1"),
        lambda: ex.open_box("box_1"),
        lambda: ex.navigate_to("drawer_1"),
        lambda: ex.open_drawer("drawer_1"),
    ):
        result = step()
        if not result.success:
            print(f"{result.action} failed: {result.reason}", file=sys.stderr)
            return 1
    apple = ex.ground_truth().objects["apple_1"].position_m
    detector = TorchDetector()
    x0, y0, x1, y1 = CROP_PX
    depth_mm, poses, boxes = [], [], []
    fx = fy = cx = cy = 0.0
    while len(depth_mm) < FRAMES:
        frame = decode_frame(camera_frame(ex.sense(names.ROBOT_CAMERA)))
        found = [b for b in detector.detect(frame.rgb, 0.3) if b.label == "Apple"]
        if len(found) != 1:
            continue
        bx0, by0, bx1, by1 = found[0].box_px
        depth_mm.append(np.rint(frame.depth_m[y0:y1, x0:x1] * 1000).astype(np.uint16))
        poses.append(frame.world_T_camera)
        boxes.append((bx0 - x0, by0 - y0, bx1 - x0, by1 - y0))
        fx, fy, cx, cy = frame.intrinsics.pinhole
    ex.world.close()
    out = Path(__file__).with_name("drawer_apple_frames.npz")
    np.savez_compressed(
        out,
        depth_mm=np.array(depth_mm),
        world_T_camera=np.array(poses),
        box_px=np.array(boxes),
        intrinsics=np.array([fx, fy, cx - x0, cy - y0]),
        apple_m=np.array(apple),
    )
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
