"""What the planner needs of the knowledge base and the robot, and where a run's time goes.

`DynamicPlanner` talks to both through these interfaces, so Algorithm 1 is tested without a
network; `TimedKnowledge` wraps a `Knowledge` and counts the wall time spent waiting on each.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

from schemas import knowledge_planning as kp
from schemas.executor import ActionResult

Request = TypeVar("Request")
Reply = TypeVar("Reply")


class Knowledge(Protocol):
    """The knowledge-base queries the planner needs."""

    def task(self, request: kp.TaskRequest) -> kp.TaskReply: ...
    def preconditions(self, action: str) -> kp.PreconditionsReply: ...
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

    def _timed(self, query: Callable[[Request], Reply], request: Request) -> Reply:
        t0 = time.perf_counter()
        try:
            return query(request)
        finally:
            self.timing.knowledge_s += time.perf_counter() - t0

    def task(self, request: kp.TaskRequest) -> kp.TaskReply:
        return self._timed(self.inner.task, request)

    def preconditions(self, action: str) -> kp.PreconditionsReply:
        reply = self._timed(self.inner.preconditions, action)
        self.timing.perception_s += reply.detect_s
        return reply

    def alternatives(self, action: str) -> kp.AlternativesReply:
        return self._timed(self.inner.alternatives, action)

    def resolve(self, action: str) -> kp.ResolveReply:
        return self._timed(self.inner.resolve, action)

    def outcome(self, request: kp.OutcomeRequest) -> kp.OutcomeReply:
        return self._timed(self.inner.outcome, request)

    def goal(self, request: kp.GoalRequest) -> kp.GoalReply:
        return self._timed(self.inner.goal, request)

    def perform(self, robot: Robot, service_name: str, request: dict[str, Any]) -> ActionResult:
        t0 = time.perf_counter()
        try:
            return robot.perform(service_name, request)
        finally:
            self.timing.executor_s += time.perf_counter() - t0
