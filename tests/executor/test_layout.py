"""A scene that cannot be laid out is refused at load, naming what is wrong with what."""

from __future__ import annotations

from pathlib import Path

import pytest

from services.executor.errors import SceneError
from services.executor.layout import check_layout, check_reachable
from services.executor.scene import compose, load_scene
from tests.utils import REPO, artprof_cli

SCENES = sorted((REPO / "services" / "executor" / "scenes").glob("*.toml"))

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
