"""The MuJoCo robot's battery model (`[robot.battery]`): spent by driving and by actions,
charged at a charger's stand-off, published in the state and the map; off by default."""

from __future__ import annotations

import msgspec
import pytest

from services.executor.actions import Executor
from simulator.errors import SceneError
from simulator.scene import BatterySpec, load_scene, scene_path
from simulator.world import World


def scene4_with_battery(spec: BatterySpec) -> World:
    """Scene 4 with the battery `spec` and a charger at table_1."""
    scene = load_scene(scene_path(4))
    robot = msgspec.structs.replace(scene.robot, battery=spec)
    furniture = [
        msgspec.structs.replace(f, charger=True) if f.id == "table_1" else f
        for f in scene.furniture
    ]
    return World(msgspec.structs.replace(scene, robot=robot, furniture=furniture), seed=1)


def test_driving_and_acting_spend_the_charge_and_charging_fills_it_where_the_charger_is() -> None:
    spec = BatterySpec(start_pct=40.0, use_pct_per_m=5.0, use_pct_per_action={"open": 3.0})
    ex = Executor(scene4_with_battery(spec))
    assert ex.snapshot().battery_pct == 40.0
    smap = ex.semantic_map()
    assert smap.battery is not None and smap.battery.use_pct_per_m == 5.0
    assert [e.id for e in smap.entities if e.charger] == ["table_1"]
    drive = ex.navigate_to("drawer_1")
    assert drive.success
    used = drive.details["battery_used_pct"]
    assert used == pytest.approx(40.0 - ex.snapshot().battery_pct)
    assert 5.0 < used < 5.0 * 4.0, "the path from the start to the cabinet is 1-4 m"
    opened = ex.open("drawer_1")
    assert opened.success and opened.details["battery_used_pct"] == pytest.approx(3.0)
    far = ex.charge("table_1")
    assert not far.success and far.code == "not_reachable"
    assert ex.navigate_to("table_1").success
    t0, before = ex.world.time_s, ex.snapshot().battery_pct
    assert before is not None and before < 40.0
    charged = ex.charge("table_1")
    assert charged.success and ex.snapshot().battery_pct == 100.0
    # the charge's own time, and the arm's unstow and stow around it
    charge_s = (100.0 - before) / spec.charge_pct_per_s
    assert charge_s <= ex.world.time_s - t0 <= charge_s + 3.0


def test_an_empty_battery_refuses_every_action_but_charging_before_anything_moves() -> None:
    ex = Executor(scene4_with_battery(BatterySpec(start_pct=3.0, use_pct_per_m=5.0)))
    assert ex.navigate_to("box_1").success  # it may run down on the way
    assert ex.snapshot().battery_pct == 0.0
    pose = ex.robot.base_pose()
    refused = ex.navigate_to("table_1")
    assert not refused.success and refused.code == "out_of_battery"
    assert ex.robot.base_pose() == pose


def test_a_scene_without_a_battery_has_none_and_a_bad_model_is_refused() -> None:
    ex = Executor(World(load_scene(scene_path(4)), seed=1))
    assert ex.snapshot().battery_pct is None and ex.semantic_map().battery is None
    with pytest.raises(SceneError, match="names no action: fly"):
        Executor(scene4_with_battery(BatterySpec(use_pct_per_action={"fly": 1.0})))
