"""`artprof run --world` and `artprof up --world` as a user types them."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from core import zenoh_helper as zh
from schemas import knowledge as kn
from schemas.common import full_key
from schemas.executor import SNAPSHOT_KEY, SnapshotRequest, WorldState
from tests.helpers.processes import REPO, artprof_cli

pytestmark = [pytest.mark.integration]


def test_run_world_does_the_task_and_exits_zero() -> None:
    proc = artprof_cli(
        "run",
        "--world",
        "test_world.yaml",
        "--task",
        "PuttingSomethingSomewhere",
        "--object",
        "Apple",
        "--place",
        "trash_top",
        "--json",
    )
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-3000:]
    summary = json.loads(proc.stdout)
    assert summary["success"] is True
    assert summary["scene"] == "test_world"
    assert summary["actions"][-1]["class"] == "PuttingDownAnObject"


def test_a_world_that_does_not_exist_is_one_line_and_exit_2() -> None:
    proc = artprof_cli("run", "--world", "no_such_world.yaml")
    assert proc.returncode == 2
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, proc.stderr
    assert "no_such_world.yaml" in lines[0] and "test_world.yaml" in lines[0]


def test_a_world_and_a_scene_together_are_refused() -> None:
    proc = artprof_cli("run", "--world", "test_world.yaml", "--scene", "1")
    assert proc.returncode == 2
    assert "--world" in proc.stderr and "--scene" in proc.stderr


def test_up_world_serves_the_world_until_interrupted() -> None:
    port = zh.free_port()
    child = subprocess.Popen(
        [sys.executable, "-m", "artprof.cli", "up", "--port", str(port), "--world", "test_world"],
        cwd=REPO,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env=dict(os.environ),
    )
    try:
        assert child.stdout is not None
        seen: list[str] = []
        deadline = time.monotonic() + 120
        while time.monotonic() < deadline:
            line = child.stdout.readline()
            if not line:
                break
            seen.append(line)
            if line.startswith("artprof up on"):
                break
        text = "".join(seen)
        assert "loaded the semantic map of test_world" in text, text
        # one backend stands in for the executor and perception: no perception process
        started = seen[-1].split(": ", 1)[1]
        assert started.startswith("knowledge, executor, planner ready"), text
        session = zh.open_session(zh.client_options(port, "artprof"))
        try:
            state = zh.call(
                session, full_key("artprof", SNAPSHOT_KEY), SnapshotRequest(), WorldState, 10
            )
            assert state.scene == "test_world" and state.room == "kitchen"
            instances = zh.call(
                session,
                full_key("artprof", kn.INSTANCES_KEY),
                kn.InstancesRequest(cls="Door"),
                kn.InstancesReply,
                10,
            )
            assert len(instances.instances) == 3  # the knowledge base holds the world's doors
        finally:
            session.close()
    finally:
        child.send_signal(signal.SIGINT)
        out, _ = child.communicate(timeout=60)
    assert child.returncode == 0, out[-2000:]
