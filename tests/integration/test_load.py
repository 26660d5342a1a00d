"""Short load and soak runs of the knowledge service (the full ones are `bench/load/run.py`)."""

from __future__ import annotations

from collections.abc import Iterator
from pathlib import Path

import pytest

from artprof.system.launcher import Launcher
from bench.common import SCENE
from bench.load.run import load, soak
from core import zenoh_helper as zh
from schemas import knowledge as kn
from schemas.common import full_key
from tests.helpers.processes import running

pytestmark = [pytest.mark.integration, pytest.mark.slow]


@pytest.fixture()
def knowledge(tmp_path: Path) -> Iterator[Launcher]:
    with running(
        tmp_path, ["knowledge"], {"knowledge": ["--journal-path", str(tmp_path / "j.jsonl")]}
    ) as launcher:
        assert launcher.session is not None
        zh.call(launcher.session, full_key("artprof", kn.MAP_KEY), SCENE, kn.MapReply, 30)
        yield launcher


def test_eight_clients_at_once_get_every_answer_right(knowledge: Launcher) -> None:
    result = load(knowledge, clients=8, queries=250)
    assert result["errors"] == 0, result["first_errors"]
    assert result["loaded"]["n"] == 8 * 250


def test_a_100_hz_detection_stream_loses_nothing_and_memory_stays_bounded(
    knowledge: Launcher,
) -> None:
    result = soak(knowledge, rate_hz=100, seconds=15)
    assert result["lost"] == 0
    assert result["published"] >= 100 * 15 * 5 * 0.9
    # bounded: ten perception instances kept per object; the stated bound for a run is 100 MB
    assert result["rss_mb_max"] - result["rss_mb_first"] < 100
