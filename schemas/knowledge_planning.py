"""Knowledge-service channels the planner runs a task through: instantiate a task, check an
action's preconditions, rank the pre-actions that could meet them, resolve what an action acts on,
report its outcome, and check or pursue a goal.

Action instances are ABox individuals the knowledge base keeps in memory
(`PickingUpAnObject_001`); the classes and operators they name are those of
`schemas.knowledge`.
"""

from __future__ import annotations

from typing import Final

import msgspec

from schemas.knowledge import OperatorInfo

# --------------------------------------------------------------------------- tasks

TASK_KEY: Final = "knowledge/task"
"""Queryable: `TaskRequest` -> `TaskReply`."""


class TaskRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Instantiate a task (paper 5.2): a task class, or the generic one with object and place."""

    task: str = "PuttingSomethingSomewhere"
    object: str | None = None
    """Object class or instance for the task's `objectActedOn` (overrides the class's own)."""
    place: str | None = None
    """Place class or instance for the task's `toLocation` (overrides the class's own)."""


class ActionInstance(msgspec.Struct):
    """An action individual kept in memory, e.g. `PickingUpAnObject_001`."""

    id: str
    cls: str = msgspec.field(name="class")
    object_acted_on: str | None = None
    to_location: str | None = None
    from_location: str | None = None
    operator: str | None = None
    service_name: str | None = None


class TaskReply(msgspec.Struct):
    task: str
    """The task instance, e.g. `TakeAnAppleToPlate_001`."""
    task_class: str
    object_acted_on: str | None
    to_location: str | None
    actions: list[ActionInstance]
    """The sub-actions in execution order."""
    goals: list[str] = []
    """For a task class given as a goal (its `goalCondition` values in OWL): the conditions, and
    no task instance or actions; the planner pursues them as `planner/run` goals."""


# --------------------------------------------------------------------------- preconditions

PRECONDITIONS_KEY: Final = "knowledge/preconditions"
"""Queryable: `ConditionRequest` -> `PreconditionsReply`."""


class ConditionRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Check an action instance's preconditions, or ask for the pre-actions that could meet them."""

    action: str
    """Action instance id, e.g. `PickingUpAnObject_001`."""
    detect: bool = True
    """Run perception's synchronous detect before checking (when perception is up)."""


class ConditionStatus(msgspec.Struct):
    condition: str
    """Condition individual, e.g. `ObjectWithinReach`."""
    predicate: str
    """Its predicate: perceived, withinReach, gripperEmpty, holding, closed, open, at."""
    role: str
    """The action role it is about: objectActedOn, toLocation, ..."""
    subject: str | None
    """The individual the role resolved to (None when nothing matches yet)."""
    holds: bool
    reason: str = ""


class PreconditionsReply(msgspec.Struct):
    action: str
    holds: bool
    conditions: list[ConditionStatus]
    detect: str = "not_requested"
    """As `InstancesReply.detect`: `unavailable: <service>: <why>` names who was away."""
    detect_s: float = 0.0
    """Wall time the synchronous detect took (perception), seconds."""
    achieved: bool = False
    """Every effect of the action holds already: as a pre-action it has nothing left to do."""


# --------------------------------------------------------------------------- alternatives

ALTERNATIVES_KEY: Final = "knowledge/alternatives"
"""Queryable: `ConditionRequest` -> `AlternativesReply`."""


class AlternativeScore(msgspec.Struct):
    """What ranked one pre-action sequence: the condition it makes hold (conditions in ontology
    order), then, for a search, the expected cost over the habit's likelihood (lower first)."""

    addresses: str
    """The unmet condition's predicate it makes hold: perceived, withinReach, open, ..."""
    role: str
    """The action role that condition is about: objectActedOn, toLocation, ..."""
    steps: int
    """How many actions the sequence has."""
    habit_likelihood: float | None = None
    """For a search: likelihood of the storage habit that puts the object in the container the
    sequence opens; None when no habit ranks it."""
    distance_m: float | None = None
    """Distance from the robot's base to the entity the sequence ends acting on."""
    cost_s: float | None = None
    """What the sequence is expected to take: the drive there at the robot's driving speed and
    each action's expected duration (the ontology's `expectedDurationS`). A search ranks its
    steps by this over the habit's likelihood."""


class AlternativesReply(msgspec.Struct):
    action: str
    unmet: list[ConditionStatus]
    sequences: list[list[ActionInstance]]
    """Pre-action sequences that could make the preconditions hold, best ranked first."""
    scores: list[AlternativeScore] = []
    """One per sequence, in the same order: why it ranks where it does."""
    explanation: str = ""
    """Why there are none, when there are none."""


# --------------------------------------------------------------------------- resolve

RESOLVE_KEY: Final = "knowledge/resolve"
"""Queryable: `ResolveRequest` -> `ResolveReply`."""


class Binding(msgspec.Struct):
    """What an action role names and the individual it resolves to now."""

    value: str
    """The role's value: a class (`Apple`) or an individual (`plate_1`)."""
    entity: str | None
    """The individual it stands for now (`apple_1`), None when nothing matches yet."""
    position_m: tuple[float, float, float] | None = None
    size_m: tuple[float, float, float] | None = None
    source: str | None = None
    """`map` or `perception`."""
    held: bool = False
    """The robot holds it: it moves with the hand, not where perception last saw it rest."""
    cls: str | None = msgspec.field(default=None, name="class")
    """The entity's most specific class (`Banana`), None when nothing matches yet."""
    spot_xy_m: tuple[float, float] | None = None
    """A place a put-down sets its object on, when other things already stand there (a
    plate): the free spot beside them (world x, y), which the put-down request carries."""
    view_xy_m: tuple[float, float] | None = None
    """A surface a look goes to, when earlier looks covered only part of it: the centre of the
    part not covered yet (world x, y), which the drive's request carries."""


