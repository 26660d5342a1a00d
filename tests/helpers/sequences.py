"""The paper's action sequences of scenes 1-4 (DESIGN.md), as the end-to-end tests compare them,
and how an executed action is named for that comparison."""

from __future__ import annotations

import re

EXPECTED: dict[int, list[tuple[str, str, str]]] = {
    1: [
        ("PickingUpAnObject", "apple", "succeeded"),
        ("NavigatingTo", "plate_1", "succeeded"),
        ("PuttingDownAnObject", "plate_1", "succeeded"),
    ],
    2: [
        ("PickingUpAnObject", "apple", "failed"),
        ("PickingUpAnObject", "apple", "succeeded"),
        ("NavigatingTo", "plate_1", "succeeded"),
        ("PuttingDownAnObject", "plate_1", "succeeded"),
    ],
    3: [
        ("NavigatingTo", "box_1", "succeeded"),
        ("OpeningABox", "box_1", "succeeded"),
        ("PickingUpAnObject", "apple", "succeeded"),
        ("NavigatingTo", "plate_1", "succeeded"),
        ("PuttingDownAnObject", "plate_1", "succeeded"),
    ],
    4: [
        ("NavigatingTo", "box_1", "succeeded"),
        ("OpeningABox", "box_1", "succeeded"),
        ("NavigatingTo", "drawer_1", "succeeded"),
        ("OpeningADrawer", "drawer_1", "succeeded"),
        ("PickingUpAnObject", "apple", "succeeded"),
        ("NavigatingTo", "plate_1", "succeeded"),
        ("PuttingDownAnObject", "plate_1", "succeeded"),
    ],
}


def subject_of(cls: str, obj: str | None, target: str | None) -> str:
    """What an action was about: map ids as they are; a perceived object by its kind (`apple`),
    since the knowledge base numbers what it perceives (`apple_2` when a stray red blob was seen
    first and became `apple_1`)."""
    if cls in {"NavigatingTo", "PuttingDownAnObject"}:
        return target or ""
    if obj in {"box_1", "drawer_1"}:
        return obj
    return re.sub(r"_\d+$", "", obj or "")
