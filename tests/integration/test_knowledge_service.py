"""The knowledge service as a real process behind the embedded router, queried over Zenoh."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import msgspec
import pytest
import zenoh

from artprof.system.launcher import Launcher
from core import zenoh_helper as zh
from schemas import knowledge as kn
from schemas import knowledge_planning as kp
from schemas.common import Error, full_key
from schemas.executor import STATE_KEY, WorldState
from schemas.perception import DETECTIONS_KEY, Detection, DetectionBatch
from tests.helpers.kb_world import SCENE_MAP
from tests.helpers.processes import running, wait_for, wait_until

pytestmark = pytest.mark.integration


@pytest.fixture(scope="module")
def system(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Launcher]:
    """One knowledge service for the module: each test loads its map, which starts a new world
    (the restart test leaves it restarted and serving)."""
    tmp_path = tmp_path_factory.mktemp("knowledge")
    journal = tmp_path / "abox.jsonl"
    extra = {"knowledge": ["--journal-path", str(journal)]}
    with running(tmp_path, ["knowledge"], extra) as launcher:
        yield launcher


def key(suffix: str) -> str:
    return full_key("artprof", suffix)


def raw(
    launcher: Launcher, suffix: str, payload: bytes | str, params: str = ""
) -> tuple[bool, Any]:
    assert launcher.session is not None
    body = payload.encode() if isinstance(payload, str) else payload
    ok, reply = zh.call_raw(launcher.session, key(suffix) + params, body, timeout_s=10)
    return ok, json.loads(reply)


def call(launcher: Launcher, suffix: str, request: Any, reply_type: type[Any]) -> Any:
    assert launcher.session is not None
    return zh.call(launcher.session, key(suffix), request, reply_type, timeout_s=10)


def load_scene(launcher: Launcher) -> None:
    call(launcher, kn.MAP_KEY, msgspec.convert(SCENE_MAP, kn.SemanticMap), kn.MapReply)


def publish_apple(launcher: Launcher, x_m: float) -> None:
    assert launcher.session is not None
    batch = DetectionBatch(
        stamp_s=5.0,
        camera="robot",
        detections=[Detection("Apple", 0.9, (1, 1, 5, 5), (x_m, 0.0, 0.45), (0.08, 0.08, 0.08))],
    )
    zh.publish_json(launcher.session.declare_publisher(key(DETECTIONS_KEY)), batch)


def test_every_endpoint_answers(system: Launcher) -> None:
    load_scene(system)
    assert call(system, kn.PING_KEY, {}, dict)["service"] == "knowledge"
    sim = call(
        system, kn.SIMILARITY_KEY, kn.SimilarityRequest("Apple", "Orange"), kn.SimilarityReply
    )
    assert round(sim.similarity, 2) == 0.95
    op = call(
        system,
        kn.OPERATOR_KEY,
        kn.OperatorRequest("PickingUpAnObject", "Watermelon"),
        kn.OperatorReply,
    )
    assert op.operator == "pickingUpFootball"
    task = call(system, kp.TASK_KEY, kp.TaskRequest(task="TakeAnAppleToPlate"), kp.TaskReply)
    pick = task.actions[0].id
    pre = call(system, kp.PRECONDITIONS_KEY, kp.ConditionRequest(pick), kp.PreconditionsReply)
    assert pre.holds is False
    assert pre.detect.startswith("unavailable")  # no perception service running here
    alts = call(
        system, kp.ALTERNATIVES_KEY, kp.ConditionRequest(pick, detect=False), kp.AlternativesReply
    )
    # a search: each step ends opening a container or looking at a place, ranked by cost
    assert alts.sequences and alts.scores[0].cost_s is not None
    assert {seq[-1].cls for seq in alts.sequences} <= {"OpeningABox", "OpeningADrawer", "LookingAt"}
    assert any(seq[-1].cls == "OpeningABox" for seq in alts.sequences)
    costs = [s.cost_s / s.habit_likelihood for s in alts.scores if s.cost_s and s.habit_likelihood]
    assert costs == sorted(costs)
    told = call(
        system,
        kn.TELL_KEY,
        kn.TellRequest([kn.Triple("ap:cup_1", "rdf:type", "ap:Cup")]),
        kn.TellReply,
    )
    assert told.asserted == 1
    inst = call(system, kn.INSTANCES_KEY, kn.InstancesRequest(cls="Vessel"), kn.InstancesReply)
    assert [i.id for i in inst.instances] == ["cup_1"]
    ask = call(system, kn.ASK_KEY, kn.AskRequest("subclass_of(X, ap:'Fruit')"), kn.AskReply)
    assert len(ask.solutions) == 5
    ok, outcome = raw(system, kp.OUTCOME_KEY, json.dumps({"action": pick, "success": False}))
    assert ok and outcome["asserted"] == []


def test_selector_parameters_work_like_a_json_payload(system: Launcher) -> None:
    ok, reply = raw(system, kn.SIMILARITY_KEY, b"", "?a=WaterBottle;b=MilkBottle")
    assert ok and round(reply["similarity"], 2) == 0.77


BAD_REQUESTS: list[tuple[str, bytes, str]] = [
    (kn.INSTANCES_KEY, b"{not json", "bad_request"),
    (kn.INSTANCES_KEY, b'{"class": 42}', "bad_request"),
    (kn.INSTANCES_KEY, b'{"klass": "Fruit"}', "bad_request"),
    (kn.INSTANCES_KEY, b"[]", "bad_request"),
    (kn.INSTANCES_KEY, b'{"class": "Fruti"}', "unknown_name"),
    (kn.OPERATOR_KEY, b'{"action": "Juggling", "object": "Apple"}', "unknown_name"),
    (kn.OPERATOR_KEY, b'{"action": "PickingUpAnObject"}', "bad_request"),
    (kn.SIMILARITY_KEY, b'{"a": "Apple", "b": "\\u00e4\\u0000\\ud83e"}', "bad_request"),
    (kp.TASK_KEY, b'{"task": "Nope"}', "unknown_name"),
    (kp.PRECONDITIONS_KEY, b'{"action": "PickingUpAnObject_404"}', "unknown_name"),
    (kn.ASK_KEY, b'{"goal": "shell(\'id\')"}', "unsafe_goal"),
    (kn.ASK_KEY, b'{"goal": "repeat, fail", "timeout_s": 0.3}', "timeout"),
    (kn.ASK_KEY, b'{"goal": "foo("}', "bad_goal"),
    (kn.TELL_KEY, b'{"triples": [{"s": "ap:x", "p": "ap:nope", "o": "ap:y"}]}', "unknown_name"),
    (kn.MAP_KEY, b'{"scene": "x"}', "bad_request"),
    (kn.ASK_KEY, b'{"goal": "' + b"a" * (2 << 20) + b'"}', "too_large"),
]


@pytest.mark.parametrize(("suffix", "payload", "code"), BAD_REQUESTS)
def test_bad_requests_get_a_typed_error_and_the_service_keeps_serving(
    system: Launcher, suffix: str, payload: bytes, code: str
) -> None:
    ok, reply = raw(system, suffix, payload)
    assert not ok
    error = msgspec.convert(reply, Error)
    assert error.code == code, error
    assert error.message
    ok, pong = raw(system, kn.PING_KEY, b"{}")
    assert ok and pong["service"] == "knowledge"


def test_streams_update_the_abox_and_bad_stream_messages_are_dropped(system: Launcher) -> None:
    assert system.session is not None
    load_scene(system)
    system.session.put(key(DETECTIONS_KEY), b"garbage", encoding=zenoh.Encoding.APPLICATION_JSON)
    system.session.put(
        key(STATE_KEY), b'{"stamp_s": "x"}', encoding=zenoh.Encoding.APPLICATION_JSON
    )
    publish_apple(system, 0.5)
    zh.publish_json(
        system.session.declare_publisher(key(STATE_KEY)),
        WorldState(
            stamp_s=5.0, base_x_m=0.1, base_y_m=0.0, base_yaw_rad=0.0, articulations={"box_1": 1.0}
        ),
    )

    def apples() -> list[str]:
        reply = call(system, kn.INSTANCES_KEY, kn.InstancesRequest(cls="Fruit"), kn.InstancesReply)
        return [i.id for i in reply.instances]

    assert wait_for(apples) == ["apple_1"]

    def box_state() -> str | None:
        reply = call(system, kn.INSTANCES_KEY, kn.InstancesRequest(cls="Box"), kn.InstancesReply)
        return reply.instances[0].state if reply.instances[0].state == "open" else None

    assert wait_for(box_state) == "open"


def test_kill_9_and_restart_restores_every_acknowledged_fact(system: Launcher) -> None:
    load_scene(system)
    task = call(system, kp.TASK_KEY, kp.TaskRequest(task="TakeAnAppleToPlate"), kp.TaskReply)
    call(
        system,
        kn.TELL_KEY,
        kn.TellRequest([kn.Triple("ap:cup_1", "rdf:type", "ap:Cup")]),
        kn.TellReply,
    )
    publish_apple(system, 0.5)

    def fruit() -> list[str]:
        reply = call(system, kn.INSTANCES_KEY, kn.InstancesRequest(cls="Fruit"), kn.InstancesReply)
        return [i.id for i in reply.instances]

    assert wait_for(fruit) == ["apple_1"]
    before = call(system, kn.INSTANCES_KEY, kn.InstancesRequest(cls="Object"), kn.InstancesReply)

    system.kill("knowledge")
    # the killed session's liveliness token lingers until the router notices it is gone: wait
    # for that, or wait_ready could see the dead service's token and return at once
    assert wait_until(
        lambda: "knowledge" not in zh.alive_services(system.session, "artprof", timeout_s=0.3),
        timeout_s=30,
    )
    system.spawn("knowledge")
    system.wait_ready(["knowledge"])

    after = call(system, kn.INSTANCES_KEY, kn.InstancesRequest(cls="Object"), kn.InstancesReply)
    assert msgspec.to_builtins(after) == msgspec.to_builtins(before)
    pre = call(
        system,
        kp.PRECONDITIONS_KEY,
        kp.ConditionRequest(task.actions[0].id, detect=False),
        kp.PreconditionsReply,
    )
    assert pre.action == task.actions[0].id
    nxt = call(system, kp.TASK_KEY, kp.TaskRequest(task="TakeAnAppleToPlate"), kp.TaskReply)
    assert nxt.task == "TakeAnAppleToPlate_002"


def test_a_malformed_user_ontology_stops_the_service_with_a_clear_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.ttl"
    bad.write_text("this is not turtle ;;;")
    proc = subprocess.run(
        [
            sys.executable,
            "-m",
            "services.knowledge",
            "--no-journal",
            "--ontology-paths",
            str(bad),
            "--connect",
            f"tcp/127.0.0.1:{zh.free_port()}",
        ],
        capture_output=True,
        check=False,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 2
    assert "not a valid OWL file" in proc.stderr


def test_zenoh_cli_reads_the_replies(system: Launcher) -> None:
    exe = shutil.which("zenoh", path=str(Path(sys.executable).parent))
    if exe is None:
        pytest.skip("zenoh-cli is not installed")
    proc = subprocess.run(
        [
            exe,
            "--mode",
            "client",
            "--connect",
            system.endpoint,
            "get",
            "-s",
            "artprof/knowledge/similarity?a=Apple;b=Orange",
            "--decoder",
            "json",
        ],
        capture_output=True,
        check=False,
        text=True,
        timeout=60,
    )
    reply = json.loads(proc.stdout.strip().splitlines()[-1])
    assert round(reply["similarity"], 2) == 0.95
