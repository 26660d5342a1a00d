"""What every executor backend shares (the MuJoCo executor, the PyRoboSim world).

- `UnknownNameError`: a request named an id the world does not have; the reply lists the known.
- `ActionFailed` and `run_action`: an action timed, its armed fault applied, a failure raised
  inside it turned into a failed `ActionResult` with its code.
- `ArmedFaults`: `executor/inject_fault`'s one-shot faults, the same rules for every backend.
- `BusyGuard`: one action at a time; a second one is answered `busy` at once.
- `action_callback`: decode in the Zenoh callback (a malformed request never marks busy), guard,
  then hand the work to the thread that owns the simulator.
- `Job`: a decoded request queued for the thread that owns the simulator.
- `WorldThread`: the one thread that owns the simulator; it builds the world and `start()`
  returns once it did, or raises what went wrong.
- `WorldCache`: what the world last showed (state, semantic map, ground truth, viewer geometry),
  so snapshot-like queries are answered from Zenoh threads without touching the simulator.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import msgspec
import zenoh

from artprof import zenoh_helper as zh
from schemas.common import Error, Pong
from schemas.executor import (
    ACTION_NAMES,
    ActionResult,
    GroundTruth,
    GroundTruthRequest,
    InjectFaultReply,
    InjectFaultRequest,
    SemanticMapRequest,
    SnapshotRequest,
    WorldState,
)
from schemas.knowledge import SemanticMap


class UnknownNameError(Exception):
    """A request named an id that is not in the world; the message lists the known ids."""

    def __init__(self, kind: str, name: str, known: list[str]) -> None:
        super().__init__(f"unknown {kind} {name!r}; known: {', '.join(sorted(known)) or '(none)'}")
        self.kind = kind
        self.name = name
        self.known = sorted(known)


def unknown_name_reply(exc: UnknownNameError) -> zh.RequestError:
    """The `unknown_name` error reply for `exc`, the known ids as its hint."""
    return zh.RequestError("unknown_name", str(exc), hint=f"known: {', '.join(exc.known)}")


class ActionFailed(Exception):  # noqa: N818 (it is a result, not a bug)
    """Raised inside an action to end it with a failure result (`code`, `reason`, details)."""

    def __init__(
        self, code: str, reason: str, details: dict[str, Any] | None = None, **more: Any
    ) -> None:
        super().__init__(reason)
        self.code = code
        self.reason = reason
        self.details = {**(details or {}), **more}


def run_action(
    name: str,
    body: Callable[[], tuple[str, dict[str, Any]]],
    faults: ArmedFaults,
    sim_time_s: Callable[[], float],
    add_details: Callable[[dict[str, Any]], None] | None = None,
) -> ActionResult:
    """Run one action: an armed fault fails it first; `body` returns (what it achieved, details)
    or raises `ActionFailed`; wall and simulated time are measured."""
    wall0, sim0 = time.monotonic(), sim_time_s()
    try:
        fault = faults.take(name)
        if fault is not None:
            raise ActionFailed("injected", f"injected fault: {fault}")
        reason, details = body()
        success, code = True, ""
    except ActionFailed as exc:
        success, code, reason, details = False, exc.code, exc.reason, exc.details
    if add_details is not None:
        add_details(details)
    return ActionResult(
        action=name,
        success=success,
        reason=reason,
        code=code,
        duration_s=time.monotonic() - wall0,
        sim_time_s=sim_time_s() - sim0,
        details=details,
    )


class ArmedFaults:
    """Faults armed by `executor/inject_fault`: the next call of an action (or of any) fails
    once with the given reason. Thread-safe: armed from Zenoh threads, taken by the sim's."""

    def __init__(self, unknown: type[UnknownNameError] = UnknownNameError) -> None:
        self._lock = threading.Lock()
        self._armed: dict[str, str] = {}
        self._unknown = unknown
        """What a bad action name raises: the backend's own `UnknownNameError`."""

    def arm(self, action: str = "any", reason: str = "injected fault") -> dict[str, str]:
        """Arm one; returns every pending fault. Raises `UnknownNameError` for a bad action."""
        if action != "any" and action not in ACTION_NAMES:
            raise self._unknown("action", action, [*ACTION_NAMES, "any"])
        with self._lock:
            self._armed[action] = reason
            return dict(self._armed)

    def take(self, action: str) -> str | None:
        """The reason `action` must fail now, spending the fault; None when none is armed."""
        with self._lock:
            return self._armed.pop(action, None) or self._armed.pop("any", None)

    def clear(self) -> None:
        with self._lock:
            self._armed.clear()


