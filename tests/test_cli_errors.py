"""The CLI when things go wrong: a line or two saying what happened and what to do, no traceback.

Nothing listens on a port from `free_port()`, so a client there finds no system; an embedded
router with one tiny queryable stands in for a service that answers with an `Error`.
"""

from __future__ import annotations

import os
import queue
import re
import signal
import socket
import subprocess
import sys
import threading
import time
import tomllib
import urllib.parse
import urllib.request
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import msgspec
import pytest
import zenoh
from typer.testing import CliRunner

from artprof.cli import app as cli
from artprof.cli import errors as cli_errors
from artprof.cli import view as viewer_cli
from artprof.system.launcher import StartupError
from artprof.viewer import server as viewer
from core import zenoh_helper as zh
from schemas import knowledge as kn
from schemas.common import Error

REPO = Path(__file__).resolve().parents[1]

KB_ARGS: dict[str, list[str]] = {
    "ask": ["true"],
    "instances": ["Fruit"],
    "operator": ["PickingUpAnObject", "Apple"],
    "similarity": ["Apple", "Orange"],
    "task": ["TakeAnAppleToPlate"],
    "preconditions": ["PickingUpAnObject_001"],
    "alternatives": ["PickingUpAnObject_001"],
    "tell": ["ap:cup_9", "rdf:type", "ap:Cup"],
    "map": ["MAP"],  # replaced by a valid semantic map file
}
"""Arguments of each `artprof kb` command, enough for it to get as far as connecting."""


def cli_process(*args: str, drop_env: tuple[str, ...] = ("ARTPROF_DEBUG",)) -> dict[str, Any]:
    """How the tests start `python -m artprof.cli ARGS`: stdout and stderr together, as text."""
    return {
        "args": [sys.executable, "-m", "artprof.cli", *args],
        "cwd": REPO,
        "env": {k: v for k, v in os.environ.items() if k not in drop_env},
        "stdout": subprocess.PIPE,
        "stderr": subprocess.STDOUT,
        "text": True,
    }


def artprof(*args: str, timeout: float = 60.0) -> subprocess.CompletedProcess[str]:
    """Run `python -m artprof.cli ARGS` to the end; the output in `.stdout`."""
    return subprocess.run(**cli_process(*args), timeout=timeout, check=False)


def lines_of(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.strip()]


@pytest.fixture()
def map_file(tmp_path: Path) -> Path:
    path = tmp_path / "map.json"
    path.write_bytes(msgspec.json.encode(kn.SemanticMap(scene="empty", entities=[])))
    return path


def test_every_kb_command_is_covered() -> None:
    names = {c.name for c in cli.kb_app.registered_commands}
    assert names == set(KB_ARGS)


@pytest.mark.integration
@pytest.mark.parametrize("command", [*(f"kb {name}" for name in KB_ARGS), "detect", "run"])
def test_no_system_is_a_short_message_and_exit_2(command: str, map_file: Path) -> None:
    args = command.split()
    if args[0] == "kb":
        args += [str(map_file) if a == "MAP" else a for a in KB_ARGS[args[1]]]
    endpoint = f"tcp/127.0.0.1:{zh.free_port()}"
    started = time.monotonic()
    result = artprof(*args, "--connect", endpoint)
    out = result.stdout
    assert result.returncode == 2, out
    assert len(lines_of(out)) <= 3, out
    assert "artprof up" in out, out
    assert endpoint in out, out
    assert "Traceback" not in out, out
    assert time.monotonic() - started < 30.0


@pytest.mark.integration
def test_no_system_on_the_default_endpoint_says_artprof_up() -> None:
    if not viewer.port_in_use(zh.DEFAULT_ROUTER_PORT):
        result = artprof("kb", "ask", "true")
        assert result.returncode == 2, result.stdout
        assert lines_of(result.stdout) == [
            "error: no artprof system at tcp/127.0.0.1:7447 - start one with: artprof up"
        ]
    else:
        pytest.skip("something listens on 127.0.0.1:7447")


