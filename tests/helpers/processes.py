"""Test helpers: spawn the real services on a free loopback port and dump their logs on failure;
run the command line as a user types it; read the simulator's truth after a run."""

from __future__ import annotations

import subprocess
import sys
import time
from collections import Counter
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import zenoh

from artprof import zenoh_helper as zh
from artprof.launcher import LaunchConfig, Launcher
from schemas.common import full_key
from schemas.executor import GROUND_TRUTH_KEY, GroundTruth, GroundTruthRequest

REPO = Path(__file__).resolve().parents[2]


@contextmanager
def running(
    tmp_path: Path,
    services: list[str],
    extra_args: dict[str, list[str]] | None = None,
    prefix: str = "artprof",
) -> Iterator[Launcher]:
    """Start router + services on a free port; on failure print each service's log."""
    config = LaunchConfig(
        port=zh.free_port(),
        prefix=prefix,
        services=services,
        extra_args=extra_args or {},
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


def wait_until(predicate: Callable[[], bool], timeout_s: float = 10.0) -> bool:
    """Poll `predicate` until it holds (True) or `timeout_s` passes (False)."""
    deadline = time.monotonic() + timeout_s
    while not predicate():
        if time.monotonic() > deadline:
            return False
        time.sleep(0.02)
    return True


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


def recording_rows(path: Path) -> Counter[str]:
    """Rows per `entity path|archetype` in a Rerun recording (`/plan/step|TextDocument`: 14)."""
    from rerun.chunk import RrdReader

    rows: Counter[str] = Counter()
    for chunk in RrdReader(path).stream():
        archetypes = {n.split(":")[0] for n in chunk.to_record_batch().schema.names if ":" in n}
        for archetype in archetypes:
            rows[f"{chunk.entity_path}|{archetype}"] += chunk.num_rows
    return rows
