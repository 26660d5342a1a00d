"""The executor's one exception base and its kinds."""

from __future__ import annotations

from services import backend


class ExecutorError(Exception):
    """Base of every error the executor raises on purpose."""


class SceneError(ExecutorError):
    """A scene file or the catalog is invalid; the message names what exists instead."""


class UnknownNameError(ExecutorError, backend.UnknownNameError):
    """A request named an id that is not in the world; the message lists the known ids."""


class BusyError(ExecutorError):
    """An action was requested while another one runs."""
