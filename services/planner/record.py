"""The record of one planner run: the task, the actions executed, why it failed, how often each
action was tried, and the plan events told as it goes."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from schemas import knowledge_planning as kp
from schemas.planner import ExecutedAction, PlanEvent
from services.planner.replies import checked, unmet_text


@dataclass
class RunRecord:
    """What one run did so far; `event` tells a plan event about it."""

    task: str
    started_s: float
    emit: Callable[[PlanEvent], None]
    executed: list[ExecutedAction] = field(default_factory=list)
    failure: str = ""
    attempts: dict[str, int] = field(default_factory=dict)

    def event(
        self,
        kind: str,
        action: kp.ActionInstance | None = None,
        message: str = "",
        details: dict[str, Any] | None = None,
    ) -> None:
        """Tell the plan event `kind` about `action` (none: about the run)."""
        self.emit(
            PlanEvent(
                kind=kind,
                task=self.task,
                action=action.id if action else "",
                cls=action.cls if action else "",
                message=message,
                details=details or {},
                wall_s=time.monotonic() - self.started_s,
            )
        )

    def unmet_event(
        self, action: kp.ActionInstance, pre: kp.PreconditionsReply, depth: int, **context: Any
    ) -> None:
        """`precondition_unmet`: what fails of `action`'s preconditions at `depth` (`context`,
        such as the alternative just tried, first in the details)."""
        self.event(
            "precondition_unmet",
            action,
            message=unmet_text(pre),
            details={**context, "depth": depth, "conditions": checked(pre)},
        )
