"""Still scenes (perception's training renders): posed by hand, never stepped; and perception's
renders need nothing of the executor."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Iterator

import msgspec
import numpy as np
import pytest

from simulator import arm, names
from simulator.compose import compose
from simulator.scene import load_scene, scene_path
from simulator.still import StillScene
from tests.helpers.processes import REPO


def test_the_training_renders_import_no_executor_module() -> None:
    code = (
        "import sys\n"
        "import services.perception.synth, services.perception.train\n"
        "print(sorted(m for m in sys.modules if m.startswith('services.executor')))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], cwd=REPO, capture_output=True, text=True, check=True
    )
    assert out.stdout.strip() == "[]", out.stdout


@pytest.fixture
def still() -> Iterator[StillScene]:
    scene = load_scene(scene_path(3))  # the apple in box_1
    scene.furniture = [
        msgspec.structs.replace(f, open_fraction=1.0) if f.id == "box_1" else f
        for f in scene.furniture
    ]
    s = StillScene(compose(scene, seed=None), names.ROBOT_CAMERA, 160, 120)
    yield s
    s.close()


def test_a_still_scene_opens_what_the_scene_opens_and_poses_the_robot_by_hand(
    still: StillScene,
) -> None:
    lid = still.ids.articulations["box_1"]
    assert still.data.qpos[lid.qpos_adr] == pytest.approx(lid.range_max)
    still.set_open_fraction("drawer_1", 0.5)
    drawer = still.ids.articulations["drawer_1"]
    assert still.data.qpos[drawer.qpos_adr] == pytest.approx(drawer.qpos_at(0.5))
    before = still.world_T_camera().copy()
    still.pose_robot((0.5, -0.2, 0.3), arm.carry_q())
    after = still.world_T_camera()
    assert not np.allclose(before, after)  # the mast camera moved with the base
    assert np.allclose(after[:3, :3] @ after[:3, :3].T, np.eye(3))
    assert still.data.time == 0.0  # nothing stepped


def test_a_still_scene_labels_its_geoms_by_entity_and_renders_three_passes(
    still: StillScene,
) -> None:
    still.pose_robot((-0.2, 0.0, 0.0), arm.carry_q())
    entities = set(still.entity_of_geom().values())
    assert {"table_1", "box_1", "cabinet_1", "drawer_1", "apple_1"} <= entities
    frame = still.render(with_depth=True)
    assert frame.rgb.shape == (120, 160, 3) and frame.depth_m.shape == (120, 160)
    assert frame.segmentation.shape == (120, 160, 2)
    assert float(frame.depth_m.max()) > 0.0
    k = still.intrinsics()
    assert (k.width, k.height, k.cx, k.cy) == (160, 120, 80.0, 60.0)
