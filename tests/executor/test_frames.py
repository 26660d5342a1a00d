"""Frames that someone uses: the executor renders a camera for a subscriber of its frames (Zenoh's
matching status) or for a frame query, and never for nobody; a queried frame shows the world as
it is once asked (the back-pressure rule: no frame from before the action that just ended)."""

from __future__ import annotations

import threading
from collections.abc import Iterator

import numpy as np
import pytest
import zenoh

from core import zenoh_helper as zh
from schemas import executor as ex
from schemas.common import full_key
from services.executor.service import ExecutorConfig, ExecutorService
from simulator.scene import scene_path
from tests.helpers.processes import wait_for

pytestmark = pytest.mark.integration

PREFIX = "artprof"


@pytest.fixture(scope="module")
def running() -> Iterator[tuple[ExecutorService, zenoh.Session]]:
    port = zh.free_port()
    with zh.embedded_router(port):
        config = ExecutorConfig(scene_file=str(scene_path(1)), zenoh=zh.client_options(port))
        with ExecutorService(config) as svc, zh.open_session(zh.client_options(port)) as client:
            zh.wait_alive(client, PREFIX, ["executor"], 30.0)
            yield svc, client


def sim_time_passes(client: zenoh.Session, seconds: float) -> None:
    def now() -> float:
        state: ex.WorldState = zh.call(
            client, full_key(PREFIX, ex.SNAPSHOT_KEY), ex.SnapshotRequest(), ex.WorldState
        )
        return state.stamp_s

    start = now()
    assert wait_for(lambda: now() - start >= seconds, 10 * seconds + 5, poll_s=0.05)


def test_nobody_subscribed_nothing_rendered(
    running: tuple[ExecutorService, zenoh.Session],
) -> None:
    svc, client = running
    before = svc.frames_published
    sim_time_passes(client, 1.0)  # ten periods of its 10 Hz cameras
    assert svc.frames_published == before


def test_a_subscriber_gets_its_camera_at_the_sensor_rate_and_only_that_one(
    running: tuple[ExecutorService, zenoh.Session],
) -> None:
    svc, client = running
    frames: list[ex.CameraFrame] = []
    lock = threading.Lock()

    def on_frame(sample: zenoh.Sample) -> None:
        with lock:
            frames.append(zh.decode_sample(sample, ex.CameraFrame))

    sub = client.declare_subscriber(full_key(PREFIX, ex.frame_key("robot_cam")), on_frame)
    try:
        assert wait_for(lambda: len(frames) >= 2, 10.0, poll_s=0.05)
        before, first = svc.frames_published, frames[-1].stamp_s
        sim_time_passes(client, 1.0)
        with lock:
            got = [f for f in frames if f.stamp_s > first]
    finally:
        sub.undeclare()
    assert {f.camera for f in frames} == {"robot_cam"}
    rendered = svc.frames_published - before
    assert 8 <= len(got) <= rendered <= 14  # 10 per simulated second, robot_cam alone
    publisher = svc._publishers[ex.frame_key("robot_cam")]
    assert wait_for(lambda: not zh.has_subscribers(publisher), 5.0)  # the router told it
    after = svc.frames_published
    sim_time_passes(client, 0.5)
    assert svc.frames_published == after


def frame(client: zenoh.Session, camera: str = "robot_cam") -> ex.CameraFrame:
    got: ex.CameraFrame = zh.call(
        client, full_key(PREFIX, ex.FRAME_REQUEST_KEY), ex.FrameRequest(camera), ex.CameraFrame
    )
    return got


def test_a_queried_frame_is_rendered_after_the_action_that_just_ended(
    running: tuple[ExecutorService, zenoh.Session],
) -> None:
    svc, client = running
    before = frame(client)
    requested = svc.frames_requested
    drive: ex.ActionResult = zh.call(
        client,
        full_key(PREFIX, ex.NAVIGATE_TO_KEY),
        ex.NavigateToRequest(target="box_1"),
        ex.ActionResult,
        timeout_s=60.0,
    )
    assert drive.success, drive.reason
    after = frame(client)
    assert svc.frames_requested == requested + 1
    assert after.stamp_s >= drive.stamp_s > before.stamp_s
    moved = np.subtract(after.world_T_camera, before.world_T_camera)
    assert float(np.abs(moved).max()) > 0.05  # the camera rode with the base
    assert len(after.rgb) == after.width * after.height * 3
    overview = frame(client, "overview_cam")
    assert overview.camera == "overview_cam" and overview.stamp_s >= after.stamp_s


def test_a_frame_of_an_unknown_camera_is_an_error_naming_the_cameras(
    running: tuple[ExecutorService, zenoh.Session],
) -> None:
    _svc, client = running
    with pytest.raises(zh.RemoteError) as err:
        frame(client, "wrist_cam")
    assert err.value.error.code == "unknown_name"
    assert "robot_cam, overview_cam" in err.value.error.hint
    with pytest.raises(zh.RemoteError) as err:
        zh.call(client, full_key(PREFIX, ex.FRAME_REQUEST_KEY), {"cam": 1}, ex.CameraFrame)
    assert err.value.error.code == "bad_request"
