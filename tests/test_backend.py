"""What every executor backend shares (`services/backend.py`), without a simulator."""

from __future__ import annotations

import pytest

from core import errors
from core import zenoh_helper as zh
from schemas.executor import InjectFaultRequest, SnapshotRequest, WorldState
from services import backend
from services.executor.errors import BusyError, ExecutorError
from services.pyrobosim.errors import PyRoboSimError, WorldFileError
from services.pyrobosim.errors import UnknownNameError as PyRoboSimUnknownName
from simulator.errors import UnknownNameError as ExecutorUnknownName


def test_a_fault_fails_the_next_call_once_and_any_covers_every_action() -> None:
    faults = backend.ArmedFaults()
    assert faults.arm("pick_up", "slips") == {"pick_up": "slips"}
    assert faults.take("navigate_to") is None
    assert faults.take("pick_up") == "slips"
    assert faults.take("pick_up") is None
    faults.arm("any", "power cut")
    assert faults.take("open") == "power cut"
    assert faults.take("open") is None


@pytest.mark.parametrize("unknown", [ExecutorUnknownName, PyRoboSimUnknownName])
def test_a_bad_action_name_raises_the_backends_own_error(
    unknown: type[errors.UnknownNameError],
) -> None:
    faults = backend.ArmedFaults(unknown)
    with pytest.raises(unknown, match=r"known: .*navigate_to"):
        faults.arm("fly")
    with pytest.raises(zh.RequestError) as info:
        backend.inject_fault_reply(faults.arm, InjectFaultRequest(action="fly"))
    assert info.value.error.code == "unknown_name"
    assert "pick_up" in info.value.error.hint


def test_one_action_at_a_time() -> None:
    guard = backend.BusyGuard()
    assert guard.claim("pick_up") == ""
    assert guard.claim("navigate_to") == "pick_up"  # refused: pick_up runs
    assert guard.current == "pick_up"
    guard.release()
    assert guard.claim("navigate_to") == ""
    error = backend.busy_error("open", "navigate_to")
    assert error.code == "busy" and "navigate_to is running" in error.message


def test_an_action_queryable_admits_one_action_and_refuses_the_next_busy() -> None:
    guard = backend.BusyGuard()
    pick, drive = guard.admit("pick_up"), guard.admit("navigate_to")
    assert pick(None) is None and guard.current == "pick_up"
    refused = drive(None)
    assert refused == backend.busy_error("navigate_to", "pick_up")
    assert guard.current == "pick_up"  # the refusal leaves the running action's claim
    guard.release()
    assert drive(None) is None and guard.current == "navigate_to"


def test_the_library_and_the_queryables_share_one_guard() -> None:
    guard = backend.BusyGuard()
    with guard.hold("open"):  # the executor used on its own claims and releases
        assert guard.current == "open"
        with (
            pytest.raises(BusyError, match="cannot start reset: open is running"),
            guard.hold("reset", BusyError),
        ):
            pass
    assert guard.current == ""
    # the service's queryable admitted pick_up: the executor's run of it goes ahead, anything
    # else is refused, and the claim stays for the service to release after its reply
    assert guard.admit("pick_up")(None) is None
    with (
        guard.hold("pick_up"),
        pytest.raises(errors.BusyError, match="pick_up is running"),
        guard.hold("navigate_to"),
    ):
        pass
    assert guard.current == "pick_up"


@pytest.mark.parametrize(
    ("exc", "code", "hint"),
    [
        (ExecutorUnknownName("box", "box_9", ["box_1"]), "unknown_name", "known: box_1"),
        (PyRoboSimUnknownName("location", "attic", ["kitchen"]), "unknown_name", "known: kitchen"),
        (errors.UnknownNameError("action", "fly", ["open"]), "unknown_name", "known: open"),
        (BusyError("cannot start open: pick_up is running"), "busy", ""),
        (ExecutorError("navigate_to needs exactly one of target or position_m"), "bad_request", ""),
        (PyRoboSimError("put_down takes exactly one"), "bad_request", ""),
        (WorldFileError("no such world"), "bad_request", ""),
    ],
)
def test_one_table_maps_both_backends_errors_to_their_codes(
    exc: Exception, code: str, hint: str
) -> None:
    error = backend.error_reply(exc)
    assert error is not None
    assert (error.code, error.message, error.hint, error.details) == (code, str(exc), hint, {})


def test_what_the_table_does_not_name_is_left_to_the_helper() -> None:
    assert backend.error_reply(KeyError("oops")) is None  # an `internal` reply, by `zh.Served`
    assert backend.error_reply(zh.RequestError("bad_request", "x")) is None  # its own reply


def test_the_snapshot_says_which_action_runs() -> None:
    guard = backend.BusyGuard()
    cache = backend.WorldCache(guard)
    cache.update(state=WorldState(stamp_s=1.0, base_x_m=0.5, base_y_m=0.0, base_yaw_rad=0.0))
    assert cache.snapshot(SnapshotRequest()).busy is False
    guard.claim("put_down")
    snap = cache.snapshot(SnapshotRequest())
    assert (snap.busy, snap.current_action, snap.base_x_m) == (True, "put_down", 0.5)
    assert cache.get("semantic_map") is None  # nothing cached is nothing served


def test_an_action_is_timed_and_a_failure_inside_it_is_its_result() -> None:
    faults = backend.ArmedFaults()
    clock = [0.0]

    def drive() -> tuple[str, dict[str, object]]:
        clock[0] += 2.5
        return "arrived", {"path_m": 1.0}

    def blocked() -> tuple[str, dict[str, object]]:
        raise backend.ActionFailed("no_path", "a door is shut", {"door": "hall_1"}, tried=2)

    ok = backend.run_action("navigate_to", drive, faults, lambda: clock[0])
    assert (ok.success, ok.reason, ok.code, ok.sim_time_s) == (True, "arrived", "", 2.5)
    failed = backend.run_action(
        "navigate_to", blocked, faults, lambda: clock[0], lambda d: d.setdefault("at", "room")
    )
    assert (failed.success, failed.code, failed.reason) == (False, "no_path", "a door is shut")
    assert failed.details == {"door": "hall_1", "tried": 2, "at": "room"}
    faults.arm("navigate_to", "wheel slip")
    injected = backend.run_action("navigate_to", drive, faults, lambda: clock[0])
    assert (injected.code, injected.reason) == ("injected", "injected fault: wheel slip")
    assert clock[0] == 2.5  # the armed fault struck before anything moved
