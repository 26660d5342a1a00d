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
        self._new_query: Callable[[str, str, Any], Any] | None = None
        self._new_variable: Callable[[], Any] | None = None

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

    def pending(self) -> int:
        """Jobs waiting in the queue."""
        return self._queue.qsize()

    def close(self) -> None:
        """Finish the queued jobs, then stop the thread."""
        if self._thread.is_alive():
            self._queue.put(_STOP)
            self._thread.join(timeout=30.0)

    def _run(self) -> None:
        try:
            from pyswip import Functor, Prolog, Query, Variable

            prolog = Prolog()
            list(prolog.query(f"set_prolog_flag(stack_limit, {STACK_LIMIT_BYTES})"))
            rules = str(RULES_PATH).replace("'", "\\'")
            list(prolog.query(f"use_module('{rules}')"))
            api_functor = Functor("kb_api", 3)
        except BaseException as exc:
            self._startup_error = exc
            self._ready.set()
            return
        self._ready.set()
        self._new_query = lambda api, text, out: Query(api_functor(api, text, out))
        self._new_variable = Variable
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
            assert self._new_query is not None and self._new_variable is not None
            out = self._new_variable()
            query = self._new_query(job.api, job.payload.decode("utf-8"), out)
            try:
                if not query.nextSolution():
                    raise RuntimeError(f"kb_api({job.api}) failed")
                value = out.value
            finally:
                query.closeQuery()
            raw = value if isinstance(value, bytes) else str(value).encode("utf-8")
            if job.then is not None and not raw.startswith(ERROR_PREFIX):
                job.then(raw)
            job.future.set_result(raw)
        except BaseException as exc:
            log.exception("Prolog job %s failed", job.api)
            job.future.set_exception(exc)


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
