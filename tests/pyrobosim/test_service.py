"""The PyRoboSim backend over Zenoh: `python -m services.pyrobosim` spawned on a free loopback
port, with an embedded router in the test process.

The world is PyRoboSim's `test_world.yaml` with every door closed, so that the robot stays in the
kitchen (table0_tabletop, trash_top) and a drive to the bedroom spends PyRoboSim's full planning
time before it fails: long enough to see a second action refused as busy.
"""

from __future__ import annotations

import subprocess
import sys
import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import msgspec
import pytest
import yaml
import zenoh
from pyrobosim.utils.general import get_data_folder

from core import zenoh_helper as zh
from schemas import executor as ex
from schemas import perception as pc
from schemas.common import Error, Ping, Pong, full_key
from schemas.executor import (
    ActionResult,
    GroundTruth,
    GroundTruthRequest,
    NavigateToRequest,
    OpenRequest,
    PickUpRequest,
    ResetRequest,
    SemanticMapRequest,
    SnapshotRequest,
    WorldState,
)
from schemas.knowledge import SemanticMap
from schemas.perception import DetectionBatch, DetectRequest
from tests.helpers.processes import wait_until

pytestmark = [pytest.mark.integration]

PREFIX = "artprof"


def closed_doors_world(tmp_path: Path) -> Path:
    data = yaml.safe_load((Path(get_data_folder()) / "test_world.yaml").read_text())
    for hallway in data["hallways"]:
        hallway["is_open"] = False
    path = tmp_path / "closed_doors_world.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.fixture(scope="module")
def session(tmp_path_factory: pytest.TempPathFactory) -> Iterator[zenoh.Session]:
    tmp = tmp_path_factory.mktemp("pyrobosim")
    port = zh.free_port()
    log_path = tmp / "pyrobosim.log"
    with zh.embedded_router(port), log_path.open("wb") as log:
        proc = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "services.pyrobosim",
                "--world-file",
                str(closed_doors_world(tmp)),
                "--connect",
                f"tcp/127.0.0.1:{port}",
                "--prefix",
                PREFIX,
                "--log-level",
                "WARNING",
                "--ground-truth",
            ],
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        try:
            with zh.open_session(zh.client_options(port, PREFIX)) as client:
                try:
                    zh.wait_alive(client, PREFIX, ["executor", "perception"], timeout_s=60.0)
                except zh.NoReplyError:
                    proc.kill()
                    raise AssertionError(log_path.read_text(errors="replace")) from None
                yield client
        finally:
            proc.terminate()
            try:
                assert proc.wait(timeout=15) == 0, log_path.read_text(errors="replace")
            finally:
                if proc.poll() is None:
                    proc.kill()


def call(session: zenoh.Session, suffix: str, request: Any, reply: type[Any]) -> Any:
    return zh.call(session, full_key(PREFIX, suffix), request, reply, timeout_s=20.0)


def error_of(session: zenoh.Session, suffix: str, payload: bytes) -> Error:
    ok, raw = zh.call_raw(session, full_key(PREFIX, suffix), payload, timeout_s=20.0)
    assert not ok, raw
    return msgspec.json.decode(raw, type=Error)


@pytest.fixture
def client(session: zenoh.Session) -> zenoh.Session:
    call(session, ex.RESET_KEY, ResetRequest(), WorldState)
    return session


def test_it_answers_as_executor_and_perception(client: zenoh.Session) -> None:
    assert call(client, ex.PING_KEY, Ping(), Pong).service == "executor"
    assert call(client, pc.PING_KEY, Ping(), Pong).service == "perception"
    smap: SemanticMap = call(client, ex.SEMANTIC_MAP_KEY, SemanticMapRequest(), SemanticMap)
    assert smap.robot_class == "PyRoboSimRobot"
    by_id = {e.id: e for e in smap.entities}
    assert by_id["trash_top"].cls == "TrashCan"
    assert by_id["hall_bedroom_kitchen"].state == "closed"
    state: WorldState = call(client, ex.SNAPSHOT_KEY, SnapshotRequest(), WorldState)
    assert (state.location, state.room, state.busy) == ("kitchen", "kitchen", False)


