"""A run's recording in a real Rerun viewer: the web viewer, a headless Chromium, a screenshot.

This module owns looking at a `.rrd` the way a person does, for tests and for the pictures in the
docs:

- `serve_web` serves a recording to the Rerun web viewer: `rerun --serve-web` hosts the viewer
  over HTTP, and the recording itself is served either as a file over HTTP (the default: the
  viewer then knows when it has read all of it) or through rerun's gRPC proxy.
- `screenshot` opens the viewer's URL in headless Chromium (WebGL on SwiftShader: no GPU, no
  display), drives it over the Chrome DevTools protocol (both in `artprof.evaluation.chromium`),
  waits until the viewer has really loaded and painted the recording, and writes a PNG.
  `screenshot_rrd` does both.
- The pixel helpers (`count_colour`, `shade_mask`, `busyness`, `looks_like_loading_screen`, in
  `artprof.evaluation.pixels`) are what a test checks the picture with.

"Loaded" is decided from the viewer itself, never by a fixed sleep. The page's JS handle
(`window._handle`, set once the Wasm app has started) answers the Viewer Control API: the active
recording, the blueprint's views, what is still loading, each timeline's range. `screenshot`
waits for the recording with the page at a small size (software rendering costs by the pixel,
and the viewer paints a frame per batch it ingests: loading at 480x300 is several times faster
than at 1600x1000), moves the time cursor to the end of the recording, resizes the page to the
size asked for, and keeps the first capture that is not the loading screen and did not change
since the previous one.

    python -m artprof.evaluation.screenshot screenshot RUN.rrd OUT.png [--width 1600 --height 1000]
"""

from __future__ import annotations

import argparse
import contextlib
import subprocess
import sys
import tempfile
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

from artprof.evaluation.chromium import (
    DevTools,
    chromium_command,
    chromium_executable,
    devtools_page,
)
from artprof.evaluation.pixels import (
    Busyness,
    Image,
    busyness,
    changed_fraction,
    looks_like_loading_screen,
    read_png,
)
from artprof.evaluation.viewer_state import (
    PageProbe,
    TimelineInfo,
    ViewerState,
    run_command_request,
)
from artprof.viewer.server import (
    Theme,
    Via,
    ViewerError,
    kill_group,
    log_tail,
    serve_web,
    spawn,
)

__all__ = [
    "DEFAULT_HEIGHT",
    "DEFAULT_LOAD_TIMEOUT_S",
    "DEFAULT_WIDTH",
    "LOAD_VIEWPORT",
    "Screenshot",
    "TimeCursor",
    "chromium_executable",
    "main",
    "screenshot",
    "screenshot_rrd",
]
"""The entry points; `chromium_executable` (from `artprof.evaluation.chromium`) says whether
one can run."""

DEFAULT_WIDTH = 1600
DEFAULT_HEIGHT = 1000
DEFAULT_LOAD_TIMEOUT_S = 180.0
"""On two cores the viewer app starts in 5 to 15 s (the Wasm bundle compiles in the browser); a
16 MB run recording then takes about 20 s more to load, and the full-size picture 10 s."""
LOAD_VIEWPORT = (480, 300)
"""The page size while the recording loads (see the module docstring)."""

# --------------------------------------------------------------------------- the screenshot

TimeCursor = Literal["end", "as_is"]
"""Where `screenshot` puts the time cursor: at the end of the recording (the viewer's "end of
timeline and follow"), or wherever the viewer put it (a file it plays from the start)."""


@dataclass
class Screenshot:
    """What `screenshot` wrote, and what it saw on the way."""

    path: Path
    width: int
    height: int
    load_s: float
    """From navigating to the picture that was kept."""
    state: ViewerState | None
    busyness: Busyness
    history: list[str] = field(default_factory=list)
    """One line per poll: time, phase, page state, picture stats."""


class _Poller:
    """The polling loop of `screenshot`: its deadline, its history, its last capture."""

    def __init__(self, devtools: DevTools, deadline: float, poll_s: float) -> None:
        self.devtools = devtools
        self.deadline = deadline
        self.poll_s = poll_s
        self.t0 = time.monotonic()
        self.history: list[str] = []
        self.probe = PageProbe()
        self.last_png: bytes | None = None

    def left(self) -> float:
        return self.deadline - time.monotonic()

    def note(self, phase: str, line: str) -> None:
        self.history.append(f"{time.monotonic() - self.t0:6.1f} s  {phase}: {line}")

    def look(self) -> PageProbe:
        self.probe = self.devtools.probe(max(1.0, self.left()))
        if self.probe.error:
            raise ViewerError(self.probe.describe())
        return self.probe

    def capture(self) -> bytes:
        self.last_png = self.devtools.capture_png(max(1.0, self.left()))
        return self.last_png

    def wait(self) -> None:
        time.sleep(max(0.0, min(self.poll_s, self.left())))


