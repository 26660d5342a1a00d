"""The executor service: the sim core behind Zenoh queryables, with RGB-D and state streams.

One simulation thread owns MuJoCo (and the GL context); every queryable is a `serve`d one:
its Zenoh callback only decodes, refuses a second action while one runs (`busy`, at once) and
hands the action to that thread; the quick queries are answered from caches at once. Between
actions the world keeps living at wall-clock pace, so frames and state keep flowing; during an
action it runs as fast as it can (or at wall-clock pace with `realtime`).
"""

from __future__ import annotations

import logging
import queue
import threading
import time
from collections.abc import Callable
from pathlib import Path

import msgspec
import zenoh

from core import zenoh_helper as zh
from core.service_base import ServiceBase
from schemas.common import Error, Ping, Pong
from schemas.events import load_events
from schemas.executor import (
    CAMERA_NAMES,
    CHARGE_KEY,
    CLOSE_KEY,
    FRAME_REQUEST_KEY,
    GROUND_TRUTH_KEY,
    INJECT_FAULT_KEY,
    NAVIGATE_TO_KEY,
    OPEN_BOX_KEY,
    OPEN_DRAWER_KEY,
    OPEN_KEY,
    PICK_UP_KEY,
    PING_KEY,
    PUT_DOWN_KEY,
    RESET_KEY,
    SEMANTIC_MAP_KEY,
    SNAPSHOT_KEY,
    STATE_KEY,
    WAY_FRAMES_KEY,
    ActionResult,
    CameraFrame,
    ChargeRequest,
    CloseRequest,
    FrameRequest,
    GroundTruthRequest,
    InjectFaultReply,
    InjectFaultRequest,
    NavigateToRequest,
    OpenBoxRequest,
    OpenDrawerRequest,
    OpenRequest,
    PickUpRequest,
    PutDownRequest,
    ResetRequest,
    SemanticMapRequest,
    SnapshotRequest,
    WayFramesRequest,
    WorldState,
    frame_key,
)
from schemas.viz import VIZ_GEOMETRY_KEY, VIZ_POSES_KEY, SceneGeometry, VizGeometryRequest
from services import backend
from services.executor.actions import Executor
from services.executor.frames import WayFrameBuffer, WayFrameConfig, camera_frame
from services.executor.viz import body_poses, moving_bodies, scene_geometry
from simulator import names
from simulator.world import World

log = logging.getLogger(__name__)

SERVICE_NAME = "executor"


class ExecutorConfig(msgspec.Struct, forbid_unknown_fields=True):
    """Everything the executor service needs; built once by `main()`."""

    scene_file: str
    """Scene TOML to load (`simulator/scenes/scene1.toml`, or a user's own)."""
    zenoh: zh.ZenohOptions = msgspec.field(default_factory=zh.ZenohOptions)
    """How to join the Zenoh network, and the key prefix."""
    seed: int = 0
    """Pose-jitter seed of the scene."""
    frame_rate_hz: float = 10.0
    """RGB-D frames per simulated second, per camera; 0 publishes none."""
    state_rate_hz: float = 20.0
    """`WorldState` messages per simulated second."""
    state_max_wall_hz: float = 50.0
    """At most this many `WorldState` messages per wall-clock second (the sim may run 10x real
    time; subscribers that update a knowledge base per message need not keep up with that); 0:
    no cap. The state at the end of every action is always published, before its reply."""
    frame_width: int = 320
    """Streamed frame width, pixels."""
    frame_height: int = 240
    """Streamed frame height, pixels."""
    cameras: list[str] = msgspec.field(default_factory=lambda: list(CAMERA_NAMES))
    """Which cameras stream frames."""
    realtime: bool = False
    """Run actions at wall-clock pace (False: as fast as the CPU allows)."""
    idle_realtime: bool = True
    """Between actions keep stepping at wall-clock pace (False: the world pauses)."""
    ground_truth: bool = False
    """Serve `executor/eval/ground_truth`: the simulator's truth, for tests and evaluation only
    (off unless asked for; the deployment never asks)."""
    events: str = ""
    """An events TOML file (`[[events]]`, `schemas/events.py`): what someone does to the world
    while the robot works, besides the scene file's own events. Empty: none."""
    viz_rate_hz: float = 10.0
    """`BodyPoses` for viewers per simulated second; 0 publishes none (the scene geometry is
    still served)."""
    viz_max_wall_hz: float = 10.0
    """At most this many `BodyPoses` per wall-clock second; 0: no cap. The poses at the end of
    every action are always published."""
    way_frame_spacing_m: float = 1.0
    """While the base drives, keep a frame of the robot's camera each this far and serve them on
    `executor/way_frames` (`services/executor/frames.py`); 0 keeps none."""


