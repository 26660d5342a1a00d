"""Both of the project's executors pass the conformance suite: the MuJoCo robot on scene 1 and
PyRoboSim's `test_world.yaml`, each with the knowledge base and planner already running beside
it (the suite uses those) and its ground truth served, so the fetch is judged by the world."""

from __future__ import annotations

from pathlib import Path

import pytest

from artprof import zenoh_helper as zh
from artprof.conformance.suite import SuiteOptions, lines, run_suite
from artprof.launcher import LaunchConfig, world_launch
from schemas.planner import RunRequest
from tests.helpers.processes import launched

pytestmark = [pytest.mark.integration, pytest.mark.slow]


def _passes(config: LaunchConfig, run: RunRequest) -> list[str]:
    with launched(config) as launcher:
        report = run_suite(SuiteOptions(connect=launcher.endpoint, run=run))
    status = {check.name: check.status for check in report}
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


def test_the_pyrobosim_executor_passes_on_test_world(tmp_path: Path) -> None:
    services, modules, executor = world_launch("test_world.yaml")
    config = LaunchConfig(
        port=zh.free_port(),
        services=services,
        modules=modules,
        extra_args={"knowledge": ["--no-journal"], "executor": [*executor, "--ground-truth"]},
        log_dir=tmp_path / "logs",
    )
    run = RunRequest(task="PuttingSomethingSomewhere", object="Banana", place="my_desk_desktop")
    details = _passes(config, run)
    assert "newly on my_desk_desktop" in details[-1]
