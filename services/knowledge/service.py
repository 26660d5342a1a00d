"""The knowledge service: the ontology and the ABox in SWI-Prolog, offered on Zenoh."""

from __future__ import annotations

import logging
import os
import threading
import time
from collections.abc import Callable
from functools import partial
from pathlib import Path
from typing import Any, TypeVar

import msgspec
import zenoh

from core import zenoh_helper as zh
from core.service_base import ServiceBase
from schemas import knowledge as kn
from schemas import knowledge_planning as kp
from schemas.common import Ping, Pong, full_key, to_json
from schemas.executor import STATE_KEY, WorldState
from schemas.perception import (
    DETECT_KEY,
    DETECT_WAY_KEY,
    DETECTIONS_KEY,
    DetectionBatch,
    DetectRequest,
    DetectWayReply,
    DetectWayRequest,
)
from services.knowledge.journal import MUTATING_APIS, Journal, replay_entries
from services.knowledge.prolog import ERROR_PREFIX, KnowledgeError, PrologWorker, decode_reply

log = logging.getLogger(__name__)

SERVICE_NAME = "knowledge"
ONTOLOGY_DIR = Path(__file__).resolve().parents[2] / "ontology"
BASE_ONTOLOGY = ONTOLOGY_DIR / "artprof.ttl"
BASE_ONTOLOGIES = (
    BASE_ONTOLOGY,
    ONTOLOGY_DIR / "youbot_workspace.ttl",
    ONTOLOGY_DIR / "redbot_workspace.ttl",
)
"""Loaded at start, in this order: the TBox, then the youBot arm's workspace (generated from its
kinematics by `python -m services.executor.workspace --write`)."""

Rep = TypeVar("Rep")


class KnowledgeConfig(msgspec.Struct, forbid_unknown_fields=True):
    """Everything the knowledge service needs; built once by `main()`."""

    zenoh: zh.ZenohOptions = msgspec.field(default_factory=zh.ZenohOptions)
    """How to join the Zenoh network, and the key prefix."""
    ontology_paths: list[str] = []
    """Extra OWL files (Turtle or RDF/XML) loaded after the base ontology."""
    journal_path: str | None = None
    """ABox journal; None keeps the ABox in memory only (lost on restart)."""
    journal_fsync: bool = False
    """fsync every journal line (survives power loss, not only process death)."""
    detect_timeout_s: float = 3.0
    """How long a synchronous detect may take before the query goes on without it."""
    detect_way_timeout_s: float = 12.0
    """How long the detections of the frames taken on the way since the last detect may take
    (perception looks at each: a long drive's dozen frames)."""
    call_timeout_s: float = 30.0
    """Longest a request may wait for the Prolog thread."""
    subscribe: bool = True
    """Listen to the detection stream and the robot's state."""


