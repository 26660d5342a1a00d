"""One run, one Rerun recording: everything the services publish, on one shared timeline.

The recorder is a Zenoh subscriber like any other client: camera frames (RGB, depth, pinhole and
pose), detections (2D boxes on the image, 3D boxes in the world), the robot's pose, the prior map,
plan events and knowledge-base changes. Every entry carries the `wall_time` timeline (one clock
for all services) and, where the message has one, the `sim_time` timeline.
"""

from __future__ import annotations

import logging
import time
from pathlib import Path
from typing import Any

import msgspec
import numpy as np
import rerun as rr
import zenoh

from artprof import zenoh_helper as zh
from schemas import knowledge as kn
from schemas.common import full_key
from schemas.executor import CAMERA_NAMES, STATE_KEY, CameraFrame, WorldState, frame_key
from schemas.perception import DETECTIONS_KEY, DetectionBatch
from schemas.planner import EVENTS_KEY, PlanEvent

log = logging.getLogger(__name__)

APPLICATION_ID = "artprof"


class Recorder:
    """Subscribes to a running system and writes one `.rrd`; a context manager."""

    def __init__(
        self,
        session: zenoh.Session,
        prefix: str,
        path: Path,
        recording_id: str | None = None,
        max_frame_rate_hz: float = 5.0,
    ) -> None:
        self.session = session
        self.prefix = prefix
        self.path = path
        self.min_frame_period_s = 1.0 / max_frame_rate_hz if max_frame_rate_hz > 0 else 0.0
        """Camera frames are logged at most this often per camera (wall clock): the simulation
        publishes 10 Hz of sim time, which at several times real time is far more images than a
        recording needs, and encoding them all would slow the run."""
        self._last_frame_s: dict[str, float] = {}
        self.rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id)
        self._subscribers: list[Any] = []
        self._camera_of_detections: dict[str, str] = {}

    def start(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self.rec.save(str(self.path))
        self.rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        subscriptions = [
            (full_key(self.prefix, frame_key(c)), self._on_frame) for c in CAMERA_NAMES
        ]
        subscriptions += [
            (full_key(self.prefix, STATE_KEY), self._on_state),
            (full_key(self.prefix, DETECTIONS_KEY), self._on_detections),
            (full_key(self.prefix, EVENTS_KEY), self._on_plan_event),
            (full_key(self.prefix, kn.CHANGES_KEY), self._on_change),
        ]
        for key, callback in subscriptions:
            self._subscribers.append(self.session.declare_subscriber(key, _guarded(callback)))

    def close(self) -> None:
        for sub in self._subscribers:
            sub.undeclare()
        self._subscribers.clear()
        self.rec.flush()
        self.rec.disconnect()

    def __enter__(self) -> Recorder:
        self.start()
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ------------------------------------------------------------------ logging

    def _time(self, sim_s: float | None = None) -> None:
        rr.set_time("wall_time", timestamp=time.time(), recording=self.rec)
        if sim_s is not None:
            rr.set_time("sim_time", duration=sim_s, recording=self.rec)

    def log_map(self, semantic_map: kn.SemanticMap) -> None:
        """The prior semantic map as static 3D boxes."""
        entities = semantic_map.entities
        if not entities:
            return
        self.rec.log(
            "world/map",
            rr.Boxes3D(
                centers=[e.position_m for e in entities],
                half_sizes=[tuple(max(s, 0.02) / 2 for s in e.size_m) for e in entities],
                labels=[f"{e.id} ({e.cls})" for e in entities],
            ),
            static=True,
        )

    def _on_frame(self, sample: zenoh.Sample) -> None:
        camera_key = str(sample.key_expr)
        now = time.monotonic()
        if now - self._last_frame_s.get(camera_key, -1e9) < self.min_frame_period_s:
            return  # decided before decoding: a skipped frame costs nothing
        self._last_frame_s[camera_key] = now
        frame = zh.decode_sample(sample, CameraFrame)
        rgb = np.frombuffer(frame.rgb, dtype=np.uint8).reshape(frame.height, frame.width, 3)
        depth = np.frombuffer(frame.depth_m, dtype="<f4").reshape(frame.height, frame.width)
        pose = np.asarray(frame.world_T_camera, dtype=np.float64).reshape(4, 4)
        base = f"world/cameras/{frame.camera}"
        self._time(frame.stamp_s)
        self.rec.log(base, rr.Transform3D(translation=pose[:3, 3], mat3x3=pose[:3, :3]))
        self.rec.log(
            base,
            rr.Pinhole(
                focal_length=[frame.fx, frame.fy],
                principal_point=[frame.cx, frame.cy],
                width=frame.width,
                height=frame.height,
                camera_xyz=rr.ViewCoordinates.RDF,
            ),
        )
        self.rec.log(f"{base}/rgb", rr.Image(rgb))
        self.rec.log(f"{base}/depth", rr.DepthImage(depth, meter=1.0))

    def _on_state(self, sample: zenoh.Sample) -> None:
        state = zh.decode_sample(sample, WorldState)
        self._time(state.stamp_s)
        yaw = state.base_yaw_rad
        rotation = rr.RotationAxisAngle(axis=[0, 0, 1], radians=yaw)
        self.rec.log(
            "world/robot",
            rr.Transform3D(translation=[state.base_x_m, state.base_y_m, 0.0], rotation=rotation),
        )
        self.rec.log(
            "world/robot/base", rr.Boxes3D(half_sizes=[[0.29, 0.19, 0.07]], centers=[[0, 0, 0.08]])
        )
        self.rec.log("robot/gripper_opening_m", rr.Scalars(state.gripper_opening_m))
        for container, fraction in state.articulations.items():
            self.rec.log(f"robot/articulations/{container}", rr.Scalars(fraction))

    def _on_detections(self, sample: zenoh.Sample) -> None:
        batch = zh.decode_sample(sample, DetectionBatch)
        self._time(batch.stamp_s)
        labels = [f"{d.label} {d.score:.2f}" for d in batch.detections]
        camera = batch.camera
        self.rec.log(
            f"world/cameras/{camera}/rgb/detections",
            rr.Boxes2D(
                array=[d.box_px for d in batch.detections] or np.zeros((0, 4)),
                array_format=rr.Box2DFormat.XYXY,
                labels=labels,
            ),
        )
        centers = np.zeros((0, 3))
        half_sizes = np.zeros((0, 3))
        placed = [d for d in batch.detections if d.position_m is not None and d.size_m is not None]
        if placed:
            centers = np.array([d.position_m for d in placed], dtype=np.float64)
            half_sizes = np.array([d.size_m for d in placed], dtype=np.float64) / 2
        self.rec.log(
            "world/detections",
            rr.Boxes3D(centers=centers, half_sizes=half_sizes, labels=[d.label for d in placed]),
        )

    def _on_plan_event(self, sample: zenoh.Sample) -> None:
        event = zh.decode_sample(sample, PlanEvent)
        self._time()
        level = {"task_failed": rr.TextLogLevel.ERROR, "precondition_unmet": rr.TextLogLevel.WARN}
        text = f"{event.kind} {event.action} {event.cls} {event.message}".strip()
        self.rec.log(
            "plan/events", rr.TextLog(text, level=level.get(event.kind, rr.TextLogLevel.INFO))
        )
        if event.kind == "action_result":
            self.rec.log("plan/action_results", rr.TextLog(f"{event.action}: {event.message}"))

    def _on_change(self, sample: zenoh.Sample) -> None:
        change = zh.decode_sample(sample, kn.KnowledgeChange)
        self._time()
        summary = msgspec.json.encode(change.summary).decode()
        self.rec.log("knowledge/changes", rr.TextLog(f"{change.api}: {summary[:500]}"))


def _guarded(callback: Any) -> Any:
    """A subscriber callback that logs and drops a message it cannot record."""

    def on_sample(sample: zenoh.Sample) -> None:
        try:
            callback(sample)
        except (msgspec.MsgspecError, ValueError) as exc:
            log.warning("recorder dropped a message on %s: %s", sample.key_expr, exc)

    return on_sample
