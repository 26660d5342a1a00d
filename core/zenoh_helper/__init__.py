"""The one Zenoh helper every service and the CLI share: `from core import zenoh_helper as zh`.

This package re-exports its three modules, one concept each, so that callers use `zh.X`:

- `options`: how a process joins the network (`ZenohOptions`, the shared flags, the zenoh
  config, router and client options, `free_port`, `configure_logging`);
- `query`: typed requests and replies (`decode_request`, `answer`, `Served` with its `Dispatch`,
  `inline`, `Admit` and `ErrorMapper`, `call`, `call_raw`, `RequestError`, `RemoteError`,
  `NoReplyError`, `publish_json`, `decode_sample`, `has_subscribers`, `MSGPACK`);
- `lifecycle`: sessions and readiness (`open_session`, `NotConnectedError`, `embedded_router`,
  liveliness tokens, `wait_alive`, `serve_until_signalled`).

Readiness is by liveliness tokens, never by sleeping; a bad request gets an `Error` reply.
Patch a name where it is looked up: `zh.call` as the CLI and services call it, and a module's
own name (`core.zenoh_helper.lifecycle.make_config`) for the helper's internal calls.
"""

from __future__ import annotations

from core.zenoh_helper.lifecycle import (
    NotConnectedError,
    Service,
    alive_key,
    alive_services,
    declare_alive,
    embedded_router,
    open_session,
    serve_until_signalled,
    wait_alive,
)
from core.zenoh_helper.options import (
    DEFAULT_ROUTER_ENDPOINT,
    DEFAULT_ROUTER_PORT,
    ZenohOptions,
    add_zenoh_arguments,
    client_options,
    configure_logging,
    free_port,
    make_config,
    options_from_args,
    router_options,
)
from core.zenoh_helper.query import (
    MAX_REQUEST_BYTES,
    MSGPACK,
    Admit,
    Dispatch,
    ErrorMapper,
    Handler,
    NoReplyError,
    RemoteError,
    Rep,
    Req,
    RequestError,
    Served,
    answer,
    call,
    call_raw,
    decode_request,
    decode_sample,
    has_subscribers,
    inline,
    publish_json,
    query_parameters,
    reply_error,
    reply_ok,
)

__all__ = [
    "DEFAULT_ROUTER_ENDPOINT",
    "DEFAULT_ROUTER_PORT",
    "MAX_REQUEST_BYTES",
    "MSGPACK",
    "Admit",
    "Dispatch",
    "ErrorMapper",
    "Handler",
    "NoReplyError",
    "NotConnectedError",
    "RemoteError",
    "Rep",
    "Req",
    "RequestError",
    "Served",
    "Service",
    "ZenohOptions",
    "add_zenoh_arguments",
    "alive_key",
    "alive_services",
    "answer",
    "call",
    "call_raw",
    "client_options",
    "configure_logging",
    "declare_alive",
    "decode_request",
    "decode_sample",
    "embedded_router",
    "free_port",
    "has_subscribers",
    "inline",
    "make_config",
    "open_session",
    "options_from_args",
    "publish_json",
    "query_parameters",
    "reply_error",
    "reply_ok",
    "router_options",
    "serve_until_signalled",
    "wait_alive",
]
