"""A recording in the Rerun viewer: find the `rerun` executable and serve a `.rrd` to the web
viewer on the loopback interface (`serve_web`), for `artprof view` and for the screenshots of
`artprof.evaluation.screenshot`.

`serve_web` runs `rerun --serve-web` (the web viewer over HTTP) in a process group of its own and
hands it the recording either as a file this process serves over HTTP (the default: the viewer
then knows when it has read all of it) or through rerun's gRPC proxy.
"""

from __future__ import annotations

import contextlib
import http.server
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO, Any, Literal
from urllib.parse import quote

HOST = "127.0.0.1"

Theme = Literal["light", "dark"]
"""The viewer follows the browser's colour scheme unless told; headless Chromium is light."""


class ViewerError(RuntimeError):
    """The viewer could not be served, or never showed the recording."""


# --------------------------------------------------------------------------- executables


def rerun_executable() -> str | None:
    """The `rerun` CLI of this interpreter's environment (beside `sys.executable`), else PATH's."""
    beside = Path(sys.executable).parent / ("rerun.exe" if os.name == "nt" else "rerun")
    if beside.is_file() and os.access(beside, os.X_OK):
        return str(beside)
    return shutil.which("rerun")


# --------------------------------------------------------------------------- processes, ports


def free_port() -> int:
    """A TCP port on the loopback interface that nothing listens on right now."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind((HOST, 0))
        port: int = s.getsockname()[1]
        return port


def port_in_use(port: int, host: str = HOST) -> bool:
    """Something holds `port` on `host` (it cannot be bound now)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((host, port))
        except OSError:
            return True
    return False


def port_open(port: int, host: str = HOST) -> bool:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.settimeout(0.5)
        return s.connect_ex((host, port)) == 0


def log_tail(path: Path, max_chars: int = 4000) -> str:
    try:
        text = path.read_text(errors="replace")
    except OSError:
        return "(no log)"
    return text[-max_chars:] if text.strip() else "(empty log)"


def kill_group(proc: subprocess.Popen[bytes], grace_s: float = 5.0) -> None:
    """SIGTERM the process group `proc` leads (it was started with a session of its own), wait,
    then SIGKILL whatever is left."""
    if proc.poll() is None:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(proc.pid, signal.SIGTERM)
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=grace_s)
    # The leader may have exited while children of its group live on (rerun's Python wrapper
    # runs the real binary as a child); the group id stays valid while any member does.
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.killpg(proc.pid, signal.SIGKILL)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=grace_s)


def spawn(cmd: Sequence[str], log: IO[bytes]) -> subprocess.Popen[bytes]:
    return subprocess.Popen(
        list(cmd),
        stdin=subprocess.DEVNULL,
        stdout=log,
        stderr=subprocess.STDOUT,
        start_new_session=True,  # its own process group, so all of it can be ended together
    )


# --------------------------------------------------------------------------- serving a recording


Via = Literal["http", "grpc"]
"""How `serve_web` hands the recording to the viewer: as a file over HTTP (the viewer reports it
as loading until it has read the whole file), or through rerun's gRPC proxy (`rerun --serve-web
RUN.rrd`: the viewer streams it in as if live, and cannot tell when it has all of it; for a run
of many MB `screenshot` then waits for the picture to stop changing, which at full size takes
several times longer)."""


def viewer_url(
    web_port: int,
    data_url: str,
    *,
    theme: Theme | None = None,
    hide_welcome_screen: bool = True,
) -> str:
    """The URL that opens the web viewer on port `web_port` on the recording at `data_url`.

    `data_url` is an `http://.../x.rrd` file or a gRPC proxy, `rerun+http://127.0.0.1:Q/proxy`
    (rerun 0.41 prints `http://127.0.0.1:P?url=rerun%2Bhttp%3A%2F%2Flocalhost%3AQ%2Fproxy`; use
    127.0.0.1, the server binds IPv4 only). `hide_welcome_screen` keeps the viewer from fetching
    the examples list, which fails offline with a toast in the picture.
    """
    url = f"http://{HOST}:{web_port}/?url={quote(data_url, safe='')}"
    if theme is not None:
        url += f"&theme={theme}"
    if hide_welcome_screen:
        url += "&hide_welcome_screen"
    return url


class _FileServer(http.server.ThreadingHTTPServer):
    daemon_threads = True
    block_on_close = False


