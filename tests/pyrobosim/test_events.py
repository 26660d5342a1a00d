"""Events on a PyRoboSim world: an object moved to another spawn or taken away, a storage place
or a door closed or opened, before the action they precede; never what the robot holds."""

from __future__ import annotations

from pathlib import Path

import pytest
from pyrobosim.utils.general import get_data_folder

from schemas.events import Event, EventError
from schemas.executor import NavigateToRequest, PickUpRequest, PutDownRequest
from services.pyrobosim.world import PyRoboSimWorld

TEST_WORLD = Path(get_data_folder()) / "test_world.yaml"


def test_events_naming_what_the_world_lacks_are_refused_with_the_names_it_has() -> None:
    with pytest.raises(
        EventError, match=r"move = 'pear0' is no object of world test_world.*apple0"
    ):
        PyRoboSimWorld(TEST_WORLD, events=[Event(before="pick_up", move="pear0", onto="trash_top")])
    with pytest.raises(EventError, match=r"onto = 'kitchen' is no spawn.*my_desk_desktop"):
        PyRoboSimWorld(TEST_WORLD, events=[Event(before="pick_up", move="gala", onto="kitchen")])
    with pytest.raises(EventError, match=r"close = 'table0_tabletop' is no storage place or door"):
        PyRoboSimWorld(TEST_WORLD, events=[Event(at_s=0.5, close="table0_tabletop")])


def test_moved_taken_and_closed_before_the_actions_they_precede_never_what_is_held() -> None:
    world = PyRoboSimWorld(
        TEST_WORLD,
        seed=0,
        events=[
            Event(before="navigate_to", move="banana0", onto="my_desk_desktop"),
            Event(before="navigate_to", nth=2, remove="apple0"),
            Event(before="navigate_to", nth=2, open="trash_top"),
            Event(before="put_down", move="gala", onto="counter0_left"),
            Event(before="put_down", close="hall_bedroom_kitchen"),
        ],
    )
    assert world.navigate_to(NavigateToRequest(target="table0_tabletop")).success
    truth = world.ground_truth()
    assert truth.objects["banana0"].touching == ["my_desk_desktop"]
    at = truth.objects["gala"].position_m
    assert world.pick_up(PickUpRequest(position_m=at)).success
    assert world.navigate_to(NavigateToRequest(target="trash_top")).success
    truth = world.ground_truth()
    assert "apple0" not in truth.objects
    assert truth.articulations_rad_or_m["trash_top"] == 1.0
    assert world.put_down(PutDownRequest(target="trash_top")).success
    truth = world.ground_truth()
    assert truth.objects["gala"].touching == ["trash_top"]  # it was in the robot's hand
    assert truth.articulations_rad_or_m["hall_bedroom_kitchen"] == 0.0
    applied = [(e.index, e.applied, e.note) for e in truth.events]
    assert applied[:3] == [
        (0, True, applied[0][2]),
        (1, True, "apple0 taken away"),
        (2, True, "trash_top opened"),
    ]
    assert applied[3] == (3, False, "gala is in the robot's hand")
    assert applied[4] == (4, True, "hall_bedroom_kitchen closed")
    assert applied[0][2].startswith("banana0 moved onto my_desk_desktop at (")
