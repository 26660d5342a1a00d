"""Way frames perceived while the robot still drives (issue 28).

The executor keeps a frame of the robot's camera each metre of a drive (`executor/way_frames`,
docs/executor.md "Frames on the way"), and the knowledge base's detect has perception look at
those it has not had before the newest frame (`perception/detect_way`). Perceived only then, the
frames of a drive cost the check after it about 30 ms each, while the second core sat idle during
the drive. So perception asks the executor for new way frames a few times a second and perceives
them as they come (`WayFrames.prefetch`, on the service's prefetch thread); a `detect_way` then
answers from those batches and perceives only the frames it has none of. The frames and their
batches are the same either way: the executor stays the one that says which frames there are,
and a batch is used for a frame only with that frame's number and stamp.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable

from core.frames import RGBD
from schemas.executor import WayFrames
from schemas.perception import DetectionBatch, DetectWayReply
from services.perception.pipeline import decode_frame

SKIP_TO_NEWEST = 2**62
"""An `after_seq` beyond any number: the reply holds no frames, only the newest number."""
Fetch = Callable[[str, int], WayFrames]
"""The way frames of a camera numbered after a number (`executor/way_frames`); raises when the
executor serves none."""


class WayFrameBatches:
    """The batches of way frames perceived so far, the newest `keep` of them."""

    def __init__(
        self, fetch: Fetch, perceive: Callable[[RGBD], DetectionBatch], keep: int = 48
    ) -> None:
        self._fetch = fetch
        self._perceive = perceive
        self._keep = keep
        self._batches: OrderedDict[tuple[str, int], DetectionBatch] = OrderedDict()
        self._newest: dict[str, int] = {}
        self._lock = threading.Lock()
        self.prefetched = 0
        """Way frames perceived before a detect asked for them."""

    def prefetch(self, camera: str) -> int:
        """Perceive the way frames kept since the newest one perceived; how many there were. The
        first call only learns the executor's newest number: frames kept before perception
        started (a restart mid-run) are perceived when a detect asks for them, not all at once."""
        with self._lock:
            newest = self._newest.get(camera)
        if newest is None:
            way = self._fetch(camera, SKIP_TO_NEWEST)  # no frames, and the newest number
            with self._lock:
                self._newest.setdefault(camera, way.last_seq)
            return 0
        way = self._fetch(camera, newest)
        if way.last_seq < newest:  # the executor restarted: its numbers start again
            with self._lock:
                self._forget(camera)
            way = self._fetch(camera, 0)
        for f in way.frames:
            self._batch(camera, decode_frame(f.frame, frame_id=f.seq))
        with self._lock:
            self.prefetched += len(way.frames)
            self._newest[camera] = max(self._newest.get(camera, 0), way.last_seq)
        return len(way.frames)

    def detect_way(self, camera: str, after_seq: int) -> DetectWayReply:
        """The batch of each way frame after `after_seq`, oldest first (perceived now for the
        frames the prefetch has not had yet)."""
        way = self._fetch(camera, after_seq)
        frames = [decode_frame(f.frame, frame_id=f.seq) for f in way.frames]
        reply = DetectWayReply([self._batch(camera, f) for f in frames], way.last_seq)
        with self._lock:
            if after_seq <= self._newest.get(camera, 0) <= way.last_seq:
                self._newest[camera] = way.last_seq  # the prefetch has them all now
        return reply

    def _batch(self, camera: str, frame: RGBD) -> DetectionBatch:
        key = (camera, frame.frame_id)
        with self._lock:
            batch = self._batches.get(key)
        if batch is not None and batch.stamp_s == frame.stamp_s:
            return batch
        batch = self._perceive(frame)
        with self._lock:
            self._batches[key] = batch
            while len(self._batches) > self._keep:
                self._batches.popitem(last=False)
        return batch

    def _forget(self, camera: str) -> None:
        for key in [k for k in self._batches if k[0] == camera]:
            del self._batches[key]
        self._newest.pop(camera, None)
