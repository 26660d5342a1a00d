"""`python -m services.planner`: run the planner service until interrupted.

Its flags are `PlannerConfig`'s fields (`artprof/service_cli.py`).
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

from artprof.service_cli import ServiceCli, run_service
from services.planner.service import PlannerConfig, PlannerService

CLI = ServiceCli(PlannerConfig, prog="python -m services.planner", description=__doc__)


def parse_args(argv: Sequence[str] | None = None) -> PlannerConfig:
    """Flags (the shared Zenoh ones plus `PlannerConfig`'s) into a `PlannerConfig`."""
    return CLI.parse(argv)


def main(argv: Sequence[str] | None = None) -> int:
    return run_service(CLI, PlannerService, argv, name="planner service")


if __name__ == "__main__":
    sys.exit(main())
