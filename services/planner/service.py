"""The planner service: runs tasks (Algorithm 1) against the knowledge and executor services."""

from __future__ import annotations

import logging
import os
import threading
import time
from collections.abc import Callable
from typing import Any, TypeVar

import msgspec
import zenoh

from core import zenoh_helper as zh
from core.service_base import ServiceBase
from schemas import knowledge_planning as kp
from schemas.common import Ping, Pong, full_key, to_json
from schemas.executor import ActionResult
from schemas.planner import EVENTS_KEY, PING_KEY, RUN_KEY, PlanEvent, RunReply, RunRequest
from services.planner.planner import DynamicPlanner, PlanningError
from services.planner.requests import RequestBuildError

log = logging.getLogger(__name__)

SERVICE_NAME = "planner"
Rep = TypeVar("Rep")


class PlannerConfig(msgspec.Struct, forbid_unknown_fields=True):
    """Everything the planner service needs; built once by `main()`."""

    zenoh: zh.ZenohOptions = msgspec.field(default_factory=zh.ZenohOptions)
    """How to join the Zenoh network, and the key prefix."""
    query_timeout_s: float = 20.0
    """Longest one knowledge query may take (a precondition check may run a detect)."""
    action_timeout_s: float = 180.0
    """Longest one primitive action may take on the executor."""
    service_wait_s: float = 60.0
    """How long to wait, with back-off, for a service that does not answer before failing."""


class ServiceUnavailableError(Exception):
    """A service did not come back within `service_wait_s`."""


class _Calls:
    """Typed calls with a bounded back-off while a service is away (killed, restarting)."""

    def __init__(
        self, session: zenoh.Session, config: PlannerConfig, emit: Callable[[PlanEvent], None]
    ) -> None:
        self.session = session
        self.config = config
        self.prefix = config.zenoh.prefix
        self.emit = emit

    def call(
        self,
        suffix: str,
        request: Any,
        reply_type: type[Rep],
        timeout_s: float,
        away: Callable[[Rep], str | None] | None = None,
    ) -> Rep:
        """The reply to one query, asked again with back-off while its service does not answer
        or while `away` names a service the reply says was away (a precondition check whose
        detect found perception gone), up to `service_wait_s`."""
        deadline = time.monotonic() + self.config.service_wait_s
        delay_s = 0.2
        while True:
            service = suffix.split("/", 1)[0]
            try:
                reply = zh.call(
                    self.session, full_key(self.prefix, suffix), request, reply_type, timeout_s
                )
                missing = away(reply) if away is not None else None
                if missing is None:
                    return reply
                service = missing
                error: Exception | None = None
            except zh.NoReplyError as exc:
                error = exc
            if time.monotonic() + delay_s > deadline:
                raise ServiceUnavailableError(
                    f"the {service} service did not answer {suffix} for "
                    f"{self.config.service_wait_s:.0f} s"
                ) from error
            self.emit(
                PlanEvent(
                    kind="waiting",
                    message=f"waiting for the {service} service",
                    details={"key": suffix, "retry_in_s": delay_s},
                )
            )
            log.warning("%s is away (%s); retrying in %.1f s", service, suffix, delay_s)
            time.sleep(delay_s)  # back-off between retries of a query that got no answer
            delay_s = min(delay_s * 2, 3.0)


def away_service(reply: kp.PreconditionsReply) -> str | None:
    """Who was away when the check's detect failed (`unavailable: <service>: <why>`)."""
    if not reply.detect.startswith("unavailable"):
        return None
    parts = reply.detect.split(":", 2)
    return parts[1].strip() if len(parts) > 2 and parts[1].strip() else "perception"


