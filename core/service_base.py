"""The lifecycle every artprof service shares: its session, what it declares, and how it stops.

A service subclasses `ServiceBase` and, while it starts, declares what it offers through these
helpers: `publisher`, `queryable` (a raw callback), `serve` (decoded requests answered in order
by `zenoh_helper.Served`: every service's queryables, the executors' actions with their busy
check included) and `subscribe`; it declares readiness last with `declare_alive`.
`close()` undoes everything in the one safe order:

1. the liveliness tokens (nobody starts to rely on the service any more),
2. the queryables, served keys and subscribers (no new work comes in),
3. `_stop_work()`, the subclass's own threads and resources (queued work is answered),
4. the publishers, then the session when the service opened it itself.

`close()` may be called on a service that never started or that failed half way; the service
is a context manager (`with Service(config) as s: ...`, `Lifecycle`, which the launcher uses
too) that closes a start failing half way.
"""

from __future__ import annotations

from collections.abc import Callable
from types import TracebackType
from typing import Any, Self, TypeVar

import msgspec
import zenoh

from core import zenoh_helper as zh
from schemas.common import full_key

Req = TypeVar("Req", bound=msgspec.Struct)


class Lifecycle:
    """`start()`/`close()` as a context manager; a start that fails half way is closed again,
    so nothing it declared outlives it."""

    def start(self) -> None:
        raise NotImplementedError

    def close(self) -> None:
        raise NotImplementedError

    def __enter__(self) -> Self:
        try:
            self.start()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


class ServiceBase(Lifecycle):
    """Owns a service's Zenoh session and declarations; see the module docstring."""

    def __init__(self, options: zh.ZenohOptions, session: zenoh.Session | None = None) -> None:
        self.zenoh_options = options
        self.prefix = options.prefix
        self._session = session
        self._own_session = session is None
        self._tokens: list[zenoh.LivelinessToken] = []
        self._queryables: list[zenoh.Queryable[None]] = []
        self._served: list[zh.Served] = []
        self._subscribers: list[Any] = []
        self._publishers: dict[str, zenoh.Publisher] = {}

    # ----------------------------------------------------------------- declaring

    @property
    def session(self) -> zenoh.Session:
        if self._session is None:
            raise RuntimeError(f"{type(self).__name__} has no session: start() it first")
        return self._session

    @property
    def started(self) -> bool:
        return self._session is not None

    def key(self, suffix: str) -> str:
        """The full key of `suffix` under this service's prefix."""
        return full_key(self.prefix, suffix)

    def open_session(self) -> zenoh.Session:
        """The given session, or a new one from the options (closed again by `close`)."""
        if self._session is None:
            self._session = zh.open_session(self.zenoh_options)
        return self._session

    def publisher(self, suffix: str, **options: Any) -> zenoh.Publisher:
        """Declare a publisher on `suffix`; `self._publishers[suffix]` holds it (one per key)."""
        if suffix in self._publishers:
            raise ValueError(f"a publisher on {suffix!r} is declared already")
        pub = self.session.declare_publisher(self.key(suffix), **options)
        self._publishers[suffix] = pub
        return pub

    def queryable(self, suffix: str, callback: Callable[[zenoh.Query], None]) -> None:
        """A queryable whose callback does its own decoding and replying."""
        self._queryables.append(self.session.declare_queryable(self.key(suffix), callback))

    def serve(
        self,
        suffix: str,
        request_type: type[Req],
        handler: Callable[[Req], Any],
        dispatch: zh.Dispatch | None = None,
        *,
        admit: zh.Admit | None = None,
        finish: Callable[[], None] | None = None,
        errors: zh.ErrorMapper | None = None,
        msgpack: bool = False,
    ) -> zh.Served:
        """Answer decoded `request_type` queries on `suffix` one at a time, in arrival order,
        on a thread of their own or through `dispatch`; `admit` may refuse one at once (busy),
        `finish` runs after the handler and before the reply, `errors` maps what it raised to
        its `Error`, `msgpack` replies in msgpack (see `zh.Served`)."""
        served = zh.Served(
            self.session,
            self.key(suffix),
            request_type,
            handler,
            dispatch,
            admit=admit,
            finish=finish,
            errors=errors,
            msgpack=msgpack,
        )
        self._served.append(served)
        return served

    def subscribe(self, suffix: str, callback: Callable[[zenoh.Sample], None]) -> None:
        self._subscribers.append(self.session.declare_subscriber(self.key(suffix), callback))

    def declare_alive(self, *names: str) -> None:
        """Readiness: one liveliness token per service name this process stands for."""
        for name in names:
            self._tokens.append(zh.declare_alive(self.session, self.prefix, name))

    # ----------------------------------------------------------------- stopping

    def _stop_work(self) -> None:
        """Stop the subclass's own threads and resources; nothing new arrives by now."""

    def close(self) -> None:
        """Undo everything `start` declared, in the order of the module docstring."""
        for declared in (self._tokens, self._queryables, self._subscribers):
            for declaration in declared:
                declaration.undeclare()
            declared.clear()
        for served in self._served:
            served.close()
        self._served.clear()
        self._stop_work()
        for pub in self._publishers.values():
            pub.undeclare()
        self._publishers.clear()
        if self._own_session and self._session is not None:
            self._session.close()
            self._session = None
