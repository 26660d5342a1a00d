"""Test helpers: spawn the real services on a free loopback port and dump their logs on failure."""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

from artprof import zenoh_helper as zh
from artprof.launcher import LaunchConfig, Launcher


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
