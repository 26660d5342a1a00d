"""Random-room benchmark: how the system does in rooms nobody wrote.

    .venv/bin/python bench/generalization/run.py [--rooms 20] [--seeds 0] [--baseline]
        [--events] [--out results.json]

Rooms come from `services/executor/generate.py` (`artprof scenes generate`), drawn from
`--room-seed`. Each room runs twice per seed:

- the **oracle**, a scripted full-knowledge run on the executor in this process: it reads where
  the apple is from the simulator (allowed here: it is the feasibility baseline, never the
  system) and does the shortest sequence (drive to the apple's box or drawer and open it if closed,
  or drive to the apple; pick it; drive to the plate; put it down), driving to the apple itself
  once when a pick from the container's stand-off is out of reach. A room is feasible when the
  oracle ends with the apple on the plate;
- the **system** from pixels, `artprof run --scene-file` as a user types it.

It prints rooms feasible, success over feasible rooms, executed actions against the oracle's,
the failures grouped by reason, and runs per hour (the oracle's and the system's wall time
together, start-ups included). `--baseline` runs the system a second time in every room with
the frame pipeline before issue 28 (`bench.common.PIPELINE_BEFORE_28`) and prints the ratio of
runs per hour, and the baseline's own success. `--events` gives every room one or two events
(someone moves, takes or shuts things: `events.py` says how those runs are judged). Nothing here
asserts a time or a rate.
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from artprof.system.runner import RunOptions, run_task  # noqa: E402
from bench.common import PIPELINE_BEFORE_28, head_commit, write_results  # noqa: E402
from bench.generalization import events  # noqa: E402
from schemas.executor import ActionResult  # noqa: E402
from services.executor.actions import Executor  # noqa: E402
from services.executor.generate import write_rooms  # noqa: E402
from simulator.errors import SceneError  # noqa: E402

SENSING = "camera model and believed pose"
"""What the generated rooms' robot senses through: the scene defaults (`[sensor]` unset), the
D435i-class camera model and the pose the robot believes. Draws before 2026-12-20 have no
`sensing` key: they saw exact renders from the true pose."""
from simulator.world import World  # noqa: E402


def oracle(path: Path, seed: int, where: dict[str, Any]) -> tuple[bool, int, str]:
    """(feasible, actions, why not) of the scripted full-knowledge run; a room that does not
    load for this seed is infeasible (the generator promised it would)."""
    try:
        ex = Executor(World(path, seed=seed))
    except SceneError as exc:
        return False, 0, f"the scene does not load: {exc}"
    done: list[ActionResult] = []

    def act(result: ActionResult) -> bool:
        done.append(result)
        return result.success

    def apple() -> tuple[float, float, float]:
        return ex.ground_truth().objects["apple_1"].position_m

    try:
        picked = False
        if where["kind"] in ("box", "drawer"):  # from the stand-off in front of it
            if not act(ex.navigate_to(target=where["parent"])):
                return False, len(done), done[-1].reason
            if not where["open"]:
                opened = ex.open_box if where["kind"] == "box" else ex.open_drawer
                if not act(opened(where["parent"])):
                    return False, len(done), done[-1].reason
            picked = act(ex.pick_up(apple()))
        if not picked:
            if not act(ex.navigate_to(position_m=apple())):
                return False, len(done), done[-1].reason
            if not act(ex.pick_up(apple())):
                return False, len(done), done[-1].reason
        if not act(ex.navigate_to(target="plate_1")):
            return False, len(done), done[-1].reason
        if not act(ex.put_down(target="plate_1")):
            return False, len(done), done[-1].reason
        truth = ex.ground_truth().objects["apple_1"]
        ok = "plate_1" in truth.touching and not truth.held
        return ok, len(done), "" if ok else "the apple is not on the plate"
    finally:
        ex.world.close()


def reason_kind(reason: str) -> str:
    """A failure reason without its numbers and instance ids, for grouping."""
    text = re.sub(r"\(-?\d[\d., -]*\)", "(…)", reason)
    text = re.sub(r"-?\d+\.\d+", "N", text)
    text = re.sub(r"_\d{3}\b", "", text)
    text = re.sub(r"\b(apple|table|box|drawer|plate|orange|cup|banana)_\d+\b", r"\1", text)
    return text[:140]


def system_run(path: Path, seed: int, extra: dict[str, list[str]] | None) -> dict[str, Any]:
    """`artprof run --scene-file` in the room, its wall time (start-up included) beside."""
    t0 = time.monotonic()
    ran = run_task(RunOptions(scene_file=path, seed=seed, echo=None, extra_args=extra))
    return ran | {"wall_s": round(time.monotonic() - t0, 3)}


def failed_to_load(why: str) -> dict[str, Any]:
    return {"success": False, "actions": [], "reason": why, "run_s": 0.0, "wall_s": 0.0}


def pace(rows: list[dict[str, Any]], baseline: bool) -> dict[str, Any]:
    """Runs per hour of this benchmark (oracle and system wall time), and of the baseline."""
    oracle_s = sum(r["oracle_wall_s"] for r in rows)
    hours = (oracle_s + sum(r["wall_s"] for r in rows)) / 3600
    out: dict[str, Any] = {"runs_per_hour": len(rows) / hours if hours else None}
    if baseline:
        base_hours = (oracle_s + sum(r["baseline_wall_s"] for r in rows)) / 3600
        out["baseline_runs_per_hour"] = len(rows) / base_hours if base_hours else None
        out["runs_per_hour_ratio"] = base_hours / hours if hours else None
        out["baseline_done"] = sum(1 for r in rows if r["feasible"] and r["baseline_success"])
    return out


def one_room(
    path: Path, seed: int, room: dict[str, Any], baseline: bool, with_events: bool = False
) -> dict[str, Any]:
    """The oracle and the system (and, with `baseline`, the pre-28 pipeline) in one room; with
    `with_events`, the oracle in the room without its events and the system judged on the
    world's truth (`events.py`)."""
    t0 = time.monotonic()
    calm = events.without_events(path, path.parent) if with_events else path
    possible, oracle_n, why = oracle(calm, seed, room)
    oracle_wall_s = time.monotonic() - t0
    loads = not why.startswith("the scene does not load")  # else no system either
    ran: dict[str, Any]
    if not loads:
        ran = failed_to_load(why) | {"truth": None}
    elif with_events:
        t1 = time.monotonic()
        ran = events.system_run(path, seed) | {"wall_s": 0.0}
        ran["wall_s"] = round(time.monotonic() - t1, 3)
    else:
        ran = system_run(path, seed, None)
    base = None
    if baseline:
        base = system_run(path, seed, PIPELINE_BEFORE_28) if loads else ran
    row = {
        "room": room["scene"],
        "seed": seed,
        "apple": f"{room['kind']} {'open' if room['open'] else 'closed'}",
        "feasible": possible,
        "oracle_actions": oracle_n if possible else None,
        "oracle_failure": why,
        "success": bool(ran["success"]),
        "executed_actions": len(ran["actions"]),
        "reason": ran["reason"],
        "run_s": ran["run_s"],
        "wall_s": ran["wall_s"],
        "oracle_wall_s": round(oracle_wall_s, 3),
    }
    if base is not None:
        row |= {
            "baseline_success": bool(base["success"]),
            "baseline_wall_s": base["wall_s"],
        }
    if with_events:
        row |= events.judge(room, ran) | {"executed_actions": len(ran["actions"])}
    return row


