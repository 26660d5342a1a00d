"""One RGB-D frame in, one `DetectionBatch` out: decode, detect, measure; timed per stage."""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from core.frames import RGBD, Intrinsics
from schemas.executor import CameraFrame
from schemas.perception import Detection, DetectionBatch
from services.perception import geometry, pinhole
from services.perception.detector import Box2D, Detector
from services.perception.labels import SEE_THROUGH, shape_of


class FrameError(Exception):
    """A published frame that cannot be used (wrong dimensions or encoding)."""


MAX_SIDE_PX = 4096


def decode_frame(msg: CameraFrame, frame_id: int = 0) -> RGBD:
    """Check and view a `CameraFrame`'s bytes as arrays; raises FrameError saying what is wrong."""
    w, h = msg.width, msg.height
    if not (0 < w <= MAX_SIDE_PX and 0 < h <= MAX_SIDE_PX):
        raise FrameError(f"frame size {w} x {h} px is outside 1..{MAX_SIDE_PX}")
    if len(msg.rgb) != w * h * 3:
        raise FrameError(f"rgb has {len(msg.rgb)} bytes; {w} x {h} x 3 uint8 needs {w * h * 3}")
    if len(msg.depth_m) != w * h * 4:
        raise FrameError(f"depth has {len(msg.depth_m)} bytes; {w} x {h} float32 needs {w * h * 4}")
    if len(msg.world_T_camera) != 16:
        raise FrameError(f"world_T_camera has {len(msg.world_T_camera)} values; needs 16")
    if not all(np.isfinite([msg.fx, msg.fy, msg.cx, msg.cy])) or msg.fx <= 0 or msg.fy <= 0:
        raise FrameError(f"bad intrinsics fx={msg.fx} fy={msg.fy} cx={msg.cx} cy={msg.cy}")
    mask_bytes = (w * h + 7) // 8
    if msg.self_mask and len(msg.self_mask) != mask_bytes:
        raise FrameError(
            f"self_mask has {len(msg.self_mask)} bytes; {w} x {h} packed bits need {mask_bytes}"
        )
    self_mask = None
    if msg.self_mask:
        bits = np.unpackbits(np.frombuffer(msg.self_mask, np.uint8), count=w * h)
        self_mask = bits.reshape(h, w).astype(bool)
    rgb = np.frombuffer(msg.rgb, np.uint8).reshape(h, w, 3)
    depth = np.frombuffer(msg.depth_m, "<f4").reshape(h, w)
    pose = np.array(msg.world_T_camera, dtype=np.float64).reshape(4, 4)
    return RGBD(
        camera=msg.camera,
        stamp_s=msg.stamp_s,
        rgb=rgb,
        depth_m=depth,
        intrinsics=Intrinsics(msg.fx, msg.fy, msg.cx, msg.cy, w, h),
        world_T_camera=pose,
        self_mask=self_mask,
        frame_id=frame_id,
        received_s=time.monotonic(),
    )


@dataclass
class Timings:
    """Seconds spent per stage of one frame."""

    inference_s: float = 0.0
    geometry_s: float = 0.0


