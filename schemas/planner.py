"""Planner channels: run a task, and follow the run's plan events."""

from __future__ import annotations

from typing import Any, Final

import msgspec

RUN_KEY: Final = "planner/run"
"""Queryable: `RunRequest` -> `RunReply` once the task is done or has failed."""
EVENTS_KEY: Final = "planner/events"
"""Publication: a `PlanEvent` as each step of a run happens."""
PING_KEY: Final = "planner/ping"


DEFAULT_TASK: Final = "TakeAnAppleToPlate"


class RunRequest(msgspec.Struct, forbid_unknown_fields=True):
    """A task the ontology knows (or the generic one with an object and a place), or a goal: a
    list of conditions (`apple_1 on plate_1`, `every Apple in box_1`, `box_1 closed`) that the
    knowledge base works the tasks out for. `task` and `goals` are exclusive."""

    task: str | None = None
    """Task class; `TakeAnAppleToPlate` when neither it nor `goals` is given."""
    goals: list[str] = []
    """Goal conditions: `[every] THING on|in PLACE`, `[every] THING open|closed`."""
    object: str | None = None
    """Object class or instance (for `PuttingSomethingSomewhere`: take OBJECT ...)."""
    place: str | None = None
    """Place class or instance (... to PLACE)."""
    max_depth: int = 2
    """MAXLEN of Algorithm 1: how deep pre-action sequences may nest."""
    max_attempts: int = 3
    """How often an action that failed is tried while its preconditions still hold."""
    max_chance_attempts: int = 7
    """How often an action whose failures the world reports as chance (a simulated failure, a
    slip: the ontology's ChanceFailure) is tried: 7 leaves an action that succeeds half the time a
    99 % chance (1 - 0.5**7)."""


class ExecutedAction(msgspec.Struct):
    """One primitive action the robot performed (or tried to)."""

    action: str
    """Action instance, e.g. `PickingUpAnObject_001`."""
    cls: str = msgspec.field(name="class")
    object: str | None = None
    """The individual it acted on (`apple_1`, `box_1`)."""
    target: str | None = None
    """Where it went or put something (`plate_1`)."""
    operator: str | None = None
    success: bool = False
    reason: str = ""
    duration_s: float = 0.0
    sim_time_s: float = 0.0
    """Simulated (or robot) time the action took, from its `ActionResult`."""


class GoalOutcome(msgspec.Struct):
    """One goal condition at the end of a run, as the knowledge base believes it."""

    condition: str
    holds: bool
    reason: str = ""
    """Why it does not hold."""
    actions: list[str] = []
    """The action instances executed to make it hold (in every round it was pursued)."""


class RunReply(msgspec.Struct):
    task: str
    """The task instance that ran, e.g. `TakeAnAppleToPlate_001` (empty when refused)."""
    success: bool
    reason: str = ""
    """Why it failed: which action and why."""
    actions: list[ExecutedAction] = []
    knowledge_s: float = 0.0
    """Wall time spent waiting on the knowledge base: planning, queries, and the synchronous
    detects its precondition checks triggered (`perception_s` is that part of it)."""
    executor_s: float = 0.0
    """Wall time spent waiting on executed actions (simulation)."""
    perception_s: float = 0.0
    """Wall time of the synchronous detects the precondition checks triggered (inside
    `knowledge_s`)."""
    decision_s: float = 0.0
    """Wall time of the run not spent executing actions: the planner's own work, every wait on
    the knowledge base (detects included) and the messages between them (`wall_s -
    executor_s`); divided by the actions executed, the decision time per action."""
    wall_s: float = 0.0
    sim_s: float = 0.0
    """Simulated time the executed actions took, summed (`ExecutedAction.sim_time_s`): beside
    `wall_s`, how much faster than real time the run went."""
    goals: list[GoalOutcome] = []
    """For a goal: each condition, whether it holds at the end, and what achieved it."""


class PlanEvent(msgspec.Struct):
    """What happened in a run: kind, the action it is about, and details."""

    kind: str
    """task_started, precondition_unmet (details: `conditions` as checked), alternatives_ranked
    (details: `alternatives`, each with `rank`, `sequence` and its `score`), alternative_chosen,
    alternative_skipped (an earlier alternative made the condition it is for hold),
    action_started (details: the executor `request`, the `conditions` that held), action_result,
    action_skipped (a pre-action whose effects hold already), effect_unconfirmed (a succeeded
    action whose sensed effect a fresh reading does not show: tried again), target_vanished (what
    the action acts on vanished between its check and its start: checked again), waiting,
    goal_checked (details:
    each condition's status), goal_pursued (details: the condition and the task made for it),
    task_done, task_failed."""
    task: str = ""
    action: str = ""
    cls: str = msgspec.field(name="class", default="")
    message: str = ""
    details: dict[str, Any] = {}
    wall_s: float = 0.0
    """Seconds since the run started."""