def run_rooms(ns: argparse.Namespace) -> list[dict[str, Any]]:
    """Every room of the draw, each seed: the oracle and the system (`one_room`)."""
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        index = write_rooms(ns.rooms, ns.room_seed, Path(tmp), events=ns.events)
        for room in index:
            path = Path(tmp) / room["file"]
            for seed in ns.seeds:
                row = one_room(path, seed, room, ns.baseline, ns.events)
                rows.append(row)
                verdict = (
                    f"ok {row['oracle_actions']}"
                    if row["feasible"]
                    else f"infeasible ({row['oracle_failure'][:70]})"
                )
                extra = ""
                if ns.events:
                    extra = f"; events {'+'.join(row['event_kinds'])}: " + (
                        ("true" if row["true_in_world"] else "NOT TRUE")
                        if row["target_exists"]
                        else ("nowhere" if row["nowhere"] else "NO NOWHERE FAILURE")
                    )
                print(
                    f"{room['scene']} seed {seed} apple {row['apple']}: oracle {verdict}; "
                    f"system {'done' if row['success'] else 'FAILED'} "
                    f"{row['executed_actions']} actions{extra}"
                )
    return rows


def summarise(rows: list[dict[str, Any]], ns: argparse.Namespace) -> dict[str, Any]:
    """Rooms feasible, done, the actions against the oracle's (all, and by where the apple
    is: the room's class), failures, pace; with events, the events' figures."""
    feasible = [r for r in rows if r["feasible"] and r.get("target_exists", True)]
    done = [r for r in feasible if (r["done"] if ns.events else r["success"])]
    ratios = [r["executed_actions"] / r["oracle_actions"] for r in done if r["oracle_actions"]]
    by_class: dict[str, list[float]] = {}
    for r in done:
        if r["oracle_actions"]:
            by_class.setdefault(r["apple"], []).append(r["executed_actions"] / r["oracle_actions"])
    failures = Counter(reason_kind(r["reason"]) for r in feasible if r not in done)
    infeasible = Counter(reason_kind(r["oracle_failure"]) for r in rows if not r["feasible"])
    summary = {
        "runs": len(rows),
        "feasible": len(feasible),
        "feasible_share": len(feasible) / len(rows) if rows else None,
        "done_of_feasible": len(done),
        "success_rate": len(done) / len(feasible) if feasible else None,
        "mean_ratio": statistics.fmean(ratios) if ratios else None,
        "ratio_by_class": {k: statistics.fmean(v) for k, v in sorted(by_class.items())},
        "failures_by_reason": dict(failures.most_common()),
        "infeasible_by_reason": dict(infeasible.most_common()),
        **pace(rows, ns.baseline),
    }
    if ns.events:
        summary["events"] = events.summarise(rows)
    return summary