def _extent(probe: PageProbe) -> tuple[TimelineInfo, ...] | None:
    return None if probe.state is None else probe.state.timelines


@dataclass(frozen=True)
class Shot:
    """What picture `screenshot` takes, and how it waits for the viewer."""

    width: int = DEFAULT_WIDTH
    height: int = DEFAULT_HEIGHT
    timeout_s: float = DEFAULT_LOAD_TIMEOUT_S
    time_cursor: TimeCursor = "end"
    expect_views: int | None = None
    poll_s: float = 2.0
    settle_changed_fraction: float = 0.002
    load_viewport: tuple[int, int] = LOAD_VIEWPORT


def screenshot(url: str, out_png: Path, shot: Shot = Shot()) -> Screenshot:
    """Open the web viewer at `url` (see `serve_web`) in headless Chromium and write a
    `width` x `height` PNG of it to `out_png` once it shows the recording (`shot`'s fields).

    It polls every `poll_s`. First, with the page at `load_viewport`, until the viewer's app
    has started, a recording is active, nothing is left loading, the blueprint has its views
    (at least `expect_views`, if given) and the recording's timeline ranges stopped growing
    since the previous poll. Then it moves the time cursor (`time_cursor`), resizes the page to
    `width` x `height`, and keeps the first capture that is not the loading screen and changed
    in at most `settle_changed_fraction` of its pixels since the previous capture. Raises
    `ViewerError` if the viewer crashes or that does not happen within `timeout_s`; the last
    capture is then kept beside `out_png` as `*.last.png`, and the error lists the last polls.
    """
    out_png = Path(out_png)
    out_png.parent.mkdir(parents=True, exist_ok=True)
    exe = chromium_executable()
    if exe is None:
        raise ViewerError("no Chromium found (apt-get install chromium, or set ARTPROF_CHROMIUM)")
    deadline = time.monotonic() + shot.timeout_s
    with contextlib.ExitStack() as stack:
        tmp = Path(
            stack.enter_context(
                tempfile.TemporaryDirectory(prefix="artprof-chromium-", ignore_cleanup_errors=True)
            )
        )
        user_data_dir = tmp / "profile"
        user_data_dir.mkdir()
        log_path = tmp / "chromium.log"
        log = stack.enter_context(log_path.open("wb"))
        proc = spawn(chromium_command(exe, user_data_dir, *shot.load_viewport), log)
        stack.callback(kill_group, proc)
        poller: _Poller | None = None
        try:
            ws_url = devtools_page(user_data_dir, proc, min(deadline, time.monotonic() + 60))
            devtools = stack.enter_context(DevTools(ws_url, timeout_s=min(60.0, shot.timeout_s)))
            devtools.set_viewport(*shot.load_viewport)
            devtools.call("Page.navigate", url=url)
            poller = _Poller(devtools, deadline, shot.poll_s)
            return _load_and_capture(poller, out_png, shot)
        except Exception as e:  # whatever failed (a crashed browser too): say what was seen
            raise ViewerError(_failure(e, url, out_png, shot, poller, proc, log_path)) from e
    raise AssertionError("unreachable")  # pragma: no cover  (for mypy: the with returns)


def _failure(
    error: Exception,
    url: str,
    out_png: Path,
    shot: Shot,
    poller: _Poller | None,
    proc: subprocess.Popen[bytes],
    log_path: Path,
) -> str:
    """What went wrong, for the error `screenshot` raises: the last polls, the viewer's warnings
    and errors, a capture of the page as it is (kept as `*.last.png`), Chromium's log."""
    lines = [f"{url}: {error}"]
    last_png = None if poller is None else poller.last_png
    if poller is not None and proc.poll() is None:
        with contextlib.suppress(Exception):
            poller.devtools.set_viewport(shot.width, shot.height)
            last_png = poller.devtools.capture_png(timeout_s=20)
    if last_png is not None:
        last_path = out_png.with_suffix(".last.png")
        last_path.write_bytes(last_png)
        lines.append(f"the page as it was: {last_path}")
    if poller is not None:
        lines += ["polls:", *poller.history[-12:]]
        if proc.poll() is None:
            with contextlib.suppress(Exception):
                logs = poller.devtools.viewer_logs(timeout_s=10)
                logs = [x for x in logs if not x.startswith("INFO ")]
                lines += ["viewer warnings and errors:", *(logs[-10:] or ["none"])]
    if proc.poll() is not None or poller is None:
        lines.append(f"chromium (exit {proc.poll()}) log:\n{log_tail(log_path)}")
    return "\n".join(lines)


