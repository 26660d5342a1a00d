"""The executor service over Zenoh: `python -m services.executor` spawned on a free loopback port.

Every action is called over Zenoh and the world checked afterwards through the evaluation-only
ground-truth queryable. Pick-up gets the apple's position from that ground truth as a stand-in
for perception (the real system passes perception's estimate).
"""

from __future__ import annotations

import threading
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import msgspec
import numpy as np
import pytest
import zenoh

from core import zenoh_helper as zh
from schemas import executor as ex
from schemas.common import full_key
from schemas.knowledge import SemanticMap
from tests.helpers.processes import running

pytestmark = [pytest.mark.integration, pytest.mark.slow]

PREFIX = "artprof"
ACTION_TIMEOUT_S = 60.0


class Client:
    """Typed calls to one running executor."""

    def __init__(self, session: zenoh.Session) -> None:
        self.session = session

    def call(self, suffix: str, request: Any, reply: type[Any], timeout_s: float = 10.0) -> Any:
        return zh.call(self.session, full_key(PREFIX, suffix), request, reply, timeout_s)

    def act(self, suffix: str, request: Any) -> ex.ActionResult:
        result: ex.ActionResult = self.call(suffix, request, ex.ActionResult, ACTION_TIMEOUT_S)
        return result

    def truth(self) -> ex.GroundTruth:
        truth: ex.GroundTruth = self.call(
            ex.GROUND_TRUTH_KEY, ex.GroundTruthRequest(), ex.GroundTruth
        )
        return truth

    def apple(self) -> tuple[float, float, float]:
        return self.truth().objects["apple_1"].position_m

    def snapshot(self) -> ex.WorldState:
        state: ex.WorldState = self.call(ex.SNAPSHOT_KEY, ex.SnapshotRequest(), ex.WorldState)
        return state


@pytest.fixture
def executor_for(tmp_path: Path) -> Iterator[Any]:
    stack: list[Any] = []

    def start(scene: int, *extra: str) -> Client:
        ctx = running(
            tmp_path,
            ["executor"],
            {"executor": ["--scene", str(scene), "--seed", "3", "--ground-truth", *extra]},
        )
        launcher = ctx.__enter__()
        stack.append(ctx)
        assert launcher.session is not None
        return Client(launcher.session)

    yield start
    for ctx in reversed(stack):
        ctx.__exit__(None, None, None)


def ok(result: ex.ActionResult) -> ex.ActionResult:
    assert result.success, f"{result.action}: {result.code}: {result.reason} {result.details}"
    return result


def test_scene2_slip_out_of_reach_put_down_then_plate(executor_for: Any) -> None:
    executor: Client = executor_for(2)
    rest = executor.apple()
    first = executor.act(ex.PICK_UP_KEY, ex.PickUpRequest(position_m=rest, object_id="apple_1"))
    assert not first.success and first.code == "slipped"
    truth = executor.truth().objects["apple_1"]
    assert not truth.held and "table_1" in truth.touching
    assert truth.position_m[2] == pytest.approx(rest[2], abs=0.01)

    ok(
        executor.act(
            ex.PICK_UP_KEY,
            ex.PickUpRequest(position_m=executor.apple(), operator="pickingUpOrange"),
        )
    )
    truth = executor.truth().objects["apple_1"]
    assert truth.held and truth.position_m[2] > rest[2] + 0.03
    assert executor.snapshot().gripper_holding

    before = executor.truth()
    base_before = executor.snapshot()
    far = executor.act(ex.PUT_DOWN_KEY, ex.PutDownRequest(target="plate_1"))
    assert not far.success and far.code == "not_reachable" and far.reason
    after = executor.truth()
    # refused before any motion: the arm stayed, so the apple did (it may creep a millimetre in
    # the fingers while the refusal is worked out; a put-down motion moves it by centimetres)
    assert np.allclose(
        after.objects["apple_1"].position_m, before.objects["apple_1"].position_m, atol=5e-3
    )
    base_after = executor.snapshot()
    assert base_after.base_x_m == pytest.approx(base_before.base_x_m, abs=1e-3)
    assert base_after.base_y_m == pytest.approx(base_before.base_y_m, abs=1e-3)

    ok(executor.act(ex.NAVIGATE_TO_KEY, ex.NavigateToRequest(target="plate_1")))
    ok(executor.act(ex.PUT_DOWN_KEY, ex.PutDownRequest(target="plate_1")))
    truth = executor.truth().objects["apple_1"]
    assert not truth.held and "plate_1" in truth.touching
    assert not executor.snapshot().gripper_holding


