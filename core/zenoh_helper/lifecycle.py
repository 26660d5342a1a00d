"""A process's life on the Zenoh network: opening a session, readiness, serving until a signal.

Owns `open_session` (and `NotConnectedError` when a client finds no router), the embeddable
router, readiness by liveliness tokens (`declare_alive`, `alive_services`, `wait_alive`: never by
sleeping) and `serve_until_signalled`, the main loop of every service. The options these take are
`core.zenoh_helper.options`'.
"""

from __future__ import annotations

import logging
import os
import signal
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from typing import Protocol

import zenoh

from core.zenoh_helper.options import ZenohOptions, make_config, router_options
from core.zenoh_helper.query import NoReplyError
from schemas.common import ALIVE_KEY, full_key

log = logging.getLogger("core.zenoh_helper")
"""One logger for the whole helper, named as before it was split into modules."""


class NotConnectedError(zenoh.ZError):  # type: ignore[misc]  # final in the stubs only
    """A client session reached no router at any of its endpoints (or was refused by it).

    A `zenoh.ZError`, as `zenoh.open` raised before; `reason` is zenoh's own message.
    """

    def __init__(
        self, endpoints: Sequence[str], reason: str = "", config_path: str | None = None
    ) -> None:
        super().__init__(f"no router at {', '.join(endpoints)}" + (f": {reason}" if reason else ""))
        self.endpoints = list(endpoints)
        self.reason = reason
        self.config_path = config_path


def open_session(options: ZenohOptions) -> zenoh.Session:
    """Open one Zenoh session for these options.

    A client that reaches no router at any of its endpoints raises `NotConnectedError` (a
    `zenoh.ZError`), so that callers can say "nothing is running there" instead of a traceback.
    """
    config = make_config(options)
    if options.mode != "client":
        return zenoh.open(config)
    try:
        return zenoh.open(config)
    except zenoh.ZError as exc:
        raise NotConnectedError(options.connect, str(exc), options.config_path) from exc


@contextmanager
def embedded_router(
    port: int, host: str = "127.0.0.1", config_path: str | None = None
) -> Iterator[zenoh.Session]:
    """Run a Zenoh router inside this process for as long as the context lasts.

    `config_path` applies a router config file (authentication, access control); see
    `router_options`. A zenohd plugin section in it (REST) is ignored here: plugins need zenohd.
    """
    session = open_session(router_options(port, host, config_path))
    try:
        yield session
    finally:
        session.close()


# --------------------------------------------------------------------------- readiness


def alive_key(prefix: str, service: str) -> str:
    """The liveliness key of one service under a prefix."""
    return full_key(prefix, ALIVE_KEY.format(service=service))


def declare_alive(session: zenoh.Session, prefix: str, service: str) -> zenoh.LivelinessToken:
    """Declare that `service` is ready; the token vanishes when the session closes or dies."""
    return session.liveliness().declare_token(alive_key(prefix, service))


def alive_services(session: zenoh.Session, prefix: str, timeout_s: float = 1.0) -> set[str]:
    """The services whose liveliness tokens are visible now."""
    names: set[str] = set()
    base = alive_key(prefix, "*")[:-1]
    for reply in session.liveliness().get(alive_key(prefix, "*"), timeout=timeout_s):
        if reply.ok is not None:
            names.add(str(reply.ok.key_expr)[len(base) :])
    return names


def wait_alive(
    session: zenoh.Session, prefix: str, services: list[str], timeout_s: float = 30.0
) -> None:
    """Block until every named service has declared its liveliness token (or raise NoReplyError)."""
    wanted = set(services)
    seen: set[str] = set()
    done = threading.Event()
    base = alive_key(prefix, "*")[:-1]
    lock = threading.Lock()

    def on_sample(sample: zenoh.Sample) -> None:
        if sample.kind != zenoh.SampleKind.PUT:
            return
        with lock:
            seen.add(str(sample.key_expr)[len(base) :])
            if wanted <= seen:
                done.set()

    subscriber = session.liveliness().declare_subscriber(
        alive_key(prefix, "*"), on_sample, history=True
    )
    try:
        if not done.wait(timeout_s):
            with lock:
                missing = sorted(wanted - seen)
            raise NoReplyError(
                f"services not ready after {timeout_s:.0f} s: {', '.join(missing)}",
                services=missing,
            )
    finally:
        subscriber.undeclare()


# --------------------------------------------------------------------------- serving


class Service(Protocol):
    """What every artprof service offers its `main()`."""

    def start(self) -> None: ...
    def close(self) -> None: ...


def serve_until_signalled(service: Service, name: str) -> int:
    """Start `service`, run until SIGINT/SIGTERM (a second one forces), close it; exit code.

    A service that cannot start is closed and reported; the code is 2, as for bad flags.
    """
    stop = threading.Event()

    def on_signal(_signum: int, _frame: object) -> None:
        if stop.is_set():
            os._exit(130)
        stop.set()

    signal.signal(signal.SIGINT, on_signal)
    signal.signal(signal.SIGTERM, on_signal)
    try:
        service.start()
    except Exception as exc:
        log.error("%s could not start: %s", name, exc)
        service.close()
        return 2
    try:
        stop.wait()
    finally:
        service.close()
    return 0
