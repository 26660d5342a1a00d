"""The executor's one exception base and its kinds (a scene file's errors and unknown names are
the simulator's: `simulator/errors.py`)."""

from __future__ import annotations

from core import errors


class ExecutorError(errors.BackendError):
    """Base of every error the executor raises on purpose (`bad_request` over Zenoh)."""


class BusyError(ExecutorError, errors.BusyError):
    """An action was requested while another one runs."""
