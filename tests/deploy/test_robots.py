"""Two robots on one router: every key under its own prefix, no crosstalk."""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
import zenoh

from artprof.system.launcher import LaunchConfig, Launcher
from core import zenoh_helper as zh
from schemas.common import full_key
from schemas.executor import (
    NAVIGATE_TO_KEY,
    SNAPSHOT_KEY,
    STATE_KEY,
    ActionResult,
    NavigateToRequest,
    SnapshotRequest,
    WorldState,
)
from tests.helpers.processes import launched

pytestmark = pytest.mark.integration

ROBOTS = {"artprof/r1": 1, "artprof/r2": 3}
"""Prefix -> built-in scene of its executor (different scenes, so a state says whose it is)."""


@pytest.fixture()
def two_robots(tmp_path: Path) -> Iterator[dict[str, Launcher]]:
    port = zh.free_port()
    launchers: dict[str, Launcher] = {}
    with launched(_config(port, "artprof/r1", tmp_path, router=True)) as first:
        launchers["artprof/r1"] = first
        # The second launcher joins the first one's router, as a second robot's machine would.
        with launched(_config(port, "artprof/r2", tmp_path, router=False)) as second:
            launchers["artprof/r2"] = second
            yield launchers


def _config(port: int, prefix: str, tmp_path: Path, router: bool) -> LaunchConfig:
    scene = ROBOTS[prefix]
    return LaunchConfig(
        port=port,
        prefix=prefix,
        services=["executor"],
        extra_args={"executor": ["--scene", str(scene), "--frame-rate-hz", "0"]},
        log_dir=tmp_path / prefix.replace("/", "_"),
        router=router,
    )


def snapshot(session: zenoh.Session, prefix: str) -> WorldState:
    return zh.call(session, full_key(prefix, SNAPSHOT_KEY), SnapshotRequest(), WorldState, 10)


def test_a_navigate_on_one_robot_moves_only_that_robot(two_robots: dict[str, Launcher]) -> None:
    session = two_robots["artprof/r1"].session
    assert session is not None
    before = {prefix: snapshot(session, prefix) for prefix in ROBOTS}
    assert {p: s.scene for p, s in before.items()} == {
        "artprof/r1": "scene1",
        "artprof/r2": "scene3",
    }

    result = zh.call(
        session,
        full_key("artprof/r1", NAVIGATE_TO_KEY),
        NavigateToRequest(target="plate_1"),
        ActionResult,
        60,
    )
    assert result.success, result

    after = {prefix: snapshot(session, prefix) for prefix in ROBOTS}

    def moved_m(prefix: str) -> float:
        a, b = before[prefix], after[prefix]
        return math.dist((a.base_x_m, a.base_y_m), (b.base_x_m, b.base_y_m))

    assert moved_m("artprof/r1") > 0.3
    assert moved_m("artprof/r2") < 0.01
    # r2's simulation went on living: the snapshot is fresh, not a copy of r1's.
    assert after["artprof/r2"].stamp_s > before["artprof/r2"].stamp_s


def test_each_prefix_carries_only_its_own_robot(two_robots: dict[str, Launcher]) -> None:
    session = two_robots["artprof/r2"].session
    assert session is not None
    lock = threading.Lock()
    scenes: dict[str, set[str]] = {prefix: set() for prefix in ROBOTS}
    unprefixed: list[str] = []

    def on_state(sample: zenoh.Sample) -> None:
        key = str(sample.key_expr)
        state = zh.decode_sample(sample, WorldState)
        with lock:
            scenes[key.removesuffix("/" + STATE_KEY)].add(state.scene)

    subscribers = [
        session.declare_subscriber(full_key("artprof/*", STATE_KEY), on_state),
        # Nothing is published under the default prefix while both robots run.
        session.declare_subscriber(
            full_key("artprof", "executor/**"), lambda s: unprefixed.append(str(s.key_expr))
        ),
    ]
    try:
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            with lock:
                if all(scenes.values()):
                    break
            time.sleep(0.05)
        with lock:
            assert scenes == {"artprof/r1": {"scene1"}, "artprof/r2": {"scene3"}}
        assert unprefixed == []
        # Each executor's readiness token lives under its own prefix.
        for prefix in ROBOTS:
            zh.wait_alive(session, prefix, ["executor"], timeout_s=10)
    finally:
        for subscriber in subscribers:
            subscriber.undeclare()