@pytest.mark.integration
def test_debug_shows_the_traceback() -> None:
    endpoint = f"tcp/127.0.0.1:{zh.free_port()}"
    result = artprof("--debug", "kb", "ask", "true", "--connect", endpoint)
    assert result.returncode != 0
    assert "Traceback" in result.stdout
    assert "NotConnectedError" in result.stdout


@pytest.fixture()
def router() -> Iterator[tuple[str, zenoh.Session]]:
    """An embedded router on a free port; its session serves what a test declares."""
    port = zh.free_port()
    with zh.embedded_router(port) as session:
        yield f"tcp/127.0.0.1:{port}", session


@pytest.mark.integration
def test_an_error_reply_is_one_line_and_exit_1(router: tuple[str, zenoh.Session]) -> None:
    endpoint, session = router
    error = Error(code="bad_request", message="x", hint="y")
    queryable = session.declare_queryable(
        "artprof/knowledge/ask", lambda query: zh.reply_error(query, error)
    )
    try:
        result = artprof("kb", "ask", "true", "--connect", endpoint)
    finally:
        queryable.undeclare()
    assert result.returncode == 1, result.stdout
    assert lines_of(result.stdout) == ["error: bad_request: x (hint: y)"]


@pytest.mark.integration
def test_a_service_that_is_not_running_is_named(router: tuple[str, zenoh.Session]) -> None:
    endpoint, _ = router
    result = artprof("kb", "instances", "Fruit", "--connect", endpoint, "--timeout", "2")
    assert result.returncode == 2, result.stdout
    (line,) = lines_of(result.stdout)
    assert "knowledge service" in line
    assert "artprof up" in line


# ------------------------------------------------------------------ messages, in-process


def test_error_lines_of_each_failure() -> None:
    waited = zh.NoReplyError(
        "services not ready after 30 s: executor, planner", services=["executor", "planner"]
    )
    assert cli_errors.error_lines(waited) == (
        [
            "error: services not ready after 30 s: executor, planner"
            " - start the system with: artprof up"
        ],
        2,
    )
    no_hint = zh.RemoteError("artprof/knowledge/tell", Error(code="unknown", message="a\nb"))
    assert cli_errors.error_lines(no_hint) == (["error: unknown: a b"], 1)
    refused = zh.NotConnectedError(["tcp/127.0.0.1:7447"], "refused", "deploy/zenoh/planner.json5")
    lines, code = cli_errors.error_lines(refused)
    assert code == 2
    assert len(lines) == 2
    assert "artprof up" in lines[0]
    assert "deploy/zenoh/planner.json5" in lines[1]
    assert cli_errors.error_lines(zh.NotConnectedError(["tcp/127.0.0.1:7447"]))[0] == [
        "error: no artprof system at tcp/127.0.0.1:7447 - start one with: artprof up"
    ]
    assert cli_errors.error_lines(ValueError("boom")) == (
        ["error: ValueError: boom (run with --debug for the traceback)"],
        1,
    )


class _NoSession:
    def close(self) -> None:
        pass


def test_an_unexpected_error_is_one_line_unless_debug(monkeypatch: pytest.MonkeyPatch) -> None:
    def broken(*_args: object, **_kwargs: object) -> object:
        raise ValueError("boom\nsecond line")

    monkeypatch.delenv("ARTPROF_DEBUG", raising=False)
    monkeypatch.setattr(zh, "open_session", lambda *_args: _NoSession())
    monkeypatch.setattr(zh, "call", broken)
    result = CliRunner().invoke(cli.app, ["kb", "ask", "true"])
    assert result.exit_code == 1
    assert lines_of(result.output) == [
        "error: ValueError: boom second line (run with --debug for the traceback)"
    ]
    debug = CliRunner().invoke(cli.app, ["--debug", "kb", "ask", "true"])
    assert isinstance(debug.exception, ValueError)
    assert debug.exit_code == 1


