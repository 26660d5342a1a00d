"""Goals benchmark: states of the world asked for, judged on the simulator's truth at the end.

    .venv/bin/python bench/goals/run.py [--quick] [--seeds 0 1 2] [--out bench/goals/results.json]

Each case is a world and a goal (`artprof run --goal ...`): PyRoboSim worlds the developers
wrote from the shipped ones (closed doors and storage, actions that fail by chance, a battery)
and MuJoCo rooms (`bench/goals/scenes/`, the paper's scenes with more to do). Each runs the whole
system as `artprof run` does, with the executor's ground truth served; afterwards every
condition is judged on that truth (where each object lies, each container's and door's opening)
and the battery on the executor's last state. The baseline is `bench/goals/oracle.py`: the
fewest actions that make the goal hold when everything is known, and, where actions fail by
chance, the expected number of tries of that plan (each action 1/p times). Targets (issue 26):
at least 95 % of runs end with every condition true in the world, executed actions at most
1.5x the oracle's on average, no run ends with an empty battery. A PyRoboSim run counts as
feasible when the oracle's plan, performed in that world with the same seed, makes the goal
hold, or the system's run did (PyRoboSim may find no room on a place, which the oracle's search
does not model); the rates are over the feasible runs, as in bench/generalization. Nothing here
asserts a time.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

import msgspec
import yaml
import zenoh

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from artprof.system.runner import RunOptions, run_task  # noqa: E402
from bench.common import ground_truth, head_commit, write_results  # noqa: E402
from bench.goals.cases import CASES, EVENT_CASES, QUICK, Case  # noqa: E402
from bench.goals.oracle import Condition, Layout, expected_tries, holds, shortest_plan  # noqa: E402
from bench.pyrobosim import oracle as pyrobosim_oracle  # noqa: E402
from core import zenoh_helper as zh  # noqa: E402
from schemas import executor as ex  # noqa: E402
from schemas.common import full_key  # noqa: E402
from schemas.events import Event, events_toml  # noqa: E402
from schemas.knowledge_planning import parse_goal  # noqa: E402
from services.executor.actions import Executor  # noqa: E402
from services.pyrobosim.variants import shipped, variant  # noqa: E402
from services.pyrobosim.world import PyRoboSimWorld  # noqa: E402
from simulator.scene import load_scene  # noqa: E402
from simulator.world import World  # noqa: E402

PY_ACTIONS = {"navigate": "navigate_to", "pick": "pick_up", "place": "put_down"}


# ----------------------------------------------------------------------------- the worlds


def conditions(case: Case, places_of_class: dict[str, list[str]]) -> list[Condition]:
    """The case's goal as the oracle's conditions (a class-valued place: its one instance)."""
    out = []
    for text in case.goals:
        g = parse_goal(text)
        if g.relation in ("open", "closed"):
            out.append(Condition(g.relation, g.subject))
            continue
        place = g.place or ""
        if place in places_of_class:
            (place,) = places_of_class[place]
        out.append(Condition("on", g.subject, place, g.every))
    return out


def pyrobosim_layout(path: Path, seed: int) -> tuple[Layout, dict[str, float], dict[str, str]]:
    """The oracle's view of a PyRoboSim world (`bench/pyrobosim/oracle.py`), its actions'
    success probabilities, and each object's class."""
    world = PyRoboSimWorld(path, seed=seed)
    try:
        lay = pyrobosim_oracle.layout(world)
        classes = {
            name: world.mapping.object_class(world.sim.get_object_by_name(name).category)
            for name in world.ground_truth().objects
        }
    finally:
        world.close()
    options = yaml.safe_load(path.read_text())["robots"][0].get("action_execution_options", {})
    success = {
        PY_ACTIONS.get(a, a): float(o["success_probability"])
        for a, o in options.items()
        if "success_probability" in o
    }
    return lay, success, classes


ORACLE_TRIES = 10
"""How often the oracle's execution tries an action that failed: by chance, or because
PyRoboSim's sampling of a placement found no free pose (it samples afresh each time)."""


