"""`artprof.evaluation.chromium`: which browser, and the command line it runs with (no browser
started)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from artprof.evaluation import chromium, screenshot


def test_the_command_line_is_headless_software_webgl_on_loopback(tmp_path: Path) -> None:
    cmd = chromium.chromium_command("/usr/bin/chromium", tmp_path, 480, 300)
    assert cmd[0] == "/usr/bin/chromium"
    assert {"--headless=new", "--use-angle=swiftshader"} <= set(cmd)
    assert f"--user-data-dir={tmp_path}" in cmd
    assert "--remote-debugging-address=127.0.0.1" in cmd
    assert "--remote-debugging-port=0" in cmd
    assert "--window-size=480,300" in cmd
    assert cmd[-1] == "about:blank"
    assert ("--no-sandbox" in cmd) == (hasattr(os, "geteuid") and os.geteuid() == 0)


def test_artprof_chromium_names_the_browser(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    exe = tmp_path / "my-chrome"
    exe.write_text("#!/bin/sh\n")
    exe.chmod(0o755)
    monkeypatch.setenv("ARTPROF_CHROMIUM", str(exe))
    assert chromium.chromium_executable() == str(exe)
    monkeypatch.setenv("ARTPROF_CHROMIUM", "no-such-browser-anywhere")
    assert chromium.chromium_executable() is None
    monkeypatch.setenv("PATH", str(tmp_path))
    monkeypatch.setenv("ARTPROF_CHROMIUM", "my-chrome")
    assert chromium.chromium_executable() == str(exe)


def test_without_artprof_chromium_the_first_on_path(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.delenv("ARTPROF_CHROMIUM", raising=False)
    monkeypatch.setenv("PATH", str(tmp_path))
    assert chromium.chromium_executable() is None
    for name in ("google-chrome", "chromium-browser"):
        exe = tmp_path / name
        exe.write_text("#!/bin/sh\n")
        exe.chmod(0o755)
    assert chromium.chromium_executable() == str(tmp_path / "chromium-browser")


def test_screenshot_keeps_its_entry_points() -> None:
    assert screenshot.chromium_executable is chromium.chromium_executable
    assert callable(screenshot.screenshot)
    assert callable(screenshot.screenshot_rrd)
    assert callable(screenshot.main)


def test_the_screenshot_command_refuses_bad_flags(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        screenshot.main(["screenshot", "run.rrd"])
    assert exc.value.code == 2
    assert "out_png" in capsys.readouterr().err