def test_usage_errors_and_help_keep_their_exit_codes() -> None:
    runner = CliRunner()
    assert runner.invoke(cli.app, ["--help"]).exit_code == 0
    assert runner.invoke(cli.app, ["kb", "ask", "--help"]).exit_code == 0
    assert runner.invoke(cli.app, ["--bogus"]).exit_code == 2
    assert runner.invoke(cli.app, ["kb", "ask"]).exit_code == 2
    assert runner.invoke(cli.app, ["kb", "--config", "/no/such.json5", "ask", "x"]).exit_code == 2


# ------------------------------------------------------------------------------ view


def test_view_a_missing_file_is_one_line(tmp_path: Path) -> None:
    result = CliRunner().invoke(cli.app, ["view", str(tmp_path / "missing.rrd")])
    assert result.exit_code == 2
    assert lines_of(result.output) == [f"error: no recording at {tmp_path / 'missing.rrd'}"]


def test_view_without_rerun_says_how_to_install(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    recording = tmp_path / "run.rrd"
    recording.write_bytes(b"")
    monkeypatch.setattr(viewer, "rerun_executable", lambda: None)
    result = CliRunner().invoke(cli.app, ["view", str(recording)])
    assert result.exit_code == 2
    assert 1 <= len(lines_of(result.output)) <= 2
    assert "pip install rerun-sdk==0.41.0" in result.output


def test_the_install_hint_is_the_version_pyproject_pins() -> None:
    pyproject = tomllib.loads((REPO / "pyproject.toml").read_text())
    assert viewer_cli.RERUN_REQUIREMENT in pyproject["project"]["dependencies"]


@pytest.fixture()
def fake_rerun(tmp_path: Path) -> Path:
    """A `rerun` that writes its arguments to `args.txt` and exits with 3."""
    exe = tmp_path / "rerun"
    exe.write_text(f'#!/bin/sh\nprintf "%s\\n" "$@" > {tmp_path / "args.txt"}\nexit 3\n')
    exe.chmod(0o755)
    return exe


@pytest.mark.skipif(os.name != "posix", reason="a shell-script viewer")
def test_view_with_a_display_runs_the_viewer_and_returns_its_code(
    tmp_path: Path, fake_rerun: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    recording = tmp_path / "run.rrd"
    recording.write_bytes(b"")
    monkeypatch.setattr(viewer, "rerun_executable", lambda: str(fake_rerun))
    monkeypatch.setenv("DISPLAY", ":99")
    result = CliRunner().invoke(cli.app, ["view", str(recording)])
    assert result.exit_code == 3, result.output
    assert (tmp_path / "args.txt").read_text().splitlines() == [str(recording)]


def test_rerun_executable_is_the_one_beside_python_first() -> None:
    beside = Path(sys.executable).parent / "rerun"
    if beside.is_file():
        assert viewer.rerun_executable() == str(beside)


def _recording(path: Path) -> Path:
    """A tiny real .rrd, written by a separate process (rerun's recording is process-global)."""
    script = (
        "import rerun as rr, sys; rr.init('artprof_test'); rr.save(sys.argv[1]); "
        "rr.log('p', rr.Points3D([[0, 0, 0]]))"
    )
    subprocess.run([sys.executable, "-c", script, str(path)], check=True, timeout=60)
    return path


ANSI = re.compile(r"\x1b\[[0-9;]*m")


@pytest.mark.integration
@pytest.mark.parametrize("stop", [signal.SIGINT, signal.SIGTERM], ids=["SIGINT", "SIGTERM"])
def test_view_web_serves_prints_the_url_and_stops(tmp_path: Path, stop: signal.Signals) -> None:
    if viewer.rerun_executable() is None:
        pytest.skip("rerun-sdk is not installed")
    recording = _recording(tmp_path / "small.rrd")
    web_port, data_port = zh.free_port(), zh.free_port()
    args = ["view", str(recording), "--web-port", str(web_port), "--data-port", str(data_port)]
    child = subprocess.Popen(**cli_process(*args, drop_env=("DISPLAY", "WAYLAND_DISPLAY")))
    assert child.stdout is not None
    seen: queue.SimpleQueue[str] = queue.SimpleQueue()
    reader = threading.Thread(target=lambda: [seen.put(line) for line in child.stdout or []])
    reader.start()
    out: list[str] = []
    try:
        deadline = time.monotonic() + 40.0
        while "Ctrl-C stops it" not in out:
            assert time.monotonic() < deadline, out
            try:
                out.append(ANSI.sub("", seen.get(timeout=1.0)).strip())
            except queue.Empty:
                assert child.poll() is None, out
        url = out[out.index("Ctrl-C stops it") - 1]
        assert url.startswith(f"http://127.0.0.1:{web_port}/?url=")
        data_url = urllib.parse.unquote(urllib.parse.urlparse(url).query.split("&")[0][4:])
        with urllib.request.urlopen(url, timeout=10) as page:
            assert page.status == 200
        with urllib.request.urlopen(data_url, timeout=10) as data:
            assert data.read() == recording.read_bytes()
        child.send_signal(stop)
        assert child.wait(timeout=20) == 0
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        reader.join(timeout=10)
        child.stdout.close()
    while not seen.empty():
        out.append(ANSI.sub("", seen.get()).strip())
    ours = [line for line in out if line and not re.match(r"\d{4}-\d\d-\d\dT", line)]
    assert ours == [
        f"serving {recording} in the Rerun web viewer (no display); open in a browser:",
        url,
        "Ctrl-C stops it",
    ]
    deadline = time.monotonic() + 10.0
    while viewer.port_open(data_port) or viewer.port_open(web_port):
        assert time.monotonic() < deadline, "the viewer outlived `artprof view`"


# ------------------------------------------------------------------------------ scenes, start-up


@pytest.mark.slow  # runs the artprof command in a fresh process: seconds of imports
@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["run", "--scene", "9"], "error: no built-in scene 9; known: scene1, scene2"),
        (["up", "--scene", "9"], "error: no built-in scene 9; known: scene1, scene2"),
        (["run", "--scene-file", "/no/such.toml"], "error: cannot read scene file /no/such.toml"),
    ],
)
def test_a_scene_that_cannot_load_is_refused_before_anything_starts(
    args: list[str], says: str
) -> None:
    started = time.monotonic()
    proc = artprof(*args)
    assert proc.returncode == 2, proc.stdout
    (line,) = lines_of(proc.stdout)
    assert line.startswith(says), line
    assert time.monotonic() - started < 30  # refused up front: no service was started


