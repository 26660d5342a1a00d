"""The ABox journal: every accepted change, appended before it is acknowledged, replayed on start.

One JSON line per change (`{"api": ..., "payload": ...}`). Lines are written and flushed to the
operating system before the reply leaves, so a `kill -9` of the service loses nothing that was
acknowledged (a power cut may lose what the OS had not written yet; `fsync=True` covers that at
a cost per update). Loading a new semantic map starts a new world, so it truncates the journal.
"""

from __future__ import annotations

import logging
import os
import threading
from collections.abc import Iterator
from pathlib import Path

import msgspec

log = logging.getLogger(__name__)

MUTATING_APIS = frozenset({"map", "ingest", "state", "tell", "outcome", "task", "alternatives"})
"""The knowledge-base calls that change the ABox (task and alternatives create instances)."""


class Entry(msgspec.Struct, forbid_unknown_fields=True):
    api: str
    payload: msgspec.Raw


class Journal:
    """Append-only file of ABox changes."""

    def __init__(self, path: Path, fsync: bool = False) -> None:
        self.path = path
        self.fsync = fsync
        self._lock = threading.Lock()
        path.parent.mkdir(parents=True, exist_ok=True)
        self._file = path.open("ab")

    def append(self, api: str, payload: bytes) -> None:
        """Write one change; called on the Prolog thread right after the change is made."""
        line = b'{"api":"' + api.encode() + b'","payload":' + payload + b"}\n"
        with self._lock:
            if api == "map":
                self._file.truncate(0)
                self._file.seek(0)
            self._file.write(line)
            self._file.flush()
            if self.fsync:
                os.fsync(self._file.fileno())

    def close(self) -> None:
        with self._lock:
            self._file.close()


def replay_entries(path: Path) -> Iterator[tuple[str, bytes]]:
    """The journal's changes in order; a torn last line (killed mid-write) is skipped."""
    if not path.exists():
        return
    decoder = msgspec.json.Decoder(Entry)
    with path.open("rb") as handle:
        for number, line in enumerate(handle, start=1):
            if not line.strip():
                continue
            try:
                entry = decoder.decode(line)
            except msgspec.DecodeError:
                log.warning("journal %s line %d is torn; skipped", path, number)
                continue
            yield entry.api, bytes(entry.payload)
