"""Perception benchmark: per-frame latency by stage, and the rate the asynchronous mode sustains.

    MUJOCO_GL=egl .venv/bin/python bench/perception/run.py [--frames 60] [--threads 2]

Frames are rendered once from the executor's World (scene 1 and the Table 4 scene), then
1. decode (msgpack `CameraFrame` -> checked arrays), inference and geometry are timed per frame
   for the torch backend and for the same model exported to ONNX (onnxruntime);
2. the service runs behind an in-process router with its stream at full speed while frames are
   published as fast as it takes them; batches received per second is the sustained rate.
Prints figures and ratios (ONNX vs torch, p50 vs the 30 ms budget); asserts nothing.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import sys
import tempfile
import threading
import time
from pathlib import Path

import msgspec
import numpy as np
import zenoh

os.environ.setdefault("MUJOCO_GL", "egl")

from core import zenoh_helper as zh
from schemas.common import full_key
from schemas.executor import CameraFrame, frame_key
from schemas.perception import DETECTIONS_KEY
from services.executor.frames import camera_frame
from services.perception.detector import (
    Detector,
    OnnxDetector,
    TorchDetector,
    export_onnx,
)
from services.perception.pipeline import Perceiver, decode_frame
from services.perception.service import PerceptionConfig, PerceptionService

ROOT = Path(__file__).resolve().parents[2]
BUDGET_MS = 30.0


def render_frames(count: int) -> list[bytes]:
    """msgpack `CameraFrame`s of the robot camera in scene 1 and the Table 4 scene, as the
    executor streams them (through the scene's camera model)."""
    from services.executor.actions import Executor
    from simulator.scene import scene_path
    from simulator.world import World

    scenes = [scene_path(1), ROOT / "services" / "perception" / "scenes" / "table4.toml"]
    out = []
    for i in range(count):
        world = World(scenes[i % len(scenes)], seed=i)
        msg = camera_frame(Executor(world).sense("robot_cam", 320, 240))
        out.append(msgspec.msgpack.encode(msg))
        world.close()
    return out


def stage_latency(detector: Detector, frames: list[bytes]) -> dict[str, float]:
    """Median ms per stage over the frames (after two warm-up frames)."""
    perceiver = Perceiver(detector)
    decoder = msgspec.msgpack.Decoder(CameraFrame)
    decode_ms, infer_ms, geom_ms, total_ms = [], [], [], []
    for i, raw in enumerate([frames[0], frames[0], *frames]):
        t0 = time.perf_counter()
        frame = decode_frame(decoder.decode(raw))
        t1 = time.perf_counter()
        perceiver.perceive(frame)
        t2 = time.perf_counter()
        if i < 2:
            continue
        decode_ms.append((t1 - t0) * 1000)
        infer_ms.append(perceiver.last.inference_s * 1000)
        geom_ms.append(perceiver.last.geometry_s * 1000)
        total_ms.append((t2 - t0) * 1000)
    return {
        "decode": statistics.median(decode_ms),
        "inference": statistics.median(infer_ms),
        "geometry": statistics.median(geom_ms),
        "total": statistics.median(total_ms),
        "p90_total": float(np.percentile(total_ms, 90)),
    }


def stream_rate(frames: list[bytes], seconds: float, threads: int) -> tuple[float, float]:
    """(frames published/s, detection batches received/s) with the stream unthrottled."""
    port = zh.free_port()
    received = 0
    lock = threading.Lock()

    def on_batch(_sample: zenoh.Sample) -> None:
        nonlocal received
        with lock:
            received += 1

    with zh.embedded_router(port):
        config = PerceptionConfig(
            zenoh=zh.client_options(port),
            stream_rate_hz=1000.0,
            threads=threads,
            frames="stream",
        )
        with PerceptionService(config) as _service:
            session = zh.open_session(zh.client_options(port))
            try:
                sub = session.declare_subscriber(full_key("artprof", DETECTIONS_KEY), on_batch)
                pub = session.declare_publisher(full_key("artprof", frame_key("robot_cam")))
                zh.wait_alive(session, "artprof", ["perception"], 10.0)
                published = 0
                start = time.monotonic()
                while time.monotonic() - start < seconds:
                    pub.put(frames[published % len(frames)])
                    published += 1
                    time.sleep(0.01)  # a 100 Hz camera: faster than perception can go
                elapsed = time.monotonic() - start
                time.sleep(0.2)
                sub.undeclare()
                pub.undeclare()
            finally:
                session.close()
    return published / elapsed, received / elapsed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--frames", type=int, default=40)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--stream-seconds", type=float, default=8.0)
    parser.add_argument("--out", type=Path, default=None, help="write the figures as JSON")
    ns = parser.parse_args(argv)
    print(f"rendering {ns.frames} frames (320 x 240) ...", flush=True)
    frames = render_frames(ns.frames)
    torch_det = TorchDetector(threads=ns.threads)
    with tempfile.TemporaryDirectory() as tmp:
        onnx_path = Path(tmp) / "centernet.onnx"
        export_onnx(torch_det, onnx_path)
        onnx_det = OnnxDetector(onnx_path, threads=ns.threads)
        results = {
            "torch": stage_latency(torch_det, frames),
            "onnx": stage_latency(onnx_det, frames),
        }
    print(f"\nper-frame latency, median ms over {ns.frames} frames, {ns.threads} threads")
    print(f"{'backend':<8} {'decode':>8} {'infer':>8} {'geometry':>9} {'total':>8} {'p90':>8}")
    for name, r in results.items():
        print(
            f"{name:<8} {r['decode']:8.2f} {r['inference']:8.2f} {r['geometry']:9.2f} "
            f"{r['total']:8.2f} {r['p90_total']:8.2f}"
        )
    t, o = results["torch"], results["onnx"]
    print(f"onnx / torch total: {o['total'] / t['total']:.2f}x")
    print(f"torch p50 / {BUDGET_MS:.0f} ms budget: {t['total'] / BUDGET_MS:.2f}")
    sent, got = stream_rate(frames, ns.stream_seconds, ns.threads)
    print(
        f"\nasynchronous mode: {got:.1f} detection batches/s sustained "
        f"(camera offered {sent:.0f} frames/s; {got / sent:.2f} of them processed, the rest "
        f"superseded by newer frames)"
    )
    if ns.out is not None:
        ns.out.write_text(
            json.dumps(
                {
                    "frames": ns.frames,
                    "threads": ns.threads,
                    "latency_ms": results,
                    "budget_ms": BUDGET_MS,
                    "stream": {"offered_per_s": sent, "batches_per_s": got},
                },
                indent=2,
            )
            + "\n"
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
