"""Shared fixtures of the executor tests: worlds of the built-in scenes."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from services.executor.actions import Executor
from tests.helpers.executors import make_executor


@pytest.fixture
def scene1() -> Iterator[Executor]:
    ex = make_executor(1)
    yield ex
    ex.world.close()