def pyrobosim_feasible(
    path: Path, seed: int, plan: list[str], events: list[Event] | None = None
) -> tuple[bool, str]:
    """Whether the oracle's plan works in the PyRoboSim world itself (the symbolic oracle knows
    no capacity: PyRoboSim may find no room on a place): each step performed in the world of
    this seed, a failure by chance or a placement PyRoboSim found no pose for tried again up
    to ORACLE_TRIES times, the battery kept full (the
    oracle does not plan charging), the goal judged on the truth afterwards by the caller; the
    case's `events` happen in that world too."""
    world = PyRoboSimWorld(path, seed=seed, events=events)
    try:
        for step in plan:
            verb, arg = step.rstrip(")").split("(")
            for _ in range(ORACLE_TRIES):
                world.robot.battery_level = 100.0
                result = _perform(world, verb, arg)
                if result.success or result.code not in ("chance", "not_placed"):
                    break
            if not result.success:
                return False, f"{step}: {result.reason}"
        return True, ""
    finally:
        world.close()


def _perform(world: PyRoboSimWorld, verb: str, arg: str) -> ex.ActionResult:
    if verb == "navigate_to":
        return world.navigate_to(ex.NavigateToRequest(target=arg))
    if verb == "pick_up":
        position = world.ground_truth().objects[arg].position_m
        return world.pick_up(ex.PickUpRequest(position_m=position, object_id=arg))
    if verb == "put_down":
        return world.put_down(ex.PutDownRequest(target=arg))
    if verb == "open":
        return world.open(ex.OpenRequest(place_id=arg))
    return world.close_place(ex.CloseRequest(place_id=arg))


def mujoco_layout(path: Path, seed: int) -> tuple[Layout, dict[str, str]]:
    """The oracle's view of a MuJoCo scene: furniture as places, objects where they rest."""
    ex_ = Executor(World(load_scene(path), seed=seed))
    try:
        smap = ex_.semantic_map()
        places = {e.id: "" for e in smap.entities if e.cls != "Cabinet"}
        truth = ex_.ground_truth()
        fractions = ex_.world.articulation_fractions()
    finally:
        ex_.world.close()
    classes = {o.id: o.cls for o in load_scene(path).objects}
    objects = {}
    for name, obj in truth.objects.items():
        objects[name] = (classes[name], next(t for t in obj.touching if t in places))
    openable = frozenset(fractions)
    opened = frozenset(k for k, f in fractions.items() if f >= 0.5)
    return Layout(places, objects, openable, opened), classes


def truth_holds(
    goal: list[Condition], lay: Layout, truth: ex.GroundTruth, classes: dict[str, str]
) -> tuple[bool, list[str]]:
    """Whether the goal holds in the world's truth, with what does not."""
    where = {}
    for name, obj in truth.objects.items():
        at = [t for t in obj.touching if t in lay.places]
        wanted = [c.place for c in goal if c.place in at]
        where[name] = "" if obj.held else (wanted or at or [""])[0]
    opened = set()
    for cid, raw in truth.articulations_rad_or_m.items():
        lo, hi = truth.articulation_ranges[cid]
        if (raw - lo) / (hi - lo) >= 0.05:
            opened.add(cid)
    end = dataclasses.replace(lay, objects={n: (classes.get(n, ""), p) for n, p in where.items()})
    failing = [
        f"{c.subject} {c.relation} {c.place}".strip()
        for c in goal
        if not holds(end, [c], where, frozenset(opened))
    ]
    return not failing, failing


# ----------------------------------------------------------------------------- one run


def one_run(case: Case, seed: int, tmp: Path) -> dict[str, Any]:
    if case.world:
        path = variant(case.world, tmp, **case.changes) if case.changes else shipped(case.world)
        lay, success, classes = pyrobosim_layout(path, seed)
    else:
        path = ROOT / case.scene_file
        (lay, classes), success = mujoco_layout(path, seed), {}
    by_class: dict[str, list[str]] = {}
    for e in _map_entities(case, path, seed):
        by_class.setdefault(e.cls, []).append(e.id)
    goal = conditions(case, by_class)
    plan = shortest_plan(lay, goal)
    feasible, why = plan is not None, "" if plan is not None else "no plan"
    events = [msgspec.convert(e, Event) for e in case.events]
    if plan is not None and case.world:
        feasible, why = pyrobosim_feasible(path, seed, plan, events)
    executor_args = ["--ground-truth"]
    if events:
        events_file = tmp / f"events_{abs(hash(case.name))}_{seed}.toml"
        events_file.write_text(events_toml(events))
        executor_args += ["--events", str(events_file)]
    read: dict[str, Any] = {}

    def read_world(session: zenoh.Session) -> None:
        read["truth"] = ground_truth(session)
        read["state"] = zh.call(
            session, full_key("artprof", ex.SNAPSHOT_KEY), ex.SnapshotRequest(), ex.WorldState,
            timeout_s=30,
        )  # fmt: skip

    t0 = time.monotonic()
    options = RunOptions(
        world=str(path) if case.world else None,
        scene_file=None if case.world else path,
        seed=seed,
        goals=list(case.goals),
        echo=None,
        extra_args={"executor": executor_args},
        before_stop=read_world,
    )
    summary = run_task(options)
    true, failing = (
        truth_holds(goal, lay, read["truth"], classes) if "truth" in read else (False, ["no truth"])
    )
    battery = read["state"].battery_pct if "state" in read else None
    executed = len(summary["actions"])
    expected = expected_tries(plan, success) if plan else None
    return {
        "case": case.name,
        "seed": seed,
        "said_done": bool(summary["success"]),
        "true_in_world": true,
        "not_true": failing,
        "executed_actions": executed,
        # the world allowed the goal: the oracle's plan worked in it, or the system's run did
        "feasible": feasible or true,
        "oracle_feasible": feasible,
        "oracle_failure": why,
        "oracle_actions": len(plan) if plan is not None else None,
        "oracle_expected_actions": expected,
        "oracle_plan": plan,
        "ratio": executed / expected if expected else None,
        "battery_end_pct": battery,
        "battery_empty": battery is not None and battery <= 0.0,
        "wall_s": time.monotonic() - t0,
        "reason": summary["reason"],
        "sequence": [f"{a['class']}({a['target'] or a['object']})" for a in summary["actions"]],
    }


