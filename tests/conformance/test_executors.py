"""Both of the project's executors pass the conformance suite: the MuJoCo robot on scene 1 and
PyRoboSim's `test_world.yaml` (through `artprof up` and `artprof conformance` as a user types
them), each with the knowledge base and planner already running beside it (the suite uses
those) and its ground truth served, so the fetch is judged by the world."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from artprof.conformance.suite import SuiteOptions, lines, run_suite
from artprof.system.launcher import LaunchConfig
from core import zenoh_helper as zh
from schemas.planner import RunRequest
from tests.helpers.processes import REPO, artprof_cli, launched

pytestmark = [pytest.mark.integration, pytest.mark.slow]


def _passes(config: LaunchConfig, run: RunRequest) -> list[str]:
    with launched(config) as launcher:
        report = run_suite(SuiteOptions(connect=launcher.endpoint, run=run))
    status = {check.name: check.status for check in report}
    assert status.pop("charging") == "skip", lines(report)  # scene 1 has no battery
    assert set(status.values()) == {"pass"}, lines(report)
    return [check.detail for check in report]


def test_the_mujoco_executor_passes_on_scene_1(tmp_path: Path) -> None:
    config = LaunchConfig(
        port=zh.free_port(),
        services=["knowledge", "perception", "executor", "planner"],
        extra_args={
            "knowledge": ["--no-journal"],
            "executor": ["--scene", "1", "--ground-truth"],
        },
        log_dir=tmp_path / "logs",
        ready_timeout_s=120,
    )
    details = _passes(config, RunRequest())
    assert "apple_1 newly on plate_1" in details[-1]
    assert "navigate_to is running" in details[8]  # busy, caught during a drive


def test_the_pyrobosim_executor_passes_through_the_commands_a_user_types() -> None:
    """`artprof up --world test_world.yaml --ground-truth`, then `artprof conformance --json`."""
    port = zh.free_port()
    up = subprocess.Popen(
        [sys.executable, "-m", "artprof.cli", "up", "--world", "test_world.yaml",
         "--ground-truth", "--port", str(port)],
        cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
        start_new_session=True,
    )  # fmt: skip
    said: list[str] = []
    try:
        assert up.stdout is not None
        for line in up.stdout:  # readiness: its own line, never a sleep
            said.append(line)
            if "ready (Ctrl-C stops)" in line:
                break
        assert up.poll() is None, "".join(said)
        done = artprof_cli(
            "conformance", "--connect", f"tcp/127.0.0.1:{port}", "--json", "--task",
            "PuttingSomethingSomewhere", "--object", "Banana", "--place", "my_desk_desktop",
        )  # fmt: skip
    finally:
        os.killpg(up.pid, signal.SIGINT)  # Ctrl-C
        up.wait(timeout=30)
    report = {c["name"]: c for c in json.loads(done.stdout)["checks"]}
    off = [(c["name"], c["status"], c["detail"]) for c in report.values() if c["status"] != "pass"]
    # PyRoboSim reports its battery; test_world.yaml has no charger to check charging at
    assert off == [("charging", "skip", "no charger in the map, or no battery in the state")], (
        off or done.stderr
    )
    assert done.returncode == 0
    assert "newly on my_desk_desktop" in report["fetch"]["detail"]
