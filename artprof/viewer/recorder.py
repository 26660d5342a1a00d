"""One run, one Rerun recording: everything the services publish, on one shared timeline.

The recorder is a Zenoh client like any other: the world as the executor's viewer
geometry with every moving body's pose over time (robot links, lids, drawers, objects), camera
frames (RGB, depth, pinhole and pose, and the robot camera's depth as a coloured point cloud in
the world), detections (2D boxes on the image, 3D boxes in the world), the prior map, the
planner's reasoning as one markdown page per action, plan events and knowledge-base changes.
Every entry carries the `wall_time` timeline (one clock for all services) and, where the message
has one, the `sim_time` timeline; the file opens with the layout of `rr_layout.blueprint()`.

Camera frames are asked for at the recorder's own rate (`executor/frame`, `max_frame_rate_hz` a
camera, wall clock), so the executor renders what is recorded and no more; an executor that does
not serve frame queries has its published frames (`executor/frames/{camera}`) recorded instead,
at most at that rate. RGB is stored as JPEG.
"""

from __future__ import annotations

import logging
import threading
import time
from pathlib import Path
from typing import Any

import msgspec
import numpy as np
import rerun as rr
import zenoh

from artprof.viewer import geometry as rr_geometry
from artprof.viewer import layout as rr_layout
from artprof.viewer.plan import PlanPages
from core import zenoh_helper as zh
from schemas import knowledge as kn
from schemas.common import full_key
from schemas.executor import (
    CAMERA_NAMES,
    FRAME_REQUEST_KEY,
    STATE_KEY,
    CameraFrame,
    FrameRequest,
    WorldState,
    frame_key,
)
from schemas.perception import DETECTIONS_KEY, DetectionBatch
from schemas.planner import EVENTS_KEY, PlanEvent
from schemas.viz import (
    VIZ_GEOMETRY_KEY,
    VIZ_POSES_KEY,
    BodyPoses,
    SceneGeometry,
    VizGeometryRequest,
)

log = logging.getLogger(__name__)

