"""How a process joins the Zenoh network: `ZenohOptions`, the shared command-line flags, and the
zenoh config they build.

Owns the flags every artprof program takes (`add_zenoh_arguments`, `options_from_args`), the
options of the embeddable router and of its clients, `make_config` (explicit endpoints, multicast
scouting off), `free_port` and the logging setup of a service process. Opening a session with
these options is `core.zenoh_helper.lifecycle`'s.
"""

from __future__ import annotations

import argparse
import json
import logging
import socket

import msgspec
import zenoh

from schemas.common import DEFAULT_PREFIX

DEFAULT_ROUTER_PORT = 7447
DEFAULT_ROUTER_ENDPOINT = f"tcp/127.0.0.1:{DEFAULT_ROUTER_PORT}"


class ZenohOptions(msgspec.Struct, forbid_unknown_fields=True):
    """How a process joins the Zenoh network."""

    mode: str = "client"
    """`client` (connect to a router, the default), `peer`, or `router`."""
    connect: list[str] = msgspec.field(default_factory=lambda: [DEFAULT_ROUTER_ENDPOINT])
    """Endpoints to connect to, e.g. `tcp/127.0.0.1:7447`."""
    listen: list[str] = msgspec.field(default_factory=list)
    """Endpoints to listen on; keep them on 127.0.0.1 unless you deploy across machines."""
    config_path: str | None = None
    """A zenoh JSON5 config file applied first; the flags above override it."""
    prefix: str = DEFAULT_PREFIX
    """Key prefix of this robot's channels."""


def add_zenoh_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the flags every artprof program takes (`--mode/--connect/--listen/--config/--prefix`)."""
    group = parser.add_argument_group("zenoh")
    group.add_argument("--mode", default="client", choices=["client", "peer", "router"])
    group.add_argument(
        "--connect",
        action="append",
        default=None,
        help=f"endpoint to connect to (repeatable; default {DEFAULT_ROUTER_ENDPOINT})",
    )
    group.add_argument("--listen", action="append", default=None, help="endpoint to listen on")
    group.add_argument("--config", default=None, help="zenoh JSON5 config file")
    group.add_argument(
        "--prefix", default=DEFAULT_PREFIX, help=f"key prefix (default {DEFAULT_PREFIX})"
    )


def options_from_args(ns: argparse.Namespace) -> ZenohOptions:
    """Build `ZenohOptions` from parsed `add_zenoh_arguments` flags."""
    return ZenohOptions(
        mode=ns.mode,
        connect=ns.connect if ns.connect is not None else [DEFAULT_ROUTER_ENDPOINT],
        listen=ns.listen or [],
        config_path=ns.config,
        prefix=ns.prefix,
    )


def make_config(options: ZenohOptions) -> zenoh.Config:
    """Zenoh config for the options: explicit endpoints, multicast scouting off."""
    config = zenoh.Config.from_file(options.config_path) if options.config_path else zenoh.Config()
    config.insert_json5("mode", json.dumps(options.mode))
    if options.connect:
        config.insert_json5("connect/endpoints", json.dumps(options.connect))
    if options.listen:
        config.insert_json5("listen/endpoints", json.dumps(options.listen))
    config.insert_json5("scouting/multicast/enabled", "false")
    if options.mode == "peer":
        config.insert_json5("scouting/gossip/enabled", "true")
    return config


def router_options(
    port: int, host: str = "127.0.0.1", config_path: str | None = None
) -> ZenohOptions:
    """Options of the embeddable router: listens on `host:port` only.

    With `config_path` (e.g. `deploy/zenoh/router.json5`) the file's authentication and access
    control apply; its listen endpoints are replaced by `host:port` and its `connect` endpoints
    (router-to-router links) are kept.
    """
    return ZenohOptions(
        mode="router", connect=[], listen=[f"tcp/{host}:{port}"], config_path=config_path
    )


def client_options(
    port: int,
    prefix: str = DEFAULT_PREFIX,
    host: str = "127.0.0.1",
    config_path: str | None = None,
) -> ZenohOptions:
    """Options of a client of the router at `host:port` (credentials from `config_path`)."""
    return ZenohOptions(
        mode="client", connect=[f"tcp/{host}:{port}"], prefix=prefix, config_path=config_path
    )


def free_port() -> int:
    """A TCP port that is free on 127.0.0.1 right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return int(sock.getsockname()[1])


def configure_logging(level: str | None = None) -> None:
    """Plain timestamped logging to stderr, level from the flag or INFO."""
    logging.basicConfig(
        level=(level or "INFO").upper(),
        format="%(asctime)s %(levelname)s %(name)s: %(message)s",
    )
