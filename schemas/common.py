"""Messages and helpers shared by every channel: the `Error` reply and key building."""

from __future__ import annotations

from typing import Any, Final

import msgspec

DEFAULT_PREFIX: Final = "artprof"
"""Every key lives under this prefix; `artprof/<robot>` keeps two robots apart on one router."""

ALIVE_KEY: Final = "alive/{service}"
"""Liveliness token each service declares once it serves its queryables."""


class Error(msgspec.Struct, forbid_unknown_fields=True):
    """The reply of a queryable that could not answer: what was wrong and what would be right."""

    code: str
    """Machine-readable reason: `bad_request`, `unknown_name`, `busy`, `unsafe_goal`, ..."""
    message: str
    """One sentence a person can act on."""
    hint: str = ""
    """What would be accepted instead (the names that exist, the expected shape)."""
    details: dict[str, Any] = {}


class Ping(msgspec.Struct, forbid_unknown_fields=True):
    """Empty request for the `ping` queryables."""


class Pong(msgspec.Struct):
    """Reply of a `ping` queryable: the service is up and serving."""

    service: str
    pid: int
    uptime_s: float


def full_key(prefix: str, suffix: str) -> str:
    """Join the configured prefix and a channel suffix into one key expression."""
    prefix = prefix.strip("/")
    suffix = suffix.strip("/")
    return f"{prefix}/{suffix}" if prefix else suffix


json_encoder: Final = msgspec.json.Encoder()
"""One shared JSON encoder (msgspec encoders are thread safe)."""


def to_json(message: Any) -> bytes:
    """Encode a message as compact JSON."""
    return json_encoder.encode(message)
