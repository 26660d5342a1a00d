"""`python -m services.planner`: run the planner service until interrupted."""

from __future__ import annotations

import argparse
import sys

from artprof import zenoh_helper as zh
from services.planner.service import PlannerConfig, PlannerService


def parse_args(argv: list[str] | None = None) -> PlannerConfig:
    parser = argparse.ArgumentParser(prog="python -m services.planner", description=__doc__)
    zh.add_zenoh_arguments(parser)
    parser.add_argument("--query-timeout-s", type=float, default=20.0)
    parser.add_argument("--action-timeout-s", type=float, default=180.0)
    parser.add_argument(
        "--service-wait-s",
        type=float,
        default=60.0,
        help="how long to wait for a service that stopped answering before failing the run",
    )
    parser.add_argument("--log-level", default="INFO")
    ns = parser.parse_args(argv)
    zh.configure_logging(ns.log_level)
    return PlannerConfig(
        zenoh=zh.options_from_args(ns),
        query_timeout_s=ns.query_timeout_s,
        action_timeout_s=ns.action_timeout_s,
        service_wait_s=ns.service_wait_s,
    )


def main(argv: list[str] | None = None) -> int:
    config = parse_args(argv)
    return zh.serve_until_signalled(PlannerService(config), "planner service")


if __name__ == "__main__":
    sys.exit(main())
