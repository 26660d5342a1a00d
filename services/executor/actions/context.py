"""What an action gets of the executor, and what it gives back.

An action module never sees the `Executor`: it is handed an `ActionContext` (the world and the
robot it moves, the arm's workspace, what the robot knows it holds, the scene's faults still
armed) and returns an `Outcome` (what it achieved, its details, and what the robot knows it
holds afterwards). The Executor builds the context before each action and keeps the outcome's
belief for the next one.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from services.executor.actions.common import ActionFailed, HeldBelief
from services.executor.robot import MotionTimeoutError, Robot
from services.executor.workspace import Workspace
from simulator.scene import FaultSpec
from simulator.world import World


@dataclass
class SceneFault:
    """A fault the scene file arms (`[[faults]]`): the next `remaining` calls of `action` on
    `object` (on any object when None) go wrong the way `kind` says."""

    action: str
    kind: str
    object: str | None
    remaining: int


class SceneFaults:
    """The scene's faults not yet spent."""

    def __init__(self, specs: list[FaultSpec]) -> None:
        self._faults = [SceneFault(f.action, f.kind, f.object, f.count) for f in specs]

    def take(self, action: str, obj: str) -> SceneFault | None:
        """Spend one strike of the first fault armed for `action` on `obj`, if any."""
        for f in self._faults:
            if f.action == action and f.remaining > 0 and f.object in (None, obj):
                f.remaining -= 1
                return f
        return None


@dataclass(frozen=True)
class Outcome:
    """What an action changed: what the robot knows it holds afterwards, and either what it
    achieved (`message`, `details`) or the `failure` it ends with once that change is made."""

    held: HeldBelief | None
    message: str = ""
    details: dict[str, Any] = field(default_factory=dict)
    failure: ActionFailed | MotionTimeoutError | None = None


@dataclass(frozen=True)
class ActionContext:
    """What an action may use: the world it acts in and the robot that acts, nothing of the
    executor's bookkeeping."""

    world: World
    robot: Robot
    workspace: Workspace
    """The robot's primary arm and its workspace table (the one model of reach)."""
    held: HeldBelief | None
    """What the robot knows of the object in its hand (from the pick-up that took it)."""
    scene_faults: SceneFaults
    looked_from: dict[str, list[tuple[float, float, float]]] = field(default_factory=dict)
    """The base poses each surface was looked at from since the reset: a look stands elsewhere
    when it can (viewing.rank_for_view), a frame from there is what perception had."""

    def unchanged(self, message: str, details: dict[str, Any]) -> Outcome:
        """The outcome of an action that leaves what is held as it was."""
        return Outcome(self.held, message, details)


def after_letting_go(rest: Callable[[], Outcome]) -> Outcome:
    """Run what follows a hand opening on what it held: from then on the robot knows of nothing
    in its hand, also when `rest` fails."""
    try:
        return rest()
    except (ActionFailed, MotionTimeoutError) as exc:
        return Outcome(None, failure=exc)
