"""One Prolog thread serving a queue: pyswip is not thread safe, so nothing else calls Prolog."""

from __future__ import annotations

import logging
import queue
import threading
from collections.abc import Callable
from concurrent.futures import Future
from pathlib import Path
from typing import Any

import msgspec

log = logging.getLogger(__name__)

RULES_PATH = Path(__file__).parent / "rules" / "kb.pl"
ERROR_PREFIX = b'{"error"'
"""Every refused call's reply starts so (kb_api writes {"error": {...}} and nothing else)."""
STACK_LIMIT_BYTES = 1 << 30
"""Prolog stack limit: a goal that allocates without bound stops here (1 GiB)."""


class KnowledgeError(Exception):
    """A request the rules refused: carries the rules' code, message and hint."""

    def __init__(self, code: str, message: str, hint: str = "") -> None:
        super().__init__(f"{code}: {message}")
        self.code = code
        self.message = message
        self.hint = hint


class _Job:
    __slots__ = ("api", "future", "payload", "then")

    def __init__(
        self, api: str, payload: bytes, then: Callable[[bytes], None] | None = None
    ) -> None:
        self.api = api
        self.payload = payload
        self.future: Future[bytes] = Future()
        self.then = then


_STOP = object()


class PrologWorker:
    """Owns the SWI-Prolog engine; every call is a job on its queue, answered through a Future.

    `then`, when given, runs on the Prolog thread right after a job succeeds (the journal write),
    so acknowledgement order equals the order facts entered the knowledge base.
    """

    def __init__(self) -> None:
        self._queue: queue.Queue[Any] = queue.Queue()
        self._ready = threading.Event()
        self._startup_error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name="prolog", daemon=True)
        self._api: _KbApi | None = None

    def start(self, timeout_s: float = 30.0) -> None:
        """Start the thread and load the rules; raises if Prolog could not start."""
        self._thread.start()
        if not self._ready.wait(timeout_s):
            raise RuntimeError("Prolog did not start in time")
        if self._startup_error is not None:
            raise RuntimeError(f"Prolog failed to start: {self._startup_error}")

    def submit(
        self, api: str, payload: bytes, then: Callable[[bytes], None] | None = None
    ) -> Future[bytes]:
        """Queue one `kb_api(api, payload, Reply)` call (run at once when on the Prolog thread)."""
        job = _Job(api, payload, then)
        if threading.get_ident() == self._thread.ident:
            self._execute(job)
        else:
            self._queue.put(job)
        return job.future

    def run(self, work: Callable[[], None]) -> None:
        """Run `work` on the Prolog thread, after what is queued; its Prolog calls run inline."""
        self._queue.put(work)

    def call(self, api: str, request: Any, timeout_s: float = 30.0) -> dict[str, Any]:
        """Run one API call and return its decoded reply; raises `KnowledgeError` on refusal."""
        payload = request if isinstance(request, bytes) else msgspec.json.encode(request)
        raw = self.submit(api, payload).result(timeout=timeout_s)
        return decode_reply(raw)

    def close(self) -> None:
        """Finish the queued jobs, then stop the thread."""
        if self._thread.is_alive():
            self._queue.put(_STOP)
            self._thread.join(timeout=30.0)

    def _run(self) -> None:
        try:
            from pyswip import Prolog

            prolog = Prolog()
            list(prolog.query(f"set_prolog_flag(stack_limit, {STACK_LIMIT_BYTES})"))
            rules = str(RULES_PATH).replace("'", "\\'")
            list(prolog.query(f"use_module('{rules}')"))
            self._api = _KbApi()
        except BaseException as exc:
            self._startup_error = exc
            self._ready.set()
            return
        self._ready.set()
        while True:
            job = self._queue.get()
            if job is _STOP:
                return
            if isinstance(job, _Job):
                self._execute(job)
                continue
            try:
                job()
            except BaseException:
                log.exception("work on the Prolog thread failed")

    def _execute(self, job: _Job) -> None:
        try:
            assert self._api is not None
            raw = self._api.call(job.api, job.payload)
            if job.then is not None and not raw.startswith(ERROR_PREFIX):
                job.then(raw)
            job.future.set_result(raw)
        except BaseException as exc:
            log.exception("Prolog job %s failed", job.api)
            job.future.set_exception(exc)


