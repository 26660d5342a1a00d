"""The PyRoboSim backend service: the executor's keys and perception's detect over one world.

One worker thread owns the PyRoboSim world (PyRoboSim is not thread-safe). Every queryable is a
`serve`d one: its Zenoh callback only decodes, refuses a second action while one runs (`busy`)
and queues actions and detect for that thread;
snapshot, semantic map and ground truth are answered from caches the worker refreshes after every
action. This one process stands in for both the executor and perception: it declares both
liveliness tokens.
"""

from __future__ import annotations

import logging
import queue
import time
from collections.abc import Callable
from pathlib import Path

import msgspec
import zenoh

from core import zenoh_helper as zh
from core.service_base import ServiceBase
from schemas import executor as ex
from schemas import perception as pc
from schemas.common import Ping
from schemas.events import load_events
from schemas.perception import DetectionBatch, DetectRequest
from services import backend
from services.pyrobosim.mapping import DEFAULT_MAPPING
from services.pyrobosim.world import CAMERA, PyRoboSimWorld

log = logging.getLogger(__name__)

EXECUTOR = "executor"
PERCEPTION = "perception"
CAMERAS = ("robot", "robot_cam", CAMERA)
"""Camera names `detect` accepts (PyRoboSim's detect has one sensor: the robot's)."""


class PyRoboSimConfig(msgspec.Struct, forbid_unknown_fields=True):
    """Everything the service needs; built once by `main()`."""

    world_file: str
    """PyRoboSim world YAML; the flag also takes the name of a world shipped with PyRoboSim
    (`test_world.yaml`, `pddlstream_simple_world.yaml`)."""
    mapping_file: str = str(DEFAULT_MAPPING)
    """Category-to-class mapping TOML."""
    seed: int = 0
    """numpy seed at load and reset (RRT paths, grasps, placements)."""
    zenoh: zh.ZenohOptions = msgspec.field(default_factory=zh.ZenohOptions)
    """How to join the Zenoh network, and the key prefix."""
    state_rate_hz: float = 10.0
    """`ex.WorldState` messages per wall-clock second while idle (0: only after each action)."""
    ground_truth: bool = False
    """Serve `executor/eval/ground_truth`: the simulator's truth, for tests and evaluation only
    (off unless asked for)."""
    events: str = ""
    """An events TOML file (`[[events]]`, `schemas/events.py`): what someone does to the world
    while the robot works. Empty: none."""


