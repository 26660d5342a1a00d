"""The perception service: detections from the executor's RGB-D frames, on request and as a stream.

Frames come one of two ways (`frames`). `request`, the default: each frame perception uses is
asked of the executor (`executor/frame`), rendered for it at the next physics step, so the
camera renders only what is perceived and a detect sees the world as it is once asked (never a
frame from before the action that just ended). `stream`: it subscribes to
`executor/frames/<camera>` for its cameras and keeps the newest frame of each, for a robot that
only publishes frames. `perception/detect` answers a `DetectRequest` with the `DetectionBatch` of
that frame; `perception/detections` carries a batch per new frame at a configurable rate (the
paper's `object_detect_listener`). `perception/detect_way` gives the batches of the frames the
executor kept on the robot's way, perceived while it drove (`services/perception/way.py`).
Detections come from pixels and depth only.
"""

from __future__ import annotations

import dataclasses
import logging
import os
import threading
import time

import msgspec
import numpy as np
import zenoh

from core import zenoh_helper as zh
from core.frames import RGBD
from core.service_base import ServiceBase
from schemas.common import Ping, Pong
from schemas.executor import (
    CAMERA_NAMES,
    FRAME_KEY,
    FRAME_REQUEST_KEY,
    WAY_FRAMES_KEY,
    CameraFrame,
    FrameRequest,
    WayFrames,
    WayFramesRequest,
    frame_key,
)
from schemas.perception import (
    DETECT_KEY,
    DETECT_WAY_KEY,
    DETECTIONS_KEY,
    PING_KEY,
    DetectionBatch,
    DetectRequest,
    DetectWayReply,
    DetectWayRequest,
)
from services.perception.detector import Detector, build_detector
from services.perception.pipeline import FrameError, Perceiver, decode_frame
from services.perception.way import WayFrameBatches

log = logging.getLogger(__name__)

SERVICE_NAME = "perception"
WAY_PREFETCH_BACKOFF_S = 1.0
"""How long the way-frame prefetch waits after the executor served none."""
WARM_UP_FRAME_SHAPE = (240, 320, 3)
"""The frame the detector runs once at start (the executor's default robot-camera size)."""


class PerceptionConfig(msgspec.Struct, forbid_unknown_fields=True):
    """Everything the perception service needs; built once by `main()`."""

    zenoh: zh.ZenohOptions = msgspec.field(default_factory=zh.ZenohOptions)
    """How to join the Zenoh network, and the key prefix."""
    backend: str = "onnx"
    """Detector backend: `onnx` (onnxruntime: the committed CenterNet exported, `weights/
    centernet.onnx`, the same boxes as torch and faster on a CPU) or `torch`."""
    model_path: str | None = None
    """ONNX model or weights (`.pt`); None is the committed `weights/centernet.onnx` (`.pt`)."""
    label_map_path: str | None = None
    """JSON label map of an ONNX model; None looks beside the model (`<model>.json`)."""
    threads: int = 2
    """CPU threads of the detector."""
    score_threshold: float = 0.3
    """Detections below this confidence are dropped."""
    labels: list[str] | None = None
    """Report only these labels (e.g. leave out the furniture the semantic map already has);
    None reports every label the detector knows."""
    cameras: list[str] = msgspec.field(default_factory=lambda: list(CAMERA_NAMES))
    """Cameras whose frames are kept (executor names, `robot_cam`, `overview_cam`)."""
    stream_camera: str = "robot_cam"
    """Camera whose frames the asynchronous mode publishes detections of."""
    stream_rate_hz: float = 2.0
    """Most batches per second on `perception/detections`; 0 turns the stream off."""
    fresh_timeout_s: float = 2.0
    """How long a detect waits for its frame (`fresh` in `stream`, every one in `request`)."""
    way_prefetch_hz: float = 20.0
    """How often (per wall second) to ask the executor for the way frames it kept since the
    last and perceive them while the robot still drives; 0: only when a detect asks for them."""
    frames: str = "request"
    """`request`: ask the executor for each frame used (`executor/frame`), rendered then;
    `stream`: subscribe to `executor/frames/<camera>` and use the newest held."""


