"""Test helpers: spawn the real services on a free loopback port and dump their logs on failure;
run the command line as a user types it; read the simulator's truth after a run."""

from __future__ import annotations

import dataclasses
import subprocess
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any, TypeVar

import zenoh

from artprof.system.launcher import LaunchConfig, Launcher
from artprof.system.runner import RunOptions, run_task
from core import zenoh_helper as zh
from schemas.common import full_key
from schemas.executor import (
    GROUND_TRUTH_KEY,
    SNAPSHOT_KEY,
    GroundTruth,
    GroundTruthRequest,
    SnapshotRequest,
    WorldState,
)

REPO = Path(__file__).resolve().parents[2]

T = TypeVar("T")


@contextmanager
def running(
    tmp_path: Path,
    services: list[str],
    extra_args: dict[str, list[str]] | None = None,
    prefix: str = "artprof",
) -> Iterator[Launcher]:
    """Start router + services on a free port; on failure print each service's log. The
    knowledge service journals into `tmp_path` unless told otherwise: its default journal lives
    in the user's state directory, and a test must not replay what another one left there."""
    extra = {name: list(args) for name, args in (extra_args or {}).items()}
    if "knowledge" in services:
        flags = extra.setdefault("knowledge", [])
        if not {"--journal-path", "--no-journal"} & set(flags):
            flags += ["--journal-path", str(tmp_path / "abox.jsonl")]
    config = LaunchConfig(
        port=zh.free_port(),
        prefix=prefix,
        services=services,
        extra_args=extra,
        log_dir=tmp_path / "logs",
    )
    with launched(config) as launcher:
        yield launcher


@contextmanager
def launched(config: LaunchConfig) -> Iterator[Launcher]:
    """Start a launcher; on failure print every service log it wrote."""
    launcher = Launcher(config)
    failed = False
    try:
        launcher.start()
        yield launcher
    except BaseException:
        failed = True
        raise
    finally:
        launcher.close()
        if failed and config.log_dir is not None:
            dump_logs(config.log_dir)


def dump_logs(log_dir: Path) -> None:
    """Print every service log so a failing test shows what the processes said."""
    for path in sorted(log_dir.glob("*.log")):
        sys.stderr.write(
            f"\n===== {path.name} =====\n{path.read_text(errors='replace')[-20000:]}\n"
        )


def wait_for(predicate: Callable[[], T], timeout_s: float = 10.0, poll_s: float = 0.05) -> T:
    """Poll `predicate` every `poll_s` until its value is true or `timeout_s` passes; its last
    value (what the services stream arrives asynchronously by design)."""
    deadline = time.monotonic() + timeout_s
    while True:
        value = predicate()
        if value or time.monotonic() > deadline:
            return value
        time.sleep(poll_s)


def wait_until(predicate: Callable[[], bool], timeout_s: float = 10.0) -> bool:
    """Poll `predicate` until it holds (True) or `timeout_s` passes (False)."""
    return bool(wait_for(predicate, timeout_s, poll_s=0.02))


def artprof_cli(*args: str, timeout_s: float = 180.0) -> subprocess.CompletedProcess[str]:
    """`python -m artprof.cli ARGS` from the repository root, to the end; stdout and stderr
    apart, as text."""
    return subprocess.run(
        [sys.executable, "-m", "artprof.cli", *args],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=timeout_s,
        check=False,
    )


def ground_truth(session: zenoh.Session, prefix: str = "artprof") -> GroundTruth:
    """The executor's ground truth (measurement only: what really happened in a run)."""
    key = full_key(prefix, GROUND_TRUTH_KEY)
    return zh.call(session, key, GroundTruthRequest(), GroundTruth, timeout_s=30)


def snapshot_into(states: list[WorldState], session: zenoh.Session) -> None:
    """The executor's state as a run ended, appended to `states` (`run_and_read_back`'s
    read_more, through functools.partial)."""
    key = full_key("artprof", SNAPSHOT_KEY)
    states.append(zh.call(session, key, SnapshotRequest(), WorldState, timeout_s=30))


def run_and_read_back(
    tmp_path: Path,
    options: RunOptions,
    read_more: Callable[[zenoh.Session], None] | None = None,
) -> tuple[dict[str, Any], GroundTruth]:
    """`run_task(options)` quietly, its logs under `tmp_path/logs` (printed when the run fails),
    the executor serving its ground truth: the run's summary and the world as it ended, read
    (with `read_more`, when given) before the system stops."""
    truth: list[GroundTruth] = []

    def read_world(session: zenoh.Session) -> None:
        truth.append(ground_truth(session))
        if read_more is not None:
            read_more(session)

    summary = run_task(
        dataclasses.replace(
            options,
            log_dir=tmp_path / "logs",
            echo=None,
            before_stop=read_world,
            extra_args={
                **(options.extra_args or {}),
                "executor": [*(options.extra_args or {}).get("executor", []), "--ground-truth"],
            },
        )
    )
    if not summary["success"] or not truth:
        dump_logs(tmp_path / "logs")
    return summary, truth[0]


def recording_rows(path: Path) -> Counter[str]:
    """Rows per `entity path|archetype` in a Rerun recording (`/plan/step|TextDocument`: 14)."""
    from rerun.chunk import RrdReader

    rows: Counter[str] = Counter()
    for chunk in RrdReader(path).stream():
        archetypes = {n.split(":")[0] for n in chunk.to_record_batch().schema.names if ":" in n}
        for archetype in archetypes:
            rows[f"{chunk.entity_path}|{archetype}"] += chunk.num_rows
    return rows
