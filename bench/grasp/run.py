"""Grasp benchmark: how often the robot takes each Table 4 object with the operator the
knowledge base picks, from pixels, under friction grasps.

    .venv/bin/python bench/grasp/run.py [--seeds 20] [--first-seed 100] [--objects Cup ...]
        [--out bench/grasp/results.json]

Each trial is `artprof run --scene-file simulator/scenes/table4.toml --seed S --task
PuttingSomethingSomewhere --object X --place Table` as a user types it: the system starts,
perceives the table, resolves the newest visible X, asks for the operator (exact or by
similarity) and picks it up with that operator's grasp strategy, then sets it down on the table.
A **grasp** succeeds when the first PickingUpAnObject of the run succeeds (both pads pinch it
and it rose, held by friction); the run's later actions are reported apart. A task the robot
cannot do (too heavy, too many arms) is refused by the knowledge base before anything moves and
counts as refused, not as a failed grasp. Seconds per grasp are the successful pick-ups'
durations (sim-paced wall time of the action, not counting the planner's looks).

Seeds 100 and up: the tests and the development runs used seeds 0 to 9 of this scene. Nothing
here asserts a rate or a time.
"""

from __future__ import annotations

import argparse
import statistics
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from artprof.runner import RunOptions, run_task  # noqa: E402
from bench.common import write_results  # noqa: E402

SCENE = ROOT / "simulator" / "scenes" / "table4.toml"
OBJECTS = ["Orange", "Cup", "Football", "Apple", "WaterBottle", "Watermelon"]
"""Table 4's objects, in its order."""
ROBOT = "youbot"
"""The robot the scene file chooses (the youBot-like one: the only model built so far)."""
TARGET_RATE = 0.95


def trial(obj: str, seed: int) -> dict[str, Any]:
    """One run; what its first pick-up did."""
    ran = run_task(
        RunOptions(
            scene_file=SCENE,
            seed=seed,
            task="PuttingSomethingSomewhere",
            object=obj,
            place="Table",
            echo=None,
            timeout_s=300.0,
        )
    )
    picks = [a for a in ran["actions"] if a["class"] == "PickingUpAnObject"]
    refused = not ran["actions"] and "refused" in ran["reason"]
    first = picks[0] if picks else None
    return {
        "object": obj,
        "seed": seed,
        "refused": refused,
        "grasped": first is not None and first["result"] == "succeeded",
        "operator": first["operator"] if first else None,
        "picks": len(picks),
        "grasp_s": first["duration_s"] if first and first["result"] == "succeeded" else None,
        "first_pick": first["result"] if first else None,
        "task_done": bool(ran["success"]),
        "reason": ran["reason"],
        "run_s": ran.get("run_s"),
    }


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    per: dict[str, Any] = {}
    for obj in dict.fromkeys(r["object"] for r in rows):
        mine = [r for r in rows if r["object"] == obj]
        tried = [r for r in mine if not r["refused"]]
        grasped = [r for r in tried if r["grasped"]]
        times = [r["grasp_s"] for r in grasped if r["grasp_s"] is not None]
        per[obj] = {
            "trials": len(mine),
            "refused": len(mine) - len(tried),
            "refusal": next((r["reason"] for r in mine if r["refused"]), None),
            "grasped": len(grasped),
            "grasp_rate": len(grasped) / len(tried) if tried else None,
            "operators": sorted({r["operator"] for r in tried if r["operator"]}),
            "grasp_s_median": statistics.median(times) if times else None,
            "tasks_done": sum(r["task_done"] for r in tried),
            "target_met": (len(grasped) / len(tried) >= TARGET_RATE) if tried else None,
        }
    return per


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=100)
    parser.add_argument("--objects", nargs="+", default=OBJECTS)
    parser.add_argument("--out", type=Path, default=None)
    ns = parser.parse_args(argv)
    rows: list[dict[str, Any]] = []
    for obj in ns.objects:
        for seed in range(ns.first_seed, ns.first_seed + ns.seeds):
            row = trial(obj, seed)
            rows.append(row)
            what = (
                "refused"
                if row["refused"]
                else ("grasped" if row["grasped"] else f"FAILED ({row['first_pick']})")
            )
            print(
                f"{obj} seed {seed}: {what}; operator {row['operator']}; "
                f"task {'done' if row['task_done'] else 'not done'}",
                flush=True,
            )
            if row["refused"] and seed == ns.first_seed:
                print(f"  {row['reason']}", flush=True)
    per = summarise(rows)
    for obj, s in per.items():
        rate = "-" if s["grasp_rate"] is None else f"{s['grasp_rate']:.0%}"
        print(
            f"{obj}: grasped {s['grasped']}/{s['trials'] - s['refused']} ({rate}), refused "
            f"{s['refused']}, median {s['grasp_s_median']} s per grasp, operators {s['operators']}"
        )
    write_results(
        ns.out,
        {
            "robot": ROBOT,
            "scene": str(SCENE.relative_to(ROOT)),
            "seeds": [ns.first_seed, ns.first_seed + ns.seeds - 1],
            "target_rate": TARGET_RATE,
            "objects": per,
            "trials": rows,
        },
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