class PyRoboSimService(ServiceBase):
    """Serves the backend's queryables and state stream; `start()`/`close()` or a context
    manager."""

    def __init__(self, config: PyRoboSimConfig, session: zenoh.Session | None = None) -> None:
        super().__init__(config.zenoh, session)
        self.config = config
        self._jobs: queue.Queue[Callable[[], None] | None] = queue.Queue()
        """Work for the world's thread: an action's or detect's `zh.Served` unit."""
        self._busy = backend.BusyGuard()
        self._worker = backend.WorldThread("pyrobosim-world", self._load_world, self._loop)
        self._world: PyRoboSimWorld | None = None
        self._cache = backend.WorldCache(self._busy)
        self._started_s = time.monotonic()

    # ----------------------------------------------------------------- lifecycle

    def start(self) -> None:
        """Load the world on the worker, declare queryables and publishers, then liveliness."""
        self.open_session()
        for suffix in (ex.STATE_KEY, pc.DETECTIONS_KEY):
            self.publisher(suffix, encoding=zenoh.Encoding.APPLICATION_JSON)
        self._worker.start()
        actions: list[backend.ActionRoute] = [
            ("navigate_to", ex.NAVIGATE_TO_KEY, ex.NavigateToRequest, self._w().navigate_to),
            ("pick_up", ex.PICK_UP_KEY, ex.PickUpRequest, self._w().pick_up),
            ("put_down", ex.PUT_DOWN_KEY, ex.PutDownRequest, self._w().put_down),
            ("open", ex.OPEN_KEY, ex.OpenRequest, self._w().open),
            ("close", ex.CLOSE_KEY, ex.CloseRequest, self._w().close_place),
            ("charge", ex.CHARGE_KEY, ex.ChargeRequest, self._w().charge),
            ("reset", ex.RESET_KEY, ex.ResetRequest, self._reset),
        ]
        backend.serve_actions(self, actions, self._busy, self._jobs.put, self._end_action)
        # detect waits its turn on the world's thread; it is no action, so never busy
        detect: list[backend.QueryRoute] = [(pc.DETECT_KEY, DetectRequest, self._detect)]
        backend.serve_queries(self, detect, self._jobs.put)
        quick: list[backend.QueryRoute] = [
            (ex.SNAPSHOT_KEY, ex.SnapshotRequest, self._cache.snapshot),
            (ex.SEMANTIC_MAP_KEY, ex.SemanticMapRequest, self._cache.semantic_map),
            (ex.INJECT_FAULT_KEY, ex.InjectFaultRequest, self._inject_fault),
            (ex.PING_KEY, Ping, lambda _req: backend.pong(EXECUTOR, self._started_s)),
            (pc.PING_KEY, Ping, lambda _req: backend.pong(PERCEPTION, self._started_s)),
        ]
        if self.config.ground_truth:
            quick.append((ex.GROUND_TRUTH_KEY, ex.GroundTruthRequest, self._cache.ground_truth))
        backend.serve_queries(self, quick)
        self.declare_alive(EXECUTOR, PERCEPTION)
        log.info("pyrobosim ready: world %s, prefix %s", self.config.world_file, self.prefix)

    def _stop_work(self) -> None:
        """Answer what was queued, then stop the world's thread."""
        self._jobs.put(None)
        self._worker.join()

    # ----------------------------------------------------------------- worker thread

    def _load_world(self) -> None:
        events = load_events(Path(self.config.events)) if self.config.events else []
        self._world = PyRoboSimWorld(
            Path(self.config.world_file), Path(self.config.mapping_file), self.config.seed, events
        )
        self._refresh()

    def _loop(self) -> None:
        rate = self.config.state_rate_hz
        period = 1.0 / rate if rate > 0 else None
        next_s = time.monotonic()
        while True:
            timeout = None if period is None else max(0.0, next_s - time.monotonic())
            try:
                work = self._jobs.get(timeout=timeout)
            except queue.Empty:
                assert period is not None
                next_s = time.monotonic() + period
                try:
                    self._publish_state(self._w().state())
                except Exception:  # keep the worker alive; the next tick tries again
                    log.exception("publishing the state failed")
                continue
            if work is None:
                self._w().close()
                return
            work()  # the request's handler, for an action `_end_action`, then its reply

    def _end_action(self) -> None:
        """After an action, whatever it did, before its reply: refresh the caches, clear busy,
        publish the route driven and the end state (subscribers see it before the reply)."""
        try:
            self._refresh()
        finally:
            self._busy.release()
        final = self._cache.get("state")
        for along in self._w().take_trail():  # the route driven, then the end state
            zh.publish_json(self._publishers[ex.STATE_KEY], along)
        if final is not None:
            zh.publish_json(self._publishers[ex.STATE_KEY], final)

    def _w(self) -> PyRoboSimWorld:
        assert self._world is not None
        return self._world

    def _refresh(self) -> None:
        world = self._w()
        state, smap = world.state(), world.semantic_map()
        truth = world.ground_truth() if self.config.ground_truth else None
        self._cache.update(state=state, semantic_map=smap, ground_truth=truth)

    def _publish_state(self, state: ex.WorldState) -> None:
        self._cache.update(state=state)
        zh.publish_json(self._publishers[ex.STATE_KEY], state)

    def _reset(self, req: ex.ResetRequest) -> ex.WorldState:
        self._w().reset(req.seed)
        return self._w().state()

    def _detect(self, req: DetectRequest) -> DetectionBatch:
        if req.camera not in CAMERAS:
            raise zh.RequestError(
                "unknown_name", f"unknown camera {req.camera!r}", hint=f"cameras: {CAMERAS}"
            )
        batch = self._w().detect(req)
        zh.publish_json(self._publishers[pc.DETECTIONS_KEY], batch)
        return batch

    # ----------------------------------------------------------------- quick handlers

    def _inject_fault(self, req: ex.InjectFaultRequest) -> ex.InjectFaultReply:
        return backend.inject_fault_reply(self._w().inject_fault, req)
