"""Grasp benchmark: how often the robot lifts each Table 4 object with the operator the
knowledge base picks, from pixels, held by friction.

    .venv/bin/python bench/grasp/run.py [--robot youbot|redbot] [--seeds 20] [--first-seed 100]
        [--out FILE]

Each seed is one run of Experiment 1 (`artprof experiment1 --seed S`,
artprof/system/experiment1.py): the system starts on the Table 4 scene and, for each object,
perceives it, takes the operator, drives up, looks again and picks it up with the operator's grasp
strategy, holds it lifted two seconds and sets it down where it lay. A **grasp** succeeds when the
object was lifted and still held after the two seconds. An object this robot cannot lift (too
heavy, too many arms) is refused by the knowledge base before anything moves: it counts as refused,
not as a failed grasp, and the target (95 %) is for the objects the robot is able to lift.

To tell a grasp's failure from perception's, the bench measures (simulator truth is for measuring
here, never for acting) how far the position the pick-up was sent to lies from the object's
true centre at reset: failures with the object perceived more than `PERCEIVED_OFF_M` off are
counted apart. Seconds per grasp are the pick-up action's wall time at the simulator's pace.

Seeds 100 and up: the tests and development runs used seeds 0 to 9 of this scene. Nothing here
asserts a rate or a time.
"""

from __future__ import annotations

import argparse
import json
import math
import statistics
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from artprof.system.experiment1 import (  # noqa: E402
    EXPERIMENT1_SCENES,
    Experiment1Options,
    run_experiment1,
)
from bench.common import head_commit, write_results  # noqa: E402
from simulator.world import World  # noqa: E402

TARGET_RATE = 0.95
PERCEIVED_OFF_M = 0.03
"""A failed grasp whose perceived position was farther than this from the truth is perception's."""


def true_centres(scene: Path, seed: int) -> dict[str, list[float]]:
    """Where each object rests after reset (measuring only)."""
    w = World(scene, seed=seed)
    try:
        return {o: [float(v) for v in w.object_position_m(o)] for o in w.object_ids()}
    finally:
        w.close()


def trial(scene: Path, seed: int, tmp: Path) -> list[dict[str, Any]]:
    out = tmp / f"seed_{seed}"
    summary = run_experiment1(
        Experiment1Options(scene_file=scene, seed=seed, out_dir=out, echo=None)
    )
    report = json.loads((out / "report.json").read_text())
    truth = true_centres(scene, seed)
    rows = []
    for r in report["objects"]:
        pick = r.get("pick_up") or {}
        sent = (pick.get("details") or {}).get("requested_position_m")
        inst = r.get("instance")
        true = truth.get(inst) if inst else None
        off = math.dist(sent, true) if sent and true else None
        rows.append(
            {
                "seed": seed,
                "object": r["class"],
                "instance": inst,
                "operator": r.get("operator"),
                "exact": r.get("exact"),
                "refused": r.get("refusal") is not None,
                "refusal": r.get("refusal"),
                "lifted": r["outcome"].startswith("lifted"),
                "set_down": bool(r.get("set_down")),
                "outcome": r["outcome"],
                "grasp_s": pick.get("duration_s") if pick.get("success") else None,
                "perceived_off_m": off,
                "robot_class": summary["robot_class"],
            }
        )
    return rows


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    per: dict[str, Any] = {}
    for obj in dict.fromkeys(r["object"] for r in rows):
        mine = [r for r in rows if r["object"] == obj]
        tried = [r for r in mine if not r["refused"]]
        lifted = [r for r in tried if r["lifted"]]
        failed = [r for r in tried if not r["lifted"]]
        times = [r["grasp_s"] for r in lifted if r["grasp_s"] is not None]
        offs = [r["perceived_off_m"] for r in tried if r["perceived_off_m"] is not None]
        per[obj] = {
            "trials": len(mine),
            "refused": len(mine) - len(tried),
            "refusal": next((r["refusal"] for r in mine if r["refused"]), None),
            "lifted": len(lifted),
            "lift_rate": len(lifted) / len(tried) if tried else None,
            "target_met": (len(lifted) / len(tried) >= TARGET_RATE) if tried else None,
            "failed_perceived_off": sum(
                1
                for r in failed
                if r["perceived_off_m"] is None or r["perceived_off_m"] > PERCEIVED_OFF_M
            ),
            "failed_perceived_close": sum(
                1
                for r in failed
                if r["perceived_off_m"] is not None and r["perceived_off_m"] <= PERCEIVED_OFF_M
            ),
            "set_down": sum(r["set_down"] for r in lifted),
            "operators": sorted({r["operator"] for r in mine if r["operator"]}),
            "grasp_s_median": statistics.median(times) if times else None,
            "perceived_off_m_median": statistics.median(offs) if offs else None,
            "failures": sorted({r["outcome"][:90] for r in failed}),
        }
    return per


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=100)
    parser.add_argument("--out", type=Path, default=None)
    parser.add_argument("--robot", choices=sorted(EXPERIMENT1_SCENES), default="youbot")
    ns = parser.parse_args(argv)
    scene = EXPERIMENT1_SCENES[ns.robot]
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="artprof-bench-grasp-") as tmp:
        for seed in range(ns.first_seed, ns.first_seed + ns.seeds):
            got = trial(scene, seed, Path(tmp))
            rows += got
            line = ", ".join(
                f"{r['object']} {'refused' if r['refused'] else 'ok' if r['lifted'] else 'FAIL'}"
                for r in got
            )
            print(f"seed {seed}: {line}", flush=True)
    per = summarise(rows)
    for obj, s in per.items():
        rate = "-" if s["lift_rate"] is None else f"{s['lift_rate']:.0%}"
        print(
            f"{obj}: lifted {s['lifted']}/{s['trials'] - s['refused']} ({rate}); refused "
            f"{s['refused']}; failures perceived > 3 cm off {s['failed_perceived_off']}, within "
            f"{s['failed_perceived_close']}; median {s['grasp_s_median']} s per grasp"
        )
    commit = head_commit(ROOT)
    write_results(
        ns.out,
        {
            "commit": commit or None,
            "robot_class": rows[0]["robot_class"] if rows else None,
            "scene": str(scene.relative_to(ROOT)),
            "seeds": [ns.first_seed, ns.first_seed + ns.seeds - 1],
            "target_rate": TARGET_RATE,
            "objects": per,
            "trials": rows,
        },
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
