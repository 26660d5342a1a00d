"""When events trigger (`schemas/events.py`), for either world: the backend says which action
is about to start and what the clock reads, the schedule answers which events are due, and keeps
the record the evaluation key lists. How an event changes the world is the backend's."""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable

from schemas.events import Event
from schemas.executor import AppliedEvent

Apply = Callable[[Event], tuple[bool, str]]
"""Make an event happen in the world: (whether it did, what it did or why not)."""


class EventSchedule:
    """The events of one world since its reset: what is due, what was applied."""

    def __init__(self, events: list[Event]) -> None:
        self.events = list(events)
        self.applied: list[AppliedEvent] = []
        self._calls: Counter[str] = Counter()
        self._done: set[int] = set()

    def reset(self) -> None:
        self.applied.clear()
        self._calls.clear()
        self._done.clear()

    def before_action(self, action: str, now_s: float, apply: Apply) -> None:
        """`action` is about to start: apply the timed events that are due, then those that
        precede this call of it (in file order)."""
        self._calls[action] += 1
        self.at_time(now_s, apply)
        n = self._calls[action]
        for i, e in enumerate(self.events):
            if i not in self._done and e.before == action and e.nth == n:
                self._apply(i, e, now_s, apply)

    def at_time(self, now_s: float, apply: Apply) -> None:
        """Apply the timed events whose time has come (in file order)."""
        for i, e in enumerate(self.events):
            if i not in self._done and e.at_s is not None and now_s + 1e-9 >= e.at_s:
                self._apply(i, e, now_s, apply)

    def next_time_s(self) -> float | None:
        """When the next timed event is due (None: none left)."""
        times = [
            e.at_s for i, e in enumerate(self.events) if i not in self._done and e.at_s is not None
        ]
        return min(times) if times else None

    def _apply(self, i: int, e: Event, now_s: float, apply: Apply) -> None:
        self._done.add(i)
        ok, note = apply(e)
        self.applied.append(AppliedEvent(i, e.describe(), now_s, ok, note))
