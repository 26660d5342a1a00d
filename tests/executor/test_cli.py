"""`artprof sim`: a scripted action list on the sim core, PNG frames per action."""

from __future__ import annotations

from pathlib import Path

import cv2
from typer.testing import CliRunner

from services.executor.cli import app, parse_actions


def test_parse_actions_names_the_bad_part() -> None:
    steps = parse_actions("navigate_to box_1; open_box box_1;\n pick_up 0.4,0.1,0.42")
    assert [(s.verb, s.arg) for s in steps] == [
        ("navigate_to", "box_1"),
        ("open_box", "box_1"),
        ("pick_up", "0.4,0.1,0.42"),
    ]
    for bad in ("fly box_1", "open_box", "open_box a b"):
        try:
            parse_actions(bad)
        except ValueError as exc:
            assert bad.split()[0] in str(exc)
        else:
            raise AssertionError(f"{bad!r} accepted")


def test_sim_writes_frames_of_each_action(tmp_path: Path) -> None:
    out = tmp_path / "run"
    result = CliRunner().invoke(
        app,
        [
            "--scene",
            "1",
            "--seed",
            "2",
            "--out",
            str(out),
            "--frame-period-s",
            "2.0",
            "--width",
            "160",
            "--height",
            "120",
            "--actions",
            "pick_up apple_1; navigate_to plate_1; put_down plate_1",
        ],
    )
    assert result.exit_code == 0, result.output
    assert result.output.count("ok  ") == 3
    dirs = sorted(p.name for p in out.iterdir())
    assert dirs == ["00_pick_up_apple_1", "01_navigate_to_plate_1", "02_put_down_plate_1"]
    for d in out.iterdir():
        frames = sorted(d.glob("*.png"))
        assert frames, d
        img = cv2.imread(str(frames[-1]))
        assert img is not None and img.shape == (120, 320, 3)


def test_sim_exit_code_reports_failures(tmp_path: Path) -> None:
    result = CliRunner().invoke(
        app, ["--scene", "1", "--out", str(tmp_path), "--actions", "put_down plate_1"]
    )
    assert result.exit_code == 1
    assert "FAIL put_down plate_1" in result.output
