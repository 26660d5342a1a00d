"""When a precondition check looks again (services/planner/interfaces.py, READING_REUSE_S): a
check of another action right after one with no action between uses that reading; an action,
the same action checked again, a check that found something it sees unmet (out of reach), a
settling look, a look that failed and an old reading each make the next check ask for a new
frame."""

from __future__ import annotations

from typing import Any

import pytest

from schemas import knowledge_planning as kp
from schemas.executor import ActionResult
from services.planner import interfaces
from services.planner.interfaces import TimedKnowledge


class _Checks:
    """Records whether each check asked for a look; its looks succeed unless told otherwise."""

    def __init__(self) -> None:
        self.looks: list[bool] = []
        self.detect = "ok"
        self.conditions: list[kp.ConditionStatus] = []

    def preconditions(self, action: str, look: bool = True) -> kp.PreconditionsReply:
        self.looks.append(look)
        detect = self.detect if look else "not_requested"
        return kp.PreconditionsReply(action, True, list(self.conditions), detect=detect)


class _Robot:
    def perform(self, service_name: str, request: dict[str, Any]) -> ActionResult:
        return ActionResult(action=service_name, success=True)


def _timed() -> tuple[TimedKnowledge, _Checks]:
    checks = _Checks()
    return TimedKnowledge(checks), checks  # type: ignore[arg-type]


def test_a_check_right_after_a_look_uses_its_reading_until_the_robot_acts() -> None:
    knowledge, checks = _timed()
    knowledge.new_run()
    knowledge.preconditions("PickingUpAnObject_001")
    knowledge.preconditions("NavigatingTo_001")  # chosen at once: the robot has not moved
    knowledge.perform(_Robot(), "executor/action/navigate_to", {})
    knowledge.preconditions("PickingUpAnObject_001")  # after the drive: a new frame
    assert checks.looks == [True, False, True]
    assert knowledge.looks_reused == 1


def test_an_action_checked_again_on_the_same_reading_looks_again() -> None:
    """An apple seen in one frame: the drive to it has nothing to do (skipped), and the pick's
    second check must see a new frame, or it would get the answer of the first for ever."""
    knowledge, checks = _timed()
    knowledge.new_run()
    knowledge.preconditions("PickingUpAnObject_001")
    knowledge.preconditions("NavigatingTo_007")
    knowledge.preconditions("PickingUpAnObject_001")
    knowledge.preconditions("NavigatingTo_007")  # on the pick's new reading: not checked yet
    assert checks.looks == [True, False, True, False]


def test_settling_looks_and_failed_looks_always_ask_for_a_new_frame() -> None:
    knowledge, checks = _timed()
    knowledge.new_run()
    knowledge.preconditions("PickingUpAnObject_001")
    knowledge.preconditions("PickingUpAnObject_001", new_frame=True)
    knowledge.preconditions("PickingUpAnObject_001", new_frame=True)
    checks.detect = "unavailable: perception: no reply"
    knowledge.preconditions("PickingUpAnObject_001", new_frame=True)
    knowledge.preconditions("PickingUpAnObject_001")  # the last look failed: look again
    assert checks.looks == [True, True, True, True, True]
    assert knowledge.looks_reused == 0


def test_a_new_run_and_an_old_reading_look_again(monkeypatch: pytest.MonkeyPatch) -> None:
    knowledge, checks = _timed()
    knowledge.new_run()
    knowledge.preconditions("PickingUpAnObject_001")
    knowledge.new_run()  # the world may have been reset since
    knowledge.preconditions("PickingUpAnObject_001")
    monkeypatch.setattr(interfaces, "READING_REUSE_S", -1.0)  # every reading is too old
    knowledge.preconditions("PickingUpAnObject_001")
    assert checks.looks == [True, True, True]


def test_a_reading_that_found_something_just_out_of_reach_is_not_reused() -> None:
    """The pick's check found the apple it sees out of reach: the drive's check looks again (a
    new frame may put the apple within reach, and the drive is skipped); a check that found
    nothing located yet is reused."""
    knowledge, checks = _timed()
    knowledge.new_run()
    checks.conditions = [
        kp.ConditionStatus("ObjectWithinReach", "withinReach", "objectActedOn", "apple_1", False)
    ]
    knowledge.preconditions("PickingUpAnObject_001")
    knowledge.preconditions("NavigatingTo_003")
    checks.conditions = [
        kp.ConditionStatus("ObjectPerceived", "perceived", "objectActedOn", None, False)
    ]
    knowledge.preconditions("PickingUpAnObject_001")
    knowledge.preconditions("NavigatingTo_004")
    assert checks.looks == [True, True, True, False]