@dataclass
class Perceiver:
    """A detector plus the geometry: what the service runs per frame."""

    detector: Detector
    score_threshold: float = 0.3
    """Detections below this confidence are dropped."""
    last: Timings = field(default_factory=Timings)

    def perceive(self, frame: RGBD, labels: set[str] | None = None) -> DetectionBatch:
        """Detections of `frame` (only `labels` when given), each measured from depth."""
        t0 = time.perf_counter()
        boxes = self.detector.detect(frame.rgb, self.score_threshold)
        if labels is not None:
            boxes = [b for b in boxes if b.label in labels]
        inference_s = time.perf_counter() - t0
        batch = self.measure(frame, boxes)
        self.last.inference_s = inference_s
        return batch

    def measure(self, frame: RGBD, boxes: list[Box2D]) -> DetectionBatch:
        """The batch of `boxes` found in `frame`, each measured from its depth. With the
        sender's self-filter mask, a box mostly on the robot's own body is dropped (the arm
        itself, or what it hides too well to measure) and the robot's pixels are left out of
        every measurement."""
        t1 = time.perf_counter()
        if frame.self_mask is not None:
            boxes = [b for b in boxes if _self_share(frame.self_mask, b.box_px) <= SELF_SHARE_MAX]
        k = frame.intrinsics
        camera = pinhole.Camera(k.fx, k.fy, k.cx, k.cy, frame.world_T_camera)
        detections = [self._measure(frame, camera, b, boxes) for b in boxes]
        self.last = Timings(inference_s=0.0, geometry_s=time.perf_counter() - t1)
        h, w = frame.depth_m.shape
        return DetectionBatch(
            stamp_s=frame.stamp_s,
            camera=frame.camera,
            detections=detections,
            frame_id=frame.frame_id,
            width_px=w,
            height_px=h,
            intrinsics=frame.intrinsics.pinhole,
            world_T_camera=[float(v) for v in frame.world_T_camera.reshape(-1)],
            occluded_px=[] if frame.self_mask is None else occluded_boxes(frame.self_mask),
        )

    def _measure(
        self, frame: RGBD, camera: pinhole.Camera, box: Box2D, others: list[Box2D]
    ) -> Detection:
        inside = [o.box_px for o in others if o is not box and _contained(o.box_px, box.box_px)]
        m = geometry.measure(
            frame.depth_m,
            camera,
            box.box_px,
            shape_of(box.label),
            inside,
            frame.rgb,
            frame.self_mask,
            see_through=box.label in SEE_THROUGH,
        )
        return Detection(
            label=box.label,
            score=round(box.score, 4),
            box_px=tuple(round(v, 1) for v in box.box_px),  # type: ignore[arg-type]
            position_m=None if m is None else tuple(round(v, 4) for v in m.position_m),  # type: ignore[arg-type]
            size_m=None if m is None else tuple(round(v, 4) for v in m.size_m),  # type: ignore[arg-type]
        )


SELF_SHARE_MAX = 0.5
"""A detection whose box is more than this share the robot's own body is not measured."""


OCCLUSION_CELL_PX = 16
"""The self-filter's mask is reported to consumers on a grid of this many pixels a side ..."""
OCCLUSION_CELL_SHARE = 0.25
"""... a cell counting as hidden when this share of it is the robot."""


def occluded_boxes(mask: npt.NDArray[np.bool_]) -> list[tuple[float, float, float, float]]:
    """The self-filter's mask as a few boxes for `DetectionBatch.occluded_px`: the grid cells
    that are mostly the robot, merged along each row of cells."""
    h, w = mask.shape
    c = OCCLUSION_CELL_PX
    rows, cols = -(-h // c), -(-w // c)
    padded = np.zeros((rows * c, cols * c), dtype=np.float32)
    padded[:h, :w] = mask
    share = padded.reshape(rows, c, cols, c).mean(axis=(1, 3))
    hidden = share >= OCCLUSION_CELL_SHARE
    out: list[tuple[float, float, float, float]] = []
    for r in range(rows):
        col = 0
        while col < cols:
            if not hidden[r, col]:
                col += 1
                continue
            start = col
            while col < cols and hidden[r, col]:
                col += 1
            box = (start * c, r * c, min(col * c, w), min((r + 1) * c, h))
            out.append(tuple(float(v) for v in box))  # type: ignore[arg-type]
    return out


def _self_share(mask: npt.NDArray[np.bool_], box_px: tuple[float, float, float, float]) -> float:
    """The share of the box's pixels the self-filter marks as the robot."""
    h, w = mask.shape
    x0, y0 = max(int(box_px[0]), 0), max(int(box_px[1]), 0)
    x1, y1 = min(int(np.ceil(box_px[2])), w), min(int(np.ceil(box_px[3])), h)
    if x1 <= x0 or y1 <= y0:
        return 0.0
    return float(mask[y0:y1, x0:x1].mean())


def _contained(
    inner: tuple[float, float, float, float], outer: tuple[float, float, float, float]
) -> bool:
    """Most of `inner` lies in `outer`, and it is the smaller box (an apple on the plate)."""
    ix0, iy0, ix1, iy1 = inner
    ox0, oy0, ox1, oy1 = outer
    area_i = max(ix1 - ix0, 0) * max(iy1 - iy0, 0)
    area_o = max(ox1 - ox0, 0) * max(oy1 - oy0, 0)
    if area_i <= 0 or area_i >= 0.7 * area_o:
        return False
    w = max(min(ix1, ox1) - max(ix0, ox0), 0)
    h = max(min(iy1, oy1) - max(iy0, oy0), 0)
    return w * h >= 0.6 * area_i
