"""The four paper scenes' wall times before and after the friction grasps, in one run.

    .venv/bin/python bench/grasp/scenes.py [--before e25139d] [--seeds 0 1] [--out FILE]

`--before` is the last commit with weld grasps; it is checked out into a temporary git worktree
and each scene runs there and here, alternately (`artprof run --scene N --seed S --json`, as a
user types it), so both see the same machine. It prints each run's wall time and executed
actions and the after/before ratio of the median wall time per scene. Nothing here asserts a
time.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.common import head_commit, write_results  # noqa: E402

BEFORE = "e25139d"
"""The last commit whose grasps were welds (2026-12-20)."""


def scene_args(scene: int, seed: int) -> list[str]:
    return ["--scene", str(scene), "--seed", str(seed)]


def run_scene(tree: Path, scene: int, seed: int) -> dict[str, Any]:
    env = os.environ | {"MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    proc = subprocess.run(
        [sys.executable, "-m", "artprof.cli", "run", "--json", *scene_args(scene, seed)],
        cwd=tree,
        env=env,
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    try:
        reply = json.loads(proc.stdout)
    except json.JSONDecodeError:
        return {"success": False, "wall_s": None, "actions": [], "error": proc.stderr[-400:]}
    return {
        "success": reply["success"],
        "wall_s": reply["wall_s"],
        "run_s": reply.get("run_s"),
        "actions": [
            f"{a['class']}({a['object'] or a['target']}) {a['result']}" for a in reply["actions"]
        ],
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--before", default=BEFORE)
    parser.add_argument("--scenes", type=int, nargs="+", default=[1, 2, 3, 4])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--out", type=Path, default=None)
    ns = parser.parse_args(argv)
    head = head_commit(ROOT)
    rows: list[dict[str, Any]] = []
    with tempfile.TemporaryDirectory(prefix="artprof-before-") as tmp:
        before_tree = Path(tmp) / "tree"
        subprocess.run(
            ["git", "worktree", "add", "--detach", str(before_tree), ns.before],
            cwd=ROOT,
            check=True,
            capture_output=True,
        )
        try:
            for scene in ns.scenes:
                for seed in ns.seeds:
                    for which, tree in (("before", before_tree), ("after", ROOT)):
                        got = run_scene(tree, scene, seed)
                        rows.append({"scene": scene, "seed": seed, "code": which} | got)
                        print(
                            f"scene {scene} seed {seed} {which}: "
                            f"{'done' if got['success'] else 'FAILED'} in {got['wall_s']} s, "
                            f"{len(got['actions'])} actions",
                            flush=True,
                        )
        finally:
            subprocess.run(
                ["git", "worktree", "remove", "--force", str(before_tree)],
                cwd=ROOT,
                check=False,
                capture_output=True,
            )
    per: dict[str, Any] = {}
    for scene in ns.scenes:
        walls = {
            which: [
                r["wall_s"]
                for r in rows
                if r["scene"] == scene and r["code"] == which and r["wall_s"] is not None
            ]
            for which in ("before", "after")
        }
        b = statistics.median(walls["before"]) if walls["before"] else None
        a = statistics.median(walls["after"]) if walls["after"] else None
        per[str(scene)] = {
            "before_wall_s_median": b,
            "after_wall_s_median": a,
            "ratio": a / b if a and b else None,
            "actions_same": all(
                len(r["actions"]) == len(s["actions"])
                for r in rows
                for s in rows
                if r["scene"] == s["scene"] == scene
                and r["seed"] == s["seed"]
                and (r["code"], s["code"]) == ("before", "after")
            ),
        }
        print(f"scene {scene}: median wall {b} s before, {a} s after ({per[str(scene)]['ratio']})")
    write_results(
        ns.out, {"before": ns.before, "after": head, "seeds": ns.seeds, "scenes": per, "runs": rows}
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
