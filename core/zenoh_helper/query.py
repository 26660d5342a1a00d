"""Typed messages over Zenoh: request decoding, queryables that always answer, client calls.

Owns one request's way through a service (`decode_request` from a JSON payload or the selector's
parameters, `answer` with a reply or an `Error`, `Served` answering a queryable's queries in
order, where its service wants them answered, with an optional refusal at once such as an
executor's `busy`), the client side (`call`, `call_raw`, and the errors they raise: `RemoteError`,
`NoReplyError`), and typed publications (`publish_json`, `decode_sample`). A handler refuses a
request by raising `RequestError`; a bad or oversized request is refused before it reaches one.
"""

from __future__ import annotations

import json
import logging
import queue
import threading
from collections.abc import Callable, Sequence
from contextlib import suppress
from functools import partial
from typing import Any, TypeVar

import msgspec
import zenoh

from schemas.common import Error, to_json

log = logging.getLogger("core.zenoh_helper")
"""One logger for the whole helper, named as before it was split into modules."""

MSGPACK = zenoh.Encoding("application/msgpack")
"""The encoding of bulky messages (camera frames with raw image bytes)."""
MAX_REQUEST_BYTES = 1 << 20
"""Requests above this size are refused with an Error before decoding (1 MiB)."""

Req = TypeVar("Req", bound=msgspec.Struct)
Rep = TypeVar("Rep")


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


Admit = Callable[[Any], Error | None]
"""Asked in the Zenoh callback once a request is decoded: an `Error` refuses it at once (an
executor's `busy`), None lets it through to the handler. Must not block."""

ErrorMapper = Callable[[Exception], Error | None]
"""Turns what a handler raised into its `Error` reply (an executor's table of its errors); None
leaves it to the default: a `RequestError` is its own reply, anything else is `internal`."""


def _decode_query(query: zenoh.Query, request_type: type[Req]) -> Req:
    """The request a query carries; raises `RequestError` when it is bad or too large."""
    payload = query.payload.to_bytes() if query.payload is not None else b""
    return decode_request(request_type, payload, query_parameters(query))


def _error_of(key: object, exc: Exception, errors: ErrorMapper | None) -> Error:
    """The `Error` reply for what a handler raised; called inside the `except` that caught it."""
    if isinstance(exc, RequestError):
        return exc.error
    if errors is not None and (error := errors(exc)) is not None:
        return error
    log.exception("handler for %s failed", key)
    return Error(code="internal", message=f"{type(exc).__name__}: {exc}")


def _respond(
    query: zenoh.Query,
    request: Any,
    handler: Callable[[Any], Any],
    errors: ErrorMapper | None = None,
    finish: Callable[[], None] | None = None,
    msgpack: bool = False,
) -> None:
    """Handle a decoded request, run `finish`, then reply: the result as JSON (msgpack with
    `msgpack`, for raw image bytes) or an `Error` (JSON, always)."""
    payload = b""
    error: Error | None = None
    try:
        result = handler(request)
        payload = msgspec.msgpack.encode(result) if msgpack else to_json(result)
    except Exception as exc:  # a handler bug must still answer and keep the service running
        error = _error_of(query.key_expr, exc, errors)
    if finish is not None:
        try:
            finish()
        except Exception as exc:
            log.exception("finishing %s failed", query.key_expr)
            if error is None:
                error = Error(code="internal", message=f"{type(exc).__name__}: {exc}")
    if error is not None:
        reply_error(query, error)
    else:
        encoding = MSGPACK if msgpack else zenoh.Encoding.APPLICATION_JSON
        query.reply(query.key_expr, payload, encoding=encoding)


def answer(query: zenoh.Query, request_type: type[Req], handler: Callable[[Req], Any]) -> None:
    """Decode, handle and reply to one query; every failure becomes an `Error` reply."""
    try:
        request = _decode_query(query, request_type)
    except RequestError as exc:
        reply_error(query, exc.error)
        return
    _respond(query, request, handler)


Dispatch = Callable[[Callable[[], None]], None]
"""Runs a unit of work somewhere else (e.g. on the one Prolog thread); must not block."""


def inline(work: Callable[[], None]) -> None:
    """A `Dispatch` that does the work at once, in the Zenoh callback: only for handlers that
    read memory (a cache) and never wait."""
    work()


