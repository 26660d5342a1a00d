"""The one Zenoh helper every service and the CLI share.

Flags, session opening, the embeddable router, typed queryables that answer bad requests with an
`Error`, typed client calls, and readiness by liveliness tokens (never by sleeping).
"""

from __future__ import annotations

import argparse
import json
import logging
import os
import queue
import signal
import socket
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager, suppress
from functools import partial
from typing import Any, Protocol, TypeVar

import msgspec
import zenoh

from schemas.common import ALIVE_KEY, DEFAULT_PREFIX, Error, full_key, to_json

log = logging.getLogger(__name__)

DEFAULT_ROUTER_PORT = 7447
DEFAULT_ROUTER_ENDPOINT = f"tcp/127.0.0.1:{DEFAULT_ROUTER_PORT}"
MAX_REQUEST_BYTES = 1 << 20
"""Requests above this size are refused with an Error before decoding (1 MiB)."""

Req = TypeVar("Req", bound=msgspec.Struct)
Rep = TypeVar("Rep")


class ZenohOptions(msgspec.Struct, forbid_unknown_fields=True):
    """How a process joins the Zenoh network."""

    mode: str = "client"
    """`client` (connect to a router, the default), `peer`, or `router`."""
    connect: list[str] = msgspec.field(default_factory=lambda: [DEFAULT_ROUTER_ENDPOINT])
    """Endpoints to connect to, e.g. `tcp/127.0.0.1:7447`."""
    listen: list[str] = msgspec.field(default_factory=list)
    """Endpoints to listen on; keep them on 127.0.0.1 unless you deploy across machines."""
    config_path: str | None = None
    """A zenoh JSON5 config file applied first; the flags above override it."""
    prefix: str = DEFAULT_PREFIX
    """Key prefix of this robot's channels."""


def add_zenoh_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the flags every artprof program takes (`--mode/--connect/--listen/--config/--prefix`)."""
    group = parser.add_argument_group("zenoh")
    group.add_argument("--mode", default="client", choices=["client", "peer", "router"])
    group.add_argument(
        "--connect",
        action="append",
        default=None,
        help=f"endpoint to connect to (repeatable; default {DEFAULT_ROUTER_ENDPOINT})",
    )
    group.add_argument("--listen", action="append", default=None, help="endpoint to listen on")
    group.add_argument("--config", default=None, help="zenoh JSON5 config file")
    group.add_argument(
        "--prefix", default=DEFAULT_PREFIX, help=f"key prefix (default {DEFAULT_PREFIX})"
    )


def options_from_args(ns: argparse.Namespace) -> ZenohOptions:
    """Build `ZenohOptions` from parsed `add_zenoh_arguments` flags."""
    return ZenohOptions(
        mode=ns.mode,
        connect=ns.connect if ns.connect is not None else [DEFAULT_ROUTER_ENDPOINT],
        listen=ns.listen or [],
        config_path=ns.config,
        prefix=ns.prefix,
    )


def make_config(options: ZenohOptions) -> zenoh.Config:
    """Zenoh config for the options: explicit endpoints, multicast scouting off."""
    config = zenoh.Config.from_file(options.config_path) if options.config_path else zenoh.Config()
    config.insert_json5("mode", json.dumps(options.mode))
    if options.connect:
        config.insert_json5("connect/endpoints", json.dumps(options.connect))
    if options.listen:
        config.insert_json5("listen/endpoints", json.dumps(options.listen))
    config.insert_json5("scouting/multicast/enabled", "false")
    if options.mode == "peer":
        config.insert_json5("scouting/gossip/enabled", "true")
    return config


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


def router_options(
    port: int, host: str = "127.0.0.1", config_path: str | None = None
) -> ZenohOptions:
    """Options of the embeddable router: listens on `host:port` only.

    With `config_path` (e.g. `deploy/zenoh/router.json5`) the file's authentication and access
    control apply; its listen endpoints are replaced by `host:port` and its `connect` endpoints
    (router-to-router links) are kept.
    """
    return ZenohOptions(
        mode="router", connect=[], listen=[f"tcp/{host}:{port}"], config_path=config_path
    )


def client_options(
    port: int,
    prefix: str = DEFAULT_PREFIX,
    host: str = "127.0.0.1",
    config_path: str | None = None,
) -> ZenohOptions:
    """Options of a client of the router at `host:port` (credentials from `config_path`)."""
    return ZenohOptions(
        mode="client", connect=[f"tcp/{host}:{port}"], prefix=prefix, config_path=config_path
    )


def free_port() -> int:
    """A TCP port that is free on 127.0.0.1 right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