def inject_fault_reply(
    arm: Callable[[str, str], dict[str, str]], req: InjectFaultRequest
) -> InjectFaultReply:
    """`executor/inject_fault`'s reply: `arm` (a backend's `inject_fault`) on the request."""
    try:
        return InjectFaultReply(armed=arm(req.action, req.reason))
    except UnknownNameError as exc:
        raise unknown_name_reply(exc) from exc


class BusyGuard:
    """The name of the action running now; actions run one at a time."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._name = ""

    def claim(self, name: str) -> str:
        """Claim for `name`; returns the action already running ("" when the claim held)."""
        with self._lock:
            running = self._name
            if not running:
                self._name = name
            return running

    def release(self) -> None:
        with self._lock:
            self._name = ""

    @property
    def current(self) -> str:
        with self._lock:
            return self._name


def busy_error(name: str, running: str) -> Error:
    return Error(
        code="busy",
        message=f"cannot start {name}: {running} is running; actions run one at a time",
        hint="wait for the running action's reply, then ask again",
    )


def action_callback(
    name: str,
    request_type: type[Any],
    guard: BusyGuard | None,
    enqueue: Callable[[zenoh.Query, Any], None],
) -> Callable[[zenoh.Query], None]:
    """A queryable callback: decode (a malformed request is answered at once and never marks
    busy), claim `guard` when given (a second action is answered `busy`), then `enqueue`."""

    def on_query(query: zenoh.Query) -> None:
        try:
            payload = query.payload.to_bytes() if query.payload is not None else b""
            request = zh.decode_request(request_type, payload, zh.query_parameters(query))
        except zh.RequestError as exc:
            zh.reply_error(query, exc.error)
            query.drop()
            return
        if guard is not None:
            running = guard.claim(name)
            if running:
                zh.reply_error(query, busy_error(name, running))
                query.drop()
                return
        enqueue(query, request)

    return on_query


class WorldCache:
    """What the world last showed, written by the sim thread, read by query handlers."""

    def __init__(self, busy: BusyGuard) -> None:
        self._lock = threading.Lock()
        self._busy = busy
        self._values: dict[str, Any] = {}

    def update(self, **values: Any) -> None:
        """Set `state`, `semantic_map`, `ground_truth`, `geometry` (None: not served)."""
        with self._lock:
            self._values.update(values)

    def get(self, name: str) -> Any:
        with self._lock:
            return self._values.get(name)

    def snapshot(self, _req: SnapshotRequest) -> WorldState:
        state: WorldState | None = self.get("state")
        assert state is not None
        busy = self._busy.current
        return msgspec.structs.replace(state, busy=bool(busy), current_action=busy)

    def semantic_map(self, _req: SemanticMapRequest) -> SemanticMap:
        smap: SemanticMap | None = self.get("semantic_map")
        assert smap is not None
        return smap

    def ground_truth(self, _req: GroundTruthRequest) -> GroundTruth:
        truth: GroundTruth | None = self.get("ground_truth")
        assert truth is not None
        return truth


def pong(service: str, started_s: float) -> Pong:
    """The ping reply of a service that started at monotonic time `started_s`."""
    return Pong(service=service, pid=os.getpid(), uptime_s=time.monotonic() - started_s)


@dataclass
class Job:
    """A decoded request queued for the simulator's thread, with the query to answer."""

    name: str
    query: zenoh.Query
    request: Any
    handler: Callable[[Any], Any]
    action: bool = True
    """An action (holds busy until it ends); otherwise a queued query such as detect."""


class WorldThread:
    """The one thread that owns a simulator (neither MuJoCo's GL context nor PyRoboSim may be
    touched from elsewhere): it runs `setup` (load the world), reports how that went to the
    caller of `start`, then runs `serve` (jobs, until that returns)."""

    def __init__(self, name: str, setup: Callable[[], None], serve: Callable[[], None]) -> None:
        self._setup = setup
        self._serve = serve
        self._ready = threading.Event()
        self._startup_error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._started = False

    def start(self) -> None:
        """Start the thread and wait until the world is loaded; raise what loading raised."""
        self._started = True
        self._thread.start()
        self._ready.wait()
        if self._startup_error is not None:
            raise self._startup_error

    def join(self, timeout_s: float = 30.0) -> None:
        if self._started:
            self._thread.join(timeout=timeout_s)

    def _run(self) -> None:
        try:
            self._setup()
        except BaseException as exc:  # reported to start(), which raises it
            self._startup_error = exc
            self._ready.set()
            return
        self._ready.set()
        self._serve()