class KnowledgeService(ServiceBase):
    """Serves the knowledge queryables; every Prolog call runs on one thread (PrologWorker)."""

    def __init__(self, config: KnowledgeConfig) -> None:
        super().__init__(config.zenoh)
        self.config = config
        self.worker = PrologWorker()
        self.journal: Journal | None = None
        self._started_s = time.monotonic()
        self.replayed = 0
        self._detect_lock = threading.Lock()
        self._way_seq = 0
        """The number of the last way frame ingested (`perception/detect_way`)."""
        self._changes: zenoh.Publisher | None = None

    # ------------------------------------------------------------------ lifecycle

    def start(self) -> None:
        """Load the ontology, replay the journal, then serve on Zenoh and declare readiness."""
        self.worker.start()
        for path in [*map(str, BASE_ONTOLOGIES), *self.config.ontology_paths]:
            reply = self.worker.call("load_ontology", {"path": path})
            log.info("loaded %s (%d triples)", path, reply["triples"])
        if self.config.journal_path:
            journal_path = Path(self.config.journal_path)
            self.replayed = self._replay(journal_path)
            self.journal = Journal(journal_path, fsync=self.config.journal_fsync)
        self.open_session()
        self._changes = self.publisher(kn.CHANGES_KEY)
        self._serve_all()
        if self.config.subscribe:
            self._subscribe()
        self.declare_alive(SERVICE_NAME)
        log.info(
            "knowledge service ready under %s/ (replayed %d changes)", self.prefix, self.replayed
        )

    def _stop_work(self) -> None:
        """Finish queued work on the Prolog thread, then close the journal."""
        self.worker.close()
        self._changes = None
        if self.journal is not None:
            self.journal.close()
            self.journal = None

    # ------------------------------------------------------------------ core

    def _replay(self, path: Path) -> int:
        count = 0
        futures = []
        for api, payload in replay_entries(path):
            futures.append(self.worker.submit(api, payload))
            count += 1
        for future in futures:
            future.result(timeout=self.config.call_timeout_s)
        return count

    def kb_raw(self, api: str, request: Any) -> bytes:
        """One knowledge-base call (journaled when it changes the ABox); raises RequestError."""
        payload = request if isinstance(request, bytes) else msgspec.json.encode(request)
        then = partial(self._after_change, api, payload) if api in MUTATING_APIS else None
        raw = self.worker.submit(api, payload, then).result(timeout=self.config.call_timeout_s)
        if raw.startswith(ERROR_PREFIX):
            try:
                decode_reply(raw)
            except KnowledgeError as exc:
                raise zh.RequestError(exc.code, exc.message, exc.hint) from exc
        return raw

    def _after_change(self, api: str, payload: bytes, reply: bytes) -> None:
        """On the Prolog thread, right after a change: journal it, then tell whoever listens."""
        if self.journal is not None:
            self.journal.append(api, payload)
        if self._changes is not None and api != "state":
            summary = msgspec.json.decode(reply)
            self._changes.put(
                to_json(
                    kn.KnowledgeChange(
                        api=api, summary=summary if isinstance(summary, dict) else {}
                    )
                ),
                encoding=zenoh.Encoding.APPLICATION_JSON,
            )

    def typed(self, api: str, request: Any, reply_type: type[Rep]) -> Rep:
        """A knowledge-base call whose JSON reply is decoded straight into `reply_type`."""
        return msgspec.json.decode(self.kb_raw(api, request), type=reply_type)

    def detect(self) -> str:
        """Synchronous detect (paper `comp_object_detect`): ask perception, ingest what it saw:
        first what the frames taken on the way since the last detect showed, oldest first, then
        the newest frame."""
        with self._detect_lock:
            self._detect_way()
            try:
                batch = zh.call(
                    self.session,
                    full_key(self.prefix, DETECT_KEY),
                    DetectRequest(fresh=True),
                    DetectionBatch,
                    timeout_s=self.config.detect_timeout_s,
                )
            except zh.NoReplyError as exc:
                return f"unavailable: perception: {exc}"
            except zh.RemoteError as exc:
                away = (
                    "executor" if exc.error.code in ("no_frame", "no_fresh_frame") else "perception"
                )
                return f"unavailable: {away}: {exc}"
            self.kb_raw("ingest", batch)
            return "ok"

    def _detect_way(self) -> None:
        """Ingest the detections of the way frames after the last one ingested; nothing when the
        executor keeps none (PyRoboSim) or perception is away (the newest frame's detect says
        so)."""
        for _ in range(2):
            try:
                reply = zh.call(
                    self.session,
                    full_key(self.prefix, DETECT_WAY_KEY),
                    DetectWayRequest(after_seq=self._way_seq),
                    DetectWayReply,
                    timeout_s=self.config.detect_way_timeout_s,
                )
            except (zh.NoReplyError, zh.RemoteError):
                return
            if reply.last_seq >= self._way_seq:
                break
            self._way_seq = 0  # the executor restarted: its numbers start again
        for batch in reply.batches:
            self.kb_raw("ingest", batch)
        self._way_seq = reply.last_seq

    # ------------------------------------------------------------------ handlers

    def _relay(self, api: str, reply_type: type[Rep]) -> Callable[[Any], Rep]:
        """The handler of an endpoint that Prolog answers alone: `typed(api, request)`."""
        return lambda req: self.typed(api, req, reply_type)

    def on_instances(self, req: kn.InstancesRequest) -> kn.InstancesReply:
        status = self.detect() if req.detect else "not_requested"
        reply = self.typed("instances", req, kn.InstancesReply)
        reply.detect = status
        return reply

    def on_preconditions(self, req: kp.ConditionRequest) -> kp.PreconditionsReply:
        t0 = time.perf_counter()
        status = self.detect() if req.detect else "not_requested"
        detect_s = time.perf_counter() - t0 if req.detect else 0.0
        reply = self.typed("preconditions", req, kp.PreconditionsReply)
        reply.detect = status
        reply.detect_s = detect_s
        return reply

    def on_alternatives(self, req: kp.ConditionRequest) -> kp.AlternativesReply:
        if req.detect:
            self.detect()
        return self.typed("alternatives", req, kp.AlternativesReply)

    def on_ping(self, _req: Any) -> Pong:
        return Pong(
            service=SERVICE_NAME, pid=os.getpid(), uptime_s=time.monotonic() - self._started_s
        )

    def _serve_all(self) -> None:
        routes: list[tuple[str, type[Any], Any]] = [
            (kn.ASK_KEY, kn.AskRequest, self._relay("ask", kn.AskReply)),
            (kn.INSTANCES_KEY, kn.InstancesRequest, self.on_instances),
            (kn.OPERATOR_KEY, kn.OperatorRequest, self._relay("operator", kn.OperatorReply)),
            (
                kn.SIMILARITY_KEY,
                kn.SimilarityRequest,
                self._relay("similarity", kn.SimilarityReply),
            ),
            (kp.TASK_KEY, kp.TaskRequest, self._relay("task", kp.TaskReply)),
            (kp.GOAL_KEY, kp.GoalRequest, self._relay("goal", kp.GoalReply)),
            (kp.PRECONDITIONS_KEY, kp.ConditionRequest, self.on_preconditions),
            (kp.ALTERNATIVES_KEY, kp.ConditionRequest, self.on_alternatives),
            (kp.RESOLVE_KEY, kp.ResolveRequest, self._relay("resolve", kp.ResolveReply)),
            (kp.OUTCOME_KEY, kp.OutcomeRequest, self._relay("outcome", kp.OutcomeReply)),
            (kn.TELL_KEY, kn.TellRequest, self._relay("tell", kn.TellReply)),
            (kn.MAP_KEY, kn.SemanticMap, self._relay("map", kn.MapReply)),
            (kn.PING_KEY, Ping, self.on_ping),
        ]
        # Requests that may wait on perception get threads of their own; the rest are answered
        # on the Prolog thread itself, one thread hop fewer.
        may_detect = {kn.INSTANCES_KEY, kp.PRECONDITIONS_KEY, kp.ALTERNATIVES_KEY}
        for suffix, request_type, handler in routes:
            self.serve(
                suffix, request_type, handler, None if suffix in may_detect else self.worker.run
            )

    # ------------------------------------------------------------------ streams

    def _subscribe(self) -> None:
        self.subscribe(DETECTIONS_KEY, self._stream_handler("ingest", DetectionBatch))
        self.subscribe(STATE_KEY, self._stream_handler("state", WorldState))

    def _stream_handler(self, api: str, message_type: type[Any]) -> Any:
        """A subscriber callback that validates, then queues (never calls Prolog itself)."""

        def on_sample(sample: zenoh.Sample) -> None:
            try:
                message = zh.decode_sample(sample, message_type)
            except (msgspec.DecodeError, msgspec.ValidationError) as exc:
                log.warning("dropped a bad %s message on %s: %s", api, sample.key_expr, exc)
                return
            payload = msgspec.json.encode(message)
            future = self.worker.submit(api, payload, partial(self._after_change, api, payload))
            future.add_done_callback(lambda f: _log_stream_error(api, f))

        return on_sample


def _log_stream_error(api: str, future: Any) -> None:
    exc = future.exception()
    if exc is not None:
        log.warning("stream %s update failed: %s", api, exc)
        return
    raw: bytes = future.result()
    if raw.startswith(ERROR_PREFIX):
        log.warning("stream %s update refused: %s", api, raw[:300].decode("utf-8", "replace"))
