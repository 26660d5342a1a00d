"""What the simulator raises on purpose: an invalid scene file or catalog, and an unknown name.

They derive from the backends' shared refusals (`core/errors.py`), so a service answers them
with the codes every backend uses (`bad_request`, `unknown_name`).
"""

from __future__ import annotations

from core import errors


class SimulatorError(errors.BackendError):
    """Base of every error the simulator raises on purpose (`bad_request` over Zenoh)."""


class SceneError(SimulatorError):
    """A scene file or the catalog is invalid; the message names what exists instead."""


class UnknownNameError(SimulatorError, errors.UnknownNameError):
    """A request named an id that is not in the world; the message lists the known ids."""
