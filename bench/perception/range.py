"""Recall of an apple on a table top by its distance from the robot camera.

    .venv/bin/python bench/perception/range.py [--rooms 20] [--room-seed 77] [--out FILE]

Rooms come from the generator (`services/executor/generate.py`), kept when the apple lies on a
table. The robot drives to that table's stand-off (`navigate_to`, as a `LookingAt` does), then
backs away along its heading in 0.2 m steps, up to 2.4 m; at each stop the robot camera's frame
goes through the service's perceiver (the shipped detector and the depth geometry). A stop counts
as in frame when the apple's true centre projects into the image, and as found when an `Apple`
detection lies within `FOUND_WITHIN_M` of it (ground truth is read for scoring only). It prints
in-frame stops and recall per 0.25 m of distance; nothing here asserts a rate. The camera's
`detectionRangeM` in the ontology is chosen from this table.
"""

from __future__ import annotations

import argparse
import math
import random
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import simulator  # noqa: E402,F401  (sets MUJOCO_GL before mujoco is imported)
from bench.common import write_results  # noqa: E402
from services.executor.actions import Executor  # noqa: E402
from services.executor.generate import generate_room, to_toml  # noqa: E402
from services.perception.detector import build_detector  # noqa: E402
from services.perception.pipeline import Perceiver  # noqa: E402
from simulator.world import World  # noqa: E402

FOUND_WITHIN_M = 0.08
STEP_M = 0.2
STEPS = 13
BIN_M = 0.25


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--rooms", type=int, default=20)
    parser.add_argument("--room-seed", type=int, default=77)
    parser.add_argument("--out", type=Path, default=None)
    ns = parser.parse_args(argv)
    rng = random.Random(ns.room_seed)
    perceiver = Perceiver(build_detector("torch", None, None, 1))
    bins: dict[float, dict[str, int]] = {}
    rooms = 0
    with tempfile.TemporaryDirectory() as tmp:
        while rooms < ns.rooms:
            scene, target = generate_room(rng, f"range_{rooms:03d}")
            if target["kind"] != "table":
                continue
            path = Path(tmp) / f"{scene.name}.toml"
            path.write_text(to_toml(scene))
            ex = Executor(World(path, seed=0))
            try:
                if not ex.navigate_to(target=target["parent"]).success:
                    continue
                rooms += 1
                x, y, yaw = ex.world.base_pose()
                for k in range(STEPS):
                    if k:
                        d = k * STEP_M
                        goal = (x - d * math.cos(yaw), y - d * math.sin(yaw), yaw)
                        ex.robot.drive([goal], speed_m_s=0.5)
                        ex.robot.wait(0.4)
                    f = ex.world.render("robot_cam")
                    truth = ex.world.object_position_m("apple_1")
                    cam = np.linalg.inv(np.array(f.world_T_camera).reshape(4, 4))
                    p = cam @ np.array([*truth, 1.0])
                    if p[2] <= 0.05:
                        continue
                    u = f.intrinsics.fx * p[0] / p[2] + f.intrinsics.cx
                    v = f.intrinsics.fy * p[1] / p[2] + f.intrinsics.cy
                    if not (0 <= u < f.rgb.shape[1] and 0 <= v < f.rgb.shape[0]):
                        continue
                    dist = float(np.linalg.norm(p[:3]))
                    hit = any(
                        d.label == "Apple"
                        and d.position_m is not None
                        and math.dist(d.position_m, truth) <= FOUND_WITHIN_M
                        for d in perceiver.perceive(f).detections
                    )
                    cell = bins.setdefault(
                        math.floor(dist / BIN_M) * BIN_M, {"in_frame": 0, "found": 0}
                    )
                    cell["in_frame"] += 1
                    cell["found"] += hit
            finally:
                ex.world.close()
    rows = {}
    for lo in sorted(bins):
        c = bins[lo]
        key = f"{lo:.2f}-{lo + BIN_M:.2f} m"
        rows[key] = c
        share = 100 * c["found"] / c["in_frame"]
        print(f"{key:12s} in frame {c['in_frame']:3d}  found {c['found']:3d}  ({share:.0f} %)")
    write_results(ns.out, {"room_seed": ns.room_seed, "rooms": rooms, "bins": rows})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
