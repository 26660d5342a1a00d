"""`core.zenoh_helper.lifecycle`: sessions, readiness and the service main loop.

The readiness tests use an embedded router in this process on a free loopback port; nothing is
spawned.
"""

from __future__ import annotations

import logging
import os
import signal
import threading
import time
from collections.abc import Iterator

import pytest
import zenoh

from core import zenoh_helper as zh


def test_a_client_with_no_router_says_where_it_looked() -> None:
    options = zh.client_options(zh.free_port())
    with pytest.raises(zh.NotConnectedError) as exc:
        zh.open_session(options)
    assert isinstance(exc.value, zenoh.ZError)
    assert exc.value.endpoints == options.connect
    assert str(exc.value).startswith(f"no router at {options.connect[0]}")
    assert exc.value.config_path is None


def test_not_connected_keeps_the_config_it_tried() -> None:
    exc = zh.NotConnectedError(["tcp/a:1", "tcp/b:2"], "refused", "client.json5")
    assert str(exc) == "no router at tcp/a:1, tcp/b:2: refused"
    assert (exc.reason, exc.config_path) == ("refused", "client.json5")
    assert str(zh.NotConnectedError(["tcp/a:1"])) == "no router at tcp/a:1"


def test_alive_keys_live_under_the_prefix() -> None:
    assert zh.alive_key("artprof", "planner") == "artprof/alive/planner"
    assert zh.alive_key("artprof/robot2/", "knowledge") == "artprof/robot2/alive/knowledge"


@pytest.fixture()
def client() -> Iterator[zenoh.Session]:
    """A client session of an embedded router on a free port."""
    port = zh.free_port()
    with zh.embedded_router(port):
        session = zh.open_session(zh.client_options(port))
        try:
            yield session
        finally:
            session.close()


def test_readiness_is_a_liveliness_token(client: zenoh.Session) -> None:
    token = zh.declare_alive(client, "artprof/test", "knowledge")
    try:
        zh.wait_alive(client, "artprof/test", ["knowledge"], timeout_s=10.0)
        # a liveliness query is answered through the router: give a loaded machine time
        deadline = time.monotonic() + 10.0
        seen = zh.alive_services(client, "artprof/test", timeout_s=5.0)
        while seen != {"knowledge"} and time.monotonic() < deadline:
            seen = zh.alive_services(client, "artprof/test", timeout_s=5.0)
        assert seen == {"knowledge"}
        assert zh.alive_services(client, "artprof/other", timeout_s=5.0) == set()
    finally:
        token.undeclare()


def test_waiting_for_a_service_that_never_comes_names_it(client: zenoh.Session) -> None:
    token = zh.declare_alive(client, "artprof/test", "knowledge")
    try:
        with pytest.raises(zh.NoReplyError, match="not ready after 0 s: planner") as exc:
            zh.wait_alive(client, "artprof/test", ["knowledge", "planner"], timeout_s=0.3)
        assert exc.value.services == ["planner"]
        assert exc.value.key is None
    finally:
        token.undeclare()


# --------------------------------------------------------------------------- serve_until_signalled


@pytest.fixture()
def keep_signal_handlers() -> Iterator[None]:
    """`serve_until_signalled` installs SIGINT/SIGTERM handlers: put pytest's back after."""
    saved = {sig: signal.getsignal(sig) for sig in (signal.SIGINT, signal.SIGTERM)}
    try:
        yield
    finally:
        for sig, handler in saved.items():
            signal.signal(sig, handler)


class _Service:
    def __init__(self, fail: bool = False) -> None:
        self.fail = fail
        self.events: list[str] = []

    def start(self) -> None:
        self.events.append("start")
        if self.fail:
            raise RuntimeError("the world file is missing")
        # the signal a person (or `artprof up`) sends once the service runs
        threading.Timer(0.05, os.kill, (os.getpid(), signal.SIGTERM)).start()

    def close(self) -> None:
        self.events.append("close")


@pytest.mark.usefixtures("keep_signal_handlers")
def test_a_service_runs_until_signalled_then_closes() -> None:
    service = _Service()
    assert zh.serve_until_signalled(service, "test") == 0
    assert service.events == ["start", "close"]


@pytest.mark.usefixtures("keep_signal_handlers")
def test_a_service_that_cannot_start_is_closed_and_exits_2(
    caplog: pytest.LogCaptureFixture,
) -> None:
    service = _Service(fail=True)
    with caplog.at_level(logging.ERROR, logger="core.zenoh_helper"):
        assert zh.serve_until_signalled(service, "test") == 2
    assert service.events == ["start", "close"]
    assert caplog.messages == ["test could not start: the world file is missing"]
