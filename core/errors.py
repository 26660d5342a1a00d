"""The refusals every backend raises on purpose for a request it will not carry out: a bad
request, an unknown name, a second action while one runs. Plain exceptions with no dependency,
so the simulator and both executors share them; `services/backend.py` maps them to the `Error`
codes of a reply (`ERROR_CODES`).
"""

from __future__ import annotations


class BackendError(Exception):
    """Base of what a backend raises on purpose for a request it refuses: `bad_request`."""


class UnknownNameError(BackendError):
    """A request named an id that is not in the world; the message lists the known ids."""

    def __init__(self, kind: str, name: str, known: list[str]) -> None:
        super().__init__(f"unknown {kind} {name!r}; known: {', '.join(sorted(known)) or '(none)'}")
        self.kind = kind
        self.name = name
        self.known = sorted(known)


class BusyError(BackendError):
    """An action was requested while another one runs (raised by a simulator's own guard)."""
