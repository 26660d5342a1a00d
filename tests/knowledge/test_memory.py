"""A knowledge-base call leaves nothing behind in the process: the service can answer for days."""

from __future__ import annotations

import os

from services.knowledge.prolog import PrologWorker
from tests.helpers.kb_world import SCENE_MAP

CALLS = 10_000
"""Enough that the old per-call leak (about 1.2 KB: the reply's text buffer, never released
without a string-buffer mark) grows the process by some 12 MB."""


def rss_mb() -> float:
    with open(f"/proc/{os.getpid()}/status") as status:
        for line in status:
            if line.startswith("VmRSS:"):
                return int(line.split()[1]) / 1024
    raise AssertionError("no VmRSS in /proc/self/status")


def test_many_calls_do_not_grow_the_process(worker: PrologWorker) -> None:
    worker.call("map", SCENE_MAP)
    request = {"class": "Table", "include_hidden": True}
    for _ in range(2_000):  # warm: stacks, tables and allocator pools reach their working size
        worker.call("instances", request)
    before = rss_mb()
    for _ in range(CALLS):
        reply = worker.call("instances", request)
    grown_mb = rss_mb() - before
    assert reply["instances"]  # the calls did answer
    assert grown_mb < 6.0, f"{CALLS} calls grew the process by {grown_mb:.1f} MB"
