"""What the planner needs of the knowledge base and the robot, and where a run's time goes.

`DynamicPlanner` talks to both through these interfaces, so Algorithm 1 is tested without a
network; `TimedKnowledge` wraps a `Knowledge`, counts the wall time spent waiting on each, and
decides when a precondition check looks again (READING_REUSE_S).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

from schemas import knowledge_planning as kp
from schemas.executor import ActionResult

Request = TypeVar("Request")
Reply = TypeVar("Reply")

SETTLED_M = 0.015
"""A perceived object whose believed position moves less than this between two looks is settled."""
SETTLE_MIN_LOOKS = 3
SETTLE_MAX_LOOKS = 5
"""Extra looks before an action on an object perception placed (`resolve_settled`)."""
READING_REUSE_S = 0.25
"""A precondition check asks for no new frame when no action ran since the last check that
looked, that look is at most this old (wall seconds; between actions the world runs at the wall
clock's pace) and no check of the same action used it yet: the robot stands where it took that
reading, and a frame of the same view a few milliseconds later shows the same. The same action
checked again on the same reading would get the same answer, so it looks (an apple seen in one
frame is confirmed only by another). A reading whose check found a condition unmet about
something it located (an apple just out of reach) is not reused either: another frame refines
that estimate, and may show the drive is not needed. A check that settles an object's position
(`new_frame=True`) always looks."""


class Knowledge(Protocol):
    """The knowledge-base queries the planner needs."""

    def task(self, request: kp.TaskRequest) -> kp.TaskReply: ...
    def preconditions(self, action: str, look: bool = True) -> kp.PreconditionsReply: ...
    def alternatives(self, action: str) -> kp.AlternativesReply: ...
    def resolve(self, action: str) -> kp.ResolveReply: ...
    def outcome(self, request: kp.OutcomeRequest) -> kp.OutcomeReply: ...
    def goal(self, request: kp.GoalRequest) -> kp.GoalReply: ...


class Robot(Protocol):
    """Performs one primitive action on the executor key an operator names."""

    def perform(self, service_name: str, request: dict[str, Any]) -> ActionResult: ...


@dataclass
class Timing:
    """Where a run's wall time went."""

    knowledge_s: float = 0.0
    executor_s: float = 0.0
    perception_s: float = 0.0


class TimedKnowledge:
    """Counts the wall time spent in knowledge queries (the detects they trigger included, and
    also counted apart) and in executed actions."""

    def __init__(self, inner: Knowledge) -> None:
        self.inner = inner
        self.timing = Timing()
        self.looks_reused = 0
        self._looked_s: float | None = None
        """When the last check that looked asked for its frame; None after an action."""
        self._checked: set[str] = set()
        """The actions checked on that reading."""
        self._reusable = False
        """That reading's check found unmet only conditions about nothing located yet (a
        search's), which another frame from the same spot would not change."""

    def new_run(self) -> None:
        """Count afresh, and let the run's first check look."""
        self.timing = Timing()
        self.looks_reused = 0
        self._looked_s = None

    def _timed(self, query: Callable[[Request], Reply], request: Request) -> Reply:
        t0 = time.perf_counter()
        try:
            return query(request)
        finally:
            self.timing.knowledge_s += time.perf_counter() - t0

    def task(self, request: kp.TaskRequest) -> kp.TaskReply:
        return self._timed(self.inner.task, request)

    def preconditions(self, action: str, new_frame: bool = False) -> kp.PreconditionsReply:
        """The check; with a new frame unless the last look still stands (READING_REUSE_S)."""
        t0 = time.monotonic()
        look = (
            new_frame
            or self._looked_s is None
            or t0 - self._looked_s > READING_REUSE_S
            or action in self._checked
            or not self._reusable
        )
        reply = self._timed(lambda a: self.inner.preconditions(a, look=look), action)
        self.timing.perception_s += reply.detect_s
        if look:
            self._looked_s = t0 if reply.detect == "ok" else None
            self._checked = {action}
            self._reusable = all(c.holds or c.subject is None for c in reply.conditions)
        else:
            self.looks_reused += 1
            self._checked.add(action)
        return reply

    def alternatives(self, action: str) -> kp.AlternativesReply:
        return self._timed(self.inner.alternatives, action)

    def resolve(self, action: str) -> kp.ResolveReply:
        return self._timed(self.inner.resolve, action)

    def outcome(self, request: kp.OutcomeRequest) -> kp.OutcomeReply:
        return self._timed(self.inner.outcome, request)

    def resolve_settled(self, action_id: str) -> kp.ResolveReply:
        """What the action acts on, once perception has settled where it is. For an object
        perception placed, look again (a precondition check triggers a fresh detect) at least
        SETTLE_MIN_LOOKS times and until two resolves agree within SETTLED_M, at most
        SETTLE_MAX_LOOKS: the knowledge base keeps a resting object at the median of its last
        five detections, maybe of frames from while the arm still moved in front of it (a drawer
        just opened). An object the robot holds is not settled: it moves with the hand."""
        resolved = self.resolve(action_id)
        for look in range(SETTLE_MAX_LOOKS):
            b = resolved.roles.get("objectActedOn")
            if b is None or b.held or b.source != "perception" or not b.entity or not b.position_m:
                break
            self.preconditions(action_id, new_frame=True)
            again = self.resolve(action_id)
            b2 = again.roles.get("objectActedOn")
            if b2 is None or b2.entity != b.entity or b2.position_m is None:
                return again
            moved = math.dist(b.position_m, b2.position_m)
            resolved = again
            if look + 1 >= SETTLE_MIN_LOOKS and moved <= SETTLED_M:
                break
        return resolved

    def goal(self, request: kp.GoalRequest) -> kp.GoalReply:
        return self._timed(self.inner.goal, request)

    def perform(self, robot: Robot, service_name: str, request: dict[str, Any]) -> ActionResult:
        self._looked_s = None  # the robot moves: what it saw before is a reading of the past
        t0 = time.perf_counter()
        try:
            return robot.perform(service_name, request)
        finally:
            self.timing.executor_s += time.perf_counter() - t0
