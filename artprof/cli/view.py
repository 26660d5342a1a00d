"""`artprof view RUN.rrd`: a recording in the Rerun viewer, the native one where there is a
display, otherwise the web viewer served on 127.0.0.1 until Ctrl-C."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import threading
from pathlib import Path
from typing import Annotated

import typer

from artprof.cli.errors import one_line
from artprof.viewer import server as viewer

RERUN_REQUIREMENT = "rerun-sdk==0.41.0"
"""What `pip install` needs for `artprof view` (the version pyproject.toml pins)."""


def _has_display() -> bool:
    if sys.platform in {"darwin", "win32"}:
        return True
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))


def _until_signalled() -> None:
    """Block until Ctrl-C or SIGTERM."""
    stop = threading.Event()
    handlers = {
        signum: signal.signal(signum, lambda *_: stop.set())
        for signum in (signal.SIGINT, signal.SIGTERM)
    }
    try:
        stop.wait()
    finally:
        for signum, handler in handlers.items():
            signal.signal(signum, handler)


def view(
    recording: Annotated[
        Path, typer.Argument(metavar="RUN.rrd", help="a recording of `artprof run --record`")
    ],
    web: Annotated[
        bool, typer.Option("--web", help="serve the web viewer (the default with no display)")
    ] = False,
    web_port: Annotated[
        int, typer.Option("--web-port", min=1, max=65535, help="web viewer HTTP port")
    ] = 9090,
    data_port: Annotated[
        int, typer.Option("--data-port", min=1, max=65535, help="port the recording is served on")
    ] = 9876,
) -> None:
    """Open a recording in the Rerun viewer; serve the web viewer when there is no display."""
    if not recording.is_file():
        typer.echo(f"error: no recording at {recording}", err=True)
        raise typer.Exit(2)
    exe = viewer.rerun_executable()
    if exe is None:
        typer.echo("error: the Rerun viewer (`rerun`) is not installed", err=True)
        typer.echo(f"install it with: pip install {RERUN_REQUIREMENT}", err=True)
        raise typer.Exit(2)
    if not web and _has_display():
        # its own process group: the `rerun` script runs the viewer binary as its child
        child = subprocess.Popen([exe, str(recording)], start_new_session=True)
        try:
            raise typer.Exit(child.wait())
        except KeyboardInterrupt:
            raise typer.Exit(130) from None
        finally:
            viewer.kill_group(child)
    for port, flag in ((web_port, "--web-port"), (data_port, "--data-port")):
        if viewer.port_in_use(port):
            typer.echo(
                f"error: port {port} is in use on 127.0.0.1; pick another with {flag}", err=True
            )
            raise typer.Exit(2)
    why = "" if web else " (no display)"
    try:
        with viewer.serve_web(recording, web_port, data_port) as url:
            typer.echo(f"serving {recording} in the Rerun web viewer{why}; open in a browser:")
            typer.echo(url)
            typer.echo("Ctrl-C stops it")
            sys.stdout.flush()
            _until_signalled()
    except viewer.ViewerError as exc:
        typer.echo(f"error: the Rerun web viewer did not start: {one_line(str(exc))}", err=True)
        raise typer.Exit(2) from exc
