"""The dynamic planner against a full-knowledge optimum.

    .venv/bin/python bench/planner/run.py [--scenes 1 2 3 4] [--executed results.json]

For each scene, a PDDL rendering of the same world — where the apple really is, which containers
are closed, where the robot starts — is solved optimally by pyperplan (breadth-first search), and
the optimum's length is compared with the number of actions artprof's planner executed without
that knowledge (from a real run, or from `bench/run/run.py --out` results). The ground truth used
here is evaluation only: the PDDL planner knows what the robot had to find out.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tempfile
import time
import tomllib
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.common import write_results  # noqa: E402

SCENES = ROOT / "simulator" / "scenes"
REACH_M = 0.75

DOMAIN = """
(define (domain artprof)
  (:requirements :strips :typing)
  (:types place item - object)
  (:predicates (robot-at ?p - place) (on ?o - item ?p - place) (inside ?o - item ?p - place)
               (container ?p - place) (closed ?p - place) (opened ?p - place)
               (holding ?o - item) (hand-empty))
  (:action navigate :parameters (?from ?to - place)
    :precondition (robot-at ?from) :effect (and (robot-at ?to) (not (robot-at ?from))))
  (:action open :parameters (?c - place)
    :precondition (and (robot-at ?c) (container ?c) (closed ?c) (hand-empty))
    :effect (and (opened ?c) (not (closed ?c))))
  (:action pick-from-surface :parameters (?o - item ?p - place)
    :precondition (and (robot-at ?p) (on ?o ?p) (hand-empty))
    :effect (and (holding ?o) (not (on ?o ?p)) (not (hand-empty))))
  (:action pick-from-container :parameters (?o - item ?c - place)
    :precondition (and (robot-at ?c) (inside ?o ?c) (opened ?c) (hand-empty))
    :effect (and (holding ?o) (not (inside ?o ?c)) (not (hand-empty))))
  (:action put :parameters (?o - item ?p - place)
    :precondition (and (robot-at ?p) (holding ?o))
    :effect (and (on ?o ?p) (hand-empty) (not (holding ?o)))))
"""


def problem(scene_path: Path) -> str:
    """The scene as a PDDL problem: places are the map entities, plus where the robot starts."""
    scene = tomllib.loads(scene_path.read_text())
    furniture = {f["id"]: f for f in scene["furniture"]}
    places = [
        fid for fid, f in furniture.items() if f["class"] in {"Table", "Plate", "Box", "Drawer"}
    ]
    start = scene.get("robot", {})
    sx, sy = start.get("x_m", 0.0), start.get("y_m", 0.0)

    def xy(fid: str) -> tuple[float, float]:
        f = furniture[fid]
        if "parent" in f and "x_m" not in f:
            return xy(f["parent"])
        x, y = f.get("x_m", 0.0), f.get("y_m", 0.0)
        if "parent" in f:
            px, py = xy(f["parent"])
            return px + x, py + y
        return x, y

    near = [p for p in places if math.dist((sx, sy), xy(p)) <= REACH_M]
    init = ["(hand-empty)", f"(robot-at {near[0] if near else 'start'})"]
    for p in places:
        if furniture[p]["class"] in {"Box", "Drawer"}:
            init += [f"(container {p})", f"(closed {p})"]
    for obj in scene.get("objects", []):
        parent = obj["parent"]
        relation = "inside" if furniture[parent]["class"] in {"Box", "Drawer"} else "on"
        init.append(f"({relation} {obj['id']} {parent})")
    objects = " ".join(o["id"] for o in scene.get("objects", []))
    plate = next(p for p in places if furniture[p]["class"] == "Plate")
    apple = next(o["id"] for o in scene["objects"] if o["class"] == "Apple")
    return f"""
(define (problem {scene["name"]}) (:domain artprof)
  (:objects start {" ".join(places)} - place {objects} - item)
  (:init {" ".join(init)})
  (:goal (on {apple} {plate})))
"""


def optimum(scene_path: Path) -> list[str]:
    from pyperplan.planner import search_plan
    from pyperplan.search import breadth_first_search

    with tempfile.TemporaryDirectory() as tmp:
        domain = Path(tmp) / "domain.pddl"
        prob = Path(tmp) / "problem.pddl"
        domain.write_text(DOMAIN)
        prob.write_text(problem(scene_path))
        plan = search_plan(str(domain), str(prob), breadth_first_search, None)
    return [op.name for op in plan or []]


def executed_counts(path: Path | None, scenes: list[int]) -> dict[int, int]:
    if path is not None:
        data = json.loads(path.read_text())
        return {int(k): v[-1]["actions"] for k, v in data["scenes"].items()}
    from artprof.system.runner import RunOptions, run_task

    counts = {}
    for scene in scenes:
        summary = run_task(RunOptions(scene=scene, echo=None))
        counts[scene] = len(summary["actions"]) if summary["success"] else -1
    return counts


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--scenes", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--executed", type=Path, default=None, help="bench/run results JSON")
    parser.add_argument("--out", type=Path, default=None)
    ns = parser.parse_args(argv)
    results: dict[str, Any] = {}
    counts = executed_counts(ns.executed, ns.scenes)
    for scene in ns.scenes:
        t0 = time.perf_counter()
        plan = optimum(SCENES / f"scene{scene}.toml")
        solve_s = time.perf_counter() - t0
        done = counts.get(scene, -1)
        ratio = done / len(plan) if plan and done > 0 else float("nan")
        results[str(scene)] = {
            "optimum": plan,
            "optimum_actions": len(plan),
            "executed": done,
            "ratio": ratio,
            "pyperplan_s": solve_s,
        }
        print(
            f"scene {scene}: optimum with full knowledge {len(plan)} actions "
            f"({', '.join(plan)}); artprof executed {done} -> {ratio:.2f}x "
            f"(pyperplan {solve_s:.2f} s)"
        )
    write_results(ns.out, results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
