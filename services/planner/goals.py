"""Pursuing a goal: the knowledge base says which conditions hold and makes the task for one that
does not; the planner runs that task with Algorithm 1 (`DynamicPlanner._achieve`) and asks again.

The order is the planner's only decision, and it knows no scene: conditions about where things
are come first (in the order given), then containers to open, then containers to close, so that
closing comes after the last object went in. Every condition is checked again after every task,
so one that an earlier task undid is pursued again. A condition is given up when pursuing it
changed nothing the knowledge base believes about it (the same status before and after), or when
no action the robot knows brings it about.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

from schemas import knowledge_planning as kp
from schemas.planner import ExecutedAction, GoalOutcome

RELATION_ORDER = {"on": 0, "in": 0, "open": 1, "closed": 2}
"""Which unmet conditions are pursued first (lower first; ties in the order given)."""
ROUNDS_PER_CONDITION = 8
"""At most this many tasks per condition of the goal: each round makes one task."""


class GoalKnowledge(Protocol):
    def goal(self, request: kp.GoalRequest) -> kp.GoalReply: ...


class GoalRefusedError(Exception):
    """A goal condition does not parse, or the knowledge base refused it (unknown names)."""


@dataclass
class GoalRun:
    """What pursuing a goal needs of the planner's run: achieve one task action (Algorithm 1),
    the actions executed so far, the reason of the last failure, and plan events."""

    achieve: Callable[[kp.ActionInstance], bool]
    executed: Callable[[], list[ExecutedAction]]
    failure: Callable[[], str]
    emit: Callable[[str, str, dict[str, Any]], None]
    tasks: list[str] = field(default_factory=list)
    """The task instances made for the goal's conditions, in the order they ran."""


def parse_goals(texts: list[str]) -> list[kp.GoalCondition]:
    """The conditions of `texts`; raises `GoalRefusedError` for one that does not parse."""
    try:
        return [kp.parse_goal(text) for text in texts]
    except kp.GoalError as exc:
        raise GoalRefusedError(str(exc)) from exc


def _status_details(reply: kp.GoalReply) -> dict[str, Any]:
    return {
        "conditions": [
            {"condition": c.condition, "holds": c.holds, "reason": c.reason, "pending": c.pending}
            for c in reply.conditions
        ]
    }


def _same(a: kp.GoalStatus, b: kp.GoalStatus) -> bool:
    return (a.holds, a.pending, a.left_to_search) == (b.holds, b.pending, b.left_to_search)


def pursue_goals(
    knowledge: GoalKnowledge, run: GoalRun, conditions: list[kp.GoalCondition]
) -> tuple[list[GoalOutcome], str]:
    """Make every condition hold, as far as the robot can; returns each condition's outcome and
    the reason for those that do not hold (empty when all do)."""
    status = knowledge.goal(kp.GoalRequest(conditions))
    run.emit(
        "goal_checked", "; ".join(c.condition for c in status.conditions), _status_details(status)
    )
    achieved_by: list[list[str]] = [[] for _ in conditions]
    given_up: dict[int, str] = {}
    for _round in range(ROUNDS_PER_CONDITION * len(conditions)):
        todo = [i for i, c in enumerate(status.conditions) if not c.holds and i not in given_up]
        if not todo:
            break
        index = min(todo, key=lambda i: (RELATION_ORDER[conditions[i].relation], i))
        before = status.conditions[index]
        made = knowledge.goal(kp.GoalRequest(conditions, achieve=index))
        if made.task is None:
            given_up[index] = f"no action the robot knows makes it hold ({before.reason})"
            continue
        task = made.task
        run.tasks.append(task.task)
        run.emit(
            "goal_pursued",
            before.condition,
            {
                "condition": before.condition,
                "task": task.task,
                "actions": [a.id for a in task.actions],
            },
        )
        done = len(run.executed())
        succeeded = all(run.achieve(action) for action in task.actions)
        achieved_by[index] += [a.action for a in run.executed()[done:]]
        status = knowledge.goal(kp.GoalRequest(conditions))
        run.emit("goal_checked", before.condition, _status_details(status))
        after = status.conditions[index]
        if not after.holds and _same(before, after):
            why = run.failure() if not succeeded else after.reason
            given_up[index] = f"{task.task} changed nothing about it: {why}"
    outcomes = [
        GoalOutcome(
            c.condition, c.holds, "" if c.holds else given_up.get(i, c.reason), achieved_by[i]
        )
        for i, c in enumerate(status.conditions)
    ]
    failure = "; ".join(f"`{o.condition}`: {o.reason}" for o in outcomes if not o.holds)
    return outcomes, failure
