"""Recall of an apple inside an opened box or drawer, seen from the stand-off pose, per wall.

    .venv/bin/python bench/perception/containers.py [--per-cell 6] [--seed 7] [--arm stowed]
        [--out FILE]

For each container kind (box, drawer) and each wall it stands against (front to the room: the
container faces +x, -x, +y or -y), `--per-cell` rooms are drawn: the container at a random place
along that wall, opened, an apple at a random spot inside it, a table and a distractor elsewhere,
and the robot at the executor's own stand-off pose for that container (where `navigate_to` puts
it before a pick), its arm where `navigate_to` leaves it empty (`--arm stowed`, folded out of
view over the deck; `--arm carry` for the carry pose it drives in). The robot camera's frame
goes through the service's perceiver (the shipped detector and the depth geometry). A sample
counts as found when an `Apple` detection lies within `FOUND_WITHIN_M` of the apple's true
centre (ground truth is read for scoring only). It prints recall per kind and wall; nothing here
asserts a rate.
"""

from __future__ import annotations

import argparse
import math
import random
import sys
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

import simulator  # noqa: E402,F401  (sets MUJOCO_GL before mujoco is imported)
from bench.common import write_results  # noqa: E402
from services.executor.generate import WALL_GAP_M  # noqa: E402
from services.executor.robot import Robot  # noqa: E402
from services.executor.standoffs import standoffs_for_entity  # noqa: E402
from services.perception.detector import build_detector  # noqa: E402
from services.perception.pipeline import Perceiver  # noqa: E402
from services.perception.synth_layout import entity  # noqa: E402
from simulator.catalog import load_catalog  # noqa: E402
from simulator.compose import compose  # noqa: E402
from simulator.scene import Jitter, RobotStart, Room, SceneFile  # noqa: E402
from simulator.world import World  # noqa: E402

FOUND_WITHIN_M = 0.08
WALLS = {"west": 180.0, "east": 0.0, "south": -90.0, "north": 90.0}
"""Wall -> the container's yaw (its front, local -x, to the room)."""
FACING = {"west": "+x", "east": "-x", "south": "+y", "north": "-y"}
"""Wall -> the direction the container's front faces."""


def _room(rng: random.Random, kind: str, wall: str) -> SceneFile:
    room = Room()
    cat = load_catalog()
    template = "box" if kind == "box" else "cabinet"
    half = cat.templates[template].half_size_m
    assert half is not None
    off = half[0] + WALL_GAP_M
    if wall in ("west", "east"):
        y = rng.uniform(room.y_min_m + 1.0, room.y_max_m - 1.0)
        x = room.x_min_m + off if wall == "west" else room.x_max_m - off
    else:
        x = rng.uniform(room.x_min_m + 1.0, room.x_max_m - 1.0)
        y = room.y_min_m + off if wall == "south" else room.y_max_m - off
    furniture = [
        entity(
            template,
            x_m=x,
            y_m=y,
            yaw_deg=WALLS[wall],
            open_fraction=1.0 if kind == "box" else 0.0,
        )
    ]
    parent = "box_1"
    if kind == "drawer":
        furniture.append(entity("drawer", parent="cabinet_1", open_fraction=1.0))
        parent = "drawer_1"
    apple = entity(
        "apple", parent=parent, x_m=rng.uniform(-0.05, 0.05), y_m=rng.uniform(-0.07, 0.07)
    )
    scene = SceneFile(
        name=f"containers_{kind}_{wall}",
        jitter=Jitter(0.0, 0.0, 0.0, 0.0, 0.0),
        room=room,
        furniture=furniture,
        objects=[apple],
    )
    stand = standoffs_for_entity(compose(scene, None), parent)[0].pose
    scene.robot = RobotStart(x_m=stand[0], y_m=stand[1], yaw_deg=math.degrees(stand[2]))
    return scene


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--per-cell", type=int, default=6, help="rooms per kind and wall")
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument(
        "--arm", choices=("stowed", "carry"), default="stowed", help="the arm's pose when looking"
    )
    parser.add_argument("--out", type=Path, default=None)
    ns = parser.parse_args(argv)
    rng = random.Random(ns.seed)
    perceiver = Perceiver(build_detector("torch", None, None, 1))
    cells: dict[str, dict[str, Any]] = {}
    for kind in ("box", "drawer"):
        for wall in WALLS:
            found = 0
            misses: list[str] = []
            for i in range(ns.per_cell):
                w = World(_room(rng, kind, wall), seed=None)
                try:
                    if ns.arm == "stowed" and not Robot(w).go_stow():
                        raise RuntimeError("the empty arm could not stow")
                    frame = w.render("robot_cam")
                    truth = w.object_position_m("apple_1")
                    batch = perceiver.perceive(frame)
                    hit = any(
                        d.label == "Apple"
                        and d.position_m is not None
                        and math.dist(d.position_m, truth) <= FOUND_WITHIN_M
                        for d in batch.detections
                    )
                    found += hit
                    if not hit:
                        misses.append(f"{i}: " + ", ".join(d.label for d in batch.detections))
                finally:
                    w.close()
            key = f"{kind} facing {FACING[wall]}"
            cells[key] = {"found": found, "of": ns.per_cell, "misses": misses}
            print(f"{key:18s} recall {found}/{ns.per_cell}")
    total = sum(c["found"] for c in cells.values())
    n = sum(c["of"] for c in cells.values())
    print(f"overall recall {total}/{n} ({100 * total / n:.0f} %)")
    write_results(ns.out, {"seed": ns.seed, "per_cell": ns.per_cell, "arm": ns.arm, "cells": cells})
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
