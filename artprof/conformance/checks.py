"""The executor contract's checks, each a function of a `Probe` that returns a `Check`.

A check fails when the executor answers what the contract forbids (silence, a reply that does
not decode into its schema, a success the world does not show, an action run beside another);
it is skipped, with the reason, where the executor leaves out what the contract makes optional
(fault injection, reset, ground truth, frames) or where it cannot be seen (an action too quick
to be caught running).
"""

from __future__ import annotations

import math
import threading
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any, Literal

import msgspec
import zenoh

from core import zenoh_helper as zh
from schemas import executor as ex
from schemas import perception as pc
from schemas.common import Error, Ping, Pong, full_key
from schemas.knowledge import MapEntity, SemanticMap

Status = Literal["pass", "fail", "skip"]

ACTION_KEYS: dict[str, str] = {
    "navigate_to": ex.NAVIGATE_TO_KEY,
    "pick_up": ex.PICK_UP_KEY,
    "put_down": ex.PUT_DOWN_KEY,
    "open": ex.OPEN_KEY,
    "open_box": ex.OPEN_BOX_KEY,
    "open_drawer": ex.OPEN_DRAWER_KEY,
    "close": ex.CLOSE_KEY,
    "charge": ex.CHARGE_KEY,
}
REQUIRED_ACTIONS = ("navigate_to", "pick_up", "put_down")
OPENING_ACTIONS = ("open", "open_box", "open_drawer")
UNKNOWN_ID = "no_such_id_conformance"
"""An id no world has: requests naming it must be refused with `unknown_name`."""
NOT_JSON = b"\xffnot json"


@dataclass
class Check:
    """One check's outcome: `detail` says what was seen, in a sentence or two."""

    name: str
    status: Status
    detail: str
    required: bool = True


class CheckFailed(Exception):  # noqa: N818 (an outcome, not a bug)
    """Raised inside a check: the executor broke the contract (`detail` says how)."""


class CheckSkipped(Exception):  # noqa: N818
    """Raised inside a check: what it checks is optional and absent, or could not be seen."""


def expect(ok: object, detail: str) -> None:
    """Go on when `ok`, else fail the check with `detail`."""
    if not ok:
        raise CheckFailed(detail)


@dataclass
class Reply:
    """What one query got: `ok` (a reply), `err` (an error reply) or `none` (nothing)."""

    kind: Literal["ok", "err", "none"]
    payload: bytes = b""

    def error(self) -> Error | None:
        try:
            return msgspec.json.decode(self.payload, type=Error) if self.kind == "err" else None
        except msgspec.MsgspecError:
            return None


