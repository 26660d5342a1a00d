"""The shared service lifecycle (artprof/service_base.py), without a network."""

from __future__ import annotations

import pytest

from artprof import zenoh_helper as zh
from artprof.service_base import Lifecycle, ServiceBase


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
