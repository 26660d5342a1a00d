"""Executors on the built-in scenes, for the action tests that need a world of their own."""

from __future__ import annotations

from services.executor.actions import Executor
from simulator.scene import scene_path
from simulator.world import World


def make_executor(scene: int, seed: int = 0) -> Executor:
    """An executor on built-in scene `scene` (1-4) drawn with jitter seed `seed`; close its
    world when done."""
    return Executor(World(scene_path(scene), seed=seed))