def test_scene4_open_box_and_drawer_over_zenoh(executor_for: Any) -> None:
    executor: Client = executor_for(4)
    smap: SemanticMap = executor.call(ex.SEMANTIC_MAP_KEY, ex.SemanticMapRequest(), SemanticMap)
    assert {e.id: e.state for e in smap.entities if e.state} == {
        "box_1": "closed",
        "drawer_1": "closed",
    }
    ok(executor.act(ex.NAVIGATE_TO_KEY, ex.NavigateToRequest(target="box_1")))
    ok(executor.act(ex.OPEN_BOX_KEY, ex.OpenBoxRequest(box_id="box_1")))
    way = executor.call(ex.WAY_FRAMES_KEY, ex.WayFramesRequest(), ex.WayFrames)
    ok(executor.act(ex.NAVIGATE_TO_KEY, ex.NavigateToRequest(target="drawer_1")))
    # the 3 m drive from the box to the cabinet left frames of the robot's camera on the way,
    # taken as it went: numbered on, stamped within the drive, each from another pose
    drive = executor.call(
        ex.WAY_FRAMES_KEY, ex.WayFramesRequest(after_seq=way.last_seq), ex.WayFrames
    )
    assert len(drive.frames) >= 2 and drive.last_seq == drive.frames[-1].seq
    assert [f.seq for f in drive.frames] == list(range(way.last_seq + 1, drive.last_seq + 1))
    stamps = [f.frame.stamp_s for f in drive.frames]
    assert stamps == sorted(stamps) and stamps[-1] < executor.snapshot().stamp_s
    poses = {tuple(round(v, 2) for v in f.frame.world_T_camera[3:12:4]) for f in drive.frames}
    assert len(poses) == len(drive.frames)
    ok(executor.act(ex.OPEN_DRAWER_KEY, ex.OpenDrawerRequest(drawer_id="drawer_1")))
    opened = executor.call(
        ex.WAY_FRAMES_KEY, ex.WayFramesRequest(after_seq=drive.last_seq), ex.WayFrames
    )
    assert opened.frames == []  # no drive, no way frame
    truth = executor.truth()
    for cid in ("box_1", "drawer_1"):
        lo, hi = truth.articulation_ranges[cid]
        assert truth.articulations_rad_or_m[cid] >= lo + 0.9 * (hi - lo), cid
    state = executor.snapshot()
    assert state.articulations["box_1"] > 0.9 and state.articulations["drawer_1"] > 0.9
    smap = executor.call(ex.SEMANTIC_MAP_KEY, ex.SemanticMapRequest(), SemanticMap)
    assert {e.id: e.state for e in smap.entities if e.state} == {
        "box_1": "open",
        "drawer_1": "open",
    }
    ok(executor.act(ex.PICK_UP_KEY, ex.PickUpRequest(position_m=executor.apple())))
    assert executor.truth().objects["apple_1"].held
    ok(executor.act(ex.NAVIGATE_TO_KEY, ex.NavigateToRequest(target="plate_1")))
    ok(executor.act(ex.PUT_DOWN_KEY, ex.PutDownRequest(target="plate_1")))
    assert "plate_1" in executor.truth().objects["apple_1"].touching


