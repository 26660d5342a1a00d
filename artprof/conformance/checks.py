"""The executor contract's checks that ask and refuse, each a function of a `Probe` that returns
its pass detail: readiness, the snapshot, the semantic map, the state stream, the keys served,
bad requests, the optional reset and ground truth, and perception's detect.

A check fails when the executor answers what the contract forbids (silence, a reply that does
not decode into its schema, a request it should refuse answered as if it were right); it is
skipped, with the reason, where the executor leaves out what the contract makes optional (reset,
ground truth). The checks that make the robot act are in `artprof.conformance.acting`.
"""

from __future__ import annotations

import math
import time

import msgspec

from artprof.conformance.probe import (
    ACTION_KEYS,
    NOT_JSON,
    CheckSkipped,
    Probe,
    base_moved_m,
    expect,
)
from core import zenoh_helper as zh
from schemas import executor as ex
from schemas import perception as pc
from schemas.common import Error, Ping, Pong
from schemas.knowledge import SemanticMap

REQUIRED_ACTIONS = ("navigate_to", "pick_up", "put_down")
OPENING_ACTIONS = ("open", "open_box", "open_drawer")
UNKNOWN_ID = "no_such_id_conformance"
"""An id no world has: requests naming it must be refused with `unknown_name`."""


# ----------------------------------------------------------------------------- readiness, state


def readiness(p: Probe) -> str:
    alive = zh.alive_services(p.session, p.prefix, timeout_s=2.0)
    expect(
        "executor" in alive,
        f"no liveliness token {zh.alive_key(p.prefix, 'executor')}; "
        f"tokens seen: {', '.join(sorted(alive)) or 'none'}",
    )
    token = zh.alive_key(p.prefix, "executor")
    if not p.has(ex.PING_KEY):
        return f"token {token} declared (executor/ping, optional, is not served)"
    pong: Pong = p.call(ex.PING_KEY, Ping(), Pong)
    return f"token {token} declared; ping answered by {pong.service} (pid {pong.pid})"


def snapshot(p: Probe) -> str:
    state = p.snapshot()
    expect(not state.busy, "snapshot says busy while no action was asked for")
    for name in ("base_x_m", "base_y_m", "base_yaw_rad", "stamp_s"):
        expect(math.isfinite(getattr(state, name)), f"snapshot {name} is not finite")
    return (
        f"WorldState at t={state.stamp_s:.2f} s, base ({state.base_x_m:.2f}, {state.base_y_m:.2f})"
    )


def semantic_map(p: Probe) -> str:
    smap: SemanticMap = p.call(ex.SEMANTIC_MAP_KEY, ex.SemanticMapRequest(), SemanticMap)
    ids = [e.id for e in smap.entities]
    expect(ids, "the semantic map has no entities")
    dupes = sorted({i for i in ids if ids.count(i) > 1})
    expect(not dupes, f"ids named twice: {', '.join(dupes)}")
    rooms = {e.id for e in smap.entities if e.cls == "Room"}
    for e in smap.entities:
        expect(
            all(math.isfinite(v) for v in (*e.position_m, *e.size_m)),
            f"{e.id}: a coordinate is not finite",
        )
        expect(
            e.state in (None, "open", "closed"), f"{e.id}: state {e.state!r} is not open or closed"
        )
        expect(e.room is None or e.room in rooms, f"{e.id}: room {e.room!r} is no Room of the map")
        expect(
            e.connects is None or (len(e.connects) == 2 and set(e.connects) <= rooms),
            f"{e.id}: connects {e.connects} does not name two rooms of the map",
        )
        expect(
            e.part_of is None or e.part_of in ids,
            f"{e.id}: part_of {e.part_of!r} is not in the map",
        )
    p.semantic_map = smap
    return f"{len(ids)} entities of {smap.scene}, robot class {smap.robot_class}"


def state_stream(p: Probe) -> str:
    with p.states() as got:
        deadline = time.monotonic() + 5.0
        while not got and time.monotonic() < deadline:
            time.sleep(0.05)
    expect(got, f"nothing on {p.key(ex.STATE_KEY)} within 5 s while idle")
    expect(
        all(state is not None for _, state in got), "a sample on executor/state is no WorldState"
    )
    return f"{len(got)} WorldState messages in the first wait"


# ----------------------------------------------------------------------------- keys, bad requests


def keys_served(p: Probe) -> str:
    for name, suffix in ACTION_KEYS.items():
        p.served[name] = p.has(suffix)
    missing = [n for n in REQUIRED_ACTIONS if not p.served[n]]
    expect(not missing, f"no queryable answers {', '.join(p.key(ACTION_KEYS[n]) for n in missing)}")
    smap = p.semantic_map
    openable = [e.id for e in smap.entities if e.state is not None] if smap else []
    opening = [n for n in OPENING_ACTIONS if p.served[n]]
    expect(
        not openable or opening,
        f"the map has things that open ({', '.join(openable[:5])}) but no opening action is served",
    )
    return "served: " + ", ".join(n for n, ok in p.served.items() if ok)


