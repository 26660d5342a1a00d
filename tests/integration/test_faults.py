"""Faults in the middle of a run: services killed with SIGKILL, restarted or not."""

from __future__ import annotations

import queue
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import msgspec
import pytest
import zenoh

from artprof.system.launcher import Launcher
from core import zenoh_helper as zh
from schemas.common import full_key
from schemas.executor import GROUND_TRUTH_KEY, GroundTruth, GroundTruthRequest
from schemas.planner import EVENTS_KEY, RUN_KEY, PlanEvent, RunReply, RunRequest
from tests.helpers.processes import running
from tests.helpers.sequences import EXPECTED, executed_steps

pytestmark = [pytest.mark.integration, pytest.mark.slow]

ALL = ["knowledge", "perception", "executor", "planner"]


class Run:
    """A task running on a background thread, its plan events on a queue."""

    def __init__(self, launcher: Launcher) -> None:
        assert launcher.session is not None
        self.session = launcher.session
        self.events: queue.Queue[PlanEvent] = queue.Queue()
        self._sub = self.session.declare_subscriber(full_key("artprof", EVENTS_KEY), self._on_event)
        self.reply: RunReply | None = None
        self.error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, daemon=True)
        self._thread.start()

    def _on_event(self, sample: zenoh.Sample) -> None:
        self.events.put(msgspec.json.decode(sample.payload.to_bytes(), type=PlanEvent))

    def _run(self) -> None:
        try:
            self.reply = zh.call(
                self.session, full_key("artprof", RUN_KEY), RunRequest(), RunReply, timeout_s=600
            )
        except BaseException as exc:
            self.error = exc

    def wait_for(self, kind: str, timeout_s: float = 300) -> PlanEvent:
        deadline = time.monotonic() + timeout_s
        while True:
            event = self.events.get(timeout=max(0.1, deadline - time.monotonic()))
            if event.kind == kind:
                return event
            if event.kind == "task_failed":
                raise AssertionError(f"the task failed while waiting for {kind}: {event.message}")

    def result(self, timeout_s: float = 600) -> RunReply:
        self._thread.join(timeout_s)
        self._sub.undeclare()
        if self.error is not None:
            raise self.error
        assert self.reply is not None
        return self.reply


@pytest.fixture()
def scene4(tmp_path: Path) -> Iterator[Launcher]:
    extra = {
        "executor": ["--scene", "4", "--ground-truth"],
        "knowledge": ["--journal-path", str(tmp_path / "abox.jsonl")],
        "planner": ["--service-wait-s", "30"],
    }
    with running(tmp_path, ALL, extra) as launcher:
        launcher.load_semantic_map()
        yield launcher


def apple_on_plate(launcher: Launcher) -> bool:
    assert launcher.session is not None
    truth = zh.call(
        launcher.session,
        full_key("artprof", GROUND_TRUTH_KEY),
        GroundTruthRequest(),
        GroundTruth,
        30,
    )
    apple = truth.objects["apple_1"]
    return not apple.held and "plate_1" in apple.touching


@pytest.mark.parametrize("service", ["knowledge", "perception"])
def test_a_service_killed_and_restarted_mid_run_the_task_completes(
    scene4: Launcher, service: str
) -> None:
    """The knowledge service restores its ABox from its journal; while perception is away the
    planner waits for it; either way the task completes as if nothing happened."""
    run = Run(scene4)
    run.wait_for("action_result")  # the first action is done: the ABox holds facts
    scene4.kill(service)
    scene4.spawn(service)
    scene4.wait_ready([service])
    reply = run.result()
    assert reply.success, reply.reason
    assert executed_steps(reply) == EXPECTED[4]
    assert apple_on_plate(scene4)


def test_an_executor_that_never_comes_back_fails_the_run_with_that_reason(tmp_path: Path) -> None:
    extra = {"executor": ["--scene", "4"], "planner": ["--service-wait-s", "5"]}
    with running(tmp_path, ALL, extra) as launcher:
        launcher.load_semantic_map()
        run = Run(launcher)
        run.wait_for("action_result")
        launcher.kill("executor")
        started = time.monotonic()
        reply = run.result()
        waited_s = time.monotonic() - started
        events: list[Any] = []
        while not run.events.empty():
            events.append(run.events.get())
    assert not reply.success
    assert "executor" in reply.reason
    assert waited_s < 60
    assert any(e.kind == "waiting" and "executor" in e.message for e in events)


def test_a_router_restart_mid_run_the_sessions_reconnect_and_the_run_goes_on(
    tmp_path: Path,
) -> None:
    extra = {
        "executor": ["--scene", "1", "--ground-truth"],
        "planner": ["--service-wait-s", "60", "--query-timeout-s", "5"],
    }
    with running(tmp_path, ALL, extra) as launcher:
        launcher.load_semantic_map()
        run = Run(launcher)  # its reply may be lost with the old router: follow the events instead
        run.wait_for("action_result")
        assert launcher.router is not None
        launcher.router.close()
        launcher.router = zh.open_session(zh.router_options(launcher.config.port))
        done = run.wait_for("task_done", timeout_s=240)
        assert done.message.startswith("3 actions")
        assert apple_on_plate(launcher)


def test_an_executor_killed_and_restarted_mid_run_the_planner_waits_and_completes(
    tmp_path: Path,
) -> None:
    """A restarted simulator starts its scene afresh (robot at the start, containers closed):
    the planner waits for it with back-off, the knowledge base follows the new world through the
    state stream, and the task still ends with the apple on the plate, by a longer way."""
    extra = {"executor": ["--scene", "1", "--ground-truth"], "planner": ["--service-wait-s", "60"]}
    with running(tmp_path, ALL, extra) as launcher:
        launcher.load_semantic_map()
        run = Run(launcher)
        run.wait_for("action_result")  # the apple is picked up
        launcher.kill("executor")
        launcher.spawn("executor")
        launcher.wait_ready(["executor"])
        done = run.wait_for("task_done", timeout_s=300)
        assert done.kind == "task_done"
        assert apple_on_plate(launcher)