def _load_and_capture(poller: _Poller, out_png: Path, shot: Shot) -> Screenshot:
    devtools = poller.devtools
    width, height, expect_views = shot.width, shot.height, shot.expect_views
    # 1. The recording loads, in a small page.
    previous_extent: tuple[TimelineInfo, ...] | None = None
    while True:
        if poller.left() <= 0:
            raise ViewerError(f"not loaded: {poller.probe.describe()}")
        probe = poller.look()
        poller.note("loading", probe.describe())
        if probe.started and probe.state is None:
            break  # a viewer without Viewer Control: the pixels alone decide below
        state = probe.state
        if (
            state is not None
            and state.loaded
            and (expect_views is None or len(state.views) >= expect_views)
            and _extent(probe) == previous_extent
        ):
            break
        previous_extent = _extent(probe)
        poller.wait()

    # 2. The time cursor to the end; the page to its final size.
    if shot.time_cursor == "end" and poller.probe.state is not None:
        try:
            devtools.viewer_control(
                run_command_request("recording.seek_to_end_and_follow"), poller.left()
            )
            poller.note("time", "cursor to the end of the recording")
        except ViewerError as e:
            poller.note("time", f"could not move the cursor: {e}")
    devtools.set_viewport(width, height)

    # 3. The picture settles.
    previous: Image | None = None
    previous_extent = _extent(poller.probe)
    while True:
        if poller.left() <= 0:
            raise ViewerError(f"the picture did not settle: {poller.probe.describe()}")
        probe = poller.look()
        png = poller.capture()
        img = read_png(png)
        stats = busyness(img)
        changed = 1.0 if previous is None else changed_fraction(previous, img)
        poller.note(
            "picture", f"{img.shape[1]}x{img.shape[0]}, {stats}, {changed:.2%} changed since last"
        )
        if (
            img.shape[:2] == (height, width)
            and not looks_like_loading_screen(img)
            and changed <= shot.settle_changed_fraction
            and _extent(probe) == previous_extent
        ):
            out_png.write_bytes(png)
            return Screenshot(
                path=out_png,
                width=width,
                height=height,
                load_s=time.monotonic() - poller.t0,
                state=probe.state,
                busyness=stats,
                history=poller.history,
            )
        previous, previous_extent = img, _extent(probe)
        poller.wait()


def screenshot_rrd(
    rrd: Path, out_png: Path, shot: Shot = Shot(), *, theme: Theme | None = None, via: Via = "http"
) -> Screenshot:
    """`serve_web` + `screenshot`: a picture of the recording `rrd` in the web viewer."""
    with serve_web(Path(rrd), via=via, theme=theme) as url:
        return screenshot(url, out_png, shot)


# --------------------------------------------------------------------------- CLI


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m artprof.evaluation.screenshot",
        description="Pictures of Rerun recordings in the web viewer (headless Chromium).",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    shot = sub.add_parser("screenshot", help="a PNG of a recording in the web viewer")
    shot.add_argument("rrd", type=Path)
    shot.add_argument("out_png", type=Path)
    shot.add_argument("--width", type=int, default=DEFAULT_WIDTH)
    shot.add_argument("--height", type=int, default=DEFAULT_HEIGHT)
    shot.add_argument("--timeout", type=float, default=DEFAULT_LOAD_TIMEOUT_S, help="seconds")
    shot.add_argument("--theme", choices=["light", "dark"], default=None)
    shot.add_argument("--via", choices=["http", "grpc"], default="http")
    shot.add_argument("--time", choices=["end", "as_is"], default="end", dest="time_cursor")
    shot.add_argument("-v", "--verbose", action="store_true", help="print each poll")
    args = parser.parse_args(argv)
    try:
        picture = Shot(args.width, args.height, args.timeout, time_cursor=args.time_cursor)
        result = screenshot_rrd(args.rrd, args.out_png, picture, theme=args.theme, via=args.via)
    except ViewerError as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    if args.verbose:
        print("\n".join(result.history), file=sys.stderr)
    print(
        f"{result.path}: {result.width}x{result.height}, ready after {result.load_s:.1f} s, "
        f"{result.busyness}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