class ResolveRequest(msgspec.Struct, forbid_unknown_fields=True):
    """What an action instance acts on right now, and the operator that performs it."""

    action: str


class ResolveReply(msgspec.Struct):
    action: str
    cls: str = msgspec.field(name="class")
    roles: dict[str, Binding] = {}
    """objectActedOn, toLocation, fromLocation: whichever the action has."""
    operator: OperatorInfo | None = None


# --------------------------------------------------------------------------- outcome

OUTCOME_KEY: Final = "knowledge/outcome"
"""Queryable: `OutcomeRequest` -> `OutcomeReply`."""


class OutcomeRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Report an executed action so its effects enter the ABox."""

    action: str
    success: bool
    reason: str = ""
    code: str = ""
    """The executor's failure code; `not_reachable` teaches the knowledge base that the action's
    subject is out of reach from where the robot stands."""
    roles: dict[str, str] = {}
    """Role -> entity id the action was performed on (`objectActedOn`, `toLocation`), as
    `knowledge/resolve` named them before it ran. A role left out is resolved again when the
    outcome arrives, which can name another instance: the object a closing hand hides from the
    camera is no longer a visible instance of its class by then."""
    stamp_s: float = 0.0
    """When the action ended on the executor's clock (`ActionResult.stamp_s`; 0: unknown). A
    robot state stamped before it arrives late (another channel, a stalled link) and does not
    undo the outcome: an old "gripper empty" does not release what the pick just grasped."""


class OutcomeReply(msgspec.Struct):
    action: str
    asserted: list[str]
    """Effects asserted (condition names); empty on failure."""
    failure_kind: str = ""
    """For a failure, what its code says by the ontology's failure kinds: `ChanceFailure` (try
    again), `ExplainedFailure` (why it cannot work: plan again, never the same try), or
    `UnexplainedFailure`; empty on success."""
    to_confirm: list[str] = []
    """For a success, the action's effects that only a reading afterwards shows
    (`ap:confirmedBySensing`: a look's `PlaceObserved`, where the sensor can miss): the planner
    checks them and repeats the action while they do not hold, as a chance failure."""


# --------------------------------------------------------------------------- goals

GOAL_KEY: Final = "knowledge/goal"
"""Queryable: `GoalRequest` -> `GoalReply`: whether each condition of a goal holds, and (with
`achieve`) the task that makes one of them hold."""

GOAL_RELATIONS: Final = ("on", "in", "open", "closed")
"""The relations a goal condition may state; `in` means the same as `on`."""


class GoalError(ValueError):
    """A goal condition's text does not parse."""


class GoalCondition(msgspec.Struct, forbid_unknown_fields=True):
    """One condition of a goal over the knowledge base's vocabulary.

    `apple_1 on plate_1`, `Apple on Plate`, `every Waste in dumpster`, `fridge closed`,
    `box_1 open`: `subject` is a class or an individual; `place` is given for `on`/`in`; `every`
    means every instance of the class that exists (those known and those a search of every place
    where such things lie or are kept finds).
    """

    relation: str
    subject: str
    place: str | None = None
    every: bool = False

    def text(self) -> str:
        """The condition as it is written on the command line."""
        every = "every " if self.every else ""
        if self.place is None:
            return f"{every}{self.subject} {self.relation}"
        return f"{every}{self.subject} {self.relation} {self.place}"


def parse_goal(text: str) -> GoalCondition:
    """`[every] SUBJECT on|in PLACE` or `[every] SUBJECT open|closed`; raises `GoalError`."""
    words = text.split()
    every = bool(words) and words[0] == "every"
    rest = words[1:] if every else words
    usage = "write `[every] THING on PLACE` (or `in`), or `[every] THING closed` (or `open`)"
    if len(rest) == 3 and rest[1] in ("on", "in"):
        return GoalCondition(rest[1], rest[0], rest[2], every)
    if len(rest) == 2 and rest[1] in ("open", "closed"):
        return GoalCondition(rest[1], rest[0], None, every)
    raise GoalError(f"goal condition {text!r} does not parse: {usage}")


class GoalRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Check a goal's conditions; with `achieve`, also make the task for that condition."""

    conditions: list[GoalCondition]
    achieve: int | None = None
    """Index into `conditions`: instantiate the task that makes that one hold."""


class GoalStatus(msgspec.Struct):
    """What the knowledge base believes of one goal condition now."""

    condition: str
    """The condition as text (`every Apple on plate_1`)."""
    holds: bool
    reason: str = ""
    """Why it does not hold."""
    pending: list[str] = []
    """The instances the condition is about that do not satisfy it yet."""
    searched: bool = True
    """For `every`: nowhere is left to look for more instances of the class."""
    left_to_search: list[str] = []
    """For `every`: the places still to look at (or open) for more instances, best first."""


class GoalReply(msgspec.Struct):
    conditions: list[GoalStatus]
    holds: bool
    """Every condition holds."""
    task: TaskReply | None = None
    """With `achieve`: the task whose actions make that condition hold."""
