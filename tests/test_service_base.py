"""The shared service lifecycle (core/service_base.py), without a network."""

from __future__ import annotations

from collections.abc import Callable

import msgspec
import pytest

from core import zenoh_helper as zh
from core.service_base import Lifecycle, ServiceBase
from schemas.common import Error, to_json
from tests.helpers.zenoh_fakes import FakeQuery, FakeServingSession


class _Half(Lifecycle):
    def __init__(self) -> None:
        self.events: list[str] = []

    def start(self) -> None:
        self.events.append("start")
        raise RuntimeError("the world file is missing")

    def close(self) -> None:
        self.events.append("close")


def test_a_start_that_fails_half_way_is_closed_and_the_error_kept() -> None:
    half = _Half()
    with pytest.raises(RuntimeError, match="world file"), half:
        pytest.fail("the body must not run")
    assert half.events == ["start", "close"]


class _Service(ServiceBase):
    def __init__(self) -> None:
        super().__init__(zh.ZenohOptions(prefix="artprof/test"))
        self.stopped = 0

    def start(self) -> None:
        raise AssertionError("not started in this test")

    def _stop_work(self) -> None:
        self.stopped += 1


def test_a_service_that_never_started_closes_cleanly_and_says_it_has_no_session() -> None:
    service = _Service()
    assert not service.started
    assert service.key("executor/ping") == "artprof/test/executor/ping"
    with pytest.raises(RuntimeError, match="start\\(\\) it first"):
        _ = service.session
    service.close()
    service.close()  # twice is fine
    assert service.stopped == 2


def test_a_start_that_fails_after_declaring_closes_without_a_second_error() -> None:
    """What a start declared before it failed is undeclared once, and the failure is what is
    reported (the executor refusing a scene MuJoCo cannot compile, seen in a real run)."""
    session = zh.open_session(zh.ZenohOptions(mode="peer", listen=[], connect=[]))
    try:

        class _Declares(ServiceBase):
            def start(self) -> None:
                self.publisher("executor/state")
                self.publisher("executor/frames/robot_cam")
                raise ValueError("size 2 must be positive in geom")

        service = _Declares(zh.ZenohOptions(prefix="artprof/test"), session)
        with pytest.raises(ValueError, match="must be positive"), service:
            pass
        assert not service._publishers
    finally:
        session.close()


class _Act(msgspec.Struct, forbid_unknown_fields=True):
    target: str


class _Done(msgspec.Struct):
    reached: str


class _RefusedError(Exception):
    pass


def test_an_action_is_admitted_in_the_callback_and_finished_before_its_reply() -> None:
    """The executors' action path: decode and admit in the Zenoh callback (a bad request and a
    refused one are answered at once, nothing queued), the handler and `finish` on the thread
    `dispatch` hands the work to, then the reply; `errors` maps what the handler raised."""
    events: list[str] = []
    queued: list[Callable[[], None]] = []
    running: list[str] = []

    def admit(req: _Act) -> Error | None:
        if running:
            return Error(code="busy", message=f"{running[0]} is running")
        running.append(req.target)
        return None

    def act(req: _Act) -> _Done:
        events.append("handler")
        if req.target == "wall":
            raise _RefusedError("a wall is no target")
        return _Done(reached=req.target)

    def finish() -> None:
        events.append("finish")
        running.clear()

    def errors(exc: Exception) -> Error | None:
        return (
            Error(code="bad_request", message=str(exc)) if isinstance(exc, _RefusedError) else None
        )

    session = FakeServingSession()
    service = _Service()
    service._session = session  # type: ignore[assignment]
    service.serve("act", _Act, act, queued.append, admit=admit, finish=finish, errors=errors)
    on_query = session.callbacks["artprof/test/act"]

    bad = FakeQuery(b'{"where": "kitchen"}', events=events)
    on_query(bad)
    assert bad.error().code == "bad_request" and bad.dropped and not running and not queued

    first = FakeQuery(b'{"target": "kitchen"}', events=events)
    on_query(first)
    assert first.replies == [] and running == ["kitchen"] and len(queued) == 1
    second = FakeQuery(b'{"target": "table"}', events=events)
    on_query(second)
    assert second.error() == Error(code="busy", message="kitchen is running")
    assert second.dropped and len(queued) == 1  # refused at once, never queued

    events.clear()
    queued.pop()()
    assert events == ["handler", "finish", "reply"]
    assert first.replies == [("ok", to_json(_Done(reached="kitchen")))] and first.dropped
    assert not running

    wall = FakeQuery(b'{"target": "wall"}', events=events)
    on_query(wall)
    queued.pop()()
    assert wall.error() == Error(code="bad_request", message="a wall is no target")
    assert not running  # finish ran after the failure too
    service._session = None
