"""`python -m services.pyrobosim`: run the PyRoboSim backend until SIGINT/SIGTERM.

It serves the executor's action keys and perception's detect over one PyRoboSim world, standing
in for both services (`artprof/alive/executor` and `artprof/alive/perception`). Its flags are
`PyRoboSimConfig`'s fields (`core/flags.py`); `--world-file` takes
a path or the name of a world shipped with PyRoboSim, resolved here.
"""

from __future__ import annotations

import argparse
import logging
import sys
from pathlib import Path
from typing import Any

from core.flags import ByHand, ServiceCli
from services.pyrobosim.errors import PyRoboSimError
from services.pyrobosim.mapping import world_path
from services.pyrobosim.service import PyRoboSimConfig, PyRoboSimService

log = logging.getLogger("services.pyrobosim")


def resolved_files(ns: argparse.Namespace, parser: argparse.ArgumentParser) -> dict[str, Any]:
    """`world_file` as a path (a shipped world's name resolved); the mapping file must exist."""
    try:
        world = world_path(ns.world_file)
    except PyRoboSimError as exc:
        parser.error(str(exc))
    if not Path(ns.mapping_file).is_file():
        parser.error(f"no mapping file {ns.mapping_file!r}")
    return {"world_file": str(world)}


CLI = ServiceCli(
    PyRoboSimConfig,
    prog="python -m services.pyrobosim",
    description="PyRoboSim backend: executor actions and perception's detect.",
    by_hand=ByHand([], resolved_files),
)

main = CLI.main(PyRoboSimService, name="pyrobosim")


if __name__ == "__main__":
    sys.exit(main())