class PerceptionService(ServiceBase):
    """Serves `detect`, publishes the detection stream; one Perceiver shared under a lock."""

    def __init__(self, config: PerceptionConfig, detector: Detector | None = None) -> None:
        super().__init__(config.zenoh)
        self.config = config
        self._detector = detector
        self.perceiver: Perceiver | None = None
        self._publisher: zenoh.Publisher | None = None
        self._frames: dict[str, RGBD] = {}
        self._frame_counts: dict[str, int] = {}
        self._frames_changed = threading.Condition()
        self._perceive_lock = threading.Lock()
        self._stop = threading.Event()
        self._stream_thread: threading.Thread | None = None
        self._threads: list[threading.Thread] = []
        self.way = WayFrameBatches(self._fetch_way, self.perceive)
        self._started_s = time.monotonic()
        self.dropped_frames = 0
        self.published = 0

    # ------------------------------------------------------------------ lifecycle

    def start(self) -> None:
        """Load the detector, subscribe to frames, serve, start the stream, declare readiness."""
        detector = self._detector or build_detector(
            self.config.backend,
            self.config.model_path,
            self.config.label_map_path,
            self.config.threads,
        )
        unknown = sorted(set(self.config.labels or []) - set(detector.labels))
        if unknown:
            raise ValueError(
                f"labels {', '.join(unknown)} are not the detector's: {', '.join(detector.labels)}"
            )
        self.perceiver = Perceiver(detector, self.config.score_threshold)
        # one inference before readiness: the runtime's first run allocates its buffers (40 ms
        # here), which the first detect of a run would otherwise wait for
        detector.detect(np.zeros(WARM_UP_FRAME_SHAPE, dtype=np.uint8), 1.0)
        self.open_session()
        if self.config.frames == "stream":
            for camera in self.config.cameras:
                self.subscribe(frame_key(camera), self._on_frame)
        self.serve(DETECT_KEY, DetectRequest, self.on_detect)
        self.serve(DETECT_WAY_KEY, DetectWayRequest, self.on_detect_way)
        self.serve(PING_KEY, Ping, self.on_ping)
        if self.config.stream_rate_hz > 0:
            self._publisher = self.publisher(DETECTIONS_KEY)
            self._stream_thread = threading.Thread(
                target=self._stream, name="perception-stream", daemon=True
            )
            self._stream_thread.start()
        if self.config.way_prefetch_hz > 0:
            thread = threading.Thread(target=self._prefetch_way, name="way-prefetch", daemon=True)
            thread.start()
            self._threads.append(thread)
        self.declare_alive(SERVICE_NAME)
        log.info(
            "perception ready under %s/ (%s detector, %d labels, stream %.1f Hz)",
            self.prefix,
            self.config.backend,
            len(detector.labels),
            self.config.stream_rate_hz,
        )

    def _stop_work(self) -> None:
        """Stop the detection stream's thread."""
        self._stop.set()
        with self._frames_changed:
            self._frames_changed.notify_all()
        if self._stream_thread is not None:
            self._stream_thread.join(timeout=5.0)
            self._stream_thread = None
        for thread in self._threads:
            thread.join(timeout=5.0)
        self._threads.clear()
        self._publisher = None

    # ------------------------------------------------------------------ frames

    def _on_frame(self, sample: zenoh.Sample) -> None:
        """Keep the newest valid frame per camera; drop a bad one with its reason."""
        try:
            msg = zh.decode_sample(sample, CameraFrame)
            if msg.camera not in self.config.cameras:
                return
            count = self._frame_counts.get(msg.camera, 0) + 1
            frame = decode_frame(msg, frame_id=count)
        except (msgspec.DecodeError, msgspec.ValidationError, FrameError) as exc:
            self.dropped_frames += 1
            if self.dropped_frames <= 10 or self.dropped_frames % 100 == 0:
                log.warning("dropped frame %d on %s: %s", self.dropped_frames, sample.key_expr, exc)
            return
        with self._frames_changed:
            self._frame_counts[msg.camera] = count
            self._frames[msg.camera] = frame
            self._frames_changed.notify_all()

    def add_frame(self, frame: RGBD) -> None:
        """Hand a frame in directly (tests and benchmarks without an executor)."""
        with self._frames_changed:
            count = self._frame_counts.get(frame.camera, 0) + 1
            self._frame_counts[frame.camera] = count
            self._frames[frame.camera] = dataclasses.replace(
                frame, frame_id=count, received_s=time.monotonic()
            )
            self._frames_changed.notify_all()

    def resolve_camera(self, name: str) -> str:
        """An executor camera name; `robot` is accepted for `robot_cam`."""
        if name in self.config.cameras:
            return name
        if f"{name}_cam" in self.config.cameras:
            return f"{name}_cam"
        raise zh.RequestError(
            "unknown_name",
            f"unknown camera {name!r}",
            hint=f"cameras: {', '.join(self.config.cameras)}",
        )

    def request_frame(self, camera: str, timeout_s: float) -> RGBD:
        """A frame of `camera` rendered for this call (`executor/frame`); kept as the newest."""
        try:
            msg = zh.call(
                self.session,
                self.key(FRAME_REQUEST_KEY),
                FrameRequest(camera=camera),
                CameraFrame,
                timeout_s,
            )
            with self._frames_changed:
                count = self._frame_counts.get(camera, 0) + 1
                frame = decode_frame(msg, frame_id=count)
                self._frame_counts[camera] = count
                self._frames[camera] = frame
                self._frames_changed.notify_all()
            return frame
        except (zh.NoReplyError, zh.RemoteError, msgspec.MsgspecError, FrameError) as exc:
            raise zh.RequestError(
                "no_frame",
                f"no frame of {camera} from {FRAME_REQUEST_KEY}: {exc}",
                hint="is an executor serving it? perception --frames stream subscribes to "
                f"{frame_key(camera)} instead",
            ) from exc

    def frame(self, camera: str, newer_than_s: float | None, timeout_s: float) -> RGBD:
        """The newest frame of `camera`, waiting for one received after `newer_than_s`; with
        `frames = request`, one rendered for this call."""
        if self.config.frames == "request":
            return self.request_frame(camera, timeout_s)
        deadline = time.monotonic() + timeout_s
        with self._frames_changed:
            while True:
                frame = self._frames.get(camera)
                if frame is not None and (newer_than_s is None or frame.received_s > newer_than_s):
                    return frame
                remaining = deadline - time.monotonic()
                if remaining <= 0 or self._stop.is_set():
                    break
                self._frames_changed.wait(remaining)
        if frame is None:
            raise zh.RequestError(
                "no_frame",
                f"no frame from camera {camera} yet",
                hint=f"is the executor publishing {FRAME_KEY.format(camera=camera)}?",
            )
        raise zh.RequestError(
            "no_fresh_frame",
            f"no frame of {camera} newer than the request within {timeout_s:.1f} s",
            hint="send fresh=false to use the newest frame held",
        )

    # ------------------------------------------------------------------ handlers

    @property
    def labels(self) -> tuple[str, ...]:
        """The labels this service reports."""
        assert self.perceiver is not None
        known = self.perceiver.detector.labels
        return tuple(c for c in known if self.config.labels is None or c in self.config.labels)

    def on_detect(self, req: DetectRequest) -> DetectionBatch:
        labels = set(self.labels)
        if req.class_filter is not None:
            if req.class_filter not in labels:
                raise zh.RequestError(
                    "unknown_name",
                    f"unknown class filter {req.class_filter!r}",
                    hint=f"labels: {', '.join(self.labels)}",
                )
            labels = {req.class_filter}
        camera = self.resolve_camera(req.camera)
        asked_s = time.monotonic()
        frame = self.frame(camera, asked_s if req.fresh else None, self.config.fresh_timeout_s)
        return self.perceive(frame, labels)

    def on_detect_way(self, req: DetectWayRequest) -> DetectWayReply:
        """Detections in each way frame after `req.after_seq` (`executor/way_frames`), from the
        batches perceived while the robot drove where there are (`services/perception/way.py`)."""
        camera = self.resolve_camera(req.camera)
        try:
            return self.way.detect_way(camera, req.after_seq)
        except (zh.NoReplyError, zh.RemoteError, msgspec.MsgspecError, FrameError) as exc:
            raise zh.RequestError(
                "no_way_frames",
                f"no way frames of {camera} from {WAY_FRAMES_KEY}: {exc}",
                hint="an executor that keeps none (PyRoboSim) does not serve them",
            ) from exc

    def _fetch_way(self, camera: str, after_seq: int) -> WayFrames:
        return zh.call(
            self.session,
            self.key(WAY_FRAMES_KEY),
            WayFramesRequest(camera=camera, after_seq=after_seq),
            WayFrames,
            self.config.fresh_timeout_s,
        )

    def _prefetch_way(self) -> None:
        """Perceive the robot camera's way frames as the executor keeps them."""
        period_s = 1.0 / self.config.way_prefetch_hz
        camera = WayFramesRequest().camera
        while not self._stop.wait(period_s):
            try:
                self.way.prefetch(camera)
            except (zh.NoReplyError, zh.RemoteError, msgspec.MsgspecError, FrameError) as exc:
                log.debug("way prefetch: %s", exc)  # an executor that keeps none, or away
                self._stop.wait(WAY_PREFETCH_BACKOFF_S)
            except Exception:  # a bug in one frame must not end the prefetch
                log.exception("way prefetch failed")
                self._stop.wait(WAY_PREFETCH_BACKOFF_S)

    def perceive(self, frame: RGBD, labels: set[str] | None = None) -> DetectionBatch:
        """Run the perceiver on one frame (serialised: one model, two callers)."""
        assert self.perceiver is not None
        if labels is None and self.config.labels is not None:
            labels = set(self.labels)
        with self._perceive_lock:
            batch = self.perceiver.perceive(frame, labels)
            timings = self.perceiver.last
        batch.inference_ms = round(timings.inference_s * 1000, 2)
        batch.geometry_ms = round(timings.geometry_s * 1000, 2)
        return batch

    def on_ping(self, _req: Ping) -> Pong:
        return Pong(
            service=SERVICE_NAME, pid=os.getpid(), uptime_s=time.monotonic() - self._started_s
        )

    # ------------------------------------------------------------------ stream

    def _stream(self) -> None:
        """Publish the batch of each new frame of the stream camera, at most at the rate."""
        period_s = 1.0 / self.config.stream_rate_hz
        last_id = 0
        camera = self.config.stream_camera
        while not self._stop.is_set():
            started = time.monotonic()
            if self.config.frames == "request":
                try:
                    self.request_frame(camera, self.config.fresh_timeout_s)
                except zh.RequestError as exc:
                    log.debug("stream: %s", exc)
                    self._stop.wait(period_s)
                    continue
            with self._frames_changed:
                frame = self._frames.get(camera)
                if frame is None or frame.frame_id == last_id:
                    self._frames_changed.wait(period_s)
                    continue
            last_id = frame.frame_id
            try:
                batch = self.perceive(frame)
            except Exception:  # a bug in one frame must not end the stream
                log.exception("stream: perceiving frame %d failed", frame.frame_id)
                continue
            assert self._publisher is not None
            zh.publish_json(self._publisher, batch)
            self.published += 1
            self._stop.wait(max(period_s - (time.monotonic() - started), 0.0))