# --------------------------------------------------------------------------- errors


class RequestError(Exception):
    """Raised by a handler to answer the query with an `Error` reply."""

    def __init__(self, code: str, message: str, hint: str = "", **details: Any) -> None:
        super().__init__(message)
        self.error = Error(code=code, message=message, hint=hint, details=details)


class RemoteError(Exception):
    """A queryable answered with an `Error` reply."""

    def __init__(self, key: str, error: Error) -> None:
        super().__init__(
            f"{key}: {error.code}: {error.message}" + (f" ({error.hint})" if error.hint else "")
        )
        self.key = key
        self.error = error


class NoReplyError(Exception):
    """Nothing answered a query within its timeout (the service is not running or is stuck).

    `key` is the key that was asked (from `call`), `services` the services that were awaited
    (from `wait_alive`); either may be empty.
    """

    def __init__(self, message: str, key: str | None = None, services: Sequence[str] = ()) -> None:
        super().__init__(message)
        self.key = key
        self.services = list(services)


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


# --------------------------------------------------------------------------- decoding

_decoders: dict[type[Any], msgspec.json.Decoder[Any]] = {}
_error_decoder = msgspec.json.Decoder(Error)


def _decoder(request_type: type[Req]) -> msgspec.json.Decoder[Req]:
    dec = _decoders.get(request_type)
    if dec is None:
        dec = msgspec.json.Decoder(request_type)
        _decoders[request_type] = dec
    return dec


def _field_names(request_type: type[msgspec.Struct]) -> list[str]:
    return [f.encode_name for f in msgspec.structs.fields(request_type)]


def decode_request(request_type: type[Req], payload: bytes, parameters: dict[str, str]) -> Req:
    """Decode a request from the JSON payload or, when there is none, from selector parameters.

    Raises `RequestError` naming what was wrong and the fields that exist.
    """
    fields = ", ".join(_field_names(request_type)) or "(none)"
    if len(payload) > MAX_REQUEST_BYTES:
        raise RequestError(
            "too_large",
            f"request of {len(payload)} bytes exceeds the limit of {MAX_REQUEST_BYTES} bytes",
        )
    try:
        if payload.strip():
            return _decoder(request_type).decode(payload)
        converted: dict[str, Any] = {}
        for name, value in parameters.items():
            converted[name] = _parameter_value(value)
        return msgspec.convert(converted, request_type, strict=False)
    except msgspec.ValidationError as exc:
        raise RequestError(
            "bad_request", f"invalid {request_type.__name__}: {exc}", hint=f"fields: {fields}"
        ) from exc
    except msgspec.DecodeError as exc:
        raise RequestError(
            "bad_request",
            f"payload is not valid JSON for {request_type.__name__}: {exc}",
            hint=f"send a JSON object with fields: {fields}",
        ) from exc


def _parameter_value(value: str) -> Any:
    """Selector parameters are strings; JSON lists/objects are accepted inside them."""
    stripped = value.strip()
    if stripped[:1] in "[{":
        try:
            return json.loads(stripped)
        except json.JSONDecodeError:
            return value
    return value


def query_parameters(query: zenoh.Query) -> dict[str, str]:
    """The selector parameters of a query as a plain dict."""
    text = str(query.parameters)
    out: dict[str, str] = {}
    if not text:
        return out
    for part in text.split(";"):
        if not part:
            continue
        name, _, value = part.partition("=")
        out[name] = value
    return out


# --------------------------------------------------------------------------- serving

Handler = Callable[[Any], msgspec.Struct]


def reply_error(query: zenoh.Query, error: Error) -> None:
    """Answer a query with an `Error` (JSON)."""
    query.reply_err(to_json(error), encoding=zenoh.Encoding.APPLICATION_JSON)


def reply_ok(query: zenoh.Query, message: Any) -> None:
    """Answer a query with a JSON message on the query's own key."""
    query.reply(query.key_expr, to_json(message), encoding=zenoh.Encoding.APPLICATION_JSON)


def answer(query: zenoh.Query, request_type: type[Req], handler: Callable[[Req], Any]) -> None:
    """Decode, handle and reply to one query; every failure becomes an `Error` reply."""
    try:
        payload = query.payload.to_bytes() if query.payload is not None else b""
        request = decode_request(request_type, payload, query_parameters(query))
        reply_ok(query, handler(request))
    except RequestError as exc:
        reply_error(query, exc.error)
    except Exception as exc:  # a handler bug must still answer and keep the service running
        log.exception("handler for %s failed", query.key_expr)
        reply_error(query, Error(code="internal", message=f"{type(exc).__name__}: {exc}"))