def report(summary: dict[str, Any], baseline: bool) -> None:
    s = summary
    print(
        f"rooms feasible {s['feasible']}/{s['runs']}; done {s['done_of_feasible']}/"
        f"{s['feasible']} feasible; "
        + (f"executed/oracle actions mean {s['mean_ratio']:.2f}x" if s["mean_ratio"] else "")
    )
    for cls, ratio in s["ratio_by_class"].items():
        print(f"  apple {cls}: {ratio:.2f}x the oracle's actions")
    print(f"runs per hour {s['runs_per_hour']:.0f}", end="")
    if baseline:
        print(
            f"; with the frame pipeline before issue 28 {s['baseline_runs_per_hour']:.0f}: "
            f"{s['runs_per_hour_ratio']:.2f}x (baseline done {s['baseline_done']})"
        )
    else:
        print()
    if "events" in s:
        e = s["events"]
        print(
            f"events: target still there {e['fetch_done']}/{e['fetch_runs']} done; target taken "
            f"away {e['removed_answered']}/{e['removed_runs']} ended 'nowhere' within "
            f"{events.NOWHERE_WITHIN} actions (most actions {e['removed_actions_max']}); "
            f"said done but not true {e['said_done_not_true']}"
        )
    for reason, n in s["failures_by_reason"].items():
        print(f"  system failed {n}x: {reason}")
    for reason, n in s["infeasible_by_reason"].items():
        print(f"  oracle failed {n}x: {reason}")


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--rooms", type=int, default=20)
    parser.add_argument("--room-seed", type=int, default=2026, help="draws the rooms")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0], help="jitter seeds")
    parser.add_argument(
        "--baseline", action="store_true", help="also run the frame pipeline before issue 28"
    )
    parser.add_argument(
        "--events", action="store_true", help="one or two events in every room (events.py)"
    )
    parser.add_argument("--out", type=Path, default=None)
    ns = parser.parse_args(argv)
    rows = run_rooms(ns)
    summary = summarise(rows, ns)
    report(summary, ns.baseline)
    write_results(
        ns.out,
        {
            "room_seed": ns.room_seed,
            "seeds": ns.seeds,
            "commit": head_commit(ROOT) or None,
            "sensing": SENSING,
            "events": ns.events,
            "summary": summary,
            "runs": rows,
        },
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
