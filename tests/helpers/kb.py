"""Calling the knowledge base's rules without a network: the `KB` callable the rule tests use."""

from __future__ import annotations

from typing import Any

from services.knowledge.prolog import PrologWorker


class KB:
    """Calls kb_api through the worker, as the service does, without a network."""

    def __init__(self, worker: PrologWorker) -> None:
        self.worker = worker

    def __call__(self, api: str, request: Any) -> dict[str, Any]:
        return self.worker.call(api, request)
