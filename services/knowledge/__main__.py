"""`python -m services.knowledge`: run the knowledge service until interrupted.

Its flags are `KnowledgeConfig`'s fields (`core/flags.py`); the journal path is mapped
by hand, since its default is computed from the Zenoh prefix.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path
from typing import Any

from core.flags import ByHand, ServiceCli
from services.knowledge.service import KnowledgeConfig, KnowledgeService


def default_journal_path(prefix: str) -> Path:
    """Where the ABox journal lives unless `--journal-path` says otherwise."""
    base = Path(os.environ.get("XDG_STATE_HOME", Path.home() / ".local" / "state"))
    return base / "artprof" / prefix.replace("/", "_") / "abox.jsonl"


def add_journal_arguments(parser: argparse.ArgumentParser) -> None:
    """`--journal-path PATH` and `--no-journal`: the `journal_path` field."""
    parser.add_argument(
        "--journal-path",
        dest="journal_path",
        default=None,
        metavar="PATH",
        help="ABox journal file (default: $XDG_STATE_HOME/artprof/<prefix>/abox.jsonl)",
    )
    parser.add_argument("--no-journal", action="store_true", help="keep the ABox in memory only")


def journal_value(ns: argparse.Namespace, _parser: argparse.ArgumentParser) -> dict[str, Any]:
    """`journal_path`: None with `--no-journal`, else the flag's path or the prefix's default."""
    if ns.no_journal:
        return {"journal_path": None}
    return {"journal_path": ns.journal_path or str(default_journal_path(ns.prefix))}


CLI = ServiceCli(
    KnowledgeConfig,
    prog="python -m services.knowledge",
    description=__doc__,
    by_hand=ByHand(["journal_path"], journal_value, add_journal_arguments),
)

main = CLI.main(KnowledgeService, name="knowledge service")


if __name__ == "__main__":
    sys.exit(main())
