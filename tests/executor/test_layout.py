"""A scene that cannot be laid out is refused at load, naming what is wrong with what."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import pytest

from services.executor.floor import rects_overlap, robot_rect
from services.executor.layout import check_layout, check_reachable, drawer_openings_m
from services.executor.navigation import FloorPlan
from services.executor.standoffs import EDGE_STANDOFF_M
from simulator.compose import ComposedScene, compose
from simulator.errors import SceneError
from simulator.scene import load_scene
from tests.helpers.processes import REPO, artprof_cli
from tests.helpers.scenes import cabinet_with_drawer

SCENES = sorted((REPO / "simulator" / "scenes").glob("*.toml"))

BASE = """
name = "layout"
[robot]
x_m = ROBOT_X
y_m = 0.0
[[furniture]]
id = "table_1"
class = "Table"
template = "table"
x_m = 0.62
y_m = 0.0
size_m = [0.6, 0.8, 0.38]
[[furniture]]
id = "box_1"
class = "Box"
template = "box"
x_m = BOX_X
y_m = BOX_Y
yaw_deg = YAW_OF_BOX
[[objects]]
id = "apple_1"
class = "Apple"
template = "apple"
parent = "table_1"
x_m = APPLE_X
y_m = 0.0
"""
GOOD = {
    "ROBOT_X": "-0.04",
    "BOX_X": "-1.2",
    "BOX_Y": "0.8",
    "YAW_OF_BOX": "180.0",
    "APPLE_X": "-0.1",
}


def scene(tmp_path: Path, **changes: str) -> Path:
    text = BASE
    for key, value in {**GOOD, **changes}.items():
        text = text.replace(key, value)
    path = tmp_path / "layout.toml"
    path.write_text(text)
    return path


def refusal(path: Path) -> str:
    with pytest.raises(SceneError) as info:
        check_layout(compose(load_scene(path), seed=None))
    return str(info.value)


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_the_shipped_scenes_can_be_laid_out_for_many_seeds(path: Path) -> None:
    for seed in [None, *range(20)]:
        check_layout(compose(load_scene(path), seed))


def test_a_good_layout_passes(tmp_path: Path) -> None:
    check_layout(compose(load_scene(scene(tmp_path)), seed=None))


def test_furniture_in_one_place_is_refused(tmp_path: Path) -> None:
    message = refusal(scene(tmp_path, BOX_X="0.7", BOX_Y="0.1"))
    assert "table_1 and box_1 overlap" in message or "box_1 and table_1 overlap" in message


def test_a_robot_started_inside_furniture_is_refused(tmp_path: Path) -> None:
    assert "the robot starts inside table_1" in refusal(scene(tmp_path, ROBOT_X="0.5"))


def test_an_object_beside_its_table_is_refused(tmp_path: Path) -> None:
    assert "apple_1 is not on table_1" in refusal(scene(tmp_path, APPLE_X="0.45"))


def test_furniture_outside_the_room_is_refused(tmp_path: Path) -> None:
    assert "box_1 stands partly outside the room" in refusal(scene(tmp_path, BOX_Y="3.45"))


def test_a_box_facing_a_wall_has_no_room_in_front(tmp_path: Path) -> None:
    # its front (-x side in its own frame) turned to the west wall, with no room to stand
    message = refusal(scene(tmp_path, BOX_X="-2.25", YAW_OF_BOX="0.0"))
    assert "no room to stand in front of box_1" in message


@pytest.mark.slow  # runs the artprof command in a fresh process: seconds of imports
def test_the_cli_refuses_it_in_one_line_before_anything_starts(tmp_path: Path) -> None:
    proc = artprof_cli("run", "--scene-file", str(scene(tmp_path, ROBOT_X="0.5")), timeout_s=60)
    assert proc.returncode == 2
    lines = [line for line in proc.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "the robot starts inside table_1" in lines[0], proc.stderr


def test_a_workable_room_has_a_path_to_everything(tmp_path: Path) -> None:
    check_reachable(compose(load_scene(scene(tmp_path)), seed=None))


def test_an_apple_in_the_middle_of_a_wide_table_is_not_workable(tmp_path: Path) -> None:
    text = BASE.replace("size_m = [0.6, 0.8, 0.38]", "size_m = [1.5, 1.5, 0.38]")
    text = text.replace("x_m = 0.62", "x_m = 1.2")
    for key, value in {**GOOD, "ROBOT_X": "-0.5", "APPLE_X": "0.0"}.items():
        text = text.replace(key, value)
    path = tmp_path / "wide.toml"
    path.write_text(text)
    composed = compose(load_scene(path), seed=None)
    check_layout(composed)  # it lays out
    with pytest.raises(SceneError) as info:
        check_reachable(composed)  # but the arm reaches the apple from no side
    assert "no stand-off for apple_1 can be driven to" in str(info.value)


def with_extra(tmp_path: Path, extra: str, **changes: str) -> Path:
    path = scene(tmp_path, **changes)
    path.write_text(path.read_text() + extra)
    return path


def test_objects_pressed_into_each_other_are_refused(tmp_path: Path) -> None:
    cup = '[[objects]]\nid = "cup_1"\nclass = "Cup"\ntemplate = "cup"\nparent = "table_1"\n'
    near = with_extra(tmp_path, cup + "x_m = -0.03\ny_m = 0.02\n")
    assert "apple_1 and cup_1 overlap" in refusal(near)
    apart = with_extra(tmp_path, cup + "x_m = -0.1\ny_m = 0.2\n")
    check_layout(compose(load_scene(apart), seed=None))


def test_an_object_on_the_rim_of_a_plate_is_refused(tmp_path: Path) -> None:
    plate = '[[furniture]]\nid = "plate_1"\nclass = "Plate"\ntemplate = "plate"\n'
    plate += 'parent = "table_1"\nx_m = -0.1\n'
    on_rim = with_extra(tmp_path, plate + "y_m = 0.12\n")
    assert "apple_1 lies on the rim of plate_1" in refusal(on_rim)
    check_layout(compose(load_scene(with_extra(tmp_path, plate + "y_m = 0.25\n")), seed=None))


def test_an_open_drawer_in_the_way_counts_as_an_obstacle(tmp_path: Path) -> None:
    # a cabinet east of the table, its front (-x) to the table: closed, the robot fits at the
    # table's east side; with the drawer out (its travel from the catalog) it does not
    def room(open_fraction: float) -> ComposedScene:
        extra = cabinet_with_drawer(2.0, 0.0, 0.0, open_fraction)
        return compose(load_scene(with_extra(tmp_path, extra)), None)

    closed, opened = room(0.0), room(1.0)
    assert drawer_openings_m(closed) == {"drawer_1": pytest.approx(0.02)}
    assert drawer_openings_m(opened) == {"drawer_1": pytest.approx(0.30)}
    assert drawer_openings_m(closed, 1.0) == drawer_openings_m(opened)
    east_side = (0.62 + 0.3 + EDGE_STANDOFF_M, 0.0, math.pi)
    assert FloorPlan(closed, drawer_openings_m(closed)).pose_free(east_side)
    assert not FloorPlan(opened, drawer_openings_m(opened)).pose_free(east_side)
    assert FloorPlan(opened, drawer_openings_m(opened)).colliding(east_side) == ["cabinet_1"]


def test_the_pose_lattice_finds_a_path_the_exact_footprint_can_follow(tmp_path: Path) -> None:
    # the robot stands square to the table's west side, its front 3 cm from the edge, and must
    # end at the north side facing south: a straight slide cuts the table, the lattice (the
    # planner's fallback) backs off, slides and turns with every segment checked exactly
    composed = compose(load_scene(scene(tmp_path)), None)
    plan = FloorPlan(composed)
    table = plan.obstacles["table_1"]
    start = (table.cx - table.hx - 0.31, 0.0, 0.0)
    goal = (table.cx, table.cy + table.hy + 0.45, -math.pi / 2)
    assert plan.pose_free(goal)
    assert not plan.segment_free(start, goal, start)  # the straight slide cuts the table
    path = plan.lattice_path(start, goal)
    assert path is not None and path[0] == start and path[-1] == goal
    for a, b in itertools.pairwise(path):
        assert plan.segment_free(a, b, start)
    assert plan.plan(start, goal) is not None
    boxed_in = (table.cx, table.cy, 0.0)  # inside the table: nothing to plan
    assert plan.lattice_path(boxed_in, goal) is None


def test_a_stand_off_at_the_clearances_edge_joins_the_pose_lattice(tmp_path: Path) -> None:
    # the stand-off at the table's west side keeps exactly the clearance; the lattice cell it
    # rounds to lies 2.5 cm nearer the table, inside the clearance, so the lattice joins the
    # goal from a free cell beside it instead
    composed = compose(load_scene(scene(tmp_path)), None)
    plan = FloorPlan(composed)
    table = plan.obstacles["table_1"]
    goal = (table.cx - table.hx - EDGE_STANDOFF_M, 0.013, 0.0)
    assert plan.pose_free(goal)
    assert not plan.pose_free((0.0, 0.0, 0.0))  # where the goal rounds to on the 5 cm grid
    start = (-1.5, -1.0, math.pi / 2)
    path = plan.lattice_path(start, goal)
    assert path is not None and path[-1] == goal
    assert all(plan.segment_free(a, b, start) for a, b in itertools.pairwise(path))


def test_a_base_pressed_into_a_table_and_turned_backs_off_it_and_plans_on(tmp_path: Path) -> None:
    # a drive that pushed into the table's west side and stopped there, turned 33 deg: the
    # base's footprint overlaps the table's by a centimetre. The plan starts with a straight
    # move off it (a rectangle moving straight out of a convex footprint never re-enters it)
    composed = compose(load_scene(scene(tmp_path)), None)
    plan = FloorPlan(composed)
    table = plan.obstacles["table_1"]
    yaw = math.radians(33.0)
    x = next(
        table.cx - table.hx - 0.5 + 0.005 * k
        for k in range(100)
        if rects_overlap(robot_rect((table.cx - table.hx - 0.5 + 0.005 * k, 0.0, yaw), 0.0), table)
    )
    start = (x + 0.01, 0.0, yaw)
    assert plan.colliding(start) == ["table_1"]
    goal = (table.cx, table.cy + table.hy + 0.45, -math.pi / 2)
    path = plan.plan(start, goal)
    assert path is not None and path[0] == start and path[-1] == goal
    assert plan.pose_free(path[1]), "the first move ends clear of the table"
    assert math.dist(start[:2], path[1][:2]) <= 0.25
    assert all(plan.segment_free(a, b, start) for a, b in itertools.pairwise(path[1:]))
