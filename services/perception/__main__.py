"""`python -m services.perception`: run the perception service until interrupted.

Its flags are `PerceptionConfig`'s fields (`core/flags.py`); `--labels` is mapped by
hand, as one comma-separated list.
"""

from __future__ import annotations

import argparse
import sys
from typing import Any

from core.flags import ByHand, ServiceCli
from services.perception.service import PerceptionConfig, PerceptionService

BACKENDS = ("torch", "onnx")
"""Values of `--backend`."""
FRAME_SOURCES = ("request", "stream")
"""Values of `--frames`."""


def add_labels_argument(parser: argparse.ArgumentParser) -> None:
    """`--labels A,B`: the `labels` field, one comma-separated flag."""
    parser.add_argument(
        "--labels",
        default=None,
        metavar="A,B",
        help="comma-separated labels to report, e.g. only the objects (default: all)",
    )


def labels_value(ns: argparse.Namespace, _parser: argparse.ArgumentParser) -> dict[str, Any]:
    """`labels`: the comma-separated names, or None for every label."""
    return {"labels": ns.labels.split(",") if ns.labels else None}


CLI = ServiceCli(
    PerceptionConfig,
    prog="python -m services.perception",
    description=__doc__,
    choices={"backend": BACKENDS, "frames": FRAME_SOURCES},
    by_hand=ByHand(["labels"], labels_value, add_labels_argument),
)

main = CLI.main(PerceptionService, name="perception service")


if __name__ == "__main__":
    sys.exit(main())