@pytest.mark.slow  # runs the artprof command in a fresh process: seconds of imports
def test_a_scene_file_with_a_typo_names_the_field(tmp_path: Path) -> None:
    scene = tmp_path / "typo.toml"
    scene.write_text('name = "typo"\nfurnitre = []\n')
    proc = artprof("run", "--scene-file", str(scene))
    assert proc.returncode == 2
    (line,) = lines_of(proc.stdout)
    assert "furnitre" in line, line


@pytest.mark.integration
def test_a_service_that_fails_to_start_is_three_lines_with_its_logs_kept(tmp_path: Path) -> None:
    # a scene the command line's own check accepts (known templates, a layout that fits) but
    # MuJoCo refuses to compile: only the executor finds out, while starting
    scene1 = (REPO / "simulator/scenes/scene1.toml").read_text()
    assert "size_m = [0.6, 0.8, 0.38]" in scene1
    scene = tmp_path / "negative.toml"
    scene.write_text(scene1.replace("size_m = [0.6, 0.8, 0.38]", "size_m = [0.6, 0.8, -0.38]"))
    proc = artprof("run", "--scene-file", str(scene), timeout=120)
    assert proc.returncode == 2, proc.stdout
    lines = lines_of(proc.stdout)
    assert len(lines) == 3, lines
    assert lines[0] == "error: the system did not start: executor exited with code 2 while starting"
    assert "table_1" in lines[1]  # MuJoCo's last word: the element it refused
    assert "Traceback" not in proc.stdout
    logs = Path(lines[2].removeprefix("  logs: "))
    assert logs.is_file(), lines[2]  # the run's temporary directory went, its logs did not
    assert "must be positive" in logs.read_text()


