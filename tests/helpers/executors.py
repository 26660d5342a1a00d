"""Executors on the built-in scenes, for the action tests that need a world of their own."""

from __future__ import annotations

from collections.abc import Iterator

from services.executor.actions import Executor
from simulator.scene import load_scene, scene_path
from simulator.world import World


def make_executor(scene: int, seed: int = 0) -> Executor:
    """An executor on built-in scene `scene` (1-4) drawn with jitter seed `seed`; close its
    world when done."""
    return Executor(World(scene_path(scene), seed=seed))


def executor_on_file(scene_file: str, seed: int = 0) -> Iterator[Executor]:
    """An executor on a scene file, closed after use (`yield from` it in a fixture)."""
    ex = Executor(World(load_scene(scene_file), seed=seed))
    try:
        yield ex
    finally:
        ex.world.close()


def object_at(w: World, obj: str) -> tuple[float, float, float]:
    """Stand-in for perception's estimate: the object's centre from the simulator."""
    p = w.object_position_m(obj)
    return (float(p[0]), float(p[1]), float(p[2]))
