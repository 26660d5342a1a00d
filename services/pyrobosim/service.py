"""The PyRoboSim backend service: the executor's keys and perception's detect over one world.

One worker thread owns the PyRoboSim world (PyRoboSim is not thread-safe). The Zenoh callbacks
only decode, refuse a second action while one runs (`busy`) and queue work for that thread;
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
from typing import Any

import msgspec
import zenoh

from artprof import zenoh_helper as zh
from artprof.service_base import ServiceBase
from schemas import executor as ex
from schemas import perception as pc
from schemas.common import Error, Ping
from schemas.executor import (
    GroundTruthRequest,
    InjectFaultReply,
    InjectFaultRequest,
    NavigateToRequest,
    OpenRequest,
    PickUpRequest,
    PutDownRequest,
    ResetRequest,
    SemanticMapRequest,
    SnapshotRequest,
    WorldState,
)
from schemas.perception import DetectionBatch, DetectRequest
from services import backend
from services.pyrobosim.errors import PyRoboSimError, UnknownNameError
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
    """`WorldState` messages per wall-clock second while idle (0: only after each action)."""
    ground_truth: bool = False
    """Serve `executor/eval/ground_truth`: the simulator's truth, for tests and evaluation only
    (off unless asked for)."""


class PyRoboSimService(ServiceBase):
    """Serves the backend's queryables and state stream; `start()`/`close()` or a context
    manager."""

    def __init__(self, config: PyRoboSimConfig, session: zenoh.Session | None = None) -> None:
        super().__init__(config.zenoh, session)
        self.config = config
        self._jobs: queue.Queue[backend.Job | None] = queue.Queue()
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
        actions: list[tuple[str, str, type[Any], Callable[[Any], Any]]] = [
            ("navigate_to", ex.NAVIGATE_TO_KEY, NavigateToRequest, self._w().navigate_to),
            ("pick_up", ex.PICK_UP_KEY, PickUpRequest, self._w().pick_up),
            ("put_down", ex.PUT_DOWN_KEY, PutDownRequest, self._w().put_down),
            ("open", ex.OPEN_KEY, OpenRequest, self._w().open),
            ("reset", ex.RESET_KEY, ResetRequest, self._reset),
        ]
        for name, suffix, rtype, handler in actions:
            self.queryable(suffix, self._queue_callback(name, rtype, handler, action=True))
        self.queryable(
            pc.DETECT_KEY, self._queue_callback("detect", DetectRequest, self._detect, action=False)
        )
        quick: list[tuple[str, type[Any], Callable[[Any], Any]]] = [
            (ex.SNAPSHOT_KEY, SnapshotRequest, self._cache.snapshot),
            (ex.SEMANTIC_MAP_KEY, SemanticMapRequest, self._cache.semantic_map),
            (ex.INJECT_FAULT_KEY, InjectFaultRequest, self._inject_fault),
            (ex.PING_KEY, Ping, lambda _req: backend.pong(EXECUTOR, self._started_s)),
            (pc.PING_KEY, Ping, lambda _req: backend.pong(PERCEPTION, self._started_s)),
        ]
        if self.config.ground_truth:
            quick.append((ex.GROUND_TRUTH_KEY, GroundTruthRequest, self._cache.ground_truth))
        for suffix, rtype, handler in quick:
            self.serve(suffix, rtype, handler)
        self.declare_alive(EXECUTOR, PERCEPTION)
        log.info("pyrobosim ready: world %s, prefix %s", self.config.world_file, self.prefix)

    def _stop_work(self) -> None:
        """Answer what was queued, then stop the world's thread."""
        self._jobs.put(None)
        self._worker.join()

    # ----------------------------------------------------------------- zenoh side

    def _queue_callback(
        self, name: str, request_type: type[Any], handler: Callable[[Any], Any], action: bool
    ) -> Callable[[zenoh.Query], None]:
        """Decode, guard an action (not a detect, which waits its turn), hand to the worker."""

        def put(query: zenoh.Query, request: Any) -> None:
            self._jobs.put(backend.Job(name, query, request, handler, action))

        return backend.action_callback(name, request_type, self._busy if action else None, put)

    # ----------------------------------------------------------------- worker thread

    def _load_world(self) -> None:
        self._world = PyRoboSimWorld(
            Path(self.config.world_file), Path(self.config.mapping_file), self.config.seed
        )
        self._refresh()

    def _loop(self) -> None:
        rate = self.config.state_rate_hz
        period = 1.0 / rate if rate > 0 else None
        next_s = time.monotonic()
        while True:
            timeout = None if period is None else max(0.0, next_s - time.monotonic())
            try:
                job = self._jobs.get(timeout=timeout)
            except queue.Empty:
                assert period is not None
                next_s = time.monotonic() + period
                try:
                    self._publish_state(self._w().state())
                except Exception:  # keep the worker alive; the next tick tries again
                    log.exception("publishing the state failed")
                continue
            if job is None:
                self._w().close()
                return
            try:
                self._run_job(job)
            finally:
                job.query.drop()

    def _run_job(self, job: backend.Job) -> None:
        """Run one job; for an action refresh the caches, clear busy and publish the state
        before the reply leaves."""
        reply: Any = None
        error: Error | None = None
        try:
            reply = job.handler(job.request)
        except zh.RequestError as exc:
            error = exc.error
        except UnknownNameError as exc:
            error = backend.unknown_name_reply(exc).error
        except PyRoboSimError as exc:
            error = Error(code="bad_request", message=str(exc))
        except Exception as exc:  # a bug must still answer and keep the service running
            log.exception("%s failed", job.name)
            error = Error(code="internal", message=f"{type(exc).__name__}: {exc}")
        if job.action:
            self._refresh()
            self._busy.release()
            final = self._cache.get("state")
            for along in self._w().take_trail():  # the route driven, then the end state
                zh.publish_json(self._publishers[ex.STATE_KEY], along)
            if final is not None:  # subscribers see the action's end state before its reply
                zh.publish_json(self._publishers[ex.STATE_KEY], final)
        if error is not None:
            zh.reply_error(job.query, error)
        else:
            zh.reply_ok(job.query, reply)

    def _w(self) -> PyRoboSimWorld:
        assert self._world is not None
        return self._world

    def _refresh(self) -> None:
        world = self._w()
        state, smap = world.state(), world.semantic_map()
        truth = world.ground_truth() if self.config.ground_truth else None
        self._cache.update(state=state, semantic_map=smap, ground_truth=truth)

    def _publish_state(self, state: WorldState) -> None:
        self._cache.update(state=state)
        zh.publish_json(self._publishers[ex.STATE_KEY], state)

    def _reset(self, req: ResetRequest) -> WorldState:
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

    def _inject_fault(self, req: InjectFaultRequest) -> InjectFaultReply:
        return backend.inject_fault_reply(self._w().inject_fault, req)
