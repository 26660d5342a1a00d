"""What every conformance check stands on: the `Probe` (a session on the executor's network,
typed calls, and what the checks learn on the way), a check's outcome (`Check`), and how a check
fails or is skipped (`expect`, `CheckFailed`, `CheckSkipped`, `run_check`).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Literal

import msgspec
import zenoh

from core import zenoh_helper as zh
from schemas import executor as ex
from schemas.common import Error, full_key
from schemas.knowledge import SemanticMap

Status = Literal["pass", "fail", "skip"]

ACTION_KEYS: dict[str, str] = {
    "navigate_to": ex.NAVIGATE_TO_KEY,
    "pick_up": ex.PICK_UP_KEY,
    "put_down": ex.PUT_DOWN_KEY,
    "open": ex.OPEN_KEY,
    "open_box": ex.OPEN_BOX_KEY,
    "open_drawer": ex.OPEN_DRAWER_KEY,
    "close": ex.CLOSE_KEY,
    "charge": ex.CHARGE_KEY,
}
NOT_JSON = b"\xffnot json"
"""A payload every queryable must answer (with a `bad_request` Error)."""


@dataclass
class Check:
    """One check's outcome: `detail` says what was seen, in a sentence or two."""

    name: str
    status: Status
    detail: str
    required: bool = True


class CheckFailed(Exception):  # noqa: N818 (an outcome, not a bug)
    """Raised inside a check: the executor broke the contract (`detail` says how)."""


class CheckSkipped(Exception):  # noqa: N818
    """Raised inside a check: what it checks is optional and absent, or could not be seen."""


def expect(ok: object, detail: str) -> None:
    """Go on when `ok`, else fail the check with `detail`."""
    if not ok:
        raise CheckFailed(detail)


@dataclass
class Reply:
    """What one query got: `ok` (a reply), `err` (an error reply) or `none` (nothing)."""

    kind: Literal["ok", "err", "none"]
    payload: bytes = b""

    def error(self) -> Error | None:
        try:
            return msgspec.json.decode(self.payload, type=Error) if self.kind == "err" else None
        except msgspec.MsgspecError:
            return None


@dataclass
class Probe:
    """A session on the executor's network and what the checks learn on the way."""

    session: zenoh.Session
    prefix: str
    timeout_s: float = 10.0
    """How long a quick query may take."""
    action_timeout_s: float = 120.0
    """How long an action may take."""
    served: dict[str, bool] = field(default_factory=dict)
    """Action name -> whether its key answers."""
    semantic_map: SemanticMap | None = None

    def key(self, suffix: str) -> str:
        return full_key(self.prefix, suffix)

    def raw(self, suffix: str, payload: bytes, timeout_s: float | None = None) -> Reply:
        replies = self.session.get(
            self.key(suffix),
            payload=payload,
            encoding=zenoh.Encoding.APPLICATION_JSON,
            timeout=timeout_s or self.timeout_s,
        )
        for reply in replies:
            if reply.ok is not None:
                return Reply("ok", reply.ok.payload.to_bytes())
            if reply.err is not None:
                return Reply("err", reply.err.payload.to_bytes())
        return Reply("none")

    def call(
        self, suffix: str, request: Any, reply_type: type[Any], timeout_s: float | None = None
    ) -> Any:
        """The typed reply; fails the check on an error reply, silence or a bad shape."""
        reply = self.raw(suffix, msgspec.json.encode(request), timeout_s)
        expect(
            reply.kind != "none", f"{suffix}: no reply within {timeout_s or self.timeout_s:.0f} s"
        )
        if reply.kind == "err":
            error = reply.error()
            raise CheckFailed(
                f"{suffix}: error reply "
                + (f"{error.code}: {error.message}" if error else repr(reply.payload[:200]))
            )
        try:
            return msgspec.json.decode(reply.payload, type=reply_type)
        except msgspec.MsgspecError as exc:
            raise CheckFailed(f"{suffix}: the reply is no {reply_type.__name__}: {exc}") from exc

    def act(self, name: str, request: Any) -> ex.ActionResult:
        result: ex.ActionResult = self.call(
            ACTION_KEYS[name], request, ex.ActionResult, self.action_timeout_s
        )
        expect(result.action == name, f"{name}: the result names action {result.action!r}")
        expect(
            result.success or result.code in ex.FAILURE_CODES,
            f"{name}: failure code {result.code!r} is none of {', '.join(ex.FAILURE_CODES)}",
        )
        return result

    def snapshot(self) -> ex.WorldState:
        state: ex.WorldState = self.call(ex.SNAPSHOT_KEY, ex.SnapshotRequest(), ex.WorldState)
        return state

    def has(self, suffix: str) -> bool:
        """Whether a queryable answers `suffix` at all (a garbage payload must get an answer)."""
        return self.raw(suffix, NOT_JSON, 3.0).kind != "none"

    @contextmanager
    def states(self) -> Iterator[list[tuple[float, ex.WorldState]]]:
        """Collect (arrival monotonic time, state) of `executor/state` while inside."""
        got: list[tuple[float, ex.WorldState]] = []
        lock = threading.Lock()

        def on_sample(sample: zenoh.Sample) -> None:
            try:
                state = zh.decode_sample(sample, ex.WorldState)
            except msgspec.MsgspecError:
                state = None  # counted by the check that reads the stream
            with lock:
                got.append((time.monotonic(), state))  # type: ignore[arg-type]

        sub = self.session.declare_subscriber(self.key(ex.STATE_KEY), on_sample)
        try:
            yield got
        finally:
            sub.undeclare()


def run_check(
    name: str, body: Callable[[Probe], str], probe: Probe, required: bool = True
) -> Check:
    """Run one check; what it returns is its pass detail."""
    try:
        return Check(name, "pass", body(probe), required)
    except CheckFailed as exc:
        return Check(name, "fail", str(exc), required)
    except CheckSkipped as exc:
        return Check(name, "skip", str(exc), required)
    except Exception as exc:  # a check that broke is a failure the report must show
        return Check(name, "fail", f"{type(exc).__name__}: {exc}", required)


def base_moved_m(before: ex.WorldState, after: ex.WorldState) -> float:
    """How far the base is, in the plane, from where it stood in `before`."""
    return math.hypot(after.base_x_m - before.base_x_m, after.base_y_m - before.base_y_m)
