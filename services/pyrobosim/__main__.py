"""`python -m services.pyrobosim`: run the PyRoboSim backend until SIGINT/SIGTERM.

It serves the executor's action keys and perception's detect over one PyRoboSim world, standing
in for both services (`artprof/alive/executor` and `artprof/alive/perception`).
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path

from artprof import zenoh_helper as zh
from services import backend
from services.pyrobosim.errors import PyRoboSimError
from services.pyrobosim.mapping import DEFAULT_MAPPING, world_path
from services.pyrobosim.service import PyRoboSimConfig, PyRoboSimService

log = logging.getLogger("services.pyrobosim")


def parse_args(argv: list[str] | None = None) -> PyRoboSimConfig:
    """Flags (the shared Zenoh ones plus the backend's) into a `PyRoboSimConfig`."""
    parser = argparse.ArgumentParser(
        prog="python -m services.pyrobosim",
        description="PyRoboSim backend: executor actions and perception's detect.",
    )
    zh.add_zenoh_arguments(parser)
    parser.add_argument(
        "--world",
        required=True,
        help="world YAML: a path, or the name of a world shipped with PyRoboSim "
        "(test_world.yaml, pddlstream_simple_world.yaml)",
    )
    parser.add_argument(
        "--mapping",
        type=Path,
        default=DEFAULT_MAPPING,
        help="category-to-class mapping TOML (default: services/pyrobosim/mapping.toml)",
    )
    parser.add_argument("--seed", type=int, default=0, help="numpy seed at load and reset")
    parser.add_argument(
        "--state-rate-hz", type=float, default=10.0, help="WorldState per second while idle"
    )
    backend.add_ground_truth_flag(parser)
    parser.add_argument("--log-level", default="INFO")
    ns = parser.parse_args(argv)
    zh.configure_logging(ns.log_level)
    try:
        world = world_path(ns.world)
    except PyRoboSimError as exc:
        parser.error(str(exc))
    if not ns.mapping.is_file():
        parser.error(f"no mapping file {str(ns.mapping)!r}")
    return PyRoboSimConfig(
        world_file=str(world),
        mapping_file=str(ns.mapping),
        seed=ns.seed,
        zenoh=zh.options_from_args(ns),
        state_rate_hz=ns.state_rate_hz,
        ground_truth=not ns.no_ground_truth,
    )


def main(argv: list[str] | None = None) -> int:
    config = parse_args(argv)
    return zh.serve_until_signalled(PyRoboSimService(config), "pyrobosim")


if __name__ == "__main__":
    sys.exit(main())