def _map_entities(case: Case, path: Path, seed: int) -> list[Any]:
    if case.world:
        world = PyRoboSimWorld(path, seed=seed)
        try:
            return list(world.semantic_map().entities)
        finally:
            world.close()
    ex_ = Executor(World(load_scene(path), seed=seed))
    try:
        return list(ex_.semantic_map().entities)
    finally:
        ex_.world.close()


# ----------------------------------------------------------------------------- the report


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    feasible = [r for r in rows if r["feasible"]]
    ratios = [r["ratio"] for r in feasible if r["ratio"] is not None and r["true_in_world"]]
    true = sum(r["true_in_world"] for r in feasible)
    out: dict[str, Any] = {
        "runs": len(rows),
        "feasible": len(feasible),
        "infeasible": [
            f"{r['case']}, seed {r['seed']}: {r['oracle_failure']}"
            for r in rows
            if not r["feasible"]
        ],
        "true_in_world": true,
        "true_rate": true / len(feasible) if feasible else None,
        "mean_ratio": statistics.fmean(ratios) if ratios else None,
        "max_ratio": max(ratios) if ratios else None,
        "battery_empty": sum(r["battery_empty"] for r in rows),
        "said_done_but_not_true": sum(r["said_done"] and not r["true_in_world"] for r in rows),
    }
    out["targets"] = {
        "true_rate >= 0.95": out["true_rate"] is not None and out["true_rate"] >= 0.95,
        "mean_ratio <= 1.5": out["mean_ratio"] is not None and out["mean_ratio"] <= 1.5,
        "no empty battery": out["battery_empty"] == 0,
    }
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help=f"cases {sorted(QUICK)}, seed 0")
    parser.add_argument(
        "--events",
        action="store_true",
        help="the cases where someone moves, takes or shuts things meanwhile (EVENT_CASES)",
    )
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1, 2])
    parser.add_argument("--out", type=Path, default=None)
    ns = parser.parse_args(argv)
    cases = EVENT_CASES if ns.events else CASES
    cases = [c for i, c in enumerate(cases) if not ns.quick or i in QUICK]
    seeds = [0] if ns.quick else ns.seeds
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        for case in cases:
            for seed in seeds:
                row = one_run(case, seed, Path(tmp))
                rows.append(row)
                print(
                    f"{case.name[:60]:60s} seed {seed}: "
                    f"{'TRUE' if row['true_in_world'] else 'NOT ' + ', '.join(row['not_true'])}"
                    f"{'' if row['feasible'] else ' (infeasible: ' + row['oracle_failure'] + ')'}"
                    f"; {row['executed_actions']} actions, oracle {row['oracle_actions']}"
                    f" (expected {row['oracle_expected_actions'] or 0:.1f}); battery "
                    f"{row['battery_end_pct']}",
                    flush=True,
                )
    by_case = {case.name: summarise([r for r in rows if r["case"] == case.name]) for case in cases}
    overall = summarise(rows)
    print(msgspec.json.encode(overall).decode())
    write_results(
        ns.out,
        {"commit": head_commit(ROOT), "seeds": seeds, "events": ns.events, "overall": overall,
         "cases": by_case,
         "rows": rows},
    )  # fmt: skip
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