@dataclass
class Probe:
    """A session on the executor's network and what the checks learn on the way."""

    session: zenoh.Session
    prefix: str
    timeout_s: float = 10.0
    """How long a quick query may take."""
    action_timeout_s: float = 120.0
    """How long an action may take."""
    served: dict[str, bool] = field(default_factory=dict)
    """Action name -> whether its key answers."""
    semantic_map: SemanticMap | None = None

    def key(self, suffix: str) -> str:
        return full_key(self.prefix, suffix)

    def raw(self, suffix: str, payload: bytes, timeout_s: float | None = None) -> Reply:
        replies = self.session.get(
            self.key(suffix),
            payload=payload,
            encoding=zenoh.Encoding.APPLICATION_JSON,
            timeout=timeout_s or self.timeout_s,
        )
        for reply in replies:
            if reply.ok is not None:
                return Reply("ok", reply.ok.payload.to_bytes())
            if reply.err is not None:
                return Reply("err", reply.err.payload.to_bytes())
        return Reply("none")

    def call(
        self, suffix: str, request: Any, reply_type: type[Any], timeout_s: float | None = None
    ) -> Any:
        """The typed reply; fails the check on an error reply, silence or a bad shape."""
        reply = self.raw(suffix, msgspec.json.encode(request), timeout_s)
        expect(
            reply.kind != "none", f"{suffix}: no reply within {timeout_s or self.timeout_s:.0f} s"
        )
        if reply.kind == "err":
            error = reply.error()
            raise CheckFailed(
                f"{suffix}: error reply "
                + (f"{error.code}: {error.message}" if error else repr(reply.payload[:200]))
            )
        try:
            return msgspec.json.decode(reply.payload, type=reply_type)
        except msgspec.MsgspecError as exc:
            raise CheckFailed(f"{suffix}: the reply is no {reply_type.__name__}: {exc}") from exc

    def act(self, name: str, request: Any) -> ex.ActionResult:
        result: ex.ActionResult = self.call(
            ACTION_KEYS[name], request, ex.ActionResult, self.action_timeout_s
        )
        expect(result.action == name, f"{name}: the result names action {result.action!r}")
        expect(
            result.success or result.code in ex.FAILURE_CODES,
            f"{name}: failure code {result.code!r} is none of {', '.join(ex.FAILURE_CODES)}",
        )
        return result

    def snapshot(self) -> ex.WorldState:
        state: ex.WorldState = self.call(ex.SNAPSHOT_KEY, ex.SnapshotRequest(), ex.WorldState)
        return state

    def has(self, suffix: str) -> bool:
        """Whether a queryable answers `suffix` at all (a garbage payload must get an answer)."""
        return self.raw(suffix, NOT_JSON, 3.0).kind != "none"

    @contextmanager
    def states(self) -> Iterator[list[tuple[float, ex.WorldState]]]:
        """Collect (arrival monotonic time, state) of `executor/state` while inside."""
        got: list[tuple[float, ex.WorldState]] = []
        lock = threading.Lock()

        def on_sample(sample: zenoh.Sample) -> None:
            try:
                state = zh.decode_sample(sample, ex.WorldState)
            except msgspec.MsgspecError:
                state = None  # counted by the check that reads the stream
            with lock:
                got.append((time.monotonic(), state))  # type: ignore[arg-type]

        sub = self.session.declare_subscriber(self.key(ex.STATE_KEY), on_sample)
        try:
            yield got
        finally:
            sub.undeclare()


def run_check(
    name: str, body: Callable[[Probe], str], probe: Probe, required: bool = True
) -> Check:
    """Run one check; what it returns is its pass detail."""
    try:
        return Check(name, "pass", body(probe), required)
    except CheckFailed as exc:
        return Check(name, "fail", str(exc), required)
    except CheckSkipped as exc:
        return Check(name, "skip", str(exc), required)
    except Exception as exc:  # a check that broke is a failure the report must show
        return Check(name, "fail", f"{type(exc).__name__}: {exc}", required)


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
    moved = math.hypot(after.base_x_m - before.base_x_m, after.base_y_m - before.base_y_m)
    expect(moved < 0.01, f"the robot moved {moved:.2f} m while answering bad requests")
    expect(after.gripper_holding == before.gripper_holding, "the gripper changed on bad requests")
    return f"{asked + 1} bad requests answered with Error replies; the robot did not move"


# ----------------------------------------------------------------------------- actions


def _places(p: Probe) -> list[MapEntity]:
    """Map entities a drive may go to and end at: not rooms, doors or parts of others."""
    smap = p.semantic_map
    expect(smap is not None, "no semantic map (its check failed)")
    assert smap is not None
    return [
        e
        for e in smap.entities
        if e.cls not in {"Room", "Door"} and e.part_of is None and e.on is None
    ]


def _distance(e: MapEntity, state: ex.WorldState) -> float:
    return math.hypot(e.position_m[0] - state.base_x_m, e.position_m[1] - state.base_y_m)


def _by_distance(p: Probe, state: ex.WorldState) -> list[MapEntity]:
    return sorted(_places(p), key=lambda e: _distance(e, state))


def _reports(got: list[tuple[float, ex.WorldState]], end: ex.WorldState) -> bool:
    """Whether a streamed state shows the base where `end` has it."""
    return any(
        s is not None and math.hypot(s.base_x_m - end.base_x_m, s.base_y_m - end.base_y_m) < 0.01
        for _, s in got
    )


