"""A look at a table stands where the head camera covers its top (`navigate_to` with
`view_xy_m`, services/executor/viewing.py): checked on the frame the robot then senses."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from services.executor import workspace
from services.executor.actions import Executor
from services.executor.standoffs import STANDOFF_MARGIN_M
from services.executor.viewing import VIEW_RANGE_M
from services.perception.pipeline import occluded_boxes
from simulator import arm, names
from simulator.world import World

SCENE4 = Path("simulator/scenes/scene4.toml")


def _uncovered(ex: Executor, table: str) -> list[tuple[float, float]]:
    """Points of the table's top (a 7 x 7 grid, 3 cm inside its edges) that the robot's frame
    does not show: out of the image, farther than the range, or behind its own arm."""
    frame = ex.sense(names.ROBOT_CAMERA)
    t = frame.world_T_camera
    fx, fy, cx, cy = frame.intrinsics.pinhole
    assert frame.self_mask is not None
    boxes = occluded_boxes(frame.self_mask)
    top = ex.world.composed.furniture[table]
    hx, hy = top.half_size_m[0] - 0.03, top.half_size_m[1] - 0.03
    missed = []
    for u in np.linspace(-hx, hx, 7):
        for v in np.linspace(-hy, hy, 7):
            x, y = top.to_world_xy(float(u), float(v))
            d = np.array([x, y, top.support_z_m]) - t[:3, 3]
            c = t[:3, :3].T @ d
            px, py = fx * c[0] / c[2] + cx, fy * c[1] / c[2] + cy
            shown = (
                c[2] > 0.05
                and np.linalg.norm(d) <= VIEW_RANGE_M + 0.1
                and 0 <= px < frame.intrinsics.width
                and 0 <= py < frame.intrinsics.height
                and not any(x0 <= px < x1 and y0 <= py < y1 for x0, y0, x1, y1 in boxes)
            )
            if not shown:
                missed.append((x, y))
    return missed


def _reached(ex: Executor, table: str) -> int:
    """Points of the table's top (a 5 x 5 grid, 3 cm inside its edges) the arm reaches from where
    the base stands, as a put-down or a pick-up judges it."""
    ws = workspace.for_model(ex.world.composed.scene.robot.model)
    top = ex.world.composed.furniture[table]
    hx, hy = top.half_size_m[0] - 0.03, top.half_size_m[1] - 0.03
    pose = ex.robot.base_pose()
    return sum(
        ws.reaches(
            arm.world_to_base((*top.to_world_xy(u, v), top.support_z_m), pose), STANDOFF_MARGIN_M
        )
        for u in np.linspace(-hx, hx, 5)
        for v in np.linspace(-hy, hy, 5)
    )


@pytest.mark.slow  # drives in a MuJoCo world: seconds
def test_a_look_at_a_table_stands_where_the_camera_covers_its_whole_top() -> None:
    ex = Executor(World(SCENE4, seed=0))
    try:
        top = ex.world.composed.furniture["table_2"]
        result = ex.navigate_to(target="table_2", view_xy_m=(top.x_m, top.y_m))
        assert result.success, result.reason
        assert _uncovered(ex, "table_2") == []
        # of the stand-offs that show it all, one from which the arm reaches most of the top
        # (a thing the look finds is picked from there): 12 of its 25 grid points, against 10
        # from the nearest one that shows it all
        assert _reached(ex, "table_2") >= 12
        # a look for one corner of it: the stand-off nearest that corner that shows it
        corner = top.to_world_xy(top.half_size_m[0] - 0.05, top.half_size_m[1] - 0.05)
        assert ex.navigate_to(target="table_2", view_xy_m=corner).success
        assert not any(
            np.hypot(x - corner[0], y - corner[1]) < 0.1 for x, y in _uncovered(ex, "table_2")
        )
    finally:
        ex.world.close()


def test_view_xy_m_needs_a_target() -> None:
    ex = Executor(World(SCENE4, seed=0))
    try:
        with pytest.raises(Exception, match="view_xy_m only with a target"):
            ex.navigate_to(position_m=(0.0, 0.0, 0.0), view_xy_m=(0.0, 0.0))
    finally:
        ex.world.close()


@pytest.mark.slow  # drives in a MuJoCo world: seconds
def test_a_second_look_at_the_same_part_stands_elsewhere_if_another_stand_off_shows_it() -> None:
    """A frame from where the robot already looked is what perception had (its arm hides the
    same part of the image): a look again at the same part of the top stands at another good
    stand-off, and a third goes to neither of the two."""
    ex = Executor(World(SCENE4, seed=0))
    try:
        top = ex.world.composed.furniture["table_2"]
        poses = []
        for _ in range(3):
            result = ex.navigate_to(target="table_2", view_xy_m=(top.x_m, top.y_m))
            assert result.success, result.reason
            poses.append(result.details["goal"])
            assert len(_uncovered(ex, "table_2")) <= 5, "each still shows most of the top"
        for i, j in ((0, 1), (0, 2), (1, 2)):
            assert np.hypot(poses[i][0] - poses[j][0], poses[i][1] - poses[j][1]) > 0.1
        assert [list(p) for p in ex.looked_from["table_2"]] == poses
        ex.reset()
        assert ex.looked_from == {}
    finally:
        ex.world.close()
