"""`core.zenoh_helper.query`: request decoding, `Error` replies, `Served` and client calls,
with stand-ins for zenoh's query, reply, sample and session (no network)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import msgspec
import pytest
import zenoh

from core import zenoh_helper as zh
from schemas.common import Error, to_json
from tests.helpers.zenoh_fakes import FakePayload, FakeQuery, FakeServingSession, as_any


class Req(msgspec.Struct, forbid_unknown_fields=True):
    name: str
    count: int = 1
    tags: list[str] = []
    flag: bool = False


class Rep(msgspec.Struct):
    text: str


# --------------------------------------------------------------------------- decoding


def test_a_json_payload_is_decoded() -> None:
    req = zh.decode_request(Req, b'{"name": "apple", "count": 3}', {})
    assert req == Req(name="apple", count=3)


def test_without_a_payload_the_parameters_are_the_request() -> None:
    params = {"name": "apple", "count": "3", "flag": "true", "tags": '["a", "b"]'}
    assert zh.decode_request(Req, b"  ", params) == Req(
        name="apple", count=3, tags=["a", "b"], flag=True
    )


def test_a_parameter_that_only_looks_like_json_stays_a_string() -> None:
    assert zh.decode_request(Req, b"", {"name": "[not json"}) == Req(name="[not json")


@pytest.mark.parametrize(
    ("payload", "params", "message"),
    [
        (b"{not json", {}, "payload is not valid JSON for Req"),
        (b'{"name": 3}', {}, "invalid Req: Expected `str`, got `int`"),
        (b'{"nam": "apple"}', {}, "invalid Req: Object contains unknown field `nam`"),
        (b"[]", {}, "invalid Req: Expected `object`, got `array`"),
        (b"", {"count": "many", "name": "x"}, "invalid Req: Expected `int`"),
        (b"", {}, "invalid Req: Object missing required field `name`"),
    ],
)
def test_a_bad_request_is_a_bad_request_error_naming_the_fields(
    payload: bytes, params: dict[str, str], message: str
) -> None:
    with pytest.raises(zh.RequestError) as exc:
        zh.decode_request(Req, payload, params)
    error = exc.value.error
    assert error.code == "bad_request"
    assert message in error.message
    assert "name, count, tags, flag" in error.hint


def test_an_oversized_request_is_refused_before_decoding() -> None:
    payload = b'{"name": "' + b"a" * zh.MAX_REQUEST_BYTES + b'"}'
    with pytest.raises(zh.RequestError) as exc:
        zh.decode_request(Req, payload, {})
    assert exc.value.error.code == "too_large"
    assert str(zh.MAX_REQUEST_BYTES) in exc.value.error.message


def test_request_error_carries_an_error_reply() -> None:
    exc = zh.RequestError("unknown_name", "no such class Fruti", hint="Fruit", near=["Fruit"])
    assert str(exc) == "no such class Fruti"
    assert exc.error == Error(
        code="unknown_name",
        message="no such class Fruti",
        hint="Fruit",
        details={"near": ["Fruit"]},
    )


# --------------------------------------------------------------------------- serving


def test_query_parameters_split_on_semicolons() -> None:
    query = FakeQuery(parameters="class=Fruit;detect=true;;flag;eq=a=b")
    assert zh.query_parameters(as_any(query)) == {
        "class": "Fruit",
        "detect": "true",
        "flag": "",
        "eq": "a=b",
    }
    assert zh.query_parameters(as_any(FakeQuery())) == {}


def test_answer_replies_with_the_handler_result_as_json() -> None:
    query = FakeQuery(parameters="name=apple;count=2")
    zh.answer(as_any(query), Req, lambda r: Rep(text=f"{r.name} x{r.count}"))
    assert query.replies == [("ok", to_json(Rep(text="apple x2")))]


def test_a_bad_request_gets_an_error_reply_and_never_reaches_the_handler() -> None:
    seen: list[Req] = []
    query = FakeQuery(payload_bytes=b'{"name": 1}')
    zh.answer(as_any(query), Req, seen.append)
    error = query.error()
    assert error.code == "bad_request"
    assert error.hint == "fields: name, count, tags, flag"
    assert seen == []


def test_a_handler_refusal_and_a_handler_bug_both_answer() -> None:
    def refuse(_req: Req) -> Rep:
        raise zh.RequestError("busy", "already running a task", running="t1")

    query = FakeQuery(payload_bytes=b'{"name": "x"}')
    zh.answer(as_any(query), Req, refuse)
    assert query.error() == Error(
        code="busy", message="already running a task", details={"running": "t1"}
    )

    def bug(_req: Req) -> Rep:
        raise KeyError("oops")

    query = FakeQuery(payload_bytes=b'{"name": "x"}')
    zh.answer(as_any(query), Req, bug)
    assert query.error() == Error(code="internal", message="KeyError: 'oops'")


def test_served_answers_through_dispatch_in_order_and_drops_each_query() -> None:
    session = FakeServingSession()
    work: list[Callable[[], None]] = []
    served = zh.Served(
        as_any(session),
        "artprof/test/echo",
        Req,
        lambda r: Rep(text=r.name),
        dispatch=work.append,
    )
    queries = [FakeQuery(payload_bytes=to_json({"name": n})) for n in ("a", "b")]
    for q in queries:
        session.callbacks["artprof/test/echo"](q)
    assert [q.replies for q in queries] == [[], []]  # the callback only enqueues
    for unit in work:
        unit()
    assert [q.replies for q in queries] == [
        [("ok", to_json(Rep(text="a")))],
        [("ok", to_json(Rep(text="b")))],
    ]
    assert all(q.dropped for q in queries)
    served.close()
    assert session.queryable.undeclared


def test_served_on_its_own_thread_answers_what_it_received_before_closing() -> None:
    session = FakeServingSession()
    served = zh.Served(
        as_any(session),
        "artprof/test/echo",
        Req,
        lambda r: Rep(text=r.name),
    )
    queries = [FakeQuery(payload_bytes=to_json({"name": str(i)})) for i in range(20)]
    for q in queries:
        session.callbacks["artprof/test/echo"](q)
    served.close()
    assert [q.replies for q in queries] == [[("ok", to_json(Rep(text=str(i))))] for i in range(20)]


# --------------------------------------------------------------------------- calling


@dataclass
class FakeSample:
    data: bytes
    encoding: str = "application/json"

    @property
    def payload(self) -> FakePayload:
        return FakePayload(self.data)


@dataclass
class Sent:
    """One reply of a `session.get`."""

    ok: FakeSample | None = None
    err: FakeSample | None = None


class FakeCallingSession:
    def __init__(self, *replies: Sent) -> None:
        self.replies = list(replies)
        self.asked: list[tuple[str, bytes, float]] = []

    def get(self, key: str, payload: bytes, encoding: Any, timeout: float) -> list[Sent]:
        assert encoding == zenoh.Encoding.APPLICATION_JSON
        self.asked.append((key, payload, timeout))
        return self.replies


def session_of(*replies: Sent) -> Any:
    return as_any(FakeCallingSession(*replies))


def test_call_sends_json_and_decodes_the_typed_reply() -> None:
    session = session_of(Sent(ok=FakeSample(b'{"text": "hi"}')))
    assert zh.call(session, "artprof/x", Req(name="a"), Rep, timeout_s=2.0) == Rep(text="hi")
    assert session.asked == [("artprof/x", to_json(Req(name="a")), 2.0)]
    zh.call(session, "artprof/x", None, Rep)
    assert session.asked[-1] == ("artprof/x", b"", 5.0)


def test_call_raises_the_remote_error() -> None:
    error = Error(code="unknown_name", message="no Fruti", hint="Fruit")
    with pytest.raises(zh.RemoteError) as exc:
        zh.call(session_of(Sent(err=FakeSample(to_json(error)))), "artprof/k", None, Rep)
    assert exc.value.error == error
    assert exc.value.key == "artprof/k"
    assert str(exc.value) == "artprof/k: unknown_name: no Fruti (Fruit)"


def test_an_error_reply_that_is_not_an_error_is_kept_as_text() -> None:
    with pytest.raises(zh.RemoteError) as exc:
        zh.call(session_of(Sent(err=FakeSample(b"denied"))), "artprof/k", None, Rep)
    assert exc.value.error == Error(code="remote", message="denied")


def test_no_reply_names_the_key() -> None:
    with pytest.raises(zh.NoReplyError, match=r"no reply from artprof/k within 1\.5 s") as exc:
        zh.call(session_of(), "artprof/k", None, Rep, timeout_s=1.5)
    assert exc.value.key == "artprof/k"
    assert exc.value.services == []


def test_call_raw_returns_the_first_reply_as_bytes() -> None:
    assert zh.call_raw(session_of(Sent(ok=FakeSample(b"{}"))), "artprof/k", b"") == (True, b"{}")
    assert zh.call_raw(session_of(Sent(err=FakeSample(b"no"))), "artprof/k", b"") == (False, b"no")
    with pytest.raises(zh.NoReplyError) as exc:
        zh.call_raw(session_of(), "artprof/k?a=1", b"")
    assert exc.value.key == "artprof/k"


def test_decode_sample_reads_json_or_msgpack() -> None:
    as_json = FakeSample(b'{"text": "j"}')
    as_msgpack = FakeSample(msgspec.msgpack.encode(Rep(text="m")), encoding="application/msgpack")
    assert zh.decode_sample(as_any(as_json), Rep) == Rep(text="j")
    assert zh.decode_sample(as_any(as_msgpack), Rep) == Rep(text="m")