def _file_handler(path: Path, url_path: str) -> type[http.server.BaseHTTPRequestHandler]:
    class Handler(http.server.BaseHTTPRequestHandler):
        """Serves the one file at `url_path`, readable from any origin (the viewer's page is
        on another port)."""

        def _head(self) -> bool:
            if self.path.split("?")[0] != url_path:
                self.send_error(404)
                return False
            self.send_response(200)
            self.send_header("Access-Control-Allow-Origin", "*")
            self.send_header("Content-Type", "application/octet-stream")
            self.send_header("Content-Length", str(path.stat().st_size))
            self.end_headers()
            return True

        def do_HEAD(self) -> None:
            self._head()

        def do_GET(self) -> None:
            if self._head():
                with path.open("rb") as f, contextlib.suppress(ConnectionError):
                    shutil.copyfileobj(f, self.wfile, 1 << 20)

        def log_message(self, format: str, *args: Any) -> None:
            pass

    return Handler


@contextlib.contextmanager
def serve_file(path: Path, port: int | None = None) -> Iterator[str]:
    """Serve one file over HTTP on the loopback interface (a thread of this process, CORS open);
    yield its URL."""
    name = "recording.rrd"
    server = _FileServer((HOST, port or 0), _file_handler(Path(path), f"/{name}"))
    thread = threading.Thread(target=server.serve_forever, name="artprof-rrd-http", daemon=True)
    thread.start()
    try:
        yield f"http://{HOST}:{server.server_address[1]}/{name}"
    finally:
        server.shutdown()
        server.server_close()
        thread.join(timeout=5)


@contextlib.contextmanager
def serve_web(
    rrd: Path,
    web_port: int | None = None,
    data_port: int | None = None,
    *,
    via: Via = "http",
    theme: Theme | None = None,
    timeout_s: float = 60.0,
    log_path: Path | None = None,
    server_memory_limit: str | None = None,
) -> Iterator[str]:
    """Serve `rrd` to the Rerun web viewer on the loopback interface; yield the viewer's URL.

    `rerun --serve-web` hosts the viewer on `web_port`. With `via="http"` this process serves
    the file on `data_port`; with `via="grpc"` rerun's own gRPC proxy serves it there
    (`--port`; buffered up to `server_memory_limit`, rerun's default 1GiB). Ports left out are
    picked free. rerun runs in its own process group, logging to `log_path` (a temporary file if
    not given), and is killed, group and all, on exit. Raises `ViewerError` with rerun's log if
    it exits or its ports do not open within `timeout_s`.
    """
    rrd = Path(rrd)
    if not rrd.is_file():
        raise ViewerError(f"no recording at {rrd}")
    exe = rerun_executable()
    if exe is None:
        raise ViewerError("no `rerun` executable (pip install rerun-sdk)")
    web_port = free_port() if web_port is None else web_port
    with contextlib.ExitStack() as stack:
        cmd = [exe, "--serve-web", "--bind", HOST, "--web-viewer-port", str(web_port)]
        ports = [web_port]
        if via == "http":
            data_url = stack.enter_context(serve_file(rrd, data_port))
            cmd.append(data_url)  # a URL the web viewer opens itself: rerun serves no gRPC
        else:
            data_port = free_port() if data_port is None else data_port
            data_url = f"rerun+http://{HOST}:{data_port}/proxy"
            cmd += ["--port", str(data_port), str(rrd)]
            ports.append(data_port)
        if server_memory_limit is not None:
            cmd += ["--server-memory-limit", server_memory_limit]
        if log_path is None:
            tmp = stack.enter_context(tempfile.TemporaryDirectory(prefix="artprof-rerun-"))
            log_path = Path(tmp) / "rerun-serve-web.log"
        log = stack.enter_context(log_path.open("wb"))
        proc = spawn(cmd, log)
        stack.callback(kill_group, proc)
        deadline = time.monotonic() + timeout_s
        while not all(port_open(p) for p in ports):
            if proc.poll() is not None:
                raise ViewerError(
                    f"`{' '.join(cmd)}` exited with {proc.returncode}:\n{log_tail(log_path)}"
                )
            if time.monotonic() > deadline:
                raise ViewerError(
                    f"`{' '.join(cmd)}`: ports {ports} not open after {timeout_s:.0f} s:\n"
                    f"{log_tail(log_path)}"
                )
            time.sleep(0.1)
        yield viewer_url(web_port, data_url, theme=theme)
