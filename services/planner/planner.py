"""Dynamic task planning (paper 5.3, Algorithm 1), with the knowledge base and robot behind
interfaces so the algorithm is tested without a network.

Nothing here knows a scene: the task's actions, whether they can run, the pre-action sequences
that could make them runnable, the operator and the executor key all come from the knowledge base;
what really happened comes from the executor.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

import msgspec

from schemas import knowledge_planning as kp
from schemas.executor import ActionResult
from schemas.planner import (
    DEFAULT_TASK,
    ExecutedAction,
    GoalOutcome,
    PlanEvent,
    RunReply,
    RunRequest,
)
from services.planner.goals import GoalRefusedError, GoalRun, parse_goals, pursue_goals
from services.planner.requests import build_request

CHANCE_FAILURE = "ChanceFailure"
"""A failure the world reports as chance (knowledge/outcome's `failure_kind`): tried again up to
the run's `max_chance_attempts`."""
EXPLAINED_FAILURE = "ExplainedFailure"
"""A failure that says why the action cannot work: its preconditions are planned for again,
never the same try repeated."""
SETTLED_M = 0.015
"""A perceived object whose believed position moves less than this between two looks is settled."""
SETTLE_MIN_LOOKS = 3
SETTLE_MAX_LOOKS = 5
"""Extra looks before an action on an object perception placed (`_resolve_settled`)."""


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


class PlanningError(Exception):
    """The knowledge base refused the task (unknown names, bad roles)."""


@dataclass
class Timing:
    """Where a run's wall time went."""

    knowledge_s: float = 0.0
    executor_s: float = 0.0
    perception_s: float = 0.0


@dataclass
class _Run:
    task: str
    started_s: float
    executed: list[ExecutedAction] = field(default_factory=list)
    failure: str = ""
    attempts: dict[str, int] = field(default_factory=dict)


def _names(seq: list[kp.ActionInstance]) -> str:
    return " -> ".join(f"{a.cls}({a.object_acted_on or a.to_location})" for a in seq)


def _unmet_set(pre: kp.PreconditionsReply) -> set[tuple[str, str | None]]:
    return {(c.condition, c.subject) for c in pre.conditions if not c.holds}


def _unmet_preds(pre: kp.PreconditionsReply) -> set[tuple[str, str]]:
    return {(c.predicate, c.role) for c in pre.conditions if not c.holds}


def _addressed(alts: kp.AlternativesReply, number: int) -> tuple[str, str] | None:
    """The unmet condition (predicate, role) alternative `number` was planned to make hold."""
    if number > len(alts.scores):
        return None
    score = alts.scores[number - 1]
    return (score.addresses, score.role)


def _unmet(pre: kp.PreconditionsReply) -> str:
    return "; ".join(c.reason or c.condition for c in pre.conditions if not c.holds)


def _checked(pre: kp.PreconditionsReply) -> list[dict[str, Any]]:
    """The preconditions as checked, for plan events (and so for the recording)."""
    return [
        {"condition": c.condition, "subject": c.subject, "holds": c.holds, "reason": c.reason}
        for c in pre.conditions
    ]


def _ranked(alts: kp.AlternativesReply) -> list[dict[str, Any]]:
    """The alternatives in the knowledge base's order, each with what ranked it."""
    scores: list[kp.AlternativeScore | None] = list(alts.scores)
    scores += [None] * (len(alts.sequences) - len(scores))
    return [
        {
            "rank": rank,
            "sequence": _names(sequence),
            "score": msgspec.to_builtins(score) if score is not None else {},
        }
        for rank, (sequence, score) in enumerate(zip(alts.sequences, scores, strict=False), 1)
    ]


class DynamicPlanner:
    """Runs a task: each action when its preconditions hold, otherwise the knowledge base's
    alternatives depth-first up to `max_depth`. A failed action is repeated while its
    preconditions hold, up to `max_attempts` (`max_chance_attempts` when the knowledge base
    says the failure was chance; never when it says why the action cannot work)."""

    def __init__(
        self,
        knowledge: Knowledge,
        robot: Robot,
        emit: Callable[[PlanEvent], None] = lambda _event: None,
    ) -> None:
        self.knowledge = _TimedKnowledge(knowledge)
        self.robot = robot
        self.emit = emit

    def run(self, request: RunRequest) -> RunReply:
        """Plan and execute one task to the end; a task that fails is a reply, not an exception.

        Raises `PlanningError` when the knowledge base refuses the task itself (unknown names).
        """
        started = time.monotonic()
        self.knowledge.timing = Timing()
        self._request = request
        if request.goals:
            if request.task is not None or request.object is not None or request.place is not None:
                raise PlanningError("a run takes either goals or a task (with object, place)")
            run = _Run("", started)
            outcomes = self._pursue(run, request.goals)
            success = all(o.holds for o in outcomes)
        else:
            task = self.knowledge.task(
                kp.TaskRequest(
                    task=DEFAULT_TASK if request.task is None else request.task,
                    object=request.object,
                    place=request.place,
                )
            )
            run = _Run(task.task, started)
            if task.goals:  # a task class given as the state it leaves the world in
                outcomes = self._pursue(run, task.goals)
                success = all(o.holds for o in outcomes)
            else:
                self._event(
                    "task_started",
                    run,
                    message=_names(task.actions),
                    details={
                        "task_class": task.task_class,
                        "actions": [a.id for a in task.actions],
                    },
                )
                outcomes = []
                success = all(self._achieve(run, action, 0) for action in task.actions)
        if success:
            self._event("task_done", run, message=f"{len(run.executed)} actions executed")
        else:
            self._event("task_failed", run, message=run.failure)
        timing = self.knowledge.timing
        wall_s = time.monotonic() - started
        return RunReply(
            task=run.task,
            success=success,
            reason="" if success else run.failure,
            actions=run.executed,
            knowledge_s=timing.knowledge_s,
            executor_s=timing.executor_s,
            perception_s=timing.perception_s,
            decision_s=max(0.0, wall_s - timing.executor_s),
            wall_s=wall_s,
            goals=outcomes,
        )

    def _pursue(self, run: _Run, texts: list[str]) -> list[GoalOutcome]:
        """A goal's conditions, each made to hold by the tasks the knowledge base makes for it."""
        try:
            conditions = parse_goals(texts)
        except GoalRefusedError as exc:
            raise PlanningError(str(exc)) from exc
        goal_run = GoalRun(
            achieve=lambda action: self._achieve(run, action, 0),
            executed=lambda: run.executed,
            failure=lambda: run.failure,
            emit=lambda kind, message, details: self._event(
                kind, run, message=message, details=details
            ),
        )
        self._event(
            "task_started", run, message="goal: " + "; ".join(texts), details={"goals": texts}
        )
        outcomes, failure = pursue_goals(self.knowledge, goal_run, conditions)
        run.task = ", ".join(goal_run.tasks)
        run.failure = failure
        return outcomes

    # ------------------------------------------------------------------ Algorithm 1

    def _achieve(self, run: _Run, action: kp.ActionInstance, depth: int) -> bool:
        """Execute `action`, first making its preconditions hold when they do not."""
        pre = self.knowledge.preconditions(action.id)
        if depth > 0 and pre.achieved:
            # a pre-action whose effects the world already shows (the alternatives were ranked
            # before an earlier one changed it): doing it again would change nothing
            self._event("action_skipped", run, action, message="its effects hold already")
            return True
        if pre.holds:
            return self._execute(run, action, depth, pre)
        self._unmet_event(run, action, pre, depth)
        if depth >= self._request.max_depth:
            run.failure = (
                f"{action.cls} {action.id} cannot execute ({_unmet(pre)}) and the pre-action "
                f"depth limit of {self._request.max_depth} is reached"
            )
            return False
        tried: list[str] = []
        # Algorithm 1 tries the alternatives it was given; when trying them changed which
        # preconditions fail (the world moved under the robot: a restarted simulator), the
        # knowledge base is asked again, at most max_attempts rounds.
        for _round in range(self._request.max_attempts):
            unmet_before = _unmet_set(pre)
            alts = self.knowledge.alternatives(action.id)
            if not alts.sequences:
                run.failure = (
                    f"{action.cls} {action.id} cannot execute: {alts.explanation or _unmet(pre)}"
                )
                return False
            self._event(
                "alternatives_ranked",
                run,
                action,
                message=f"{len(alts.sequences)} alternative(s)",
                details={"depth": depth, "alternatives": _ranked(alts)},
            )
            for number, sequence in enumerate(alts.sequences, start=1):
                addressed = _addressed(alts, number)
                if addressed is not None and addressed not in _unmet_preds(pre):
                    # an earlier alternative made the condition this one is for hold already
                    self._event(
                        "alternative_skipped",
                        run,
                        action,
                        message=_names(sequence),
                        details={"alternative": number, "depth": depth, "holds": addressed[0]},
                    )
                    continue
                self._event(
                    "alternative_chosen",
                    run,
                    action,
                    message=_names(sequence),
                    details={"alternative": number, "of": len(alts.sequences), "depth": depth},
                )
                tried.append(_names(sequence))
                if not all(self._achieve(run, step, depth + 1) for step in sequence):
                    continue
                pre = self.knowledge.preconditions(action.id)
                if pre.holds:
                    return self._execute(run, action, depth, pre)
                self._unmet_event(run, action, pre, depth, after_alternative=number)
            if _unmet_set(pre) == unmet_before:
                break
        run.failure = (
            f"{action.cls} {action.id} cannot execute ({_unmet(pre)}); tried "
            + "; ".join(f"[{t}]" for t in tried)
        )
        return False

    def _resolve_settled(self, action_id: str) -> kp.ResolveReply:
        """What the action acts on, once perception has settled where it is. For an object
        perception placed, look again (a precondition check triggers a fresh detect) at least
        SETTLE_MIN_LOOKS times and until two resolves agree within SETTLED_M, at most
        SETTLE_MAX_LOOKS: the knowledge base keeps a resting object at the median of its last
        five detections, and those may be frames the stream brought while the arm was still
        moving in front of it (a drawer just opened)."""
        resolved = self.knowledge.resolve(action_id)
        for look in range(SETTLE_MAX_LOOKS):
            b = resolved.roles.get("objectActedOn")
            if b is None or b.source != "perception" or b.position_m is None or b.entity is None:
                break
            self.knowledge.preconditions(action_id)
            again = self.knowledge.resolve(action_id)
            b2 = again.roles.get("objectActedOn")
            if b2 is None or b2.entity != b.entity or b2.position_m is None:
                return again
            moved = math.dist(b.position_m, b2.position_m)
            resolved = again
            if look + 1 >= SETTLE_MIN_LOOKS and moved <= SETTLED_M:
                break
        return resolved

    def _execute(
        self, run: _Run, action: kp.ActionInstance, depth: int, pre: kp.PreconditionsReply
    ) -> bool:
        """Perform the action; repeat it while it fails with its preconditions still holding."""
        while True:
            attempt = run.attempts.get(action.id, 0) + 1
            run.attempts[action.id] = attempt
            resolved = self._resolve_settled(action.id)
            if resolved.operator is None:
                run.failure = f"no manipulation operator performs {action.cls} {action.id}"
                return False
            obj = resolved.roles.get("objectActedOn")
            if obj is not None and obj.entity is None:
                # what it acts on vanished between the check and the act (seen in one frame
                # only): check again, as after a failure, within the budget for chance
                self._event("target_vanished", run, action, message=obj.value)
                if attempt >= self._request.max_chance_attempts:
                    run.failure = f"{action.cls} {action.id}: {obj.value} kept vanishing"
                    return False
                return self._achieve(run, action, depth)
            request = build_request(resolved)
            place = resolved.roles.get("toLocation")
            executed = ExecutedAction(
                action=action.id,
                cls=action.cls,
                object=obj.entity if obj else None,
                target=place.entity if place else None,
                operator=resolved.operator.operator,
            )
            self._event(
                "action_started",
                run,
                action,
                message=resolved.operator.service_name,
                details={"request": request, "attempt": attempt, "conditions": _checked(pre)},
            )
            result = self.knowledge.perform(self.robot, resolved.operator.service_name, request)
            # the outcome is about what was acted on, not what the roles resolve to afterwards
            acted_on = {role: b.entity for role, b in resolved.roles.items() if b.entity}
            outcome = kp.OutcomeRequest(
                action.id, result.success, result.reason, result.code, acted_on, result.stamp_s
            )
            reply = self.knowledge.outcome(outcome)
            kind = reply.failure_kind
            executed.success = result.success
            executed.reason = result.reason
            executed.duration_s = result.duration_s
            run.executed.append(executed)
            self._event(
                "action_result",
                run,
                action,
                message="succeeded" if result.success else f"failed: {result.reason}",
                details={
                    "success": result.success,
                    "code": result.code,
                    "duration_s": result.duration_s,
                    "attempt": attempt,
                },
            )
            if result.success:
                missing = self._unconfirmed(run, action, reply.to_confirm)
                if not missing:
                    return True
                # the action ran, but the reading that shows its effect missed: a sensor's chance
                kind = CHANCE_FAILURE
                result = ActionResult(
                    action=result.action,
                    success=False,
                    reason=f"{missing} did not hold after it (the readings missed)",
                )
            budget = self._request.max_attempts
            if kind == CHANCE_FAILURE:
                budget = max(budget, self._request.max_chance_attempts)
            if attempt >= budget:
                run.failure = (
                    f"{action.cls} {action.id} failed {attempt} times; last: {result.reason}"
                )
                return False
            pre = self.knowledge.preconditions(action.id)
            if not pre.holds:
                # the failure changed the world: plan for the preconditions again
                return self._achieve(run, action, depth)
            if kind == EXPLAINED_FAILURE:
                # it said why it cannot work, and nothing the knowledge base knows changed:
                # the same try would fail the same way
                run.failure = (
                    f"{action.cls} {action.id} failed ({result.code}: {result.reason}) and its "
                    "preconditions still hold: nothing else to try for it"
                )
                return False

    def _unconfirmed(self, run: _Run, action: kp.ActionInstance, effects: list[str]) -> str:
        """The effects of a succeeded action that a fresh reading does not show (empty when
        there are none to confirm, or all hold)."""
        if not effects or self.knowledge.preconditions(action.id).achieved:
            return ""
        self._event("effect_unconfirmed", run, action, message=", ".join(effects))
        return ", ".join(effects)

    def _unmet_event(
        self,
        run: _Run,
        action: kp.ActionInstance,
        pre: kp.PreconditionsReply,
        depth: int,
        **context: Any,
    ) -> None:
        """`precondition_unmet`: what fails of `action`'s preconditions at `depth` (`context`,
        such as the alternative just tried, first in the details)."""
        self._event(
            "precondition_unmet",
            run,
            action,
            message=_unmet(pre),
            details={**context, "depth": depth, "conditions": _checked(pre)},
        )

    def _event(
        self,
        kind: str,
        run: _Run,
        action: kp.ActionInstance | None = None,
        message: str = "",
        details: dict[str, Any] | None = None,
    ) -> None:
        self.emit(
            PlanEvent(
                kind=kind,
                task=run.task,
                action=action.id if action else "",
                cls=action.cls if action else "",
                message=message,
                details=details or {},
                wall_s=time.monotonic() - run.started_s,
            )
        )


class _TimedKnowledge:
    """Counts the wall time spent in knowledge queries (the detects they trigger included, and
    also counted apart) and in executed actions."""

    def __init__(self, inner: Knowledge) -> None:
        self.inner = inner
        self.timing = Timing()

    def _timed(self, fn: Callable[..., Any], *args: Any) -> Any:
        t0 = time.perf_counter()
        try:
            return fn(*args)
        finally:
            self.timing.knowledge_s += time.perf_counter() - t0

    def task(self, request: kp.TaskRequest) -> kp.TaskReply:
        return self._timed(self.inner.task, request)  # type: ignore[no-any-return]

    def preconditions(self, action: str) -> kp.PreconditionsReply:
        reply: kp.PreconditionsReply = self._timed(self.inner.preconditions, action)
        self.timing.perception_s += reply.detect_s
        return reply

    def alternatives(self, action: str) -> kp.AlternativesReply:
        return self._timed(self.inner.alternatives, action)  # type: ignore[no-any-return]

    def resolve(self, action: str) -> kp.ResolveReply:
        return self._timed(self.inner.resolve, action)  # type: ignore[no-any-return]

    def outcome(self, request: kp.OutcomeRequest) -> kp.OutcomeReply:
        return self._timed(self.inner.outcome, request)  # type: ignore[no-any-return]

    def goal(self, request: kp.GoalRequest) -> kp.GoalReply:
        return self._timed(self.inner.goal, request)  # type: ignore[no-any-return]

    def perform(self, robot: Robot, service_name: str, request: dict[str, Any]) -> ActionResult:
        t0 = time.perf_counter()
        try:
            return robot.perform(service_name, request)
        finally:
            self.timing.executor_s += time.perf_counter() - t0
