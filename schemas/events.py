"""Events: what someone else does to the world while the robot works (issue 27).

An events file (`artprof up --events FILE.toml`, `artprof run --events FILE.toml`) holds
`[[events]]` tables; a MuJoCo scene file may hold the same tables. Each event has one trigger
and one effect:

- trigger: `before = "ACTION"` (an executor action name, `ACTION_NAMES`) with `nth = N` (the
  Nth call of that action since the reset; default 1), or `at_s = T` (simulated seconds since
  the reset);
- effect: `move = "ID"` with `onto = "ID"` (MuJoCo: optional `x_m`, `y_m` on it, else a free
  spot; PyRoboSim: a spawn), `remove = "ID"`, `close = "ID"` or `open = "ID"`.

The executor applies an event the instant it triggers, before the action it precedes starts; no
service is told. Only the evaluation key, `executor/eval/ground_truth`, lists those applied
(`GroundTruth.events`, `schemas.executor.AppliedEvent`).
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Final

import msgspec

from schemas.executor import ACTION_NAMES

EFFECTS: Final = ("move", "remove", "close", "open")


class EventError(ValueError):
    """An events file that cannot be used: its path or index, and what is wrong."""


class Event(msgspec.Struct, forbid_unknown_fields=True, omit_defaults=True):
    """One thing someone does to the world: one trigger, one effect."""

    before: str | None = None
    """Trigger: just before a call of this executor action (`navigate_to`, `pick_up`, ...)."""
    nth: int = 1
    """With `before`: the Nth call of that action since the reset (1: the first)."""
    at_s: float | None = None
    """Trigger: once the simulated clock reaches this many seconds since the reset."""
    move: str | None = None
    """Effect: the object (or, on MuJoCo, a dish such as a plate) to move, by id."""
    onto: str | None = None
    """With `move`: the support or container it is moved onto or into (PyRoboSim: a spawn)."""
    x_m: float | None = None
    """With `move` on MuJoCo: where on `onto` (world x); with `y_m`; else a free spot."""
    y_m: float | None = None
    remove: str | None = None
    """Effect: the object taken away."""
    close: str | None = None
    """Effect: the box, drawer, storage place or door closed."""
    open: str | None = None
    """Effect: the box, drawer, storage place or door opened."""

    @property
    def effect(self) -> tuple[str, str]:
        """(kind, id): `("move", "apple_1")`."""
        for kind in EFFECTS:
            value = getattr(self, kind)
            if value is not None:
                return kind, str(value)
        raise EventError("an event needs an effect")  # check_shape refuses this at load

    def describe(self) -> str:
        """`before the 2nd pick_up: move apple_1 onto table_2`."""
        if self.before is not None:
            when = f"before {ordinal(self.nth)} {self.before}"
        else:
            when = f"at {self.at_s:g} s"
        kind, target = self.effect
        what = f"{kind} {target}"
        if kind == "move":
            what += f" onto {self.onto}"
            if self.x_m is not None and self.y_m is not None:
                what += f" at ({self.x_m:.2f}, {self.y_m:.2f})"
        return f"{when}: {what}"


class EventsFile(msgspec.Struct, forbid_unknown_fields=True):
    events: list[Event] = msgspec.field(default_factory=list)


def ordinal(n: int) -> str:
    """`the 1st`, `the 2nd`, `the 11th`."""
    suffix = "th" if 10 <= n % 100 <= 20 else {1: "st", 2: "nd", 3: "rd"}.get(n % 10, "th")
    return f"the {n}{suffix}"


def check_shape(events: list[Event], where: str) -> None:
    """One trigger and one effect per event, `onto` with `move` only; names what is wrong."""
    for i, e in enumerate(events):
        at = f"{where}: event {i}"
        triggers = (e.before is not None) + (e.at_s is not None)
        if triggers != 1:
            raise EventError(f"{at}: give exactly one trigger, `before = ACTION` or `at_s = T`")
        if e.before is not None and e.before not in ACTION_NAMES:
            raise EventError(
                f"{at}: before = {e.before!r} is no executor action; known: "
                f"{', '.join(ACTION_NAMES)}"
            )
        if e.nth < 1:
            raise EventError(f"{at}: nth = {e.nth}: calls count from 1")
        if e.at_s is not None and e.at_s < 0:
            raise EventError(f"{at}: at_s = {e.at_s}: the clock starts at 0")
        effects = [k for k in EFFECTS if getattr(e, k) is not None]
        if len(effects) != 1:
            raise EventError(
                f"{at}: give exactly one effect of {', '.join(EFFECTS)} (got "
                f"{', '.join(effects) or 'none'})"
            )
        if (e.onto is not None) != (effects == ["move"]):
            raise EventError(f"{at}: `move` needs `onto`, and only `move` takes it")
        if (e.x_m is None) != (e.y_m is None) or (e.x_m is not None and effects != ["move"]):
            raise EventError(f"{at}: `x_m` and `y_m` go together, with `move`")


@dataclass(frozen=True)
class Names:
    """What a world has, for checking the ids its events name."""

    world: str
    """`scene scene4`, `world test_world`."""
    objects: list[str]
    """What `remove` may name (and `move`, unless `movable` says more)."""
    supports: list[str]
    supports_are: str
    """`table, plate, box or drawer`."""
    openable: list[str]
    openable_are: str
    """`box or drawer`."""
    movable: list[str] | None = None
    """What `move` may name when more than the objects (MuJoCo: the plates as well)."""


def check_names(events: list[Event], names: Names, where: str) -> None:
    """Refuse an event naming what the world lacks, with the names it has."""
    for i, e in enumerate(events):
        kind, target = e.effect
        if kind in ("close", "open"):
            known, what = names.openable, names.openable_are
        elif kind == "move" and names.movable is not None:
            known, what = names.movable, "object or plate"
        else:
            known, what = names.objects, "object"
        checks = [(kind, target, known, what)]
        if kind == "move":
            checks.append(("onto", str(e.onto), names.supports, names.supports_are))
        for key, value, allowed, is_a in checks:
            if value not in allowed:
                raise EventError(
                    f"{where}: event {i}: {key} = {value!r} is no {is_a} of {names.world}; "
                    f"known: {', '.join(allowed) or 'none'}"
                )


def events_toml(events: list[Event]) -> str:
    """The `[[events]]` tables of `events`, as `load_events` reads them back (a generator or a
    benchmark writes its events file with this)."""
    out = []
    for e in events:
        out.append("[[events]]")
        for key, value in msgspec.structs.asdict(e).items():
            if value is None or (key == "nth" and value == 1):
                continue
            out.append(f"{key} = {json.dumps(value)}")
    return "\n".join(out) + "\n"


def load_events(path: Path) -> list[Event]:
    """The `[[events]]` of a TOML file, their shape checked (the ids are the world's to check)."""
    try:
        events = msgspec.toml.decode(Path(path).read_bytes(), type=EventsFile).events
    except (msgspec.ValidationError, msgspec.DecodeError) as exc:
        raise EventError(f"{path}: {exc}") from exc
    except OSError as exc:
        raise EventError(f"cannot read events file {path}: {exc}") from exc
    check_shape(events, str(path))
    return events
