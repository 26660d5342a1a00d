"""What the `artprof` command line says when a command ends in an exception: at most three
lines saying what happened and what to do, and the exit code (2: nothing to talk to; 1: an
error reply or a bug). `Commands` is the top-level typer group that applies it; tracebacks only
with `artprof --debug`."""

from __future__ import annotations

from typing import Any

import typer
from typer.core import TyperGroup

from artprof.system.launcher import SERVICE_MODULES
from core import zenoh_helper as zh


def one_line(text: str) -> str:
    return " ".join(str(text).split())


def _up_command(endpoints: list[str]) -> str:
    """`artprof up`, with `--port` when the endpoint is a local one on another port."""
    for endpoint in endpoints:
        _, _, address = endpoint.partition("/")
        host, _, port = address.rpartition(":")
        if host in {"127.0.0.1", "localhost"} and port.isdigit():
            if int(port) != zh.DEFAULT_ROUTER_PORT:
                return f"artprof up --port {port}"
            break
    return "artprof up"


def error_lines(exc: BaseException) -> tuple[list[str], int]:
    """What to print for an exception that ends a command (at most three lines), and the code.

    No router -> 2, a service that does not answer -> 2, an `Error` reply -> 1, a bug -> 1.
    """
    if isinstance(exc, zh.NotConnectedError):
        where = ", ".join(dict.fromkeys(exc.endpoints)) or zh.DEFAULT_ROUTER_ENDPOINT
        lines = [
            f"error: no artprof system at {where} - start one with: {_up_command(exc.endpoints)}"
        ]
        if exc.config_path:
            lines.append(
                f"  (or the router refused the login or TLS settings of {exc.config_path})"
            )
        return lines, 2
    if isinstance(exc, zh.NoReplyError):
        if exc.services:
            return [f"error: {one_line(str(exc))} - start the system with: artprof up"], 2
        key = exc.key or "the request"
        service = next((p for p in key.split("/") if p in SERVICE_MODULES), None)
        who = f"the {service} service did not answer" if service else "nothing answered"
        return [f"error: {who} {key}: is it running? start the system with: artprof up"], 2
    if isinstance(exc, zh.RemoteError):
        error = exc.error
        hint = f" (hint: {one_line(error.hint)})" if error.hint else ""
        return [f"error: {error.code}: {one_line(error.message)}{hint}"], 1
    return [
        f"error: {type(exc).__name__}: {one_line(str(exc))} (run with --debug for the traceback)"
    ], 1


class Commands(TyperGroup):
    """The top-level group: an exception ends a command with `error_lines`, not a traceback."""

    def invoke(self, ctx: Any) -> Any:
        try:
            return super().invoke(ctx)
        except (typer.Exit, typer.Abort, typer.TyperException):
            raise  # exit codes, Ctrl-C, usage errors: typer's own handling
        except Exception as exc:
            if ctx.params.get("debug"):
                raise
            lines, code = error_lines(exc)
            for line in lines:
                typer.echo(line, err=True)
            raise typer.Exit(code) from exc


def startup_error_lines(exc: BaseException) -> list[str]:
    """A system that did not start, in three lines: what, the failing service's last log line,
    and where the logs are (the launcher's message carries the tail of that log)."""
    first, _, rest = str(exc).partition("\n")
    lines = [f"error: the system did not start: {first}"]
    tail = [line for line in rest.splitlines() if line.strip()]
    marks = [i for i, line in enumerate(tail) if line.startswith("--- last lines of ")]
    said = tail[marks[-1] + 1 :] if marks else tail  # the last log shown: its last line
    if said:
        lines.append(f"  {one_line(said[-1])[:300]}")
    if marks:
        logs = tail[marks[-1]].removeprefix("--- last lines of ").rstrip(":")
        lines.append(f"  logs: {logs}")
    return lines
