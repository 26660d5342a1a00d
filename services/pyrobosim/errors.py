"""What the PyRoboSim backend raises for a request that is wrong (not for a failed action)."""

from __future__ import annotations


class PyRoboSimError(Exception):
    """Base of every error the backend raises on purpose; the service answers `bad_request`."""


class UnknownNameError(PyRoboSimError):
    """A request named an id that is not in the world; the message lists the known ids."""

    def __init__(self, kind: str, name: str, known: list[str]) -> None:
        super().__init__(f"unknown {kind} {name!r}; known: {', '.join(sorted(known)) or '(none)'}")
        self.kind = kind
        self.name = name
        self.known = sorted(known)


class WorldFileError(PyRoboSimError):
    """A world or mapping file is missing or invalid."""
