"""A drawer a pull left partly out (tried from the box's stand-off next to it): its handle is then
too near the cabinet's stand-off for the arm, so a drive to the drawer stands back as far as the
drawer is out, and the opening is finished from there."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.executor.actions import Executor
from simulator.world import World

ROOM = Path("tests/data/room_partly_out_drawer.toml")

pytestmark = pytest.mark.slow  # drives and pulls in a MuJoCo world: seconds


def test_a_drawer_left_partly_out_is_opened_from_a_stand_off_that_far_back() -> None:
    ex = Executor(World(ROOM, seed=0))
    try:
        assert ex.navigate_to("box_1").success
        assert ex.open_box("box_1").success
        pulled = ex.open_drawer("drawer_1")  # from the box's stand-off: the pull stops short
        assert not pulled.success and "only" in pulled.reason
        out = ex.world.articulation_fraction("drawer_1")
        assert 0.3 < out < 0.8
        front = ex.navigate_to("drawer_1")
        assert front.success, front.reason
        nominal = ex.navigate_to("cabinet_1")
        assert nominal.success
        # the drive to the drawer stood back from the cabinet's front (along x: the cabinet
        # faces -x) by what the drawer is out
        back_m = nominal.details["goal"][0] - front.details["goal"][0]
        travel_m = ex.world.composed.furniture["drawer_1"].template.travel_m
        assert back_m == pytest.approx(out * travel_m, abs=0.02)
        assert ex.navigate_to("drawer_1").success
        assert ex.open_drawer("drawer_1").success
        assert ex.world.articulation_fraction("drawer_1") >= 0.9
    finally:
        ex.world.close()
