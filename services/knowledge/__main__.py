"""`python -m services.knowledge`: run the knowledge service until interrupted."""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

from artprof import zenoh_helper as zh
from services.knowledge.service import KnowledgeConfig, KnowledgeService


def default_journal_path(prefix: str) -> Path:
    """Where the ABox journal lives unless `--journal` says otherwise."""
    base = Path(os.environ.get("XDG_STATE_HOME", Path.home() / ".local" / "state"))
    return base / "artprof" / prefix.replace("/", "_") / "abox.jsonl"


def parse_args(argv: list[str] | None = None) -> KnowledgeConfig:
    parser = argparse.ArgumentParser(prog="python -m services.knowledge", description=__doc__)
    zh.add_zenoh_arguments(parser)
    parser.add_argument(
        "--ontology", action="append", default=[], help="extra OWL file to load (repeatable)"
    )
    parser.add_argument(
        "--journal", default=None, help="ABox journal file (default: XDG state dir)"
    )
    parser.add_argument("--no-journal", action="store_true", help="keep the ABox in memory only")
    parser.add_argument("--fsync", action="store_true", help="fsync every journal line")
    parser.add_argument(
        "--no-subscribe", action="store_true", help="ignore detection/state streams"
    )
    parser.add_argument("--log-level", default="INFO")
    ns = parser.parse_args(argv)
    zh.configure_logging(ns.log_level)
    options = zh.options_from_args(ns)
    journal = None if ns.no_journal else (ns.journal or str(default_journal_path(options.prefix)))
    return KnowledgeConfig(
        zenoh=options,
        ontology_paths=list(ns.ontology),
        journal_path=journal,
        journal_fsync=ns.fsync,
        subscribe=not ns.no_subscribe,
    )


def main(argv: list[str] | None = None) -> int:
    config = parse_args(argv)
    return zh.serve_until_signalled(KnowledgeService(config), "knowledge service")


if __name__ == "__main__":
    sys.exit(main())
