"""The frames the executor sends: a rendered frame's message (`camera_frame`), and the frames on
the way, what the robot's camera shows while it drives (issue 27 part 5, issue 28).

A drive passes tables, boxes and drawers it does not stop at, and the robot's camera sees them.
The perception stream samples frames at a wall-clock rate, so the faster a run goes, the fewer
of them it sees. So the executor keeps a frame of the robot's camera every `spacing_m` of travel
or `turn_rad` of turn while a `navigate_to` runs, counted in simulated motion however fast it
runs, the newest `kept` of them, each with a sequence number that never restarts in the process
(a reset clears the frames, not the count). `executor/way_frames` hands out those after a number
(`schemas.executor.WayFramesRequest`). The knowledge base's detect has perception look at them,
oldest first, before the newest frame (`perception/detect_way`), so a table passed on the way
counts as seen and an apple on it is found without a stop.
"""

from __future__ import annotations

import math
import threading
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from core.frames import RGBD
from schemas.executor import CameraFrame, WayFrame, WayFrames, WayFramesRequest

Pose = tuple[float, float, float]


def camera_frame(frame: RGBD) -> CameraFrame:
    """The message of a rendered frame: intrinsics, pose and raw image bytes."""
    k = frame.intrinsics
    return CameraFrame(
        camera=frame.camera,
        stamp_s=frame.stamp_s,
        width=k.width,
        height=k.height,
        fx=k.fx,
        fy=k.fy,
        cx=k.cx,
        cy=k.cy,
        world_T_camera=[float(v) for v in frame.world_T_camera.flatten()],
        rgb=frame.rgb.tobytes(),
        depth_m=frame.depth_m.astype("<f4").tobytes(),
        self_mask=b"" if frame.self_mask is None else np.packbits(frame.self_mask).tobytes(),
    )


@dataclass(frozen=True)
class WayFrameConfig:
    spacing_m: float = 1.0
    """A frame each this much travel of the base (0: none kept)."""
    turn_rad: float = 0.8
    """Or each this much turn (about the camera's horizontal field of view, 1.2 rad, less a
    third of overlap)."""
    kept: int = 24
    """The newest this many are kept (a long drive's, at 1 m apart)."""


class WayFrameBuffer:
    """The way frames of one camera. `observe` runs on the sim thread after physics steps;
    `after` answers queries from any thread."""

    def __init__(
        self,
        camera: str,
        config: WayFrameConfig,
        sense: Callable[[], CameraFrame],
        pose: Callable[[], Pose],
    ) -> None:
        self.camera = camera
        self.config = config
        self._sense = sense
        self._pose = pose
        self._frames: deque[WayFrame] = deque(maxlen=max(config.kept, 1))
        self._lock = threading.Lock()
        self._seq = 0
        self._last: Pose | None = None
        """Where the base was at the last frame of this drive; None: not driving."""

    @property
    def enabled(self) -> bool:
        return self.config.spacing_m > 0 and self.config.kept > 0

    def start_drive(self) -> None:
        """A `navigate_to` starts: frames count from where the base stands (the frame after
        the action before shows what is seen from here)."""
        if self.enabled:
            self._last = self._pose()

    def end_drive(self) -> None:
        self._last = None

    def clear(self) -> None:
        """A new world: what the old one showed is kept no more."""
        with self._lock:
            self._frames.clear()
        self._last = None

    def observe(self, _world: object = None) -> None:
        """After a physics step chunk: a frame when the base has gone far enough or turned."""
        if self._last is None:
            return
        x, y, yaw = self._pose()
        lx, ly, lyaw = self._last
        turned = abs(math.remainder(yaw - lyaw, math.tau))
        if math.hypot(x - lx, y - ly) < self.config.spacing_m and turned < self.config.turn_rad:
            return
        self._last = (x, y, yaw)
        frame = self._sense()
        with self._lock:
            self._seq += 1
            self._frames.append(WayFrame(seq=self._seq, frame=frame))

    def after(self, req: WayFramesRequest) -> WayFrames:
        """The frames kept after `req.after_seq`, oldest first, and the newest number given."""
        with self._lock:
            frames = [f for f in self._frames if f.seq > req.after_seq]
            return WayFrames(frames=frames, last_seq=self._seq)