@pytest.mark.slow  # runs the artprof command in a fresh process: seconds of imports
def test_a_scene_with_an_unknown_template_is_refused_before_anything_starts(
    tmp_path: Path,
) -> None:
    scene1 = (REPO / "simulator/scenes/scene1.toml").read_text()
    scene = tmp_path / "unicorn.toml"
    scene.write_text(scene1.replace('template = "apple"', 'template = "unicorn"'))
    proc = artprof("run", "--scene-file", str(scene), timeout=60)
    assert proc.returncode == 2, proc.stdout
    lines = lines_of(proc.stdout)
    assert len(lines) == 1 and "unknown template 'unicorn'" in lines[0], lines


def test_startup_error_lines_keep_what_failed_and_where_the_logs_are() -> None:
    error = StartupError(
        "executor exited with code 2 while starting\n--- last lines of /tmp/x/executor.log:\n"
        "INFO loading\n\nERROR cannot load scene: bad\n"
    )
    assert cli_errors.startup_error_lines(error) == [
        "error: the system did not start: executor exited with code 2 while starting",
        "  ERROR cannot load scene: bad",
        "  logs: /tmp/x/executor.log",
    ]
    assert cli_errors.startup_error_lines(StartupError("not ready after 30 s: perception")) == [
        "error: the system did not start: not ready after 30 s: perception"
    ]


@pytest.mark.slow  # runs the artprof command in a fresh process: seconds of imports
def test_up_on_a_port_in_use_says_so_in_one_line() -> None:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        sock.listen()
        port = sock.getsockname()[1]
        proc = artprof("up", "--port", str(port), "--services", "knowledge")
    assert proc.returncode == 2, proc.stdout
    (line,) = lines_of(proc.stdout)
    assert line.startswith(f"error: port {port} is in use on 127.0.0.1"), line


@pytest.mark.parametrize(
    ("args", "says"),
    [
        (["--goal", "Apple on Plate", "--task", "TakeAnAppleToPlate"], "are exclusive"),
        (["--goal", "Apple on Plate", "--object", "Apple"], "are exclusive"),
        (["--goal", "apple_1 beside plate_1"], "does not parse"),
        (["--goal", "every"], "does not parse"),
    ],
)
def test_run_refuses_a_goal_it_cannot_mean_before_anything_starts(
    args: list[str], says: str
) -> None:
    result = CliRunner().invoke(cli.app, ["run", "--scene", "1", *args])
    assert result.exit_code == 2
    assert says in result.output
    assert "Traceback" not in result.output


def test_a_malformed_events_file_is_refused_before_anything_starts(tmp_path: Path) -> None:
    bad = tmp_path / "events.toml"
    bad.write_text('[[events]]\nbefore = "pick_up"\nmove = "apple_1"\n')
    for command in (["run", "--scene", "4"], ["up", "--scene", "4"]):
        result = CliRunner().invoke(cli.app, [*command, "--events", str(bad)])
        assert result.exit_code == 2, result.output
        assert "error: --events:" in result.output
        assert "event 0: `move` needs `onto`" in result.output
    both = CliRunner().invoke(
        cli.app, ["run", "--connect", "tcp/127.0.0.1:7447", "--events", str(bad)]
    )
    assert both.exit_code == 2 and "not --connect" in both.output
