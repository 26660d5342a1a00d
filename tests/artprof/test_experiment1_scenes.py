"""Experiment 1's default scenes are files the simulator loads (no system started)."""

from __future__ import annotations

from artprof.system.experiment1 import EXPERIMENT1_SCENES
from simulator.scene import load_scene


def test_every_robot_has_a_scene_that_loads() -> None:
    assert set(EXPERIMENT1_SCENES) == {"youbot", "redbot"}
    for robot, path in EXPERIMENT1_SCENES.items():
        assert path.is_file(), f"{robot}: no {path}"
        assert load_scene(path).objects, f"{robot}: {path} has no objects"