class Served:
    """A queryable whose queries are answered one at a time, in arrival order.

    The Zenoh callback decodes (a bad request is answered at once and reaches nothing), asks
    `admit` when given (an `Error` it returns is the reply, at once), and enqueues; answering
    happens on a worker thread of this queryable's own or, with `dispatch`, wherever that puts
    it (the knowledge service answers on its Prolog thread, saving a thread hop; an executor on
    its simulation thread). There `handler` runs, then `finish` (whatever the handler did: an
    executor publishes the action's end state and clears busy), then the reply leaves; `errors`
    maps what the handler raised to its `Error`; `msgpack` sends the result as msgpack (a
    camera frame's raw bytes). Nothing received is dropped: the queue is unbounded, and every
    query is dropped (its reply stream finalised) once answered.
    """

    def __init__(
        self,
        session: zenoh.Session,
        key: str,
        request_type: type[Req],
        handler: Callable[[Req], Any],
        dispatch: Dispatch | None = None,
        *,
        admit: Admit | None = None,
        finish: Callable[[], None] | None = None,
        errors: ErrorMapper | None = None,
        msgpack: bool = False,
    ) -> None:
        self.key = key
        self._msgpack = msgpack
        self._request_type = request_type
        self._handler = handler
        self._admit = admit
        self._finish = finish
        self._errors = errors
        self._thread: threading.Thread | None = None
        if dispatch is None:
            self._work: queue.SimpleQueue[Callable[[], None] | None] = queue.SimpleQueue()
            self._thread = threading.Thread(target=self._run, name=f"serve:{key}", daemon=True)
            self._thread.start()
            dispatch = self._work.put
        self._dispatch: Dispatch = dispatch
        self._queryable = session.declare_queryable(key, self._on_query)

    def _on_query(self, query: zenoh.Query) -> None:
        try:
            request = _decode_query(query, self._request_type)
            refusal = self._admit(request) if self._admit is not None else None
        except Exception as exc:  # a bad request; or an admit bug, which must still answer
            refusal = _error_of(query.key_expr, exc, self._errors)
        if refusal is not None:
            try:
                reply_error(query, refusal)
            finally:
                query.drop()
            return
        self._dispatch(partial(self._answer, query, request))

    def _answer(self, query: zenoh.Query, request: Any) -> None:
        try:
            _respond(query, request, self._handler, self._errors, self._finish, self._msgpack)
        finally:
            query.drop()  # finalises the reply stream at once, not at garbage collection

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


# --------------------------------------------------------------------------- calling


def call(
    session: zenoh.Session,
    key: str,
    request: Any,
    reply_type: type[Rep],
    timeout_s: float = 5.0,
) -> Rep:
    """Send one typed request and return the typed reply (JSON, or msgpack where the reply says
    so); raises `RemoteError` or `NoReplyError`."""
    payload = to_json(request) if request is not None else b""
    replies = session.get(
        key, payload=payload, encoding=zenoh.Encoding.APPLICATION_JSON, timeout=timeout_s
    )
    for reply in replies:
        if reply.ok is not None:
            raw = reply.ok.payload.to_bytes()
            if str(reply.ok.encoding).startswith("application/msgpack"):
                return msgspec.msgpack.decode(raw, type=reply_type)
            return msgspec.json.decode(raw, type=reply_type)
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


# --------------------------------------------------------------------------- publications


def decode_sample(sample: zenoh.Sample, message_type: type[Rep]) -> Rep:
    """Decode a published sample by its encoding: JSON, or msgpack for bulky data."""
    raw = sample.payload.to_bytes()
    if str(sample.encoding).startswith("application/json") or raw[:1] == b"{":
        return msgspec.json.decode(raw, type=message_type)
    return msgspec.msgpack.decode(raw, type=message_type)


def publish_json(publisher: zenoh.Publisher, message: Any) -> None:
    """Publish a message as JSON."""
    publisher.put(to_json(message), encoding=zenoh.Encoding.APPLICATION_JSON)


def has_subscribers(publisher: zenoh.Publisher) -> bool:
    """Whether a subscriber matches the publication now (Zenoh's matching status; cheap, about
    2 µs): a sender of costly data (a rendered frame) renders only for someone."""
    status: Any = publisher.matching_status  # a MatchingStatus; the stubs say bool
    return bool(status.matching)
