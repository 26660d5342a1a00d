"""The executor's one exception base and its kinds."""

from __future__ import annotations


class ExecutorError(Exception):
    """Base of every error the executor raises on purpose."""


class SceneError(ExecutorError):
    """A scene file or the catalog is invalid; the message names what exists instead."""


class UnknownNameError(ExecutorError):
    """A request named an id that is not in the world; the message lists the known ids."""

    def __init__(self, kind: str, name: str, known: list[str]) -> None:
        super().__init__(f"unknown {kind} {name!r}; known: {', '.join(sorted(known)) or '(none)'}")
        self.kind = kind
        self.name = name
        self.known = sorted(known)


class BusyError(ExecutorError):
    """An action was requested while another one runs."""