Dispatch = Callable[[Callable[[], None]], None]
"""Runs a unit of work somewhere else (e.g. on the one Prolog thread); must not block."""


class Served:
    """A queryable whose queries are answered one at a time, in arrival order.

    The Zenoh callback only enqueues; answering happens on a worker thread of this queryable's
    own or, with `dispatch`, wherever that puts it (the knowledge service answers on its Prolog
    thread, saving a thread hop). Nothing received is dropped: the queue is unbounded.
    """

    def __init__(
        self,
        session: zenoh.Session,
        key: str,
        request_type: type[Req],
        handler: Callable[[Req], Any],
        dispatch: Dispatch | None = None,
    ) -> None:
        self.key = key
        self._request_type = request_type
        self._handler = handler
        self._thread: threading.Thread | None = None
        if dispatch is None:
            self._work: queue.SimpleQueue[Callable[[], None] | None] = queue.SimpleQueue()
            self._thread = threading.Thread(target=self._run, name=f"serve:{key}", daemon=True)
            self._thread.start()
            dispatch = self._work.put
        self._dispatch: Dispatch = dispatch
        self._queryable = session.declare_queryable(key, self._on_query)

    def _on_query(self, query: zenoh.Query) -> None:
        self._dispatch(partial(_answer_and_drop, query, self._request_type, self._handler))

    def _run(self) -> None:
        while (work := self._work.get()) is not None:
            work()

    def close(self) -> None:
        """Stop serving; queries already received are answered first."""
        with suppress(zenoh.ZError):
            self._queryable.undeclare()
        if self._thread is not None:
            self._work.put(None)
            self._thread.join(timeout=5.0)


def _answer_and_drop(
    query: zenoh.Query, request_type: type[Req], handler: Callable[[Req], Any]
) -> None:
    try:
        answer(query, request_type, handler)
    finally:
        query.drop()  # finalises the reply stream at once, not at garbage collection


# --------------------------------------------------------------------------- calling


def call(
    session: zenoh.Session,
    key: str,
    request: Any,
    reply_type: type[Rep],
    timeout_s: float = 5.0,
) -> Rep:
    """Send one typed request and return the typed reply; raises `RemoteError` or `NoReplyError`."""
    payload = to_json(request) if request is not None else b""
    replies = session.get(
        key, payload=payload, encoding=zenoh.Encoding.APPLICATION_JSON, timeout=timeout_s
    )
    for reply in replies:
        if reply.ok is not None:
            return msgspec.json.decode(reply.ok.payload.to_bytes(), type=reply_type)
        if reply.err is not None:
            raw = reply.err.payload.to_bytes()
            try:
                error = _error_decoder.decode(raw)
            except msgspec.MsgspecError:
                error = Error(code="remote", message=raw.decode("utf-8", "replace"))
            raise RemoteError(key, error)
    raise NoReplyError(f"no reply from {key} within {timeout_s:.1f} s", key=key)


def call_raw(
    session: zenoh.Session, selector: str, payload: bytes, timeout_s: float = 5.0
) -> tuple[bool, bytes]:
    """Send raw bytes and return (ok, reply bytes) of the first reply; raises `NoReplyError`."""
    replies = session.get(
        selector, payload=payload, encoding=zenoh.Encoding.APPLICATION_JSON, timeout=timeout_s
    )
    for reply in replies:
        if reply.ok is not None:
            return True, reply.ok.payload.to_bytes()
        if reply.err is not None:
            return False, reply.err.payload.to_bytes()
    raise NoReplyError(
        f"no reply from {selector} within {timeout_s:.1f} s", key=selector.split("?", 1)[0]
    )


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


def configure_logging(level: str | None = None) -> None:
    """Plain timestamped logging to stderr, level from the flag or INFO."""
    logging.basicConfig(
        level=(level or "INFO").upper(),
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
    )


def decode_sample(sample: zenoh.Sample, message_type: type[Rep]) -> Rep:
    """Decode a published sample by its encoding: JSON, or msgpack for bulky data."""
    raw = sample.payload.to_bytes()
    if str(sample.encoding).startswith("application/json") or raw[:1] == b"{":
        return msgspec.json.decode(raw, type=message_type)
    return msgspec.msgpack.decode(raw, type=message_type)


def publish_json(publisher: zenoh.Publisher, message: Any) -> None:
    """Publish a message as JSON."""
    publisher.put(to_json(message), encoding=zenoh.Encoding.APPLICATION_JSON)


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
