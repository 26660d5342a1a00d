"""How an `artprof` command talks to a running system: one client session, one typed request.

Owns the options every querying command shares (`--connect`, `--prefix`, `--json`, `--timeout`,
the `--config` zenoh client file) and `Client`, the small context object that carries that
config file from where it is given (`artprof kb --config`, `artprof detect --config`) to the
request, instead of module-level state. `print_reply` prints a reply as text or as JSON.
`query_command` declares a command of a group with the four shared options after its own and
hands it a `Query`: those options with the group's `Client`, to send its request and print the
reply.
"""

from __future__ import annotations

import inspect
import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, TypeVar

import msgspec
import typer
import zenoh

from core import zenoh_helper as zh
from schemas.common import DEFAULT_PREFIX, full_key

R = TypeVar("R")

ConnectOpt = Annotated[
    list[str] | None,
    typer.Option("--connect", help=f"router endpoint (default {zh.DEFAULT_ROUTER_ENDPOINT})"),
]
PrefixOpt = Annotated[str, typer.Option("--prefix", help="key prefix")]
JsonOpt = Annotated[bool, typer.Option("--json", help="print the reply as JSON")]
TimeoutOpt = Annotated[float, typer.Option("--timeout", help="seconds to wait for the reply")]
ClientConfigOpt = Annotated[
    Path | None,
    typer.Option(
        "--config", exists=True, dir_okay=False, help="zenoh JSON5 client config (logins, TLS)"
    ),
]


@dataclass(frozen=True)
class Client:
    """What a command needs to reach the services besides its own flags: the zenoh client
    config file (logins, TLS), if one was given."""

    config_path: Path | None = None

    @staticmethod
    def of(ctx: typer.Context) -> Client:
        """The `Client` a group callback put on the context (`ctx.obj`), else a plain one."""
        return ctx.find_object(Client) or Client()

    def session(self, connect: list[str] | None, prefix: str) -> zenoh.Session:
        """A client session to `connect` (default the local router); raises
        `zh.NotConnectedError` when no router is there."""
        options = zh.ZenohOptions(
            mode="client",
            connect=connect or [zh.DEFAULT_ROUTER_ENDPOINT],
            prefix=prefix,
            config_path=str(self.config_path) if self.config_path is not None else None,
        )
        return zh.open_session(options)

    def request(
        self,
        suffix: str,
        request: Any,
        reply_type: type[Any],
        connect: list[str] | None,
        prefix: str,
        timeout_s: float,
    ) -> Any:
        """Send one request to `prefix/suffix` in a session of its own; the typed reply."""
        session = self.session(connect, prefix)  # no router: NotConnectedError, see error_lines
        try:
            key = full_key(prefix, suffix)
            return zh.call(session, key, request, reply_type, timeout_s=timeout_s)
        finally:
            session.close()


def print_reply(reply: Any, as_json: bool, text: str) -> None:
    """Print `text`, or the reply itself as indented JSON with `--json`."""
    if as_json:
        typer.echo(json.dumps(msgspec.to_builtins(reply), indent=2))
    else:
        typer.echo(text)


@dataclass(frozen=True)
class Query:
    """What a `query_command` gets besides its own flags: the group's `Client` and the shared
    `--connect`, `--prefix`, `--json` and `--timeout`."""

    client: Client
    connect: list[str] | None
    prefix: str
    as_json: bool
    timeout_s: float

    def request(self, suffix: str, request: Any, reply_type: type[R]) -> R:
        """`Client.request` with the shared flags: the typed reply from `prefix/suffix`."""
        reply: R = self.client.request(
            suffix, request, reply_type, self.connect, self.prefix, self.timeout_s
        )
        return reply

    def print(self, reply: Any, text: str) -> None:
        """`print_reply` with `--json`."""
        print_reply(reply, self.as_json, text)


_QUERY_OPTIONS = [
    inspect.Parameter(name, inspect.Parameter.KEYWORD_ONLY, default=default, annotation=option)
    for name, option, default in (
        ("connect", ConnectOpt, None),
        ("prefix", PrefixOpt, DEFAULT_PREFIX),
        ("as_json", JsonOpt, False),
        ("timeout", TimeoutOpt, 15.0),
    )
]
"""The shared options, in the order `Query` takes them, as parameters typer reads."""

_CONTEXT = inspect.Parameter(
    "ctx", inspect.Parameter.POSITIONAL_OR_KEYWORD, annotation=typer.Context
)


def query_command(
    app: typer.Typer, name: str
) -> Callable[[Callable[..., None]], Callable[..., None]]:
    """Declare `command(query, <its own arguments and options>)` as `app`'s command `name`: the
    command line takes its own parameters, then `--connect --prefix --json --timeout`, and the
    command gets those four with the `Client` of the context as a `Query`."""

    def declare(command: Callable[..., None]) -> Callable[..., None]:
        own = list(inspect.signature(command, eval_str=True).parameters.values())[1:]

        def run(ctx: typer.Context, **flags: Any) -> None:
            shared = [flags.pop(option.name) for option in _QUERY_OPTIONS]
            command(Query(Client.of(ctx), *shared), **flags)

        run.__signature__ = inspect.Signature([_CONTEXT, *own, *_QUERY_OPTIONS])  # type: ignore[attr-defined]
        run.__doc__ = command.__doc__
        app.command(name)(run)
        return command

    return declare
