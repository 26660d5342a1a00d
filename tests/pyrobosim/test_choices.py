"""What the PyRoboSim robot decides for itself: where on a place an object goes (so that more
fits) and which planned path it drives on a low battery (never one that would empty it)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pyrobosim.utils.general import get_data_folder
from pyrobosim.utils.polygon import sample_from_polygon, transform_polygon
from pyrobosim.utils.pose import Pose

from schemas.executor import NavigateToRequest, OpenRequest, PickUpRequest, PutDownRequest
from services.pyrobosim import manipulation
from services.pyrobosim.variants import variant
from services.pyrobosim.world import PyRoboSimWorld

TEST_WORLD = Path(get_data_folder()) / "test_world.yaml"
PROBES = 1000


def go(world: PyRoboSimWorld, target: str) -> None:
    result = world.navigate_to(NavigateToRequest(target=target))
    assert result.success, result


def room_left(world: PyRoboSimWorld, spawn: str, obj: str) -> float:
    """The share of poses drawn on `spawn` where `obj`'s footprint would still be free."""
    sp = world.spawns[spawn]
    poly = world.sim.get_object_by_name(obj).raw_collision_polygon
    free = 0
    for _ in range(PROBES):
        x, y = sample_from_polygon(sp.polygon)
        placed = transform_polygon(
            poly, Pose(x=x, y=y, yaw=float(np.random.uniform(-np.pi, np.pi)))
        )
        free += placed.within(sp.polygon) and not any(
            placed.intersects(o.collision_polygon) for o in sp.children
        )
    return free / PROBES


def apple_into_the_can(seed: int) -> float:
    """apple0 set down in the can beside fuji; the room left there for gala."""
    world = PyRoboSimWorld(TEST_WORLD, seed=seed)
    go(world, "trash_top")
    assert world.open(OpenRequest(place_id="trash_top")).success
    go(world, "my_desk_desktop")
    assert world.pick_up(
        PickUpRequest(position_m=world.ground_truth().objects["apple0"].position_m)
    ).success
    go(world, "trash_top")
    placed = world.put_down(PutDownRequest(target="trash_top"))
    return room_left(world, "trash_top", "gala") if placed.success else 0.0


@pytest.mark.slow
def test_an_object_is_set_down_where_it_leaves_the_most_room_for_another(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # PyRoboSim's own placement takes the first free pose it draws; in the small trash can of
    # test_world.yaml that often leaves no room for a second apple beside fuji
    seeds = range(6)
    packed = [apple_into_the_can(s) for s in seeds]
    monkeypatch.setattr(manipulation, "packed_pose", lambda obj, spawn: None)
    first_free = [apple_into_the_can(s) for s in seeds]
    assert sum(packed) >= 2.0 * sum(first_free) > 0.0
    assert sum(r > 0 for r in packed) >= sum(r > 0 for r in first_free)


def test_a_drive_that_would_empty_the_battery_is_refused_before_the_robot_moves(
    tmp_path: Path,
) -> None:
    path = variant("test_world.yaml", tmp_path, battery=(("navigate", 1.5),), battery_pct=3.0)
    world = PyRoboSimWorld(path, seed=0)
    before = world.state()
    refused = world.navigate_to(NavigateToRequest(target="my_desk_desktop"))
    assert (refused.success, refused.code) == (False, "out_of_battery")
    assert "of 5 paths to my_desk_desktop" in refused.reason
    assert refused.details["use_pct"] > 3.0
    after = world.state()
    assert (after.base_x_m, after.base_y_m, after.battery_pct) == (
        before.base_x_m, before.base_y_m, 3.0,
    )  # fmt: skip
    # a drive the charge covers goes ahead
    world.robot.battery_level = 100.0
    assert world.navigate_to(NavigateToRequest(target="my_desk_desktop")).success
    assert world.state().battery_pct < 100.0
