"""Dynamic task planning (paper 5.3, Algorithm 1), with the knowledge base and robot behind
interfaces (`services.planner.interfaces`) so the algorithm is tested without a network.

Nothing here knows a scene: the task's actions, whether they can run, the pre-action sequences
that could make them runnable, the operator and the executor key all come from the knowledge base;
what really happened comes from the executor.
"""

from __future__ import annotations

import time
from collections.abc import Callable

from schemas import knowledge as kn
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
from services.planner.interfaces import Knowledge, Robot, TimedKnowledge
from services.planner.record import RunRecord
from services.planner.replies import (
    addressed,
    checked,
    keep_order,
    ranked,
    sequence_text,
    unmet_conditions,
    unmet_predicates,
    unmet_text,
)
from services.planner.requests import build_request

CHANCE_FAILURE = "ChanceFailure"
"""A failure the world reports as chance (knowledge/outcome's `failure_kind`): tried again up to
the run's `max_chance_attempts`."""
EXPLAINED_FAILURE = "ExplainedFailure"
"""A failure that says why the action cannot work: its preconditions are planned for again,
never the same try repeated."""


class PlanningError(Exception):
    """The knowledge base refused the task (unknown names, bad roles)."""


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
        self.knowledge = TimedKnowledge(knowledge)
        self.robot = robot
        self.emit = emit
        self._purposes: list[tuple[str, tuple[str, str] | None]] = []
        """(action, the unmet condition) of each alternative running, innermost last."""

    def run(self, request: RunRequest) -> RunReply:
        """Plan and execute one task to the end; a task that fails is a reply, not an exception.

        Raises `PlanningError` when the knowledge base refuses the task itself (unknown names).
        """
        started = time.monotonic()
        self.knowledge.new_run()
        self._request = request
        if request.goals:
            if request.task is not None or request.object is not None or request.place is not None:
                raise PlanningError("a run takes either goals or a task (with object, place)")
            run = RunRecord("", started, self.emit)
            outcomes = self._pursue(run, request.goals)
            success = all(o.holds for o in outcomes)
        else:
            run, outcomes, success = self._run_task(request, started)
        if success:
            run.event("task_done", message=f"{len(run.executed)} actions executed")
        else:
            run.event("task_failed", message=run.failure)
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
            sim_s=sum(a.sim_time_s for a in run.executed),
            goals=outcomes,
        )

    def _run_task(
        self, request: RunRequest, started: float
    ) -> tuple[RunRecord, list[GoalOutcome], bool]:
        """The task the knowledge base instantiates for `request`, its actions achieved in
        order, or its goal conditions pursued when the task class is given as a goal."""
        task = self.knowledge.task(
            kp.TaskRequest(
                task=DEFAULT_TASK if request.task is None else request.task,
                object=request.object,
                place=request.place,
            )
        )
        run = RunRecord(task.task, started, self.emit)
        if task.goals:  # a task class given as the state it leaves the world in
            outcomes = self._pursue(run, task.goals)
            return run, outcomes, all(o.holds for o in outcomes)
        run.event(
            "task_started",
            message=sequence_text(task.actions),
            details={"task_class": task.task_class, "actions": [a.id for a in task.actions]},
        )
        return run, [], all(self._achieve(run, action, 0) for action in task.actions)

    def _pursue(self, run: RunRecord, texts: list[str]) -> list[GoalOutcome]:
        """A goal's conditions, each made to hold by the tasks the knowledge base makes for it."""
        try:
            conditions = parse_goals(texts)
        except GoalRefusedError as exc:
            raise PlanningError(str(exc)) from exc
        goal_run = GoalRun(
            achieve=lambda action: self._achieve(run, action, 0),
            executed=lambda: run.executed,
            failure=lambda: run.failure,
            emit=lambda kind, message, details: run.event(kind, message=message, details=details),
        )
        run.event("task_started", message="goal: " + "; ".join(texts), details={"goals": texts})
        outcomes, failure = pursue_goals(self.knowledge, goal_run, conditions)
        run.task = ", ".join(goal_run.tasks)
        run.failure = failure
        return outcomes

    # ------------------------------------------------------------------ Algorithm 1

    def _achieve(self, run: RunRecord, action: kp.ActionInstance, depth: int) -> bool:
        """Execute `action`, first making its preconditions hold when they do not."""
        pre = self.knowledge.preconditions(action.id)
        if depth > 0 and pre.achieved:
            # a pre-action whose effects the world already shows (the alternatives were ranked
            # before an earlier one changed it): doing it again would change nothing
            run.event("action_skipped", action, message="its effects hold already")
            return True
        if pre.holds:
            return self._execute(run, action, depth, pre)
        run.unmet_event(action, pre, depth)
        if depth >= self._request.max_depth:
            run.failure = (
                f"{action.cls} {action.id} cannot execute ({unmet_text(pre)}) and the pre-action "
                f"depth limit of {self._request.max_depth} is reached"
            )
            return False
        tried: list[str] = []
        # Algorithm 1 tries the alternatives it was given; the knowledge base is asked again
        # after each that ran (it changed what the robot knows): what it proposes anew comes
        # first, else the order chosen stays (`keep_order`). An alternative that failed is not
        # tried again while the unmet conditions are what they were when it failed.
        tried_when: dict[str, set[tuple[str, str | None]]] = {}
        order: list[str] | None = None
        budget: int | None = None
        rounds = 0
        while True:
            alts = keep_order(self.knowledge.alternatives(action.id), order)
            order = [sequence_text(seq) for seq in alts.sequences]
            if not alts.sequences and not alts.unmet:  # they came to hold meanwhile (a frame)
                pre = self.knowledge.preconditions(action.id)
                if pre.holds:
                    return self._execute(run, action, depth, pre)
            if not alts.sequences:
                run.failure = (
                    f"{action.cls} {action.id} cannot execute: "
                    f"{alts.explanation or unmet_text(pre)}"
                    + ("; tried " + "; ".join(f"[{t}]" for t in tried) if tried else "")
                )
                return False
            if budget is None:  # each first-ranked one twice (a search may start over once)
                budget = 2 * len(alts.sequences) + self._request.max_attempts
            run.event(
                "alternatives_ranked",
                action,
                message=f"{len(alts.sequences)} alternative(s)",
                details={"depth": depth, "alternatives": ranked(alts)},
            )
            outcome = self._try_alternatives(run, action, depth, pre, alts, tried, tried_when)
            if isinstance(outcome, bool):
                return outcome
            if outcome is None:
                break
            pre = outcome
            rounds += 1
            if rounds >= budget:
                break
        run.failure = (
            f"{action.cls} {action.id} cannot execute ({unmet_text(pre)}); tried "
            + "; ".join(f"[{t}]" for t in tried)
        )
        return False

    def _try_alternatives(
        self,
        run: RunRecord,
        action: kp.ActionInstance,
        depth: int,
        pre: kp.PreconditionsReply,
        alts: kp.AlternativesReply,
        tried: list[str],
        tried_when: dict[str, set[tuple[str, str | None]]],
    ) -> bool | kp.PreconditionsReply | None:
        """Try the ranked alternatives until one runs: the action's result once it could run
        after one; the preconditions as they are after an alternative that ran but left them
        unmet (to rank again); None when none could run."""
        for number, sequence in enumerate(alts.sequences, start=1):
            made_hold = addressed(alts, number)
            text = sequence_text(sequence)
            stale = tried_when.get(text) == unmet_conditions(pre)
            if stale or (made_hold is not None and made_hold not in unmet_predicates(pre)):
                # tried already with nothing changed since, or an earlier alternative made the
                # condition this one is for hold already
                holds = made_hold[0] if made_hold and not stale else None
                details = {"alternative": number, "depth": depth, "holds": holds, "tried": stale}
                run.event("alternative_skipped", action, message=text, details=details)
                continue
            run.event(
                "alternative_chosen",
                action,
                message=text,
                details={"alternative": number, "of": len(alts.sequences), "depth": depth},
            )
            tried.append(text)
            self._purposes.append((action.id, made_hold))
            try:
                done = all(self._achieve(run, step, depth + 1) for step in sequence)
            finally:
                self._purposes.pop()
            if not done:
                tried_when[text] = unmet_conditions(pre)
                continue
            pre = self.knowledge.preconditions(action.id)
            if pre.holds:
                return self._execute(run, action, depth, pre)
            run.unmet_event(action, pre, depth, after_alternative=number)
            return pre
        return None

    def _execute(
        self, run: RunRecord, action: kp.ActionInstance, depth: int, pre: kp.PreconditionsReply
    ) -> bool:
        """Perform the action; repeat it while it fails with its preconditions still holding."""
        while True:
            attempt = run.attempts.get(action.id, 0) + 1
            run.attempts[action.id] = attempt
            resolved = self.knowledge.resolve_settled(action.id)
            if resolved.operator is None:
                run.failure = f"no manipulation operator performs {action.cls} {action.id}"
                return False
            obj = resolved.roles.get("objectActedOn")
            if obj is not None and obj.entity is None:
                return self._target_vanished(run, action, depth, obj.value, attempt)
            result, reply = self._perform(run, action, resolved, resolved.operator, pre, attempt)
            kind = reply.failure_kind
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
            if attempt >= self._tries(kind):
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

    def _tries(self, failure_kind: str) -> int:
        """How often an action that failed so may be tried in all."""
        if failure_kind == CHANCE_FAILURE:
            return max(self._request.max_attempts, self._request.max_chance_attempts)
        return self._request.max_attempts

    def _target_vanished(
        self, run: RunRecord, action: kp.ActionInstance, depth: int, target: str, attempt: int
    ) -> bool:
        """What the action acts on vanished between the check and the act (seen in one frame
        only): check again, as after a failure, within the budget for chance."""
        run.event("target_vanished", action, message=target)
        if attempt >= self._request.max_chance_attempts:
            run.failure = f"{action.cls} {action.id}: {target} kept vanishing"
            return False
        return self._achieve(run, action, depth)

    def _perform(
        self,
        run: RunRecord,
        action: kp.ActionInstance,
        resolved: kp.ResolveReply,
        operator: kn.OperatorInfo,
        pre: kp.PreconditionsReply,
        attempt: int,
    ) -> tuple[ActionResult, kp.OutcomeReply]:
        """One try of the action on what `resolved` names: the executor's result and what the
        knowledge base made of it, recorded in the run and told in plan events."""
        request = build_request(resolved)
        obj = resolved.roles.get("objectActedOn")
        place = resolved.roles.get("toLocation")
        executed = ExecutedAction(
            action=action.id,
            cls=action.cls,
            object=obj.entity if obj else None,
            target=place.entity if place else None,
            operator=operator.operator,
        )
        run.event(
            "action_started",
            action,
            message=operator.service_name,
            details={"request": request, "attempt": attempt, "conditions": checked(pre)},
        )
        result = self.knowledge.perform(self.robot, operator.service_name, request)
        # the outcome is about what was acted on, not what the roles resolve to afterwards
        acted_on = {role: b.entity for role, b in resolved.roles.items() if b.entity}
        outcome = kp.OutcomeRequest(
            action.id, result.success, result.reason, result.code, acted_on, result.stamp_s
        )
        reply = self.knowledge.outcome(outcome)
        executed.success = result.success
        executed.reason = result.reason
        executed.duration_s = result.duration_s
        executed.sim_time_s = result.sim_time_s
        run.executed.append(executed)
        run.event(
            "action_result",
            action,
            message="succeeded" if result.success else f"failed: {result.reason}",
            details={
                "success": result.success,
                "code": result.code,
                "duration_s": result.duration_s,
                "attempt": attempt,
            },
        )
        return result, reply

    def _unconfirmed(self, run: RunRecord, action: kp.ActionInstance, effects: list[str]) -> str:
        """The effects of a succeeded action that a fresh reading does not show (empty when
        there are none to confirm, or all hold, or the condition the pre-action was chosen for
        holds now: a look at a table that did not cover all of it, but found the apple)."""
        if not effects or self.knowledge.preconditions(action.id).achieved:
            return ""
        parent, made_hold = self._purposes[-1] if self._purposes else ("", None)
        # with a new frame: a thing the look saw in one frame is confirmed by a second
        moot = made_hold is not None and made_hold not in unmet_predicates(
            self.knowledge.preconditions(parent, new_frame=True)
        )
        run.event("effect_unconfirmed", action, message=", ".join(effects), details={"moot": moot})
        return "" if moot else ", ".join(effects)
