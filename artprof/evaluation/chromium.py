"""Headless Chromium, driven over the Chrome DevTools protocol, for looking at the web viewer.

Owns finding the browser (`chromium_executable`: `$ARTPROF_CHROMIUM` or the first on PATH), its
command line (`chromium_command`: WebGL on SwiftShader, no GPU, no display, DevTools on a port
it picks), the page's DevTools websocket once it is up (`devtools_page`), and `DevTools`, a
minimal synchronous client on that page: commands, JS evaluation, viewport, PNG captures, and
the Rerun viewer's page probe and Viewer Control API. `artprof.evaluation.screenshot` decides
with these when the viewer has loaded a recording.
"""

from __future__ import annotations

import base64
import contextlib
import json
import os
import shutil
import subprocess
import time
import urllib.request
from pathlib import Path
from typing import Any

from artprof.evaluation.viewer_state import (
    PAGE_PROBE_JS,
    VIEWER_CONTROL_JS,
    PageProbe,
    encode_field,
    parse_probe,
    parse_viewer_logs,
)
from artprof.viewer.server import ViewerError

HOST = "127.0.0.1"

CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")

CHROMIUM_FLAGS = (
    "--headless=new",
    # WebGL on the CPU: the viewer renders with wgpu on WebGL2, which SwiftShader provides.
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-quic",
    "--disable-extensions",
    "--disable-dev-shm-usage",
    "--hide-scrollbars",
    "--mute-audio",
)


def chromium_executable() -> str | None:
    """`$ARTPROF_CHROMIUM` if set, else the first Chromium or Chrome on PATH (Debian's is
    `chromium`)."""
    override = os.environ.get("ARTPROF_CHROMIUM")
    if override:
        return override if Path(override).is_file() else shutil.which(override)
    for name in CHROMIUM_NAMES:
        found = shutil.which(name)
        if found:
            return found
    return None


def chromium_command(executable: str, user_data_dir: Path, width: int, height: int) -> list[str]:
    """The headless Chromium command line `screenshot` runs (DevTools on a port it picks)."""
    cmd = [executable, *CHROMIUM_FLAGS]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--no-sandbox")  # Chromium refuses to run as root with its sandbox
    cmd += [
        f"--user-data-dir={user_data_dir}",
        "--remote-debugging-address=127.0.0.1",
        "--remote-debugging-port=0",  # Chromium picks a free one and writes DevToolsActivePort
        f"--window-size={width},{height}",
        "about:blank",
    ]
    return cmd


# --------------------------------------------------------------------------- DevTools protocol


class DevTools:
    """A minimal Chrome DevTools protocol client on one page's websocket (synchronous); a
    context manager."""

    def __init__(self, ws_url: str, timeout_s: float = 60.0) -> None:
        self.ws_url = ws_url
        self.timeout_s = timeout_s
        self._next_id = 0
        self._stack = contextlib.ExitStack()

    def __enter__(self) -> DevTools:
        from websockets.sync.client import connect

        self._ws = self._stack.enter_context(
            connect(self.ws_url, max_size=None, open_timeout=self.timeout_s)
        )
        return self

    def __exit__(self, *exc: object) -> None:
        with contextlib.suppress(Exception):
            self._stack.close()

    def call(self, method: str, timeout_s: float | None = None, **params: Any) -> dict[str, Any]:
        """Send one command, return its `result`; events in between are dropped."""
        self._next_id += 1
        msg_id = self._next_id
        self._ws.send(json.dumps({"id": msg_id, "method": method, "params": params}))
        deadline = time.monotonic() + (self.timeout_s if timeout_s is None else timeout_s)
        while True:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError(f"DevTools {method}: no answer")
            msg = json.loads(self._ws.recv(timeout=left))
            if msg.get("id") == msg_id:
                if "error" in msg:
                    raise ViewerError(f"DevTools {method}: {msg['error']}")
                result: dict[str, Any] = msg.get("result", {})
                return result

    def evaluate(self, expression: str, timeout_s: float | None = None) -> Any:
        """The value of a JS expression in the page (a promise is awaited)."""
        result = self.call(
            "Runtime.evaluate",
            timeout_s,
            expression=expression,
            returnByValue=True,
            awaitPromise=True,
        )
        if "exceptionDetails" in result:
            raise ViewerError(f"page script failed: {result['exceptionDetails'].get('text')}")
        return result.get("result", {}).get("value")

    def set_viewport(self, width: int, height: int) -> None:
        self.call(
            "Emulation.setDeviceMetricsOverride",
            width=width,
            height=height,
            deviceScaleFactor=1,
            mobile=False,
        )

    def capture_png(self, timeout_s: float | None = None) -> bytes:
        result = self.call("Page.captureScreenshot", timeout_s, format="png")
        return base64.b64decode(result["data"])

    def probe(self, timeout_s: float | None = None) -> PageProbe:
        """Ask the viewer page how it is doing; a page that does not answer is not started."""
        try:
            return parse_probe(str(self.evaluate(PAGE_PROBE_JS, timeout_s)))
        except (ViewerError, ValueError) as e:  # e.g. the page is still navigating
            return PageProbe(text=f"(no answer from the page: {e})")

    def viewer_control(self, request: bytes, timeout_s: float | None = None) -> bytes:
        """One Viewer Control operation (an encoded `ViewerControlRequest`) in the web viewer;
        the encoded `ViewerControlResponse`."""
        answer = self.evaluate(VIEWER_CONTROL_JS % base64.b64encode(request).decode(), timeout_s)
        if not isinstance(answer, str) or answer.startswith("ERR"):
            raise ViewerError(f"viewer control failed: {answer}")
        return base64.b64decode(answer)

    def viewer_logs(self, timeout_s: float | None = None) -> list[str]:
        """The viewer's recent log messages (INFO and above), oldest first."""
        return parse_viewer_logs(self.viewer_control(encode_field(2, b""), timeout_s))


def devtools_page(user_data_dir: Path, proc: subprocess.Popen[bytes], deadline: float) -> str:
    """The websocket URL of Chromium's first page, once its DevTools endpoint answers."""
    port_file = user_data_dir / "DevToolsActivePort"
    while True:
        if proc.poll() is not None:
            raise ViewerError(f"chromium exited with {proc.returncode} before DevTools came up")
        if time.monotonic() > deadline:
            raise ViewerError("chromium's DevTools endpoint did not come up")
        with contextlib.suppress(OSError, ValueError, IndexError):
            port = int(port_file.read_text().split()[0])
            with urllib.request.urlopen(f"http://{HOST}:{port}/json/list", timeout=5) as r:
                targets = json.load(r)
            for target in targets:
                if target.get("type") == "page" and target.get("webSocketDebuggerUrl"):
                    return str(target["webSocketDebuggerUrl"])
        time.sleep(0.2)
