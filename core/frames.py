"""One camera's RGB-D frame in memory, as the simulator renders it and as perception decodes it
from a `CameraFrame` message: the same type on both sides of the wire, so that a frame rendered
in process (a benchmark, an evaluation, a test) goes to the perceiver as it is."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt


@dataclass(frozen=True)
class Intrinsics:
    """Pinhole intrinsics of an image, pixels."""

    fx: float
    fy: float
    cx: float
    cy: float
    width: int
    height: int

    @property
    def pinhole(self) -> tuple[float, float, float, float]:
        """fx, fy, cx, cy (what a `DetectionBatch` carries)."""
        return (self.fx, self.fy, self.cx, self.cy)


@dataclass(frozen=True)
class RGBD:
    """One RGB-D frame of a camera."""

    camera: str
    stamp_s: float
    """Simulated (or sensor) time of the frame."""
    rgb: npt.NDArray[np.uint8]
    """H x W x 3."""
    depth_m: npt.NDArray[np.float32]
    """H x W, metres along the optical axis."""
    intrinsics: Intrinsics
    world_T_camera: npt.NDArray[np.float64]
    """4 x 4, OpenCV optical frame (x right, y down, z forward) in the world."""
    self_mask: npt.NDArray[np.bool_] | None = None
    """H x W, True where the camera sees the robot itself (the sender's self-filter); None when
    not computed."""
    frame_id: int = 0
    """The receiver's count of the frames of this camera (0 where nobody counts)."""
    received_s: float = 0.0
    """Monotonic time the receiving process got it (for `fresh`); 0 for a frame rendered here."""
