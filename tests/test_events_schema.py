"""The events file (`schemas/events.py`): one trigger and one effect per event, refused with
what is wrong before any world is loaded."""

from __future__ import annotations

from pathlib import Path

import pytest

from schemas.events import Event, EventError, check_shape, events_toml, load_events


def test_an_events_file_reads_into_events_that_describe_themselves(tmp_path: Path) -> None:
    path = tmp_path / "events.toml"
    path.write_text(
        '[[events]]\nbefore = "pick_up"\nnth = 2\nmove = "apple_1"\nonto = "table_1"\n'
        '[[events]]\nat_s = 12.5\nclose = "drawer_1"\n'
    )
    first, second = load_events(path)
    assert first.describe() == "before the 2nd pick_up: move apple_1 onto table_1"
    assert second.describe() == "at 12.5 s: close drawer_1"
    assert first.effect == ("move", "apple_1") and second.effect == ("close", "drawer_1")


@pytest.mark.parametrize(
    ("event", "says"),
    [
        (Event(move="apple_1", onto="table_1"), "exactly one trigger"),
        (Event(before="pick_up", at_s=1.0, remove="apple_1"), "exactly one trigger"),
        (Event(before="fly", remove="apple_1"), "'fly' is no executor action; known: navigate_to"),
        (Event(before="pick_up", nth=0, remove="apple_1"), "nth = 0: calls count from 1"),
        (Event(at_s=-1.0, remove="apple_1"), "at_s = -1.0"),
        (Event(before="pick_up"), "exactly one effect of move, remove, close, open (got none)"),
        (Event(before="pick_up", remove="a", close="b"), "(got remove, close)"),
        (Event(before="pick_up", move="apple_1"), "`move` needs `onto`"),
        (Event(before="pick_up", remove="apple_1", onto="t"), "only `move` takes it"),
        (Event(before="pick_up", move="a", onto="t", x_m=1.0), "`x_m` and `y_m` go together"),
    ],
)
def test_a_malformed_event_is_refused_saying_what_is_wrong(event: Event, says: str) -> None:
    with pytest.raises(EventError, match=r"events.toml: event 0") as exc:
        check_shape([event], "events.toml")
    assert says in str(exc.value)


def test_a_misspelt_field_or_a_missing_file_is_refused_with_its_path(tmp_path: Path) -> None:
    path = tmp_path / "typo.toml"
    path.write_text('[[events]]\nbefore = "pick_up"\nremvoe = "apple_1"\n')
    with pytest.raises(EventError, match=r"typo.toml.*remvoe"):
        load_events(path)
    with pytest.raises(EventError, match=r"cannot read events file"):
        load_events(tmp_path / "absent.toml")


def test_events_written_as_toml_read_back_the_same(tmp_path: Path) -> None:
    events = [
        Event(before="put_down", nth=3, move="apple_1", onto="plate_1", x_m=1.25, y_m=-0.5),
        Event(at_s=7.0, open="box_1"),
    ]
    path = tmp_path / "events.toml"
    path.write_text(events_toml(events))
    assert load_events(path) == events
