"""`python -m services.executor`: run the executor service until SIGINT/SIGTERM.

Its flags are `ExecutorConfig`'s fields (`core/flags.py`); two are mapped by hand: the
scene (`--scene N` or `--scene-file PATH`, one of them) and `--frame-size WIDTHxHEIGHT` for
`frame_width` and `frame_height`.
"""

from __future__ import annotations

import argparse
import logging
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import msgspec

from core import zenoh_helper as zh
from core.flags import ByHand, ServiceCli
from services.executor.errors import ExecutorError
from services.executor.service import ExecutorConfig, ExecutorService
from simulator.errors import SimulatorError
from simulator.scene import scene_path

log = logging.getLogger("services.executor")

DEFAULT_SCENE = 1
"""The built-in scene loaded when neither `--scene` nor `--scene-file` is given."""


def default_frame_size() -> str:
    """`WIDTHxHEIGHT` of `ExecutorConfig`'s default `frame_width` and `frame_height`."""
    defaults = {f.name: f.default for f in msgspec.structs.fields(ExecutorConfig)}
    return f"{defaults['frame_width']}x{defaults['frame_height']}"


def add_scene_and_frame_size(parser: argparse.ArgumentParser) -> None:
    """`--scene N | --scene-file PATH` (`scene_file`) and `--frame-size` (width and height)."""
    # Defaults None: argparse lets `--scene 1 --scene-file F` pass when 1 is the default.
    which = parser.add_mutually_exclusive_group()
    which.add_argument(
        "--scene", type=int, default=None, help=f"built-in scene 1..4 (default {DEFAULT_SCENE})"
    )
    which.add_argument("--scene-file", type=Path, default=None, help="a scene TOML file")
    parser.add_argument(
        "--frame-size",
        default=None,
        metavar="WIDTHxHEIGHT",
        help=f"size of streamed frames, pixels (default: {default_frame_size()})",
    )


def scene_and_frame_size(ns: argparse.Namespace, parser: argparse.ArgumentParser) -> dict[str, Any]:
    """`scene_file`, and `frame_width`/`frame_height` when `--frame-size` was given."""
    values: dict[str, Any] = {}
    if ns.frame_size is not None:
        try:
            values["frame_width"], values["frame_height"] = (
                int(v) for v in ns.frame_size.lower().split("x")
            )
        except ValueError:
            parser.error(f"--frame-size must be WIDTHxHEIGHT, got {ns.frame_size!r}")
    try:
        if ns.scene_file is not None:
            scene = ns.scene_file
        else:
            scene = scene_path(DEFAULT_SCENE if ns.scene is None else ns.scene)
    except SimulatorError as exc:
        parser.error(str(exc))
    values["scene_file"] = str(scene)
    return values


CLI = ServiceCli(
    ExecutorConfig,
    prog="python -m services.executor",
    description="MuJoCo executor service.",
    by_hand=ByHand(
        ["scene_file", "frame_width", "frame_height"],
        scene_and_frame_size,
        add_scene_and_frame_size,
    ),
)


def main(argv: Sequence[str] | None = None) -> int:
    config = CLI.parse(argv)
    try:
        service = ExecutorService(config)
    except (ExecutorError, SimulatorError) as exc:
        log.error("cannot start: %s", exc)
        return 2
    return zh.serve_until_signalled(service, "executor")


if __name__ == "__main__":
    sys.exit(main())
