"""Where a scene's run spends its time: every process of `artprof run --scene N` sampled by py-spy.

    .venv/bin/python bench/profile/run.py [--scene 4] [--rate-hz 50] [--baseline] \
        [--out bench/profile/results.json]

py-spy (`--subprocesses --nonblocking`: it never stops a process to read it) samples a run of
the scene (`artprof run`'s own code, `run_task`, in a child of this script) and the four services
it starts, `rate_hz` times a second, on-CPU only; `--baseline` profiles a second run with the
frame pipeline before issue 28 (`bench.common.PIPELINE_BEFORE_28`), to show where the time went.
Each sample is put in one category by the innermost frame that names one (start-up imports
first, wherever they are on the stack), so the categories of a process add up to its CPU
seconds. The run's own JSON (wall,
simulated and decision seconds) is kept beside them. A profile describes; nothing here is a
target, and the sampler's own cost (a few per cent) is in the wall times.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from collections import Counter, defaultdict
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from artprof.system.runner import RunOptions, run_task  # noqa: E402
from bench.common import PIPELINE_BEFORE_28, head_commit, write_results  # noqa: E402

CATEGORIES: list[tuple[str, re.Pattern[str]]] = [
    ("sensor model", re.compile(r"simulator/sensor\.py")),
    ("rendering", re.compile(r"render_rgbd|mujoco/rendering|render_self_mask|simulator/camera")),
    ("physics", re.compile(r"World\.step|mj_step")),
    ("detector", re.compile(r"torch/|perception/model\.py|perception/detector\.py|onnxruntime")),
    ("geometry", re.compile(r"perception/(geometry|silhouette|primitives|pinhole|pipeline)")),
    ("prolog", re.compile(r"pyswip|knowledge/prolog\.py")),
    ("messages", re.compile(r"msgspec|zenoh_helper|camera_frame|json")),
]
"""Category of a sample: the first pattern (in this order) an innermost-first frame matches."""
STARTUP = re.compile(r"_find_and_load|<module> \(")
"""A sample under an import is start-up, whatever it runs."""


def process_name(frame: str) -> str:
    """`executor`, `perception`, ... from py-spy's process frame; `cli` for `artprof run`."""
    found = re.search(r"-m services\.(\w+)", frame)
    return found.group(1) if found else "cli"


def categorise(frames: list[str]) -> str:
    if any(STARTUP.search(f) for f in frames):
        return "start-up imports"
    for f in reversed(frames):
        for name, pattern in CATEGORIES:
            if pattern.search(f):
                return name
    return "other"


def summarise(raw: Path, rate_hz: float, top: int = 8) -> dict[str, Any]:
    """Per process: CPU seconds, by category, and the busiest innermost frames."""
    cats: dict[str, Counter[str]] = defaultdict(Counter)
    leaves: dict[str, Counter[str]] = defaultdict(Counter)
    for line in raw.read_text().splitlines():
        stack, _, count = line.rpartition(" ")
        frames = stack.split(";")
        procs = [i for i, f in enumerate(frames) if f.startswith("process ")]
        if not procs or not count.isdigit():
            continue
        own = frames[procs[-1] + 1 :]
        if not own:
            continue
        name = process_name(frames[procs[-1]]) if len(procs) > 1 else "cli"
        n = int(count)
        cats[name][categorise(own)] += n
        leaves[name][own[-1]] += n
    out: dict[str, Any] = {}
    for name in sorted(cats, key=lambda p: -sum(cats[p].values())):
        total = sum(cats[name].values())
        out[name] = {
            "cpu_s": round(total / rate_hz, 2),
            "categories_s": {c: round(n / rate_hz, 2) for c, n in cats[name].most_common()},
            "top_frames_s": [[f, round(n / rate_hz, 2)] for f, n in leaves[name].most_common(top)],
        }
    return out


def one_run(scene: int, before_28: bool) -> int:
    """The profiled child: one run of the scene, its summary as JSON on stdout."""
    extra = PIPELINE_BEFORE_28 if before_28 else None
    summary = run_task(RunOptions(scene=scene, echo=None, extra_args=extra))
    print(json.dumps(summary))
    return 0 if summary["success"] else 1


def profile(scene: int, rate_hz: float, before_28: bool = False) -> dict[str, Any]:
    spy = shutil.which("py-spy", path=str(Path(sys.executable).parent)) or shutil.which("py-spy")
    if spy is None:
        raise SystemExit("py-spy is not installed: bash scripts/setup.sh --dev installs it")
    with tempfile.TemporaryDirectory(prefix="artprof-profile-") as tmp:
        raw = Path(tmp) / "samples.txt"
        command = [
            spy,
            "record",
            "--subprocesses",
            "--nonblocking",
            "--rate",
            str(int(rate_hz)),
            "--format",
            "raw",
            "--output",
            str(raw),
            "--",
            sys.executable,
            str(Path(__file__).resolve()),
            "--one-run",
            "--scene",
            str(scene),
            *(["--baseline"] if before_28 else []),
        ]
        env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
        done = subprocess.run(
            command, capture_output=True, text=True, env=env, timeout=600, check=False
        )
        if done.returncode != 0:
            raise SystemExit(f"the profiled run failed:\n{done.stderr[-2000:]}")
        start = done.stdout.index("{")
        run, _end = json.JSONDecoder().raw_decode(done.stdout[start:])  # py-spy's lines follow
        processes = summarise(raw, rate_hz)
    keys = ("success", "wall_s", "startup_s", "run_s", "sim_s", "executor_s", "decision_s")
    return {
        "scene": scene,
        "rate_hz": rate_hz,
        "run": {k: run.get(k) for k in keys} | {"actions": len(run["actions"])},
        "processes": processes,
    }


def show(label: str, result: dict[str, Any]) -> None:
    r = result["run"]
    print(
        f"{label}: wall {r['wall_s']:.1f} s (start-up {r['startup_s']:.1f} s, run "
        f"{r['run_s']:.1f} s: actions {r['executor_s']:.2f} s, deciding {r['decision_s']:.2f} s)"
    )
    for name, p in result["processes"].items():
        cats = ", ".join(f"{c} {s:.2f}" for c, s in p["categories_s"].items())
        print(f"  {name:<11} {p['cpu_s']:6.2f} CPU s: {cats}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--scene", type=int, default=4)
    parser.add_argument("--rate-hz", type=float, default=50.0)
    parser.add_argument("--baseline", action="store_true", help="also the pre-28 pipeline")
    parser.add_argument("--one-run", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--out", type=Path, default=None)
    ns = parser.parse_args(argv)
    if ns.one_run:
        return one_run(ns.scene, ns.baseline)
    result: dict[str, Any] = profile(ns.scene, ns.rate_hz) | {"commit": head_commit(ROOT)}
    show(f"scene {ns.scene} under py-spy", result)
    if ns.baseline:
        base = profile(ns.scene, ns.rate_hz, before_28=True)
        show("the frame pipeline before issue 28", base)
        result["baseline_before_28"] = base
    write_results(ns.out, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
