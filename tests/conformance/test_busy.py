"""The busy check tells a put-down that ran beside a drive from one whose reply merely came
first: the executor ends the drive, then replies, and a put-down let in between is no breach."""

from __future__ import annotations

import msgspec

from artprof.conformance.acting import ran_beside
from artprof.conformance.probe import Reply
from schemas import executor as ex

IDLE = ex.WorldState(stamp_s=10.0, base_x_m=0.0, base_y_m=0.0, base_yaw_rad=0.0)
DRIVING = msgspec.structs.replace(IDLE, busy=True, current_action="navigate_to")
DRIVE = ex.ActionResult("navigate_to", True, stamp_s=10.0, sim_time_s=4.0)


def put(stamp_s: float, sim_time_s: float = 0.0) -> Reply:
    result = ex.ActionResult("put_down", False, code="not_holding", stamp_s=stamp_s)
    result.sim_time_s = sim_time_s
    return Reply("ok", msgspec.json.encode(result))


def test_a_put_down_begun_after_the_drive_ended_is_no_breach() -> None:
    assert not ran_beside(put(10.0), DRIVE, IDLE)
    assert not ran_beside(put(10.5, 0.5), DRIVE, IDLE)


def test_a_put_down_begun_before_the_drive_endedran_beside_it() -> None:
    assert ran_beside(put(8.0), DRIVE, IDLE)
    assert ran_beside(put(10.2, 0.5), DRIVE, IDLE)


def test_a_put_down_answered_while_the_snapshot_still_shows_the_driveran_beside_it() -> None:
    assert ran_beside(put(0.0), ex.ActionResult("navigate_to", True), DRIVING)
    assert ran_beside(put(10.0), DRIVE, DRIVING)


def test_without_stamps_or_a_running_drive_it_cannot_tell_and_says_no_breach() -> None:
    assert not ran_beside(put(0.0), ex.ActionResult("navigate_to", True), IDLE)


def test_no_reply_or_another_error_is_a_breach() -> None:
    assert ran_beside(Reply("none"), DRIVE, IDLE)
    assert ran_beside(Reply("err", b'{"code": "internal", "message": "x"}'), DRIVE, IDLE)
