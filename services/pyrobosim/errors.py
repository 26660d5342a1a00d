"""What the PyRoboSim backend raises for a request that is wrong (not for a failed action)."""

from __future__ import annotations

from core import errors


class PyRoboSimError(errors.BackendError):
    """Base of every error the backend raises on purpose; the service answers `bad_request`."""


class UnknownNameError(PyRoboSimError, errors.UnknownNameError):
    """A request named an id that is not in the world; the message lists the known ids."""


class WorldFileError(PyRoboSimError):
    """A world or mapping file is missing or invalid."""
