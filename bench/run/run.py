"""Whole-run benchmark: wall time per scene, where it went, and what recording costs.

    .venv/bin/python bench/run/run.py [--scenes 1 2 3 4] [--repeats 1] [--out results.json]

For each scene: wall time including start-up, and the shares of the run (start-up excluded) spent
deciding (everything but executing actions: the planner's work and every wait on the knowledge
base), within it in knowledge queries (the detects they trigger included) and in those detects
alone, the decision time per executed action, and the simulated seconds the actions took per
wall second (the whole run, start-up included, and the actions alone). Then the last scene again
with the frame pipeline before issue 28 (`bench.common.PIPELINE_BEFORE_28`), for those ratios
against a baseline measured in this run, and the last scene with and without a Rerun recording,
to show the recording's overhead as a ratio. Nothing here asserts an absolute time.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from artprof.system.runner import RunOptions, run_task  # noqa: E402
from bench.common import PIPELINE_BEFORE_28, write_results  # noqa: E402


def one_run(
    scene: int, seed: int, record: Path | None, extra: dict[str, list[str]] | None = None
) -> dict[str, Any]:
    options = RunOptions(scene=scene, seed=seed, record=record, echo=None, extra_args=extra)
    t0 = time.monotonic()
    summary = run_task(options)
    process_s = time.monotonic() - t0  # the run as `artprof run` costs it, start-up and stop
    summary["sim_per_wall"] = summary["sim_s"] / max(process_s, 1e-9)
    summary["sim_per_action_s"] = summary["sim_s"] / max(summary["executor_s"], 1e-9)
    summary["process_s"] = process_s
    return {
        k: summary[k]
        for k in (
            "success",
            "wall_s",
            "startup_s",
            "run_s",
            "sim_s",
            "knowledge_s",
            "executor_s",
            "perception_s",
            "decision_s",
            "decision_per_action_s",
            "process_s",
            "sim_per_wall",
            "sim_per_action_s",
        )
    } | {"actions": len(summary["actions"])}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--scenes", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--no-recording-check", action="store_true")
    parser.add_argument("--no-baseline", action="store_true", help="skip the pre-28 pipeline")
    parser.add_argument("--out", type=Path, default=None)
    ns = parser.parse_args(argv)
    results: dict[str, Any] = {"scenes": {}}
    for scene in ns.scenes:
        runs = [one_run(scene, ns.seed, None) for _ in range(ns.repeats)]
        results["scenes"][str(scene)] = runs
        r = runs[-1]
        run_s = r["run_s"] or 1.0
        print(
            f"scene {scene}: {'ok' if r['success'] else 'FAILED'}  wall {r['wall_s']:.1f} s "
            f"(start-up {r['startup_s']:.1f} s, run {r['run_s']:.1f} s)  "
            f"deciding {r['decision_s']:.2f} s = {100 * r['decision_s'] / run_s:.1f} % of the run "
            f"({r['decision_per_action_s']:.3f} s per action), of which knowledge "
            f"{r['knowledge_s']:.2f} s = {100 * r['knowledge_s'] / run_s:.1f} % "
            f"(detects it triggered {r['perception_s']:.2f} s = "
            f"{100 * r['perception_s'] / run_s:.1f} %)  actions {r['executor_s']:.1f} s  "
            f"[{r['actions']} actions]  simulated {r['sim_s']:.1f} s: "
            f"{r['sim_per_wall']:.1f}x real time start-up included, actions "
            f"{r['sim_per_action_s']:.1f}x"
        )
    if not ns.no_baseline:
        scene = ns.scenes[-1]
        base = [one_run(scene, ns.seed, None, PIPELINE_BEFORE_28) for _ in range(ns.repeats)]
        new = results["scenes"][str(scene)]
        b, n = base[-1], new[-1]
        results["baseline_before_28"] = {
            "scene": scene,
            "runs": base,
            "sim_per_wall_ratio": n["sim_per_wall"] / b["sim_per_wall"],
            "sim_per_action_s_ratio": n["sim_per_action_s"] / b["sim_per_action_s"],
            "decision_s_ratio": n["decision_s"] / max(b["decision_s"], 1e-9),
        }
        print(
            f"scene {scene} with the frame pipeline before issue 28: "
            f"{b['sim_per_wall']:.1f}x real time start-up included (now {n['sim_per_wall']:.1f}x: "
            f"{results['baseline_before_28']['sim_per_wall_ratio']:.2f}x), actions "
            f"{b['sim_per_action_s']:.1f}x (now {n['sim_per_action_s']:.1f}x), deciding "
            f"{b['decision_s']:.2f} s (now {n['decision_s']:.2f} s)"
        )
    if not ns.no_recording_check:
        scene = ns.scenes[-1]
        plain = [one_run(scene, ns.seed, None)["run_s"] for _ in range(max(1, ns.repeats))]
        with tempfile.TemporaryDirectory() as tmp:
            recorded = [
                one_run(scene, ns.seed, Path(tmp) / f"r{k}.rrd")["run_s"]
                for k in range(max(1, ns.repeats))
            ]
            size_mb = sum(p.stat().st_size for p in Path(tmp).glob("*.rrd")) / len(recorded) / 1e6
        ratio = statistics.median(recorded) / statistics.median(plain)
        results["recording"] = {
            "plain_run_s": plain,
            "recorded_run_s": recorded,
            "ratio": ratio,
            "rrd_mb": size_mb,
        }
        print(
            f"recording scene {scene}: run {statistics.median(recorded):.1f} s vs "
            f"{statistics.median(plain):.1f} s without -> {ratio:.3f}x ({size_mb:.1f} MB .rrd)"
        )
    write_results(ns.out, results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
