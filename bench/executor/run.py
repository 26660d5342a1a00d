"""Executor benchmark: physics steps/s, RGB-D frames/s, wall time per primitive action, and the
sim-time / real-time ratio while streaming frames at 10 Hz through the real Zenoh service.

    .venv/bin/python bench/executor/run.py            # about a minute on 2 cores

Prints figures and ratios against their baselines (real time; mujoco.Renderer's two-pass RGB-D).
Never gates anything on an absolute time.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import threading
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.common import ground_truth  # noqa: E402
from core import zenoh_helper as zh  # noqa: E402
from schemas.common import full_key  # noqa: E402
from schemas.executor import (  # noqa: E402
    NAVIGATE_TO_KEY,
    OPEN_BOX_KEY,
    OPEN_DRAWER_KEY,
    PICK_UP_KEY,
    PUT_DOWN_KEY,
    ActionResult,
    NavigateToRequest,
    OpenBoxRequest,
    OpenDrawerRequest,
    PickUpRequest,
    PutDownRequest,
    frame_key,
)
from services.executor.actions import Executor  # noqa: E402 - first executor import sets MUJOCO_GL
from services.executor.service import ExecutorConfig, ExecutorService  # noqa: E402
from simulator.scene import scene_path  # noqa: E402
from simulator.world import World  # noqa: E402

SCENE4 = [
    ("navigate_to", "box_1"),
    ("open_box", "box_1"),
    ("navigate_to", "drawer_1"),
    ("open_drawer", "drawer_1"),
    ("pick_up", "apple_1"),
    ("navigate_to", "plate_1"),
    ("put_down", "plate_1"),
]


def timed(fn: Callable[[], Any], repeat: int) -> float:
    t0 = time.perf_counter()
    for _ in range(repeat):
        fn()
    return (time.perf_counter() - t0) / repeat


def bench_physics(seconds: float) -> float:
    import mujoco

    w = World(scene_path(4), seed=0)
    n = int(seconds / w.timestep_s)
    t0 = time.perf_counter()
    mujoco.mj_step(w.model, w.data, nstep=n)
    return n / (time.perf_counter() - t0)


def bench_frames(width: int, height: int, repeat: int) -> dict[str, float]:
    import mujoco

    w = World(scene_path(4), seed=0)
    out: dict[str, float] = {}
    for cam in ("robot_cam", "overview_cam"):
        w.render(cam, width, height)
        out[f"rgbd_{cam}"] = 1.0 / timed(lambda c=cam: w.render(c, width, height), repeat)  # type: ignore[misc]
    # baseline: mujoco.Renderer renders twice for RGB and depth
    rgb = mujoco.Renderer(w.model, height, width)
    dep = mujoco.Renderer(w.model, height, width)
    dep.enable_depth_rendering()

    def two_pass() -> None:
        for r in (rgb, dep):
            r.update_scene(w.data, camera="robot_cam")
            r.render()

    two_pass()
    out["baseline_two_pass_robot_cam"] = 1.0 / timed(two_pass, repeat)
    rgb.close()
    dep.close()
    w.close()
    return out


def run_script(ex: Executor, steps: list[tuple[str, str]]) -> list[Any]:
    results = []
    w = ex.world
    for verb, arg in steps:
        if verb == "navigate_to":
            results.append(ex.navigate_to(arg))
        elif verb == "open_box":
            results.append(ex.open_box(arg))
        elif verb == "open_drawer":
            results.append(ex.open_drawer(arg))
        elif verb == "pick_up":
            p = w.object_position_m(arg)  # stand-in for perception
            results.append(ex.pick_up((float(p[0]), float(p[1]), float(p[2]))))
        elif verb == "put_down":
            results.append(ex.put_down(arg))
    return results


def bench_actions(seeds: list[int]) -> dict[str, list[float]]:
    """Wall time per primitive action, sim core only (no frames)."""
    times: dict[str, list[float]] = {}
    sims: dict[str, list[float]] = {}
    for seed in seeds:
        ex = Executor(World(scene_path(4), seed=seed))
        for r in run_script(ex, SCENE4):
            assert r.success, f"{r.action}: {r.reason}"
            times.setdefault(r.action, []).append(r.duration_s)
            sims.setdefault(r.action, []).append(r.sim_time_s)
        ex.world.close()
    return {k: [statistics.mean(v), statistics.mean(sims[k])] for k, v in times.items()}


def bench_service(frame_rate_hz: float) -> dict[str, float]:
    """Scene 4 through the real service (in-process, loopback router) while it streams both
    cameras at `frame_rate_hz` of sim time; a subscriber counts what arrives."""
    port = zh.free_port()
    received = {"n": 0}
    lock = threading.Lock()

    def on_frame(_sample: Any) -> None:
        with lock:
            received["n"] += 1

    with zh.embedded_router(port):
        client = zh.open_session(zh.client_options(port))
        subs = [
            client.declare_subscriber(full_key("artprof", frame_key(c)), on_frame)
            for c in ("robot_cam", "overview_cam")
        ]
        config = ExecutorConfig(
            scene_file=str(scene_path(4)),
            zenoh=zh.client_options(port),
            frame_rate_hz=frame_rate_hz,
            idle_realtime=False,
            ground_truth=True,
        )
        with ExecutorService(config) as svc:
            wall = sim = 0.0
            for verb, arg in SCENE4:
                key = {
                    "navigate_to": NAVIGATE_TO_KEY,
                    "open_box": OPEN_BOX_KEY,
                    "open_drawer": OPEN_DRAWER_KEY,
                    "pick_up": PICK_UP_KEY,
                    "put_down": PUT_DOWN_KEY,
                }[verb]
                req: Any
                if verb == "navigate_to":
                    req = NavigateToRequest(target=arg)
                elif verb == "open_box":
                    req = OpenBoxRequest(box_id=arg)
                elif verb == "open_drawer":
                    req = OpenDrawerRequest(drawer_id=arg)
                elif verb == "pick_up":
                    truth = ground_truth(client)
                    req = PickUpRequest(position_m=truth.objects[arg].position_m)
                else:
                    req = PutDownRequest(target=arg)
                t0 = time.perf_counter()
                res = zh.call(client, full_key("artprof", key), req, ActionResult, timeout_s=120)
                wall += time.perf_counter() - t0
                sim += res.sim_time_s
                assert res.success, f"{res.action}: {res.reason}"
            published = svc.frames_published
        for s in subs:
            s.undeclare()
        client.close()
    return {"sim_s": sim, "wall_s": wall, "published": published, "received": received["n"]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--quick", action="store_true", help="fewer repeats")
    parser.add_argument("--out", type=Path, default=None, help="write the figures as JSON")
    ns = parser.parse_args()
    repeat = 20 if ns.quick else 60

    sps = bench_physics(5.0 if ns.quick else 20.0)
    print(
        f"physics, scene 4 (2 ms steps):     {sps:10.0f} steps/s = {sps * 0.002:6.1f} x real time"
    )

    fr = bench_frames(320, 240, repeat)
    for k, v in fr.items():
        print(f"frames 320x240 {k:32s} {v:8.1f} /s")
    print(
        f"one-pass RGB-D vs two-pass mujoco.Renderer (robot_cam): "
        f"{fr['rgbd_robot_cam'] / fr['baseline_two_pass_robot_cam']:.2f} x"
    )

    acts = bench_actions([0] if ns.quick else [0, 1, 2])
    print("primitive actions, sim core, no frames (mean wall s, mean sim s, sim/real):")
    for name, (wall, sim) in acts.items():
        print(f"  {name:12s} wall {wall:6.3f} s  sim {sim:6.2f} s  {sim / wall:7.1f} x real time")

    svc = bench_service(10.0)
    ratio = svc["sim_s"] / svc["wall_s"]
    print(
        f"service, scene 4, 2 cameras at 10 Hz sim time over Zenoh: sim {svc['sim_s']:.1f} s in "
        f"wall {svc['wall_s']:.1f} s = {ratio:.1f} x real time (target >= 5 x); "
        f"frames published {svc['published']:.0f}, received {svc['received']:.0f}"
    )
    print(f"target met: {ratio >= 5.0}")
    if ns.out is not None:
        ns.out.write_text(
            json.dumps(
                {
                    "quick": ns.quick,
                    "physics_steps_per_s": sps,
                    "frames_per_s": fr,
                    "one_pass_over_two_pass": fr["rgbd_robot_cam"]
                    / fr["baseline_two_pass_robot_cam"],
                    "actions": {k: {"wall_s": w, "sim_s": s} for k, (w, s) in acts.items()},
                    "service": svc,
                    "service_x_real_time": ratio,
                },
                indent=2,
            )
            + "\n"
        )


if __name__ == "__main__":
    main()
