"""Seen, not assumed: a real run's recording opened in a real Rerun viewer (the web viewer in
headless Chromium) shows the layout the recorder sends and the robot in the 3D view."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from artprof.evaluation import pixels, screenshot
from artprof.system.runner import RunOptions, run_task
from tests.helpers.processes import dump_logs

pytestmark = [pytest.mark.integration, pytest.mark.slow]

WIDTH, HEIGHT = 1600, 1000
ROBOT_ARM_RGB = (242, 140, 26)
"""The arm links' colour in `simulator/assets/robot.xml` (0.95 0.55 0.1): the one
saturated orange of scene 1 (the tables and the box are paler, hue alike)."""
EXPECTED_VIEWS = {
    ("3D", "world"),
    ("2D", "robot camera"),
    ("2D", "overview camera"),
    ("TextDocument", "plan step"),
    ("TextLog", "plan events"),
    ("TextLog", "knowledge changes"),
    ("TimeSeries", "gripper, lids and drawers"),
}


@pytest.mark.timeout(420)
def test_a_run_recording_shows_the_robot_in_the_layout(tmp_path: Path) -> None:
    if screenshot.chromium_executable() is None:
        pytest.skip("no Chromium (scripts/setup.sh --dev installs it)")
    rrd = tmp_path / "scene1.rrd"
    summary = run_task(
        RunOptions(scene=1, record=rrd, log_dir=tmp_path / "logs", echo=None, seed=0)
    )
    if not summary["success"]:
        dump_logs(tmp_path / "logs")
    assert summary["success"], summary["reason"]
    out = tmp_path / "scene1.png"
    shot = screenshot.screenshot_rrd(
        rrd, out, screenshot.Shot(WIDTH, HEIGHT, timeout_s=300, expect_views=7)
    )
    img = pixels.read_png(out)
    assert img.shape[:2] == (HEIGHT, WIDTH)
    assert not pixels.looks_like_loading_screen(img), f"{out} is the loading screen"
    # the recorder's layout, not views the viewer placed itself
    assert shot.state is not None, shot.history[-5:]
    views = {(v.view_class, v.name) for v in shot.state.views}
    assert views == EXPECTED_VIEWS, views
    assert not [v for v in shot.state.views if v.reports], shot.state.views
    stats = pixels.busyness(img)
    assert stats.distinct_colours > 1000, f"{out}: {stats}"
    # the 3D view (left column, above the time series) draws the robot's orange arm links;
    # nowhere else on the left does that colour appear (the cameras are on the right)
    world_view = img[int(0.05 * HEIGHT) : int(0.72 * HEIGHT), : int(0.58 * WIDTH)]
    arm = pixels.shade_mask(world_view, ROBOT_ARM_RGB, hue_tolerance_deg=6, min_saturation=0.8)
    assert arm.sum() > 100, f"{out}: no robot arm in the 3D view ({arm.sum()} px)"
    # and the room around it: the floor fills a good part of the view
    floor = pixels.colour_mask(world_view, (145, 140, 130), tolerance=40)
    assert floor.mean() > 0.1, f"{out}: the floor covers {floor.mean():.0%} of the 3D view"
    # the robot camera's image is on the right, in its panel
    camera_panel = img[int(0.05 * HEIGHT) : int(0.4 * HEIGHT), int(0.6 * WIDTH) : int(0.8 * WIDTH)]
    assert len(np.unique(camera_panel.reshape(-1, 3), axis=0)) > 500