def actions(p: Probe) -> str:
    start = p.snapshot()
    expect(not start.gripper_holding, "the robot starts holding something: reset it first")
    put = p.act("put_down", ex.PutDownRequest(target=_places(p)[0].id))
    expect(
        not put.success and put.code == "not_holding",
        f"put_down with an empty hand: {put.success} {put.code!r} (expected not_holding)",
    )
    far = (start.base_x_m + 50.0, start.base_y_m + 50.0, 0.5)
    pick = p.act("pick_up", ex.PickUpRequest(position_m=far))
    expect(not pick.success, f"pick_up 70 m away succeeded: {pick.reason}")
    expect(not p.snapshot().gripper_holding, "after a failed pick_up the gripper holds something")
    errors: list[str] = []
    places = _by_distance(p, start)
    away = [e for e in places if _distance(e, start) >= 0.5]  # a drive that must move the base
    for place in away + [e for e in places if e not in away]:
        with p.states() as got:
            result = p.act("navigate_to", ex.NavigateToRequest(target=place.id))
            if not result.success:
                errors.append(f"{place.id}: {result.code}")
                continue
            state = p.snapshot()
            moved = math.hypot(state.base_x_m - start.base_x_m, state.base_y_m - start.base_y_m)
            expect(
                moved > 0.01 or state.location == place.id,
                f"navigate_to {place.id} succeeded but the base did not move and is not there",
            )
            # the stream reports where the drive ended (published before the reply; the
            # subscriber's thread may take a moment to hand it over)
            deadline = time.monotonic() + 2.0
            while not _reports(got, state) and time.monotonic() < deadline:
                time.sleep(0.02)
        expect(
            _reports(got, state),
            f"no WorldState on executor/state shows the end of the drive to {place.id}",
        )
        return (
            f"put_down with nothing held: not_holding; pick_up out of reach: {pick.code}; "
            f"navigate_to {place.id}: {moved:.2f} m, its end state on the stream"
        )
    raise CheckFailed(f"navigate_to failed for every place of the map: {'; '.join(errors)}")


def busy(p: Probe) -> str:
    """A second action while one runs is refused `busy` at once, and never runs beside it."""
    tries: list[str] = []
    tried: set[str] = set()
    for _ in range(4):  # the farthest place not tried yet: the longest drive
        untried = [e for e in _by_distance(p, p.snapshot()) if e.id not in tried]
        if not untried:
            break
        target = untried[-1]
        tried.add(target.id)
        done: list[ex.ActionResult] = []
        request = ex.NavigateToRequest(target=target.id)
        drive = threading.Thread(
            target=lambda d=done, r=request: d.append(p.act("navigate_to", r)), daemon=True
        )
        drive.start()
        while drive.is_alive():
            time.sleep(0.002)
            state = p.snapshot()
            if not state.busy:
                continue
            expect(
                state.current_action == "navigate_to",
                f"snapshot while driving names {state.current_action!r}",
            )
            reply = p.raw(
                ex.PUT_DOWN_KEY, msgspec.json.encode(ex.PutDownRequest(target=target.id)), 5.0
            )
            if drive.is_alive() or reply.kind == "err":
                error = reply.error()
                expect(
                    error is not None and error.code == "busy",
                    f"put_down while navigate_to ran: {reply.kind} {reply.payload[:200]!r}",
                )
                drive.join(p.action_timeout_s)
                expect(done, "navigate_to never replied")
                message = error.message if error else ""
                return f"put_down during navigate_to to {target.id}: busy ({message})"
        drive.join(p.action_timeout_s)
        tries.append(f"{target.id} in {done[0].duration_s if done else 0:.3f} s")
    raise CheckSkipped(
        f"no drive could be caught running (snapshot never said busy): {', '.join(tries)}"
    )