class _KbApi:
    """`kb_api(+Name, +Request, -Reply)` called through SWI-Prolog's C interface.

    pyswip turns every Python string into a Prolog atom, and atoms made that way are never
    collected: one per request would grow the atom table for as long as the service runs. Here
    the request travels as a Prolog string and each call's terms live in a foreign frame that is
    discarded afterwards. The reply's text is read inside a string-buffer mark
    (`PL_STRINGS_MARK`, as SWI-Prolog's foreign interface asks of code that is not itself called
    from Prolog): without it every `PL_get_nchars` kept its buffer, about 1 KB a call, the
    service's whole growth under a long stream. Constants from SWI-Prolog.h (9.x).
    """

    PL_ATOM = 2
    PL_STRING = 6
    REP_UTF8 = 0x00100000
    CVT_ATOM = 0x00000001
    CVT_STRING = 0x00000002
    BUF_DISCARDABLE = 0x00000000
    PL_Q_NODEBUG = 0x04
    PL_Q_CATCH_EXCEPTION = 0x08

    def __init__(self) -> None:
        import ctypes

        from pyswip.core import _lib

        self._ct = ctypes
        lib = _lib
        term_t = ctypes.c_size_t
        self._open = lib.PL_open_foreign_frame
        self._open.restype = ctypes.c_size_t
        self._open.argtypes = []
        self._discard = lib.PL_discard_foreign_frame
        self._discard.restype = None
        self._discard.argtypes = [ctypes.c_size_t]
        self._refs = lib.PL_new_term_refs
        self._refs.restype = term_t
        self._refs.argtypes = [ctypes.c_int]
        self._put_chars = lib.PL_put_chars
        self._put_chars.restype = ctypes.c_int
        self._put_chars.argtypes = [term_t, ctypes.c_int, ctypes.c_size_t, ctypes.c_char_p]
        self._get_nchars = lib.PL_get_nchars
        self._get_nchars.restype = ctypes.c_int
        self._get_nchars.argtypes = [
            term_t,
            ctypes.POINTER(ctypes.c_size_t),
            ctypes.POINTER(ctypes.c_char_p),
            ctypes.c_uint,
        ]
        predicate = lib.PL_predicate
        predicate.restype = ctypes.c_void_p
        predicate.argtypes = [ctypes.c_char_p, ctypes.c_int, ctypes.c_char_p]
        self._call = lib.PL_call_predicate
        self._call.restype = ctypes.c_int
        self._call.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_void_p, term_t]
        self._predicate = predicate(b"kb_api", 3, b"user")
        from pyswip.core import PL_STRINGS_MARK

        self._strings_mark = PL_STRINGS_MARK

    def call(self, api: str, payload: bytes) -> bytes:
        """One call; returns the reply JSON as bytes."""
        ct = self._ct
        with self._strings_mark():
            return self._call_in_mark(ct, api, payload)

    def _call_in_mark(self, ct: Any, api: str, payload: bytes) -> bytes:
        frame = self._open()
        try:
            args = self._refs(3)
            name = api.encode()
            self._put_chars(args, self.PL_ATOM | self.REP_UTF8, len(name), name)
            self._put_chars(args + 1, self.PL_STRING | self.REP_UTF8, len(payload), payload)
            flags = self.PL_Q_NODEBUG | self.PL_Q_CATCH_EXCEPTION
            if not self._call(None, flags, self._predicate, args):
                raise RuntimeError(f"kb_api({api}) failed or raised")
            length = ct.c_size_t()
            text = ct.c_char_p()
            cvt = self.CVT_STRING | self.CVT_ATOM | self.REP_UTF8 | self.BUF_DISCARDABLE
            if not self._get_nchars(args + 2, ct.byref(length), ct.byref(text), cvt):
                raise RuntimeError(f"kb_api({api}) gave no text reply")
            reply: bytes = ct.string_at(text, length.value)
            return reply
        finally:
            self._discard(frame)


def decode_reply(raw: bytes) -> dict[str, Any]:
    """Decode a `kb_api` reply; an `{"error": ...}` reply raises `KnowledgeError`."""
    reply: dict[str, Any] = msgspec.json.decode(raw)
    error = reply.get("error") if isinstance(reply, dict) else None
    if isinstance(error, dict):
        raise KnowledgeError(
            str(error.get("code", "error")),
            str(error.get("message", "")),
            str(error.get("hint", "")),
        )
    return reply
