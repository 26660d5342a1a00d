"""The PyRoboSim backend's world, without Zenoh, on PyRoboSim's shipped `test_world.yaml`.

Kitchen: `table0_tabletop` (banana0, gala), `trash_top` (closed, fuji inside); bedroom:
`my_desk_desktop` (apple0, water1, soda); bathroom: `counter0_left` (water0, banana1) and
`counter0_right`. Three hallways join the rooms. The robot starts in the kitchen.
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from pyrobosim.utils.general import get_data_folder

from schemas.executor import (
    NavigateToRequest,
    OpenRequest,
    PickUpRequest,
    PutDownRequest,
)
from schemas.perception import DetectRequest
from services.pyrobosim.errors import PyRoboSimError, UnknownNameError, WorldFileError
from services.pyrobosim.mapping import world_path
from services.pyrobosim.world import PyRoboSimWorld

TEST_WORLD = Path(get_data_folder()) / "test_world.yaml"
HALLWAYS = ("hall_bathroom_bedroom", "hall_bathroom_kitchen", "hall_bedroom_kitchen")


@pytest.fixture
def world() -> PyRoboSimWorld:
    return PyRoboSimWorld(TEST_WORLD, seed=0)


def go(world: PyRoboSimWorld, target: str) -> None:
    result = world.navigate_to(NavigateToRequest(target=target))
    assert result.success, result


def position(world: PyRoboSimWorld, name: str) -> tuple[float, float, float]:
    return world.ground_truth().objects[name].position_m


def test_the_map_has_spawns_rooms_and_doors_by_class(world: PyRoboSimWorld) -> None:
    smap = world.semantic_map()
    assert smap.scene == "test_world"
    assert smap.robot_class == "PyRoboSimRobot"
    by_id = {e.id: e for e in smap.entities}
    classes = {i: e.cls for i, e in by_id.items()}
    assert classes == {
        "table0_tabletop": "Table",
        "my_desk_desktop": "Desk",
        "counter0_left": "Counter",
        "counter0_right": "Counter",
        "trash_top": "TrashCan",
        "kitchen": "Room",
        "bedroom": "Room",
        "bathroom": "Room",
        **dict.fromkeys(HALLWAYS, "Door"),
    }  # objects are not in the map: perception finds them
    trash = by_id["trash_top"]
    assert trash.state == "closed"
    assert trash.room == "kitchen"
    assert trash.position_m[2] == pytest.approx(0.7366, abs=1e-3)  # the trash can's height
    table = by_id["table0_tabletop"]
    assert table.state is None  # a table does not open
    assert table.size_m[0] >= table.size_m[1] > 0.0
    assert table.position_m == pytest.approx((0.85, -0.5, 0.5))
    door = by_id["hall_bedroom_kitchen"]
    assert door.connects == ["kitchen", "bedroom"]
    assert door.state == "open"
    state = world.state()
    assert state.location == "kitchen"
    assert state.room == "kitchen"
    assert state.articulations == {"trash_top": 0.0, **dict.fromkeys(HALLWAYS, 1.0)}


def test_navigate_to_a_spawn_moves_the_robot_and_the_clock(world: PyRoboSimWorld) -> None:
    result = world.navigate_to(NavigateToRequest(target="my_desk_desktop"))
    assert result.success, result
    assert result.code == ""
    assert result.sim_time_s > 1.0  # path length / 1 m/s
    state = world.state()
    assert state.location == "my_desk_desktop"
    assert state.room == "bedroom"
    assert state.stamp_s == pytest.approx(result.sim_time_s)


def test_a_drive_leaves_the_states_along_its_route_once(world: PyRoboSimWorld) -> None:
    start = world.state()
    result = world.navigate_to(NavigateToRequest(target="my_desk_desktop"))
    assert result.success, result
    trail = world.take_trail()
    assert len(trail) >= 2
    assert (trail[0].base_x_m, trail[0].base_y_m) == pytest.approx((start.base_x_m, start.base_y_m))
    end = world.state()
    assert (trail[-1].base_x_m, trail[-1].base_y_m) == pytest.approx((end.base_x_m, end.base_y_m))
    stamps = [s.stamp_s for s in trail]
    assert stamps == sorted(stamps) and stamps[-1] == pytest.approx(end.stamp_s)
    assert world.take_trail() == []


def test_detect_sees_only_the_current_spawn(world: PyRoboSimWorld) -> None:
    nowhere = world.detect()
    assert nowhere.detections == []
    assert nowhere.observed_places == []  # in a room, not at a spawn
    go(world, "table0_tabletop")
    batch = world.detect()
    assert batch.camera == "pyrobosim"
    assert batch.observed_places == ["table0_tabletop"]
    assert sorted(d.label for d in batch.detections) == ["Apple", "Banana"]
    for d in batch.detections:
        assert d.score == 1.0
        assert d.size_m is not None
        assert d.size_m[0] >= d.size_m[1]
    positions = sorted(d.position_m for d in batch.detections if d.position_m is not None)
    assert positions == sorted([position(world, "gala"), position(world, "banana0")])
    only = world.detect(DetectRequest(class_filter="Banana"))
    assert [d.label for d in only.detections] == ["Banana"]


def test_a_closed_spawn_is_not_observed(world: PyRoboSimWorld) -> None:
    go(world, "trash_top")
    batch = world.detect()
    assert batch.detections == []  # fuji lies inside, but the lid is shut
    assert batch.observed_places == []


def test_pick_takes_the_object_nearest_the_position(world: PyRoboSimWorld) -> None:
    far = world.pick_up(PickUpRequest(position_m=position(world, "gala")))
    assert (far.success, far.code) == (False, "not_reachable")  # still in the kitchen
    go(world, "table0_tabletop")
    x, y, z = position(world, "gala")
    missed = world.pick_up(PickUpRequest(position_m=(x + 2.0, y, z)))
    assert (missed.success, missed.code) == (False, "nothing_grasped")
    result = world.pick_up(
        PickUpRequest(position_m=(x + 0.05, y, z), object_id="apple_7", operator="pickingUpApple")
    )
    assert result.success, result
    assert result.details["object"] == "gala"
    assert result.details["requested_object"] == "apple_7"
    assert result.details["operator"] == "pickingUpApple"
    assert world.state().gripper_holding
    assert world.ground_truth().objects["gala"].held
    again = world.pick_up(PickUpRequest(position_m=position(world, "banana0")))
    assert (again.success, again.code) == (False, "hands_full")
    assert "already holding gala" in again.reason


def test_a_pick_for_a_class_takes_only_an_object_of_that_class(world: PyRoboSimWorld) -> None:
    """The banana taken away, an apple where it lay: a pick sent for the banana grasps nothing."""
    go(world, "table0_tabletop")
    gala, banana = position(world, "gala"), position(world, "banana0")
    wrong = world.pick_up(PickUpRequest(position_m=gala, object_class="Banana"))
    assert (wrong.success, wrong.code) == (False, "nothing_grasped")
    assert "no Banana within 0.25 m" in wrong.reason and "gala lies there" in wrong.reason
    assert not world.state().gripper_holding
    between = tuple(g + 0.45 * (b - g) for g, b in zip(gala, banana, strict=True))
    assert math.dist(between[:2], gala[:2]) < math.dist(between[:2], banana[:2]) < 0.25
    picked = world.pick_up(PickUpRequest(position_m=between, object_class="Banana"))
    assert picked.success and picked.details["object"] == "banana0", picked


def test_put_down_on_the_closed_trash_fails_and_opening_needs_free_hands(
    world: PyRoboSimWorld,
) -> None:
    empty = world.put_down(PutDownRequest(target="table0_tabletop"))
    assert (empty.success, empty.code) == (False, "not_holding")
    go(world, "table0_tabletop")
    assert world.pick_up(PickUpRequest(position_m=position(world, "gala"))).success
    elsewhere = world.put_down(PutDownRequest(target="trash_top"))
    assert (elsewhere.success, elsewhere.code) == (False, "not_reachable")
    go(world, "trash_top")
    closed = world.put_down(PutDownRequest(target="trash_top"))
    assert (closed.success, closed.code) == (False, "not_open")
    assert "trash is not open" in closed.reason
    holding = world.open(OpenRequest(place_id="trash_top"))
    assert (holding.success, holding.code) == (False, "hands_full")
    assert "Robot is holding an object. Cannot open." in holding.reason


def test_open_the_trash_then_put_the_apple_in(world: PyRoboSimWorld) -> None:
    away = world.open(OpenRequest(place_id="trash_top"))
    assert (away.success, away.code) == (False, "not_reachable")
    go(world, "trash_top")
    opened = world.open(OpenRequest(place_id="trash_top"))
    assert opened.success, opened
    assert world.state().articulations["trash_top"] == 1.0
    states = {e.id: e.state for e in world.semantic_map().entities}
    assert states["trash_top"] == "open"
    assert [d.label for d in world.detect().detections] == ["Apple"]  # fuji, now visible
    go(world, "table0_tabletop")
    assert world.pick_up(PickUpRequest(position_m=position(world, "gala"))).success
    go(world, "trash_top")
    placed = world.put_down(PutDownRequest(target="trash_top"))
    assert placed.success, placed
    truth = world.ground_truth()
    assert truth.objects["gala"].touching == ["trash_top"]
    assert not truth.objects["gala"].held
    assert truth.articulations_rad_or_m["trash_top"] == 1.0
    assert not world.state().gripper_holding


def test_put_down_at_a_point_on_the_current_spawn(world: PyRoboSimWorld) -> None:
    go(world, "table0_tabletop")
    assert world.pick_up(PickUpRequest(position_m=position(world, "gala"))).success
    off = world.put_down(PutDownRequest(position_m=(3.0, 3.6, 0.3)))  # the desk, elsewhere
    assert (off.success, off.code) == (False, "not_reachable")
    placed = world.put_down(PutDownRequest(position_m=(0.6, -0.6, 0.5)))
    assert placed.success, placed
    assert position(world, "gala")[:2] == pytest.approx((0.6, -0.6))


def test_closed_doors_on_every_route_leave_no_path(world: PyRoboSimWorld) -> None:
    for name in HALLWAYS:
        assert world.sim.close_location(world.hallways[name]).is_success()
    result = world.navigate_to(NavigateToRequest(target="my_desk_desktop"))
    assert (result.success, result.code) == (False, "no_path")
    assert "Failed to plan a path" in result.reason
    assert "hall_bedroom_kitchen" in result.reason  # the closed doors are named
    assert world.state().location == "kitchen"


def test_open_a_door_standing_in_it(world: PyRoboSimWorld) -> None:
    assert world.sim.close_location(world.hallways["hall_bedroom_kitchen"]).is_success()
    assert world.state().articulations["hall_bedroom_kitchen"] == 0.0
    go(world, "hall_bedroom_kitchen")
    assert world.state().location == "hall_bedroom_kitchen"
    assert world.open(OpenRequest(place_id="hall_bedroom_kitchen")).success
    assert world.state().articulations["hall_bedroom_kitchen"] == 1.0


def test_navigate_to_a_point_goes_to_the_spawn_there(world: PyRoboSimWorld) -> None:
    inside = world.navigate_to(NavigateToRequest(position_m=(3.2, 3.5, 0.3)))
    assert inside.success, inside
    assert world.state().location == "my_desk_desktop"
    near = world.navigate_to(NavigateToRequest(position_m=(1.6, -0.5, 0.5)))  # 0.25 m off
    assert near.success, near
    assert world.state().location == "table0_tabletop"
    nowhere = world.navigate_to(NavigateToRequest(position_m=(-0.5, -0.5, 0.0)))
    assert (nowhere.success, nowhere.code) == (False, "not_reachable")
    assert "no place at (-0.50, -0.50)" in nowhere.reason


def test_bad_requests_raise_naming_what_exists(world: PyRoboSimWorld) -> None:
    with pytest.raises(UnknownNameError, match="table0_tabletop"):
        world.navigate_to(NavigateToRequest(target="moon"))
    with pytest.raises(PyRoboSimError, match="exactly one"):
        world.navigate_to(NavigateToRequest())
    with pytest.raises(UnknownNameError):
        world.put_down(PutDownRequest(target="kitchen"))
    with pytest.raises(UnknownNameError, match="trash_top"):
        world.open(OpenRequest(place_id="moon"))
    with pytest.raises(PyRoboSimError, match="cannot be opened"):
        world.open(OpenRequest(place_id="table0_tabletop"))
    with pytest.raises(UnknownNameError):
        world.inject_fault("fly")


def test_an_injected_fault_fails_the_next_call_once(world: PyRoboSimWorld) -> None:
    assert world.inject_fault("navigate_to", "wheel slip") == {"navigate_to": "wheel slip"}
    failed = world.navigate_to(NavigateToRequest(target="table0_tabletop"))
    assert (failed.success, failed.code) == (False, "injected")
    assert "wheel slip" in failed.reason
    assert world.navigate_to(NavigateToRequest(target="table0_tabletop")).success


def test_reset_reloads_the_world_reproducibly(world: PyRoboSimWorld) -> None:
    before = position(world, "gala")  # sampled at load from the seed
    go(world, "table0_tabletop")
    assert world.pick_up(PickUpRequest(position_m=before)).success
    world.reset()
    assert world.state().location == "kitchen"
    assert world.state().stamp_s == 0.0
    assert position(world, "gala") == before
    assert not world.ground_truth().objects["gala"].held


def test_unmapped_categories_keep_their_names(tmp_path: Path) -> None:
    mapping = tmp_path / "mapping.toml"
    mapping.write_text('[locations]\ntable = "Table"\n')
    world = PyRoboSimWorld(TEST_WORLD, mapping, seed=0)
    classes = {e.id: e.cls for e in world.semantic_map().entities}
    assert classes["table0_tabletop"] == "Table"
    assert classes["trash_top"] == "trash_can"
    assert classes["counter0_left"] == "counter"
    go(world, "table0_tabletop")
    assert sorted(d.label for d in world.detect().detections) == ["apple", "banana"]
    assert world.state().articulations["trash_top"] == 0.0  # closed at load: still openable


def test_world_files_by_path_or_shipped_name(tmp_path: Path) -> None:
    assert world_path("test_world.yaml") == TEST_WORLD
    assert world_path("test_world") == TEST_WORLD
    assert world_path(TEST_WORLD) == TEST_WORLD
    with pytest.raises(WorldFileError, match=r"test_world\.yaml"):
        world_path(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.toml"
    bad.write_text("[objects]\napple = 3\n")
    with pytest.raises(WorldFileError, match=r"bad\.toml"):
        PyRoboSimWorld(TEST_WORLD, bad)
