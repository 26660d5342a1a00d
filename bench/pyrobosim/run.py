"""PyRoboSim worlds benchmark: per task, success, executed actions against the shortest
full-knowledge sequence, and wall time.

    .venv/bin/python bench/pyrobosim/run.py [--quick] [--seeds 0 1] [--out results.json]

Each task runs the whole system as `artprof run --world` does (knowledge, planner and the
PyRoboSim backend as processes; the robot starts knowing the map of places and doors, not where
any object is). The baseline is `bench/pyrobosim/oracle.py`: the fewest actions that do the task
when everything is known, found by breadth-first search over the same world. The ratio is
executed / oracle actions; a task the oracle cannot do is reported as infeasible and left out of
the success rate. Nothing here asserts an absolute time.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from artprof.system.runner import RunOptions, run_task  # noqa: E402
from bench.common import write_results  # noqa: E402
from bench.pyrobosim.oracle import layout, shortest_plan  # noqa: E402
from services.pyrobosim.variants import shipped, variant  # noqa: E402
from services.pyrobosim.world import PyRoboSimWorld  # noqa: E402


@dataclass(frozen=True)
class Task:
    name: str
    world: str
    obj: str
    place: str
    close: tuple[str, ...] = ()
    remove: tuple[tuple[str, str], ...] = field(default_factory=tuple)


ROSCON = "roscon_2024_workshop_world.yaml"
"""A third PyRoboSim world (its ROSCon 2024 workshop): tried after the rules were written for the
first two; its soda, kept in a storage place no habit names, is why a search ends with every
other place (the `objectsCanBeAnywhere` habit)."""

TASKS = [
    Task("apple into the closed trash can", "test_world.yaml", "Apple", "trash_top"),
    Task(
        "banana to the desk, none where it looks first",
        "test_world.yaml",
        "Banana",
        "my_desk_desktop",
        remove=(("banana", "table0"),),
    ),
    Task(
        "banana to the desk, shortest door closed",
        "test_world.yaml",
        "Banana",
        "my_desk_desktop",
        close=("kitchen-bedroom",),
    ),
    Task(
        "banana to the desk, every door to it closed",
        "test_world.yaml",
        "Banana",
        "my_desk_desktop",
        close=("kitchen-bedroom", "bathroom-bedroom"),
    ),
    Task("water to the kitchen table", "test_world.yaml", "WaterBottle", "table0_tabletop"),
    Task("coke to the counter", "test_world.yaml", "Coke", "counter0_right"),
    Task(
        "apple to the counter (pddlstream world)",
        "pddlstream_simple_world.yaml",
        "Apple",
        "counter0_left",
    ),
    Task(
        "banana to the desk (pddlstream world)",
        "pddlstream_simple_world.yaml",
        "Banana",
        "desk0_desktop",
    ),
    Task("waste into the dumpster (roscon world)", ROSCON, "Waste", "dumpster_disposal"),
    Task("bread to the table (roscon world)", ROSCON, "Bread", "table_tabletop"),
    Task("soda to the desk (roscon world)", ROSCON, "Soda", "desk_desktop"),
    Task(
        "coke that is nowhere (infeasible)",
        "test_world.yaml",
        "Coke",
        "table0_tabletop",
        remove=(("coke", "my_desk"),),
    ),
]
QUICK = {0, 3}


def world_file(task: Task, tmp: Path) -> Path:
    if task.close or task.remove:
        return variant(task.world, tmp, close=task.close, remove=task.remove)
    return shipped(task.world)


def one_task(task: Task, seed: int, tmp: Path) -> dict[str, Any]:
    path = world_file(task, tmp)
    world = PyRoboSimWorld(path, seed=seed)
    plan = shortest_plan(layout(world, task.obj), task.place)
    world.close()
    t0 = time.monotonic()
    summary = run_task(
        RunOptions(
            world=str(path),
            seed=seed,
            task="PuttingSomethingSomewhere",
            object=task.obj,
            place=task.place,
            echo=None,
        )
    )
    executed = len(summary["actions"])
    return {
        "task": task.name,
        "feasible": plan is not None,
        "success": bool(summary["success"]),
        "executed_actions": executed,
        "oracle_actions": len(plan) if plan is not None else None,
        "oracle_plan": plan,
        "ratio": executed / len(plan) if plan else None,
        "wall_s": time.monotonic() - t0,
        "run_s": summary["run_s"],
        "reason": summary["reason"],
        "sequence": [f"{a['class']}({a['target'] or a['object']})" for a in summary["actions"]],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="two tasks only (CI smoke)")
    parser.add_argument(
        "--seeds", type=int, nargs="+", default=[0, 1], help="PyRoboSim seeds (RRT, placements)"
    )
    parser.add_argument("--out", type=Path, default=None)
    ns = parser.parse_args(argv)
    tasks = [t for k, t in enumerate(TASKS) if not ns.quick or k in QUICK]
    seeds = ns.seeds[:1] if ns.quick else ns.seeds
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for seed, task in ((seed, task) for seed in seeds for task in tasks):
            row = {"seed": seed} | one_task(task, seed, Path(tmp))
            rows.append(row)
            ratio = f"{row['ratio']:.2f}x" if row["ratio"] is not None else "-"
            oracle = row["oracle_actions"] if row["feasible"] else "infeasible"
            print(
                f"seed {seed} {task.name}: {'done' if row['success'] else 'FAILED'}  "
                f"{row['executed_actions']} actions vs oracle {oracle} ({ratio})  "
                f"wall {row['wall_s']:.1f} s (run {row['run_s']:.1f} s)"
            )
    feasible = [r for r in rows if r["feasible"]]
    done = [r for r in feasible if r["success"]]
    ratios = [r["ratio"] for r in done if r["ratio"] is not None]
    summary = {
        "tasks": len(rows),
        "feasible": len(feasible),
        "done_of_feasible": len(done),
        "infeasible_refused": sum(1 for r in rows if not r["feasible"] and not r["success"]),
        "mean_ratio": statistics.fmean(ratios) if ratios else None,
        "max_ratio": max(ratios) if ratios else None,
        "median_run_s": statistics.median(r["run_s"] for r in rows) if rows else None,
    }
    print(
        f"done {len(done)}/{len(feasible)} feasible task runs over seeds {seeds}; "
        f"executed/oracle actions mean "
        f"{summary['mean_ratio']:.2f}x, max {summary['max_ratio']:.2f}x; "
        f"infeasible ended with a failure: {summary['infeasible_refused']}"
        f"/{len(rows) - len(feasible)}"
    )
    for row in rows:
        if row["feasible"] and not row["success"]:
            print(f"  failed (seed {row['seed']}) {row['task']}: {row['reason']}")
    write_results(ns.out, {"seeds": seeds, "summary": summary, "tasks": rows})
    return 0


if __name__ == "__main__":
    sys.exit(main())
