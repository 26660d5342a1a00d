"""Stand-ins for the zenoh objects the query helpers use (query, payload, queryable, a session
that declares queryables), for the tests of `zenoh_helper.query` and `ServiceBase` that run
without a network."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import msgspec
import zenoh

from schemas.common import Error


def as_any(fake: object) -> Any:
    """A stand-in where the helper expects a zenoh object."""
    return fake


@dataclass
class FakePayload:
    data: bytes

    def to_bytes(self) -> bytes:
        return self.data


@dataclass
class FakeQuery:
    """What `answer` and `Served` use of a `zenoh.Query`; records the replies (and, with an
    `events` log, "reply" in it when one leaves)."""

    payload_bytes: bytes | None = None
    parameters: str = ""
    key_expr: str = "artprof/test/thing"
    replies: list[tuple[str, bytes]] = field(default_factory=list)
    dropped: bool = False
    events: list[str] | None = None

    @property
    def payload(self) -> FakePayload | None:
        return None if self.payload_bytes is None else FakePayload(self.payload_bytes)

    def reply(self, key: str, data: bytes, encoding: Any = None) -> None:
        assert key == self.key_expr
        self._record("ok", data, encoding)

    def reply_err(self, data: bytes, encoding: Any = None) -> None:
        self._record("err", data, encoding)

    def _record(self, kind: str, data: bytes, encoding: Any) -> None:
        assert encoding == zenoh.Encoding.APPLICATION_JSON
        if self.events is not None:
            self.events.append("reply")
        self.replies.append((kind, data))

    def drop(self) -> None:
        self.dropped = True

    def error(self) -> Error:
        """The one reply, an `Error`."""
        ((kind, data),) = self.replies
        assert kind == "err"
        return msgspec.json.decode(data, type=Error)


class FakeQueryable:
    def __init__(self) -> None:
        self.undeclared = False

    def undeclare(self) -> None:
        self.undeclared = True


class FakeServingSession:
    """Declares queryables: `callbacks[key]` is the callback of the one on `key`."""

    def __init__(self) -> None:
        self.callbacks: dict[str, Callable[[Any], None]] = {}
        self.queryable = FakeQueryable()

    def declare_queryable(self, key: str, callback: Callable[[Any], None]) -> FakeQueryable:
        self.callbacks[key] = callback
        return self.queryable
