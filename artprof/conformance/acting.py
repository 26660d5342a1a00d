"""The executor contract's checks that make the robot act, each a function of a `Probe` that
returns its pass detail: the primitive actions and their refusals, an action refused `busy` while
another runs, opening and closing, charging, and the optional fault injection.

A check fails when a success is one the world (the snapshot, the state stream) does not show, or
an action runs beside another; it is skipped where the map or the executor has nothing to try it
on (nothing closed, no charger, no injection) or where it cannot be seen (an action too quick to
be caught running).
"""

from __future__ import annotations

import math
import threading
import time

import msgspec

from artprof.conformance.probe import (
    CheckFailed,
    CheckSkipped,
    Probe,
    Reply,
    base_moved_m,
    expect,
)
from schemas import executor as ex
from schemas.knowledge import MapEntity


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
    return any(s is not None and base_moved_m(end, s) < 0.01 for _, s in got)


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
            moved = base_moved_m(start, state)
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


def ran_beside(put: Reply, drive: ex.ActionResult, after: ex.WorldState) -> bool:
    """Whether a put_down that was not refused `busy` ran while the drive did.

    The drive's reply may reach the probe a moment after the put_down's (the executor ends the
    drive, then replies), so a put_down answered before it is no breach by itself. It is one
    when the snapshot taken after its reply still shows the drive running, or when both results
    carry stamps and the put_down began before the drive ended.
    """
    if put.kind != "ok":
        return True  # an error other than busy, or no reply within 5 s
    if after.busy and after.current_action == "navigate_to":
        return True
    try:
        result = msgspec.json.decode(put.payload, type=ex.ActionResult)
    except msgspec.MsgspecError:
        return True
    if result.stamp_s and drive.stamp_s:
        return result.stamp_s - result.sim_time_s < drive.stamp_s - 1e-9
    return False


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
            after = p.snapshot()
            error = reply.error()
            if error is not None and error.code == "busy":
                drive.join(p.action_timeout_s)
                expect(done, "navigate_to never replied")
                return f"put_down during navigate_to to {target.id}: busy ({error.message})"
            drive.join(p.action_timeout_s)
            expect(done, "navigate_to never replied")
            expect(
                not ran_beside(reply, done[0], after),
                f"put_down while navigate_to ran: {reply.kind} {reply.payload[:200]!r}",
            )
            break  # the drive ended before the put_down began: try a longer one
        drive.join(p.action_timeout_s)
        tries.append(f"{target.id} in {done[0].duration_s if done else 0:.3f} s")
    raise CheckSkipped(
        "no drive could be caught running (the snapshot never said busy, or the drive ended "
        f"before the put_down began): {', '.join(tries)}"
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
