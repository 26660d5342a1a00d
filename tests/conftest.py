"""Shared fixtures: one Prolog worker with the base ontology (one engine per test process)."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

from services.knowledge.prolog import PrologWorker
from services.knowledge.service import BASE_ONTOLOGIES


class KB:
    """Calls kb_api through the worker, as the service does, without a network."""

    def __init__(self, worker: PrologWorker) -> None:
        self.worker = worker

    def __call__(self, api: str, request: Any) -> dict[str, Any]:
        return self.worker.call(api, request)


@pytest.fixture(scope="session")
def worker() -> Iterator[PrologWorker]:
    w = PrologWorker()
    w.start()
    for path in BASE_ONTOLOGIES:
        w.call("load_ontology", {"path": str(path)})
    yield w
    w.close()


@pytest.fixture()
def kb(worker: PrologWorker) -> KB:
    return KB(worker)
