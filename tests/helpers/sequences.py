"""The paper's action sequences of scenes 1-4 (DESIGN.md), as the end-to-end tests compare them,
and how an executed action is named for that comparison."""

from __future__ import annotations

import re
from typing import Final

from schemas.planner import RunReply

Step = tuple[str, str, str]
"""An executed action as compared: class, what it was about (`subject_of`), its outcome."""

_PICK_UP: Final = ("PickingUpAnObject", "apple", "succeeded")
_TO_THE_PLATE: Final = (
    ("NavigatingTo", "plate_1", "succeeded"),
    ("PuttingDownAnObject", "plate_1", "succeeded"),
)
_OPEN_THE_BOX: Final = (
    ("NavigatingTo", "box_1", "succeeded"),
    ("OpeningABox", "box_1", "succeeded"),
)
_OPEN_THE_DRAWER: Final = (
    ("NavigatingTo", "drawer_1", "succeeded"),
    ("OpeningADrawer", "drawer_1", "succeeded"),
)

EXPECTED: dict[int, list[Step]] = {
    1: [_PICK_UP, *_TO_THE_PLATE],
    2: [("PickingUpAnObject", "apple", "failed"), _PICK_UP, *_TO_THE_PLATE],
    3: [*_OPEN_THE_BOX, _PICK_UP, *_TO_THE_PLATE],
    4: [*_OPEN_THE_BOX, *_OPEN_THE_DRAWER, _PICK_UP, *_TO_THE_PLATE],
}
"""Scene 1: the apple is on the table; 2: the first grasp slips; 3: the apple is in the box;
4: in the drawer, so the box is looked into first."""


def subject_of(cls: str, obj: str | None, target: str | None) -> str:
    """What an action was about: map ids as they are; a perceived object by its kind (`apple`),
    since the knowledge base numbers what it perceives (`apple_2` when a stray red blob was seen
    first and became `apple_1`)."""
    if cls in {"NavigatingTo", "PuttingDownAnObject"} or obj is None:
        return target or ""
    if obj in {"box_1", "drawer_1"}:
        return obj
    return re.sub(r"_\d+$", "", obj or "")


def executed_steps(reply: RunReply) -> list[Step]:
    """The actions of a planner's run as `EXPECTED` states them."""
    return [
        (a.cls, subject_of(a.cls, a.object, a.target), "succeeded" if a.success else "failed")
        for a in reply.actions
    ]