def test_bad_requests_busy_faults_and_streams(executor_for: Any) -> None:
    executor: Client = executor_for(1, "--frame-rate-hz", "10")
    s = executor.session

    frames: list[ex.CameraFrame] = []
    states: list[ex.WorldState] = []
    got = threading.Event()

    def on_frame(sample: zenoh.Sample) -> None:
        frames.append(zh.decode_sample(sample, ex.CameraFrame))
        got.set()

    sub_f = s.declare_subscriber(full_key(PREFIX, ex.frame_key("robot_cam")), on_frame)
    sub_s = s.declare_subscriber(
        full_key(PREFIX, ex.STATE_KEY),
        lambda smp: states.append(zh.decode_sample(smp, ex.WorldState)),
    )
    assert got.wait(20), "no robot_cam frame"
    f = frames[-1]
    assert (f.width, f.height) == (320, 240) and len(f.rgb) == 320 * 240 * 3
    depth = np.frombuffer(f.depth_m, dtype="<f4").reshape(240, 320)
    assert 0.1 < float(np.median(depth)) < 10.0
    assert len(f.world_T_camera) == 16 and f.fx > 0 and f.cx == 160.0

    # bad requests: an Error that says what was wrong, never silence
    with pytest.raises(zh.RemoteError) as err:
        executor.act(ex.OPEN_BOX_KEY, {"box_id": "box_9"})
    assert err.value.error.code == "unknown_name" and "box_1" in err.value.error.hint
    with pytest.raises(zh.RemoteError) as err:
        executor.act(ex.OPEN_DRAWER_KEY, {"drawer": "drawer_1"})
    assert err.value.error.code == "bad_request" and "drawer_id" in err.value.error.hint
    with pytest.raises(zh.RemoteError) as err:
        executor.act(ex.PICK_UP_KEY, {"position_m": "here"})
    assert err.value.error.code == "bad_request"
    with pytest.raises(zh.RemoteError) as err:
        executor.act(ex.NAVIGATE_TO_KEY, {})
    assert err.value.error.code == "bad_request" and "exactly one" in err.value.error.message
    with pytest.raises(zh.RemoteError) as err:
        executor.call(ex.INJECT_FAULT_KEY, {"action": "fly"}, ex.InjectFaultReply)
    assert err.value.error.code == "unknown_name"

    # injected fault: the next pick-up fails once
    armed: ex.InjectFaultReply = executor.call(
        ex.INJECT_FAULT_KEY,
        ex.InjectFaultRequest(action="pick_up", reason="test"),
        ex.InjectFaultReply,
    )
    assert armed.armed == {"pick_up": "test"}
    failed = executor.act(ex.PICK_UP_KEY, ex.PickUpRequest(position_m=executor.apple()))
    assert not failed.success and failed.code == "injected"

    # a second action while one runs is refused with a busy Error
    results: list[ex.ActionResult] = []
    worker = threading.Thread(
        target=lambda: results.append(
            executor.act(ex.NAVIGATE_TO_KEY, ex.NavigateToRequest(target="box_1"))
        )
    )
    worker.start()
    refused: zh.RemoteError | None = None
    while worker.is_alive() and refused is None:
        if executor.snapshot().busy:
            try:
                executor.act(ex.OPEN_BOX_KEY, ex.OpenBoxRequest(box_id="box_1"))
            except zh.RemoteError as exc:
                refused = exc
    worker.join(ACTION_TIMEOUT_S)
    assert refused is not None and refused.error.code == "busy"
    assert "navigate_to is running" in refused.error.message
    assert results and results[0].success

    # reset rebuilds the scene for a new seed: the robot is back at its start
    reset: ex.WorldState = executor.call(
        ex.RESET_KEY, ex.ResetRequest(seed=5), ex.WorldState, ACTION_TIMEOUT_S
    )
    assert abs(reset.base_x_m - (-0.04)) < 0.03 and abs(reset.base_y_m) < 0.03
    assert "table_1" in executor.truth().objects["apple_1"].touching

    assert states, "ex.WorldState is published"
    last = states[-1]
    assert set(last.articulations) == {"box_1", "drawer_1"} and last.scene == "scene1"
    raw = msgspec.json.encode(last)
    assert b"base_yaw_rad" in raw
    sub_f.undeclare()
    sub_s.undeclare()