APPLICATION_ID = "artprof"
POINT_CLOUD_CAMERAS = ("robot_cam",)
"""Cameras whose depth is drawn in the world as a point cloud (the overview camera only shows)."""
POINT_CLOUD_STRIDE = 3
"""Every third pixel of each row and column: 8,500 points of a 320 x 240 frame, 3 ms a frame to
back-project and log (every second pixel: 9 ms)."""
JPEG_QUALITY = 90
"""RGB images are stored as JPEG at this quality: a tenth of the raw size, no visible loss."""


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
        self._stop = threading.Event()
        self._frames_thread: threading.Thread | None = None
        self.rec = rr.RecordingStream(APPLICATION_ID, recording_id=recording_id)
        self._subscribers: list[Any] = []
        self._lock = threading.Lock()
        """Guards the world's entity paths and the plan pages (callbacks run on several
        threads)."""
        self._body_paths: dict[str, str] = {}
        self._generation = -1
        self.poses_drawn = 0
        """`BodyPoses` messages drawn so far (a test or a dashboard can wait on it)."""
        self._draw_base_box = False
        self._path_xy: list[tuple[float, float]] = []
        """Where the base has been, for the path drawn on the floor (`world/robot_path`)."""
        """True when the executor serves no viewer geometry: the base is drawn from the state."""
        self._pages = PlanPages()

    def start(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        # the world's geometry first: the layout's 3D eye is placed from the room's size
        geometry = self._fetch_geometry()
        self.rec.save(str(self.path), default_blueprint=rr_layout.blueprint(geometry))
        self.rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
        if geometry is not None:
            self.log_geometry(geometry)
        subscriptions = [
            (full_key(self.prefix, VIZ_GEOMETRY_KEY), self._on_geometry),  # after a reset
            (full_key(self.prefix, VIZ_POSES_KEY), self._on_poses),
            (full_key(self.prefix, STATE_KEY), self._on_state),
            (full_key(self.prefix, DETECTIONS_KEY), self._on_detections),
            (full_key(self.prefix, EVENTS_KEY), self._on_plan_event),
            (full_key(self.prefix, kn.CHANGES_KEY), self._on_change),
        ]
        for key, callback in subscriptions:
            self._subscribers.append(self.session.declare_subscriber(key, _guarded(callback)))
        self._frames_thread = threading.Thread(
            target=self._ask_frames, name="recorder-frames", daemon=True
        )
        self._frames_thread.start()

    def _ask_frames(self) -> None:
        """Each camera's frame at the recorder's rate, asked of `executor/frame`; where nobody
        serves it, the published frames are subscribed to instead."""
        period_s = self.min_frame_period_s or 0.2
        served = False
        while not self._stop.is_set():
            started = time.monotonic()
            for camera in CAMERA_NAMES:
                try:
                    frame = zh.call(
                        self.session,
                        full_key(self.prefix, FRAME_REQUEST_KEY),
                        FrameRequest(camera=camera),
                        CameraFrame,
                        timeout_s=5.0,
                    )
                except zh.RemoteError:
                    served = True  # served, but not this camera (an executor with one)
                    continue
                except zh.NoReplyError:
                    if served:
                        continue  # the executor is away for a moment
                    self._subscribe_to_frames()
                    return
                served = True
                self._log_frame(frame)
            self._stop.wait(max(0.0, period_s - (time.monotonic() - started)))

    def _subscribe_to_frames(self) -> None:
        log.info("%s is not served: recording the published frames", FRAME_REQUEST_KEY)
        with self._lock:
            for camera in CAMERA_NAMES:
                key = full_key(self.prefix, frame_key(camera))
                sub = self.session.declare_subscriber(key, _guarded(self._on_frame))
                self._subscribers.append(sub)

    def _fetch_geometry(self) -> SceneGeometry | None:
        """The world as it is now, asked once: its geometry is published only when it changes."""
        try:
            return zh.call(
                self.session,
                full_key(self.prefix, VIZ_GEOMETRY_KEY),
                VizGeometryRequest(),
                SceneGeometry,
                timeout_s=5.0,
            )
        except (zh.NoReplyError, zh.RemoteError) as exc:
            log.info("no viewer geometry from the executor (%s): the robot is drawn as a box", exc)
            self._draw_base_box = True
            return None

    def close(self) -> None:
        self._stop.set()
        if self._frames_thread is not None:
            self._frames_thread.join(timeout=10.0)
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
                show_labels=False,  # the real geometry is drawn: names on hover, not over it
            ),
            static=True,
        )

    def log_geometry(self, geometry: SceneGeometry) -> None:
        """Draw a (re)loaded world; a generation already drawn is skipped."""
        with self._lock:
            if geometry.generation == self._generation:
                return
            self._generation = geometry.generation
            self._draw_base_box = False
            self._path_xy = []  # a new world: the old path is gone with it
            self._time(geometry.stamp_s)
            if self._body_paths:
                self.rec.log(rr_geometry.SCENE_ROOT, rr.Clear(recursive=True))
            self._body_paths = rr_geometry.log_geometry(self.rec, geometry)

    def _on_geometry(self, sample: zenoh.Sample) -> None:
        self.log_geometry(zh.decode_sample(sample, SceneGeometry))

    def _on_poses(self, sample: zenoh.Sample) -> None:
        poses = zh.decode_sample(sample, BodyPoses)
        with self._lock:
            if poses.generation != self._generation:
                return  # poses of a world not drawn (yet): its geometry comes first
            self._time(poses.stamp_s)
            rr_geometry.log_poses(self.rec, poses, self._body_paths)
            self.poses_drawn += 1

    def _on_frame(self, sample: zenoh.Sample) -> None:
        camera_key = str(sample.key_expr)
        now = time.monotonic()
        if now - self._last_frame_s.get(camera_key, -1e9) < self.min_frame_period_s:
            return  # decided before decoding: a skipped frame costs nothing
        self._last_frame_s[camera_key] = now
        self._log_frame(zh.decode_sample(sample, CameraFrame))

    def _log_frame(self, frame: CameraFrame) -> None:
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
        self.rec.log(f"{base}/rgb", rr.Image(rgb).compress(jpeg_quality=JPEG_QUALITY))
        self.rec.log(f"{base}/depth", rr.DepthImage(depth, meter=1.0))
        if frame.camera in POINT_CLOUD_CAMERAS:
            points, colours = rr_geometry.depth_points(
                depth, rgb, (frame.fx, frame.fy, frame.cx, frame.cy), pose, POINT_CLOUD_STRIDE
            )
            self.rec.log(
                f"world/points/{frame.camera}", rr.Points3D(points, colors=colours, radii=0.004)
            )

    def _on_state(self, sample: zenoh.Sample) -> None:
        state = zh.decode_sample(sample, WorldState)
        self._time(state.stamp_s)
        yaw = state.base_yaw_rad
        rotation = rr.RotationAxisAngle(axis=[0, 0, 1], radians=yaw)
        if self._draw_base_box:  # no viewer geometry: the base pose from the state, as a box
            self.rec.log(
                "world/robot",
                rr.Transform3D(
                    translation=[state.base_x_m, state.base_y_m, 0.0], rotation=rotation
                ),
            )
            self.rec.log(
                "world/robot/base",
                rr.Boxes3D(half_sizes=[[0.29, 0.19, 0.07]], centers=[[0, 0, 0.08]]),
            )
        self._log_path(state.base_x_m, state.base_y_m)
        self.rec.log("robot/gripper_opening_m", rr.Scalars(state.gripper_opening_m))
        for container, fraction in state.articulations.items():
            self.rec.log(f"robot/articulations/{container}", rr.Scalars(fraction))

    def _log_path(self, x: float, y: float) -> None:
        """Extend the base's path on the floor when it moved more than 2 cm."""
        with self._lock:
            if (
                self._path_xy
                and np.hypot(x - self._path_xy[-1][0], y - self._path_xy[-1][1]) < 0.02
            ):
                return
            self._path_xy.append((x, y))
            strip = [[px, py, 0.01] for px, py in self._path_xy]
        if len(strip) >= 2:
            self.rec.log("world/robot_path", rr.LineStrips3D([strip], radii=0.01))

    @property
    def path_points(self) -> int:
        """How many points the base's drawn path has."""
        with self._lock:
            return len(self._path_xy)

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
            rr_layout.PLAN_EVENTS_PATH,
            rr.TextLog(text, level=level.get(event.kind, rr.TextLogLevel.INFO)),
        )
        if event.kind == "action_result":
            self.rec.log("plan/action_results", rr.TextLog(f"{event.action}: {event.message}"))
        with self._lock:
            page = self._pages.update(event)
        if page is not None:
            self.rec.log(
                rr_layout.PLAN_STEP_PATH,
                rr.TextDocument(page.markdown(), media_type=rr.MediaType.MARKDOWN),
            )

    def _on_change(self, sample: zenoh.Sample) -> None:
        change = zh.decode_sample(sample, kn.KnowledgeChange)
        self._time()
        summary = msgspec.json.encode(change.summary).decode()
        self.rec.log(rr_layout.KNOWLEDGE_PATH, rr.TextLog(f"{change.api}: {summary[:500]}"))


def _guarded(callback: Any) -> Any:
    """A subscriber callback that logs and drops a message it cannot record."""

    def on_sample(sample: zenoh.Sample) -> None:
        try:
            callback(sample)
        except (msgspec.MsgspecError, ValueError) as exc:
            log.warning("recorder dropped a message on %s: %s", sample.key_expr, exc)

    return on_sample
