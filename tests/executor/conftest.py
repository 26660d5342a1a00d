"""Shared fixtures of the executor tests: worlds of the built-in scenes."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from services.executor.actions import Executor
from services.executor.scene import scene_path
from services.executor.world import World


def make_executor(scene: int, seed: int = 0) -> Executor:
    return Executor(World(scene_path(scene), seed=seed))


@pytest.fixture
def scene1() -> Iterator[Executor]:
    ex = make_executor(1)
    yield ex
    ex.world.close()