class ZenohKnowledge:
    """The planner's view of the knowledge service."""

    def __init__(self, calls: _Calls) -> None:
        self.calls = calls

    def _q(self, suffix: str, request: Any, reply_type: type[Rep]) -> Rep:
        return self.calls.call(suffix, request, reply_type, self.calls.config.query_timeout_s)

    def _refusable(self, what: str, suffix: str, request: Any, reply_type: type[Rep]) -> Rep:
        """A query whose refusal refuses the run: `PlanningError` with the reason and hint."""
        try:
            return self._q(suffix, request, reply_type)
        except zh.RemoteError as exc:
            hint = f" ({exc.error.hint})" if exc.error.hint else ""
            raise PlanningError(f"{what} refused: {exc.error.message}{hint}") from exc

    def task(self, request: kp.TaskRequest) -> kp.TaskReply:
        return self._refusable("task", kp.TASK_KEY, request, kp.TaskReply)

    def goal(self, request: kp.GoalRequest) -> kp.GoalReply:
        return self._refusable("goal", kp.GOAL_KEY, request, kp.GoalReply)

    def preconditions(self, action: str, look: bool = True) -> kp.PreconditionsReply:
        """The check, with a fresh look when `look`; while perception is away it waits for it (a
        check without the look it asked for would judge by what was seen before)."""
        return self.calls.call(
            kp.PRECONDITIONS_KEY,
            kp.ConditionRequest(action, detect=look),
            kp.PreconditionsReply,
            self.calls.config.query_timeout_s,
            away=away_service,
        )

    def alternatives(self, action: str) -> kp.AlternativesReply:
        return self._q(
            kp.ALTERNATIVES_KEY, kp.ConditionRequest(action, detect=False), kp.AlternativesReply
        )

    def resolve(self, action: str) -> kp.ResolveReply:
        return self._q(kp.RESOLVE_KEY, kp.ResolveRequest(action), kp.ResolveReply)

    def outcome(self, request: kp.OutcomeRequest) -> kp.OutcomeReply:
        return self._q(kp.OUTCOME_KEY, request, kp.OutcomeReply)


class ZenohRobot:
    """Performs primitive actions on the executor keys the operators name."""

    def __init__(self, calls: _Calls) -> None:
        self.calls = calls

    def perform(self, service_name: str, request: dict[str, Any]) -> ActionResult:
        try:
            return self.calls.call(
                service_name, request, ActionResult, self.calls.config.action_timeout_s
            )
        except zh.RemoteError as exc:
            return ActionResult(
                action=service_name.rsplit("/", 1)[-1],
                success=False,
                code=exc.error.code,
                reason=f"refused: {exc.error.message}",
            )


class PlannerService(ServiceBase):
    """Serves `planner/run`, one run at a time, and publishes plan events."""

    def __init__(self, config: PlannerConfig) -> None:
        super().__init__(config.zenoh)
        self.config = config
        self._events: zenoh.Publisher | None = None
        self._busy = threading.Lock()
        self._started_s = time.monotonic()

    def start(self) -> None:
        self.open_session()
        self._events = self.publisher(EVENTS_KEY, congestion_control=zenoh.CongestionControl.BLOCK)
        self.serve(RUN_KEY, RunRequest, self.on_run)
        # ping answers on its own thread, so it is answered while a run is going on
        self.serve(PING_KEY, Ping, self.on_ping)
        self.declare_alive(SERVICE_NAME)
        log.info("planner ready under %s/", self.prefix)

    def _stop_work(self) -> None:
        self._events = None

    def emit(self, event: PlanEvent) -> None:
        log.info("%s %s %s", event.kind, event.action, event.message)
        if self._events is not None:
            self._events.put(to_json(event), encoding=zenoh.Encoding.APPLICATION_JSON)

    def on_ping(self, _req: Ping) -> Pong:
        return Pong(
            service=SERVICE_NAME, pid=os.getpid(), uptime_s=time.monotonic() - self._started_s
        )

    def on_run(self, req: RunRequest) -> RunReply:
        if req.max_depth < 0 or req.max_attempts < 1 or req.max_chance_attempts < 1:
            raise zh.RequestError(
                "bad_request",
                "max_depth must be >= 0, max_attempts and max_chance_attempts >= 1",
            )
        if not self._busy.acquire(blocking=False):
            raise zh.RequestError("busy", "a task is already running; wait for its reply")
        try:
            calls = _Calls(self.session, self.config, self.emit)
            planner = DynamicPlanner(ZenohKnowledge(calls), ZenohRobot(calls), self.emit)
            try:
                return planner.run(req)
            except PlanningError as exc:
                self.emit(PlanEvent(kind="task_failed", message=str(exc)))
                raise zh.RequestError("refused", str(exc)) from exc
            except (ServiceUnavailableError, RequestBuildError) as exc:
                self.emit(PlanEvent(kind="task_failed", message=str(exc)))
                return RunReply(task="", success=False, reason=str(exc))
            except zh.RemoteError as exc:
                message = f"the knowledge base refused a query: {exc}"
                self.emit(PlanEvent(kind="task_failed", message=message))
                return RunReply(task="", success=False, reason=message)
        finally:
            self._busy.release()
