"""What every executor backend shares (the MuJoCo executor, the PyRoboSim world).

- `BackendError`, `UnknownNameError`, `BusyError`: what a backend raises for a request it
  refuses on purpose (each backend's own errors derive from them); `ERROR_CODES` is the one
  table from those to the `Error` codes of the replies, `error_reply` applies it.
- `ActionFailed` and `run_action`: an action timed, its armed fault applied, a failure raised
  inside it turned into a failed `ActionResult` with its code.
- `ArmedFaults`: `executor/inject_fault`'s one-shot faults, the same rules for every backend.
- `BusyGuard`: one action at a time; a second one is answered `busy` at once (`admit`, the
  `zh.Served` hook of an action's queryable: checked in the Zenoh callback once the request is
  decoded, so a malformed request never marks busy).
- `WorldThread`: the one thread that owns the simulator; it builds the world and `start()`
  returns once it did, or raises what went wrong.
- `WorldCache`: what the world last showed (state, semantic map, ground truth, viewer geometry),
  so snapshot-like queries are answered from Zenoh threads without touching the simulator.
- `serve_actions`, `serve_queries`: a backend's queryables from its table of routes, actions
  behind its `BusyGuard`, every refusal answered through `error_reply`.
"""

from __future__ import annotations

import contextlib
import os
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from typing import Any

import msgspec

from core import zenoh_helper as zh
from core.errors import BackendError, BusyError, UnknownNameError
from core.service_base import ServiceBase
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

ERROR_CODES: dict[type[Exception], str] = {
    UnknownNameError: "unknown_name",
    BusyError: "busy",
    BackendError: "bad_request",
}
"""The `Error` code a backend's refusal is answered with; the first row the exception is an
instance of wins (an executor's `UnknownNameError` is an `ExecutorError` too). Anything else a
handler raises is `internal`; a `zh.RequestError` is its own reply."""


def error_reply(exc: Exception) -> Error | None:
    """The `Error` reply for `exc` by `ERROR_CODES` (the message is the exception's; an unknown
    name's hint lists the known ids), None when no row matches: the `zh.ErrorMapper` of every
    backend's queryables."""
    for kind, code in ERROR_CODES.items():
        if isinstance(exc, kind):
            hint = f"known: {', '.join(exc.known)}" if isinstance(exc, UnknownNameError) else ""
            return Error(code=code, message=str(exc), hint=hint)
    return None


def unknown_name_reply(exc: UnknownNameError) -> zh.RequestError:
    """The `unknown_name` error reply for `exc`, the known ids as its hint."""
    error = error_reply(exc)
    assert error is not None
    return zh.RequestError(error.code, error.message, hint=error.hint)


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
        stamp_s=sim_time_s(),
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

    @contextlib.contextmanager
    def hold(self, name: str, refusal: type[BusyError] = BusyError) -> Iterator[None]:
        """Run action `name` exclusively (the library's side of the guard). Goes ahead when the
        claim holds, and when `name` is the action this guard's queryable admitted (its `finish`
        releases); raises `refusal` naming the running action otherwise."""
        running = self.claim(name)
        if running and running != name:
            raise refusal(busy_error(name, running).message)
        try:
            yield
        finally:
            if not running:
                self.release()

    def admit(self, name: str) -> zh.Admit:
        """The `zh.Served` admit of action `name`'s queryable: claims, or refuses with `busy`
        naming the running action. Whoever runs the action `release`s before replying."""

        def claim(_request: Any) -> Error | None:
            running = self.claim(name)
            return busy_error(name, running) if running else None

        return claim


def busy_error(name: str, running: str) -> Error:
    return Error(
        code="busy",
        message=f"cannot start {name}: {running} is running; actions run one at a time",
        hint="wait for the running action's reply, then ask again",
    )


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


ActionRoute = tuple[str, str, type[Any], Callable[[Any], Any]]
"""An action's queryable: the action's name, its key suffix, request type and handler."""
QueryRoute = tuple[str, type[Any], Callable[[Any], Any]]
"""A query's queryable: key suffix, request type and handler."""


def serve_actions(
    service: ServiceBase,
    actions: Sequence[ActionRoute],
    busy: BusyGuard,
    dispatch: zh.Dispatch,
    finish: Callable[[], None],
) -> None:
    """Serve each action: admitted by `busy` (a second one is answered `busy` at once), run
    through `dispatch` (onto the world's thread), `finish` after it and before its reply."""
    for name, suffix, rtype, handler in actions:
        service.serve(
            suffix,
            rtype,
            handler,
            dispatch,
            admit=busy.admit(name),
            finish=finish,
            errors=error_reply,
        )


def serve_queries(
    service: ServiceBase, queries: Sequence[QueryRoute], dispatch: zh.Dispatch | None = None
) -> None:
    """Serve each query through `dispatch` (None: a thread of its own, see `zh.Served`)."""
    for suffix, rtype, handler in queries:
        service.serve(suffix, rtype, handler, dispatch, errors=error_reply)
