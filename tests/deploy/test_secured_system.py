"""The whole system runs behind the access-controlled router, each service with its own login.

The rules must let through every channel the services really use: knowledge's synchronous
detect (perception, which needs the executor's frames), the executor's state stream into the
knowledge base, and the planner's queries of knowledge and of the executor's actions. What the
detector makes of the frames is perception's business, so this asserts that the channels
work, not that a particular plan came out.
"""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator

import pytest
import zenoh

from artprof.conformance.suite import SuiteOptions, failed, lines, run_suite
from artprof.system.launcher import LaunchConfig, Launcher
from core import zenoh_helper as zh
from schemas import knowledge as kn
from schemas.common import full_key
from schemas.executor import (
    NAVIGATE_TO_KEY,
    OPEN_BOX_KEY,
    RESET_KEY,
    ActionResult,
    NavigateToRequest,
    OpenBoxRequest,
    ResetRequest,
    WorldState,
)
from schemas.planner import EVENTS_KEY, RUN_KEY, RunReply, RunRequest
from tests.helpers.deploy import REPO, ZENOH_CONFIGS, client_config_path, open_client
from tests.helpers.processes import launched

pytestmark = [pytest.mark.integration, pytest.mark.slow]

SERVICES = ["knowledge", "perception", "executor", "planner"]


@pytest.fixture(scope="module")
def secured_system(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Launcher]:
    config = LaunchConfig(
        port=zh.free_port(),
        services=SERVICES,
        extra_args={
            "knowledge": ["--no-journal"],
            "executor": ["--scene", "1"],
            "planner": ["--action-timeout-s", "60", "--query-timeout-s", "20"],
        },
        log_dir=tmp_path_factory.mktemp("secured") / "logs",
        router_config=ZENOH_CONFIGS / "router.json5",
        client_config=client_config_path("operator"),
        service_configs={name: client_config_path(name) for name in SERVICES},
    )
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(REPO)  # the router reads deploy/zenoh/users.txt from where it starts
        with launched(config) as launcher:
            launcher.load_semantic_map()  # operator -> executor/semantic_map -> knowledge/map
            yield launcher


def test_knowledge_reaches_perception_which_sees_the_executors_frames(
    secured_system: Launcher,
) -> None:
    assert secured_system.session is not None
    reply = zh.call(
        secured_system.session,
        full_key("artprof", kn.INSTANCES_KEY),
        kn.InstancesRequest(cls="Table", detect=True),
        kn.InstancesReply,
        30,
    )
    assert reply.detect == "ok"
    assert {"table_1", "table_2"} <= {instance.id for instance in reply.instances}


def test_the_planner_runs_a_task_through_knowledge_and_the_executor(
    secured_system: Launcher,
) -> None:
    session = secured_system.session
    assert session is not None
    events: list[bytes] = []
    lock = threading.Lock()

    def on_event(sample: zenoh.Sample) -> None:
        with lock:
            events.append(sample.payload.to_bytes())

    subscriber = session.declare_subscriber(full_key("artprof", EVENTS_KEY), on_event)
    try:
        run = zh.call(session, full_key("artprof", RUN_KEY), RunRequest(), RunReply, timeout_s=240)
    finally:
        subscriber.undeclare()
    assert run.task.startswith("TakeAnAppleToPlate_")  # the planner got the task from knowledge
    assert run.actions, run.reason  # and drove the executor
    assert all(action.reason for action in run.actions)  # each action's result came back
    with lock:
        assert events  # the operator saw the plan events


def test_the_executors_state_stream_reaches_the_knowledge_base(secured_system: Launcher) -> None:
    """The planner's login opens the box; the knowledge base learns it from executor/state."""
    port = secured_system.config.port
    assert secured_system.session is not None
    # the task run before may have ended anywhere, the apple in hand: the operator resets
    reset = zh.call(
        secured_system.session, full_key("artprof", RESET_KEY), ResetRequest(), WorldState, 60
    )
    assert not reset.gripper_holding
    with open_client(port, "planner") as planner:
        for key, request in (
            (NAVIGATE_TO_KEY, NavigateToRequest(target="box_1")),
            (OPEN_BOX_KEY, OpenBoxRequest(box_id="box_1")),
        ):
            result = zh.call(planner, full_key("artprof", key), request, ActionResult, 60)
            assert result.success, result
    assert secured_system.session is not None
    deadline = time.monotonic() + 10
    state: str | None = None
    while state != "open" and time.monotonic() < deadline:
        boxes = zh.call(
            secured_system.session,
            full_key("artprof", kn.INSTANCES_KEY),
            kn.InstancesRequest(cls="Box"),
            kn.InstancesReply,
            10,
        )
        state = {i.id: i.state for i in boxes.instances}.get("box_1")
        time.sleep(0.1)
    assert state == "open"


def test_the_conformance_suite_runs_behind_the_access_control_with_the_planners_login(
    secured_system: Launcher,
) -> None:
    """The login that may call actions is the planner's; the operator's keys (reset, fault
    injection, ground truth) get no reply from that login, so their checks are skipped."""
    options = SuiteOptions(
        connect=secured_system.endpoint, zenoh_config=client_config_path("planner")
    )
    report = run_suite(options)
    status = {check.name: check.status for check in report}
    assert not failed(report), lines(report)
    assert status["reset"] == status["inject_fault"] == status["ground_truth"] == "skip"
    assert status["actions"] == status["busy"] == status["fetch"] == "pass", lines(report)
