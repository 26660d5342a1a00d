"""Shared fixtures: one Prolog worker with the base ontology (one engine per test process)."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from services.knowledge.prolog import PrologWorker
from services.knowledge.service import BASE_ONTOLOGIES
from tests.helpers.kb import KB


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