def _expect_error(p: Probe, suffix: str, payload: bytes, code: str, what: str) -> Error:
    reply = p.raw(suffix, payload)
    expect(reply.kind != "none", f"{suffix} with {what}: no reply (silence)")
    expect(reply.kind == "err", f"{suffix} with {what}: answered as if it were right")
    error = reply.error()
    expect(
        error is not None,
        f"{suffix} with {what}: the error reply is no Error: {reply.payload[:200]!r}",
    )
    assert error is not None
    expect(error.code == code, f"{suffix} with {what}: code {error.code!r}, expected {code!r}")
    expect(error.message, f"{suffix} with {what}: the Error has no message")
    return error


def bad_requests(p: Probe) -> str:
    before = p.snapshot()
    asked = 0
    for name, suffix in ACTION_KEYS.items():
        if not p.served.get(name):
            continue
        _expect_error(p, suffix, NOT_JSON, "bad_request", "a payload that is not JSON")
        _expect_error(p, suffix, b'{"bogus_field_xyz": 1}', "bad_request", "an unknown field")
        asked += 2
    unknown_ids = {
        "navigate_to": {"target": UNKNOWN_ID},
        "put_down": {"target": UNKNOWN_ID},
        "open": {"place_id": UNKNOWN_ID},
        "open_box": {"box_id": UNKNOWN_ID},
        "open_drawer": {"drawer_id": UNKNOWN_ID},
        "close": {"place_id": UNKNOWN_ID},
        "charge": {"place_id": UNKNOWN_ID},
    }
    for name, body in unknown_ids.items():
        if p.served.get(name):
            error = _expect_error(
                p,
                ACTION_KEYS[name],
                msgspec.json.encode(body),
                "unknown_name",
                f"an unknown id {body}",
            )
            expect(
                error.hint,
                f"{name}: the unknown_name Error does not list the known names in its hint",
            )
            asked += 1
    _expect_error(p, ex.SNAPSHOT_KEY, NOT_JSON, "bad_request", "a payload that is not JSON")
    after = p.snapshot()
    moved = base_moved_m(before, after)
    expect(moved < 0.01, f"the robot moved {moved:.2f} m while answering bad requests")
    expect(after.gripper_holding == before.gripper_holding, "the gripper changed on bad requests")
    return f"{asked + 1} bad requests answered with Error replies; the robot did not move"


# ----------------------------------------------------------------------------- reset, truth, detect


def reset(p: Probe) -> str:
    if not p.has(ex.RESET_KEY):
        raise CheckSkipped(
            "executor/reset is not served (optional; the fetch starts from the world as it is)"
        )
    state: ex.WorldState = p.call(
        ex.RESET_KEY, ex.ResetRequest(), ex.WorldState, p.action_timeout_s
    )
    expect(not state.gripper_holding, "after reset the gripper holds something")
    return f"reset: base at ({state.base_x_m:.2f}, {state.base_y_m:.2f})"


def ground_truth(p: Probe) -> str:
    if not p.has(ex.GROUND_TRUTH_KEY):
        raise CheckSkipped("executor/eval/ground_truth is not served (optional, for evaluation)")
    truth: ex.GroundTruth = p.call(ex.GROUND_TRUTH_KEY, ex.GroundTruthRequest(), ex.GroundTruth)
    return f"{len(truth.objects)} objects, {len(truth.articulations_rad_or_m)} articulations"


def perception(p: Probe) -> str:
    batch: pc.DetectionBatch = p.call(pc.DETECT_KEY, pc.DetectRequest(), pc.DetectionBatch, 30.0)
    frames = ""
    got: list[bytes] = []
    sub = p.session.declare_subscriber(
        p.key(ex.frame_key("robot_cam")), lambda s: got.append(s.payload.to_bytes())
    )
    try:
        deadline = time.monotonic() + 3.0
        while not got and time.monotonic() < deadline:
            time.sleep(0.05)
    finally:
        sub.undeclare()
    if got:
        frame = msgspec.msgpack.decode(got[0], type=ex.CameraFrame)
        expect(
            len(frame.rgb) == frame.width * frame.height * 3,
            "a robot_cam frame's rgb is not width x height x 3 bytes",
        )
        expect(
            len(frame.depth_m) == frame.width * frame.height * 4,
            "a robot_cam frame's depth is not width x height float32",
        )
        expect(len(frame.world_T_camera) == 16, "a robot_cam frame's pose is not 4 x 4")
        frames = f"; robot_cam frames {frame.width} x {frame.height}"
    return f"detect answered: {len(batch.detections)} detections from {batch.camera}{frames}"