def opening(p: Probe) -> str:
    """Something closed that the robot drives to opens, and the state stream says it is open;
    where `close` is served, it closes again and the state says so."""
    smap = p.semantic_map
    closed = [e for e in smap.entities if e.state == "closed"] if smap else []
    if not closed:
        raise CheckSkipped("nothing in the map is closed")
    if not p.served.get("open"):
        raise CheckSkipped("executor/action/open is not served (only the kind-specific keys)")
    tried: list[str] = []
    here = p.snapshot()
    for thing in sorted(closed, key=lambda e: _distance(e, here)):
        drive = p.act("navigate_to", ex.NavigateToRequest(target=thing.id))
        if not drive.success:
            tried.append(f"{thing.id}: navigate_to {drive.code}")
            continue
        result = p.act("open", ex.OpenRequest(place_id=thing.id))
        if not result.success:
            tried.append(f"{thing.id}: open {result.code} ({result.reason})")
            continue
        fraction = p.snapshot().articulations.get(thing.id)
        expect(
            fraction is not None and fraction > 0.5,
            f"open {thing.id} succeeded but the state gives its opening as {fraction}",
        )
        assert fraction is not None
        if not p.served.get("close"):
            return f"open {thing.id}: the state gives its opening as {fraction:.2f}"
        shut = p.act("close", ex.CloseRequest(place_id=thing.id))
        expect(shut.success, f"close {thing.id} after opening it: {shut.code} ({shut.reason})")
        after = p.snapshot().articulations.get(thing.id)
        expect(
            after is not None and after < 0.5,
            f"close {thing.id} succeeded but the state gives its opening as {after}",
        )
        return f"open {thing.id}: opening {fraction:.2f}; closed again: {after:.2f}"
    raise CheckFailed(f"nothing closed could be opened: {'; '.join(tried)}")


def charging(p: Probe) -> str:
    """Where the map has a charger and the state a battery: the robot drives to the charger and
    charges, and the state then gives the battery as full."""
    smap = p.semantic_map
    chargers = [e for e in smap.entities if e.charger] if smap else []
    here = p.snapshot()
    if not chargers or here.battery_pct is None:
        raise CheckSkipped("no charger in the map, or no battery in the state")
    expect(p.served.get("charge"), "the map has a charger but executor/action/charge is not served")
    expect(smap is not None and smap.battery is not None, "a battery in the state, none in the map")
    dock = min(chargers, key=lambda e: _distance(e, here))
    drive = p.act("navigate_to", ex.NavigateToRequest(target=dock.id))
    expect(drive.success, f"navigate_to the charger {dock.id}: {drive.code} ({drive.reason})")
    result = p.act("charge", ex.ChargeRequest(place_id=dock.id))
    expect(result.success, f"charge at {dock.id}: {result.code} ({result.reason})")
    level = p.snapshot().battery_pct
    expect(level is not None and level >= 99.0, f"charged at {dock.id}, the state says {level} %")
    return f"charged at {dock.id}: the state gives {level:.0f} %"


def inject_fault(p: Probe) -> str:
    reply = p.raw(
        ex.INJECT_FAULT_KEY,
        msgspec.json.encode(ex.InjectFaultRequest(action="navigate_to", reason="conformance")),
    )
    if reply.kind == "none":
        raise CheckSkipped("executor/inject_fault is not served (optional)")
    expect(
        reply.kind == "ok", f"inject_fault refused a well-formed request: {reply.payload[:200]!r}"
    )
    target = _by_distance(p, p.snapshot())[0]
    failed = p.act("navigate_to", ex.NavigateToRequest(target=target.id))
    expect(
        not failed.success and failed.code == "injected",
        f"the armed navigate_to gave {failed.success} {failed.code!r}",
    )
    again = p.act("navigate_to", ex.NavigateToRequest(target=target.id))
    expect(
        again.success,
        f"the fault was not one-shot: the next navigate_to failed ({again.code}: {again.reason})",
    )
    return "the next navigate_to failed once with code injected"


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