class ExecutorService(ServiceBase):
    """Serves the executor's queryables and streams; `start()`/`close()` or a context manager."""

    def __init__(self, config: ExecutorConfig, session: zenoh.Session | None = None) -> None:
        super().__init__(config.zenoh, session)
        self.config = config
        self._jobs: queue.Queue[Callable[[], None] | None] = queue.Queue()
        """Work for the sim thread: an action's `zh.Served` unit (handle, finish, reply)."""
        self._busy = backend.BusyGuard()
        self._stop = threading.Event()
        self._worker = backend.WorldThread("executor-sim", self._load_world, self._sim_loop)
        self._cache = backend.WorldCache(self._busy)
        self._executor: Executor | None = None
        self._started_s = time.monotonic()
        self._last_state_wall_s = 0.0
        self._last_viz_wall_s = 0.0
        self._generation = 0
        self._moving: list[int] = []
        self.frames_published = 0
        """Frames rendered for subscribers of `executor/frames/{camera}`."""
        self.frames_requested = 0
        """Frames rendered for `executor/frame` queries."""
        self._frame_jobs: queue.SimpleQueue[Callable[[], None]] = queue.SimpleQueue()
        """Frame requests for the sim thread, rendered at the next physics step."""
        self.way_frames = WayFrameBuffer(
            "robot_cam",
            WayFrameConfig(spacing_m=config.way_frame_spacing_m),
            lambda: camera_frame(
                self._ex().sense("robot_cam", config.frame_width, config.frame_height)
            ),
            lambda: self._ex().robot.base_pose(),  # noqa: PLW0108 (a reset rebuilds it)
        )

    # ----------------------------------------------------------------- lifecycle

    def start(self) -> None:
        """Load the world, declare queryables and publishers, then declare readiness."""
        self.open_session()
        for cam in self.config.cameras:
            self.publisher(frame_key(cam), encoding=zh.MSGPACK)
        for suffix in (STATE_KEY, VIZ_GEOMETRY_KEY, VIZ_POSES_KEY):
            self.publisher(suffix, encoding=zenoh.Encoding.APPLICATION_JSON)
        self._worker.start()
        actions: list[backend.ActionRoute] = [
            ("navigate_to", NAVIGATE_TO_KEY, NavigateToRequest, self._navigate_to),
            ("pick_up", PICK_UP_KEY, PickUpRequest, self._pick_up),
            ("put_down", PUT_DOWN_KEY, PutDownRequest, self._put_down),
            ("open_box", OPEN_BOX_KEY, OpenBoxRequest, self._open_box),
            ("open_drawer", OPEN_DRAWER_KEY, OpenDrawerRequest, self._open_drawer),
            ("open", OPEN_KEY, OpenRequest, self._open),
            ("close", CLOSE_KEY, CloseRequest, self._close),
            ("charge", CHARGE_KEY, ChargeRequest, self._charge),
            ("reset", RESET_KEY, ResetRequest, self._reset),
        ]
        backend.serve_actions(self, actions, self._busy, self._jobs.put, self._end_action)
        quick: list[backend.QueryRoute] = [
            (SNAPSHOT_KEY, SnapshotRequest, self._cache.snapshot),
            (SEMANTIC_MAP_KEY, SemanticMapRequest, self._cache.semantic_map),
            (INJECT_FAULT_KEY, InjectFaultRequest, self._inject_fault),
            (VIZ_GEOMETRY_KEY, VizGeometryRequest, self._viz_geometry),
            (PING_KEY, Ping, self._ping),
        ]
        if self.config.ground_truth:
            quick.append((GROUND_TRUTH_KEY, GroundTruthRequest, self._cache.ground_truth))
        backend.serve_queries(self, quick, zh.inline)  # from caches, in the Zenoh callback
        self.serve(
            FRAME_REQUEST_KEY,
            FrameRequest,
            self._frame_now,
            self._frame_jobs.put,
            admit=self._known_camera,
            msgpack=True,
        )
        if self.way_frames.enabled and "robot_cam" in self.config.cameras:
            self.serve(
                WAY_FRAMES_KEY, WayFramesRequest, self.way_frames.after, zh.inline, msgpack=True
            )
        self.declare_alive(SERVICE_NAME)
        log.info(
            "executor ready: scene %s, prefix %s", self.config.scene_file, self.config.zenoh.prefix
        )

    def _stop_work(self) -> None:
        """Finish the running action's reply and stop the simulation thread."""
        self._stop.set()
        self._jobs.put(None)
        self._worker.join()

    # ----------------------------------------------------------------- sim thread

    def _load_world(self) -> None:
        world = World(Path(self.config.scene_file), seed=self.config.seed)
        events = load_events(Path(self.config.events)) if self.config.events else []
        self._executor = Executor(world, self._busy, events=events)
        self._install_observers(world)
        self._refresh()
        if names.ROBOT_CAMERA in self.config.cameras:  # its renderers, before readiness
            world.warm_up(names.ROBOT_CAMERA, self.config.frame_width, self.config.frame_height)

    def _sim_loop(self) -> None:
        ex = self._executor
        assert ex is not None
        ex.world.set_realtime(True)
        while not self._stop.is_set():
            try:
                work = self._jobs.get(timeout=0.0 if self.config.idle_realtime else 0.1)
            except queue.Empty:
                work = None
            if work is None:
                if self.config.idle_realtime and not self._stop.is_set():
                    ex.robot.tick()  # the world lives on at wall-clock pace between actions
                else:
                    self._serve_frames(ex.world)  # a paused world still answers frame requests
                continue
            ex.world.set_realtime(self.config.realtime)
            try:
                work()  # the action, `_end_action`, then its reply
            finally:
                ex = self._ex()  # a reset may have rebuilt it
                ex.world.set_realtime(True)
        ex.world.close()

    def _end_action(self) -> None:
        """After an action, whatever it did, before its reply: refresh the caches, clear busy,
        publish the end state (subscribers see it before the reply) and the poses."""
        try:
            self._refresh()
        finally:
            self._busy.release()
        final = self._cache.get("state")
        if final is not None:
            zh.publish_json(self._publishers[STATE_KEY], final)
        self._publish_poses(self._ex().world, final=True)

    def _install_observers(self, world: World) -> None:
        """Stream frames, state and viewer poses of a (re)loaded world; publish its geometry."""
        world.clear_observers()
        world.add_observer(0.0, self._serve_frames)  # after every physics step chunk
        self.way_frames.clear()
        world.add_observer(0.1, self.way_frames.observe)
        if self.config.frame_rate_hz > 0:
            world.add_observer(1.0 / self.config.frame_rate_hz, self._publish_frames)
        if self.config.state_rate_hz > 0:
            world.add_observer(1.0 / self.config.state_rate_hz, self._publish_state)
        if self.config.viz_rate_hz > 0:
            world.add_observer(1.0 / self.config.viz_rate_hz, self._publish_poses)
        self._generation += 1
        self._moving = moving_bodies(world)
        geometry = scene_geometry(world, self._generation)
        self._cache.update(geometry=geometry)
        zh.publish_json(self._publishers[VIZ_GEOMETRY_KEY], geometry)

    def _publish_poses(self, world: World, final: bool = False) -> None:
        if self.config.viz_rate_hz <= 0:
            return
        now = time.monotonic()
        cap = self.config.viz_max_wall_hz
        if not final and cap > 0 and now - self._last_viz_wall_s < 1.0 / cap:
            return
        self._last_viz_wall_s = now
        poses = body_poses(world, self._generation, self._moving)
        zh.publish_json(self._publishers[VIZ_POSES_KEY], poses)

    def _serve_frames(self, _world: World) -> None:
        """Answer the frame requests that came since the last step (on the sim thread)."""
        while True:
            try:
                self._frame_jobs.get_nowait()()
            except queue.Empty:
                return

    def _known_camera(self, req: FrameRequest) -> Error | None:
        if req.camera in self.config.cameras:
            return None
        known = ", ".join(self.config.cameras)
        return Error("unknown_name", f"no camera {req.camera!r} streams here", f"known: {known}")

    def _frame_now(self, req: FrameRequest) -> CameraFrame:
        frame = self._ex().sense(req.camera, self.config.frame_width, self.config.frame_height)
        self.frames_requested += 1
        return camera_frame(frame)

    def _publish_frames(self, world: World) -> None:
        """The periodic frames of each camera someone subscribes to (Zenoh's matching status):
        no subscriber, no render."""
        for cam in self.config.cameras:
            publisher = self._publishers[frame_key(cam)]
            if not zh.has_subscribers(publisher):
                continue
            assert self._executor is not None
            frame = self._executor.sense(cam, self.config.frame_width, self.config.frame_height)
            msg = camera_frame(frame)
            publisher.put(msgspec.msgpack.encode(msg), encoding=zh.MSGPACK)
            self.frames_published += 1

    def _publish_state(self, world: World) -> None:
        assert self._executor is not None
        now = time.monotonic()
        cap = self.config.state_max_wall_hz
        if cap > 0 and now - self._last_state_wall_s < 1.0 / cap:
            return
        self._last_state_wall_s = now
        state = self._executor.snapshot()
        truth = self._executor.ground_truth() if self.config.ground_truth else None
        self._cache.update(state=state, ground_truth=truth)
        zh.publish_json(self._publishers[STATE_KEY], state)

    def _refresh(self) -> None:
        assert self._executor is not None
        state = self._executor.snapshot()
        smap = self._executor.semantic_map()
        truth = self._executor.ground_truth() if self.config.ground_truth else None
        self._cache.update(state=state, semantic_map=smap, ground_truth=truth)

    # ----------------------------------------------------------------- handlers (sim thread)

    def _ex(self) -> Executor:
        assert self._executor is not None
        return self._executor

    def _navigate_to(self, req: NavigateToRequest) -> ActionResult:
        self.way_frames.start_drive()
        try:
            return self._ex().navigate_to(
                target=req.target, position_m=req.position_m, view_xy_m=req.view_xy_m
            )
        finally:
            self.way_frames.end_drive()

    def _pick_up(self, req: PickUpRequest) -> ActionResult:
        result = self._ex().pick_up(req.position_m, req.grasp, req.object_size_m, req.hold_s)
        if req.object_id is not None:
            result.details["requested_object"] = req.object_id
        if req.operator is not None:
            result.details["operator"] = req.operator
        return result

    def _put_down(self, req: PutDownRequest) -> ActionResult:
        return self._ex().put_down(
            target=req.target, position_m=req.position_m, spot_xy_m=req.spot_xy_m
        )

    def _open_box(self, req: OpenBoxRequest) -> ActionResult:
        return self._ex().open_box(req.box_id)

    def _open_drawer(self, req: OpenDrawerRequest) -> ActionResult:
        return self._ex().open_drawer(req.drawer_id)

    def _open(self, req: OpenRequest) -> ActionResult:
        return self._ex().open(req.place_id)

    def _close(self, req: CloseRequest) -> ActionResult:
        return self._ex().close(req.place_id)

    def _charge(self, req: ChargeRequest) -> ActionResult:
        return self._ex().charge(req.place_id)

    def _reset(self, req: ResetRequest) -> WorldState:
        ex = self._ex()
        ex.reset(req.seed)
        self._install_observers(ex.world)
        return ex.snapshot()

    # ----------------------------------------------------------------- handlers (zenoh threads)

    def _viz_geometry(self, _req: VizGeometryRequest) -> SceneGeometry:
        geometry: SceneGeometry | None = self._cache.get("geometry")
        assert geometry is not None
        return geometry

    def _inject_fault(self, req: InjectFaultRequest) -> InjectFaultReply:
        return backend.inject_fault_reply(self._ex().inject_fault, req)

    def _ping(self, _req: Ping) -> Pong:
        return backend.pong(SERVICE_NAME, self._started_s)
