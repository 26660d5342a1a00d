"""Random-room benchmark: how the system does in rooms nobody wrote.

    .venv/bin/python bench/generalization/run.py [--rooms 20] [--seeds 0] [--out results.json]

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
and the failures grouped by reason. Nothing here asserts a time or a rate.
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
import tempfile
from collections import Counter
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from artprof.system.runner import RunOptions, run_task  # noqa: E402
from bench.common import head_commit, write_results  # noqa: E402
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


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--rooms", type=int, default=20)
    parser.add_argument("--room-seed", type=int, default=2026, help="draws the rooms")
    parser.add_argument("--seeds", type=int, nargs="+", default=[0], help="jitter seeds")
    parser.add_argument("--out", type=Path, default=None)
    ns = parser.parse_args(argv)
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory() as tmp:
        index = write_rooms(ns.rooms, ns.room_seed, Path(tmp))
        for room in index:
            path = Path(tmp) / room["file"]
            for seed in ns.seeds:
                possible, oracle_n, why = oracle(path, seed, room)
                if why.startswith("the scene does not load"):  # no system to start either
                    ran: dict[str, Any] = {"success": False, "actions": [], "reason": why}
                    ran["run_s"] = 0.0
                else:
                    ran = run_task(RunOptions(scene_file=path, seed=seed, echo=None))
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
                }
                rows.append(row)
                print(
                    f"{room['scene']} seed {seed} apple {row['apple']}: oracle "
                    f"{'ok ' + str(oracle_n) if possible else 'infeasible (' + why[:70] + ')'}; "
                    f"system {'done' if row['success'] else 'FAILED'} "
                    f"{row['executed_actions']} actions"
                )
    feasible = [r for r in rows if r["feasible"]]
    done = [r for r in feasible if r["success"]]
    ratios = [r["executed_actions"] / r["oracle_actions"] for r in done if r["oracle_actions"]]
    failures = Counter(reason_kind(r["reason"]) for r in feasible if not r["success"])
    infeasible = Counter(reason_kind(r["oracle_failure"]) for r in rows if not r["feasible"])
    summary = {
        "runs": len(rows),
        "feasible": len(feasible),
        "feasible_share": len(feasible) / len(rows) if rows else None,
        "done_of_feasible": len(done),
        "success_rate": len(done) / len(feasible) if feasible else None,
        "mean_ratio": statistics.fmean(ratios) if ratios else None,
        "failures_by_reason": dict(failures.most_common()),
        "infeasible_by_reason": dict(infeasible.most_common()),
    }
    print(
        f"rooms feasible {len(feasible)}/{len(rows)}; done {len(done)}/{len(feasible)} feasible; "
        + (f"executed/oracle actions mean {summary['mean_ratio']:.2f}x" if ratios else "")
    )
    for reason, n in failures.most_common():
        print(f"  system failed {n}x: {reason}")
    for reason, n in infeasible.most_common():
        print(f"  oracle failed {n}x: {reason}")
    commit = head_commit(ROOT)
    write_results(
        ns.out,
        {
            "room_seed": ns.room_seed,
            "seeds": ns.seeds,
            "commit": commit or None,
            "sensing": SENSING,
            "summary": summary,
            "runs": rows,
        },
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
