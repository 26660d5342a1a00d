"""What the benchmarks share: percentiles and the small world the knowledge benchmarks load."""

from __future__ import annotations

import json
import statistics
import subprocess
import tempfile
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import zenoh

from artprof.system.launcher import LaunchConfig, Launcher
from core import zenoh_helper as zh
from schemas import executor as ex
from schemas import knowledge as kn
from schemas.common import full_key

PREFIX = "artprof"

SCENE = kn.SemanticMap(
    scene="bench",
    entities=[
        kn.MapEntity("table_1", "Table", (1.0, 0.0, 0.4)),
        kn.MapEntity("table_2", "Table", (-2.0, 2.0, 0.4)),
        kn.MapEntity("plate_1", "Plate", (-2.0, 2.0, 0.41), on="table_2"),
        kn.MapEntity("box_1", "Box", (2.5, 2.0, 0.5), state="closed"),
        kn.MapEntity("cabinet_1", "Cabinet", (2.5, -2.0, 0.4)),
        kn.MapEntity("drawer_1", "Drawer", (2.2, -2.0, 0.5), part_of="cabinet_1", state="closed"),
    ],
)
"""A semantic map like scene 4's, for benchmarks that need no simulator."""


PIPELINE_BEFORE_28: dict[str, list[str]] = {
    "perception": ["--frames", "stream", "--backend", "torch"]
}
"""Service flags that bring back the frame pipeline before issue 28, the baseline its ratios are
measured against in the same benchmark run: perception subscribes to both cameras' frames (so
the executor renders both at 10 Hz of simulated time through the camera model, as it did for
everyone) and runs torch. Not brought back: the CLI's and perception's start-up imports of
torch, so the baseline starts about 2 s sooner than the code before did."""


def percentiles_ms(samples_s: list[float]) -> dict[str, float]:
    """p50 and p99 in milliseconds of samples in seconds."""
    ordered = sorted(samples_s)
    p99 = ordered[min(len(ordered) - 1, round(0.99 * (len(ordered) - 1)))]
    return {"p50_ms": statistics.median(ordered) * 1e3, "p99_ms": p99 * 1e3, "n": len(ordered)}


def timed(fn: Callable[[], object], n: int, warmup: int = 20) -> dict[str, float]:
    """Percentiles of `n` calls of `fn` after `warmup` calls that are not counted."""
    for _ in range(warmup):
        fn()
    samples = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return percentiles_ms(samples)


@contextmanager
def knowledge_alone() -> Iterator[Launcher]:
    """The embedded router and the knowledge service alone, with `SCENE` loaded."""
    with tempfile.TemporaryDirectory() as tmp:
        config = LaunchConfig(
            port=zh.free_port(),
            prefix=PREFIX,
            services=["knowledge"],
            extra_args={"knowledge": ["--journal-path", str(Path(tmp) / "abox.jsonl")]},
            log_dir=Path(tmp) / "logs",
        )
        with Launcher(config) as launcher:
            assert launcher.session is not None
            zh.call(launcher.session, full_key(PREFIX, kn.MAP_KEY), SCENE, kn.MapReply, 30)
            yield launcher


def ground_truth(session: zenoh.Session, prefix: str = "artprof") -> ex.GroundTruth:
    """Where everything really is, from the executor's evaluation key (a benchmark's judge and
    its oracle read it; the system never does)."""
    key = full_key(prefix, ex.GROUND_TRUTH_KEY)
    return zh.call(session, key, ex.GroundTruthRequest(), ex.GroundTruth, timeout_s=30)


def write_results(out: Path | None, results: object) -> None:
    """Write a benchmark's results as JSON when `--out` was given."""
    if out is not None:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.write_text(json.dumps(results, indent=2))


def head_commit(root: Path) -> str | None:
    """The short commit a benchmark ran at (None outside a git checkout), for its results."""
    proc = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"],
        cwd=root,
        capture_output=True,
        text=True,
        check=False,
    )
    return proc.stdout.strip() or None