def test_navigate_then_detect_round_trip(client: zenoh.Session) -> None:
    states: list[WorldState] = []
    batches: list[DetectionBatch] = []
    subs = [
        client.declare_subscriber(
            full_key(PREFIX, ex.STATE_KEY),
            lambda s: states.append(zh.decode_sample(s, WorldState)),
        ),
        client.declare_subscriber(
            full_key(PREFIX, pc.DETECTIONS_KEY),
            lambda s: batches.append(zh.decode_sample(s, DetectionBatch)),
        ),
    ]
    try:
        result: ActionResult = call(
            client, ex.NAVIGATE_TO_KEY, NavigateToRequest(target="table0_tabletop"), ActionResult
        )
        assert result.success, result
        assert wait_until(lambda: any(s.location == "table0_tabletop" for s in states))
        batch: DetectionBatch = call(client, pc.DETECT_KEY, DetectRequest(), DetectionBatch)
        assert batch.observed_places == ["table0_tabletop"]
        assert sorted(d.label for d in batch.detections) == ["Apple", "Banana"]
        assert wait_until(lambda: len(batches) == 1)
        assert batches[0] == batch
        apple = next(d for d in batch.detections if d.label == "Apple")
        assert apple.position_m is not None
        picked: ActionResult = call(
            client, ex.PICK_UP_KEY, PickUpRequest(position_m=apple.position_m), ActionResult
        )
        assert picked.success, picked
        truth: GroundTruth = call(client, ex.GROUND_TRUTH_KEY, GroundTruthRequest(), GroundTruth)
        assert truth.objects["gala"].held
        assert wait_until(lambda: states[-1].gripper_holding)
    finally:
        for sub in subs:
            sub.undeclare()


def test_bad_requests_get_errors_and_the_service_keeps_answering(client: zenoh.Session) -> None:
    assert error_of(client, ex.NAVIGATE_TO_KEY, b"{not json").code == "bad_request"
    assert error_of(client, ex.PICK_UP_KEY, b'{"position_m": "here"}').code == "bad_request"
    unknown = error_of(client, ex.NAVIGATE_TO_KEY, b'{"target": "moon"}')
    assert unknown.code == "unknown_name"
    assert "table0_tabletop" in unknown.hint
    assert error_of(client, ex.OPEN_KEY, b'{"place_id": "kitchen"}').code == "bad_request"
    assert error_of(client, pc.DETECT_KEY, b'{"camera": "overview"}').code == "unknown_name"
    assert error_of(client, ex.INJECT_FAULT_KEY, b'{"action": "fly"}').code == "unknown_name"
    assert call(client, ex.PING_KEY, Ping(), Pong).service == "executor"
    opened: ActionResult = call(
        client, ex.OPEN_KEY, OpenRequest(place_id="trash_top"), ActionResult
    )
    assert (opened.success, opened.code) == (False, "not_reachable")  # an ActionResult, not Error


def test_a_second_action_while_one_runs_is_refused_busy(client: zenoh.Session) -> None:
    results: list[ActionResult] = []
    long_drive = threading.Thread(
        target=lambda: results.append(
            call(
                client,
                ex.NAVIGATE_TO_KEY,
                NavigateToRequest(target="my_desk_desktop"),  # behind closed doors
                ActionResult,
            )
        )
    )
    long_drive.start()
    try:
        assert wait_until(
            lambda: call(client, ex.SNAPSHOT_KEY, SnapshotRequest(), WorldState).busy, 5.0
        )
        busy = error_of(client, ex.PICK_UP_KEY, b'{"position_m": [0.7, -0.3, 0.5]}')
        assert busy.code == "busy"
        assert "navigate_to is running" in busy.message
    finally:
        long_drive.join(timeout=30)
    assert [(r.success, r.code) for r in results] == [(False, "no_path")]
