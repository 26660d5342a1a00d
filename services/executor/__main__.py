"""`python -m services.executor`: run the executor service until SIGINT/SIGTERM."""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from artprof import zenoh_helper as zh
from services import backend
from services.executor.errors import ExecutorError
from services.executor.scene import scene_path
from services.executor.service import ExecutorConfig, ExecutorService

log = logging.getLogger("services.executor")


def parse_args(argv: list[str] | None = None) -> ExecutorConfig:
    """Flags (the shared Zenoh ones plus the executor's) into an `ExecutorConfig`."""
    parser = argparse.ArgumentParser(
        prog="python -m services.executor", description="MuJoCo executor service."
    )
    zh.add_zenoh_arguments(parser)
    which = parser.add_mutually_exclusive_group()
    which.add_argument("--scene", type=int, default=1, help="built-in scene 1..4 (default 1)")
    which.add_argument("--scene-file", type=Path, default=None, help="a scene TOML file")
    parser.add_argument("--seed", type=int, default=0, help="pose jitter seed (default 0)")
    parser.add_argument(
        "--frame-rate-hz", type=float, default=10.0, help="RGB-D frames per sim second (0: none)"
    )
    parser.add_argument(
        "--state-rate-hz", type=float, default=20.0, help="WorldState per sim second"
    )
    parser.add_argument(
        "--state-max-wall-hz",
        type=float,
        default=50.0,
        help="cap on WorldState messages per wall-clock second (0: none)",
    )
    parser.add_argument(
        "--viz-rate-hz", type=float, default=10.0, help="viewer BodyPoses per sim second (0: none)"
    )
    parser.add_argument(
        "--viz-max-wall-hz",
        type=float,
        default=10.0,
        help="cap on viewer BodyPoses per wall-clock second (0: none)",
    )
    parser.add_argument("--frame-size", default="320x240", help="WIDTHxHEIGHT of streamed frames")
    parser.add_argument("--realtime", action="store_true", help="run actions at wall-clock pace")
    backend.add_ground_truth_flag(parser)
    parser.add_argument("--log-level", default="INFO")
    ns = parser.parse_args(argv)
    zh.configure_logging(ns.log_level)
    try:
        width, height = (int(v) for v in ns.frame_size.lower().split("x"))
    except ValueError:
        parser.error(f"--frame-size must be WIDTHxHEIGHT, got {ns.frame_size!r}")
    try:
        scene = ns.scene_file if ns.scene_file is not None else scene_path(ns.scene)
    except ExecutorError as exc:
        parser.error(str(exc))
    return ExecutorConfig(
        scene_file=str(scene),
        zenoh=zh.options_from_args(ns),
        seed=ns.seed,
        frame_rate_hz=ns.frame_rate_hz,
        state_rate_hz=ns.state_rate_hz,
        state_max_wall_hz=ns.state_max_wall_hz,
        viz_rate_hz=ns.viz_rate_hz,
        viz_max_wall_hz=ns.viz_max_wall_hz,
        frame_width=width,
        frame_height=height,
        realtime=ns.realtime,
        ground_truth=not ns.no_ground_truth,
    )


def main(argv: list[str] | None = None) -> int:
    config = parse_args(argv)
    try:
        service = ExecutorService(config)
    except ExecutorError as exc:
        log.error("cannot start: %s", exc)
        return 2
    return zh.serve_until_signalled(service, "executor")


if __name__ == "__main__":
    sys.exit(main())
