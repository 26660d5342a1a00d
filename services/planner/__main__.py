"""`python -m services.planner`: run the planner service until interrupted.

Its flags are `PlannerConfig`'s fields (`core/flags.py`).
"""

from __future__ import annotations

import sys

from core.flags import ServiceCli
from services.planner.service import PlannerConfig, PlannerService

CLI = ServiceCli(PlannerConfig, prog="python -m services.planner", description=__doc__)

main = CLI.main(PlannerService, name="planner service")


if __name__ == "__main__":
    sys.exit(main())
