"""`python -m services.perception.evaluate`: accuracy on held-out renders (seeds never trained on).

Prints mAP@0.5 per class and overall (VOC all-point AP), the median size error per dimension and
the median 3D position error of detections matched to ground truth, and the per-frame latency of
the service's perceiver split into inference and geometry. `--write` stores the figures in the
weights' JSON.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from tqdm import tqdm

from services.perception.detector import DEFAULT_WEIGHTS, Detector, TorchDetector
from services.perception.geometry import box_iou
from services.perception.labels import OBJECT_CLASSES
from services.perception.pipeline import RGBD, Perceiver
from simulator.sensor import PoseModel, SensorModel

EVAL_SEED = 11000
"""Evaluation renders start at this seed; training draws from generators seeded "seed:chunk".
Drawn on 2026-12-15, after the detector was built: the sets from seed 1000 to 4000 were looked at
while it was developed, so they are not held out any more."""
SET_SEED_STEP = 1000
"""`--sets N` measures seeds EVAL_SEED, EVAL_SEED + 1000, ..."""

Box = tuple[float, float, float, float]
VOC_IOU = 0.5
"""A detection is right when its IoU with a ground truth is above this (VOC: strictly)."""
MIN_VISIBLE_PX = 150
"""The headline AP counts every instance with at least this many visible pixels (about 12 x 12,
an apple 1.1 m away); smaller ones are `difficult` (a detection of one is neither right nor
wrong). The border does not matter: an object cut by it counts when enough of it shows."""


def average_precision(scored: list[tuple[float, bool]], n_gt: int) -> float:
    """VOC all-point AP of (score, is true positive) detections against `n_gt` objects."""
    if n_gt == 0:
        return float("nan")
    scored = sorted(scored, key=lambda s: -s[0])
    tp = np.cumsum([1.0 if t else 0.0 for _, t in scored])
    fp = np.cumsum([0.0 if t else 1.0 for _, t in scored])
    if len(scored) == 0:
        return 0.0
    recall = np.concatenate([[0.0], tp / n_gt, [1.0]])
    precision = np.concatenate([[1.0], tp / np.maximum(tp + fp, 1e-9), [0.0]])
    for i in range(len(precision) - 2, -1, -1):
        precision[i] = max(precision[i], precision[i + 1])
    steps = np.nonzero(recall[1:] != recall[:-1])[0]
    return float(np.sum((recall[steps + 1] - recall[steps]) * precision[steps + 1]))


def voc_match(
    dets: list[tuple[str, float, Box]], gts: list[tuple[str, Box]], difficult: list[bool]
) -> list[tuple[int, int | None, str]]:
    """The PASCAL VOC devkit's matching in one image: detections in order of score, each
    compared with its best-IoU ground truth of the same label only. IoU > 0.5 with that ground
    truth: `tp` if it is not taken yet (it is taken now), `fp` if it is (a duplicate), `ignored`
    if it is difficult (neither right nor wrong). Otherwise `fp`. Returns (detection index,
    ground-truth index or None, outcome) in score order. Boxes are continuous pixel coordinates,
    so IoU has none of the devkit's +1 for pixel-inclusive corners."""
    taken: set[int] = set()
    out: list[tuple[int, int | None, str]] = []
    for di in sorted(range(len(dets)), key=lambda i: -dets[i][1]):
        label, _, box = dets[di]
        best, best_iou = None, -1.0
        for gi, (gl, gb) in enumerate(gts):
            if gl != label:
                continue
            v = box_iou(box, gb)
            if v > best_iou:
                best, best_iou = gi, v
        if best is None or best_iou <= VOC_IOU:
            out.append((di, None, "fp"))
        elif difficult[best]:
            out.append((di, best, "ignored"))
        elif best in taken:
            out.append((di, None, "fp"))
        else:
            taken.add(best)
            out.append((di, best, "tp"))
    return out


@dataclass
class Report:
    """What `evaluate` measured."""

    frames: int
    ap: dict[str, float]
    map50: float
    clear_ap: dict[str, float] = field(default_factory=dict)
    """AP where instances under MIN_VISIBLE_PX visible pixels are difficult (the headline)."""
    clear_map50: float = float("nan")
    instances: dict[str, int] = field(default_factory=dict)
    clear_instances: dict[str, int] = field(default_factory=dict)
    size_error_cm: dict[str, list[float]] = field(default_factory=dict)
    position_error_cm: dict[str, float] = field(default_factory=dict)
    object_size_error_cm: list[float] = field(default_factory=list)
    object_position_error_cm: float = float("nan")
    """Against the truth in the world, through the camera pose the robot believes."""
    object_position_error_camera_cm: float = float("nan")
    """The sensor's and the geometry's share: the same positions through the true camera pose."""
    matched_objects: int = 0
    sensor_model: dict[str, object] | None = None
    """The camera model the renders were seen through (None: exact renders)."""
    pose_model: dict[str, object] | None = None
    """How the camera's pose was believed (None: the simulator's)."""
    latency_ms: dict[str, float] = field(default_factory=dict)

    def as_json(self) -> dict[str, Any]:
        def clean(v: Any) -> Any:
            if isinstance(v, float):
                return None if np.isnan(v) else round(v, 4)
            if isinstance(v, dict):
                return {k: clean(x) for k, x in v.items()}
            if isinstance(v, list):
                return [clean(x) for x in v]
            return v

        return clean(self.__dict__)  # type: ignore[no-any-return]


def evaluate(
    detector: Detector,
    seed: int = EVAL_SEED,
    frames: int = 1000,
    score_threshold: float = 0.3,
    sensor: SensorModel | None = None,
    pose_model: PoseModel | None = None,
    robot_model: str = "youbot",
) -> Report:
    """Render `frames` held-out views from `seed` through the camera model `sensor` with the
    camera pose believed as `pose_model` says (both as the executor's robot senses by default;
    None: exact) and measure the detector and the geometry."""
    from services.perception import synth

    samples = synth.generate(
        seed, frames, sensor=sensor, pose_model=pose_model, robot_model=robot_model
    )
    perceiver = Perceiver(detector, score_threshold)
    labels = list(detector.labels)
    scored: dict[str, list[tuple[float, bool]]] = {c: [] for c in labels}
    n_gt = dict.fromkeys(labels, 0)
    clear_scored: dict[str, list[tuple[float, bool]]] = {c: [] for c in labels}
    clear_gt = dict.fromkeys(labels, 0)
    size_err: dict[str, list[np.ndarray]] = {}
    pos_err: dict[str, list[float]] = {}
    cam_err: list[float] = []
    total_ms: list[float] = []
    infer_ms: list[float] = []
    geom_ms: list[float] = []
    for s in tqdm(samples, desc="evaluate", unit="frame"):
        gts = [(i.label, i.box_px) for i in s.instances]
        for label, _ in gts:
            n_gt[label] = n_gt.get(label, 0) + 1
        # AP over all scores; the service's share (above its threshold) is measured from depth
        t0 = time.perf_counter()
        boxes = detector.detect(s.rgb, 0.05)
        t1 = time.perf_counter()
        dets = [(b.label, b.score, b.box_px) for b in boxes]
        h, w = s.depth_m.shape
        clear = [i.visible_px >= MIN_VISIBLE_PX for i in s.instances]
        for di, _, outcome in voc_match(dets, gts, [False] * len(gts)):
            scored.setdefault(dets[di][0], []).append((dets[di][1], outcome == "tp"))
        for di, _, outcome in voc_match(dets, gts, [not c for c in clear]):
            if outcome != "ignored":
                clear_scored.setdefault(dets[di][0], []).append((dets[di][1], outcome == "tp"))
        for (label, _), c in zip(gts, clear, strict=True):
            clear_gt[label] = clear_gt.get(label, 0) + int(c)
        frame = RGBD("robot_cam", 0.0, s.rgb, s.depth_m, s.intrinsics, s.world_T_camera)
        batch = perceiver.measure(frame, [b for b in boxes if b.score >= score_threshold])
        infer_ms.append((t1 - t0) * 1000)
        geom_ms.append(perceiver.last.geometry_s * 1000)
        total_ms.append(infer_ms[-1] + geom_ms[-1])
        sdets = [(d.label, d.score, d.box_px) for d in batch.detections]
        for di, gi, _ in voc_match(sdets, gts, [False] * len(gts)):
            d = batch.detections[di]
            if gi is None or d.size_m is None or d.position_m is None:
                continue
            inst = s.instances[gi]
            x0, y0, x1, y1 = inst.box_px
            if x0 <= 0 or y0 <= 0 or x1 >= w or y1 >= h:
                continue  # cut by the image border: its far side was never in view
            size_err.setdefault(d.label, []).append(
                np.abs(np.array(d.size_m) - np.array(inst.size_m)) * 100
            )
            pos_err.setdefault(d.label, []).append(
                float(np.linalg.norm(np.array(d.position_m) - np.array(inst.position_m))) * 100
            )
            if d.label in OBJECT_CLASSES:
                true_t = s.true_world_T_camera
                p = np.append(np.array(d.position_m), 1.0)
                if true_t is not None:
                    p = true_t @ np.linalg.inv(s.world_T_camera) @ p
                cam_err.append(float(np.linalg.norm(p[:3] - np.array(inst.position_m))) * 100)
    ap = {c: average_precision(scored[c], n_gt[c]) for c in labels if n_gt[c] > 0}
    clear_ap = {
        c: average_precision(clear_scored[c], clear_gt[c]) for c in labels if clear_gt[c] > 0
    }
    report = Report(
        frames=len(samples),
        ap=ap,
        map50=float(np.mean(list(ap.values()))),
        clear_ap=clear_ap,
        clear_map50=float(np.mean(list(clear_ap.values()))),
        instances=n_gt,
        clear_instances=clear_gt,
    )
    for label, errs in size_err.items():
        report.size_error_cm[label] = [float(v) for v in np.median(np.stack(errs), axis=0)]
        report.position_error_cm[label] = statistics.median(pos_err[label])
    obj_size = [e for c in OBJECT_CLASSES for e in size_err.get(c, [])]
    obj_pos = [e for c in OBJECT_CLASSES for e in pos_err.get(c, [])]
    if obj_size:
        report.object_size_error_cm = [float(v) for v in np.median(np.stack(obj_size), axis=0)]
        report.object_position_error_cm = statistics.median(obj_pos)
        report.object_position_error_camera_cm = statistics.median(cam_err)
        report.matched_objects = len(obj_size)
    report.sensor_model = sensor.as_json() if sensor is not None else None
    report.pose_model = pose_model.as_json() if pose_model is not None else None
    report.latency_ms = {
        "p50_total": float(np.percentile(total_ms, 50)),
        "p90_total": float(np.percentile(total_ms, 90)),
        "p50_inference": float(np.percentile(infer_ms, 50)),
        "p50_geometry": float(np.percentile(geom_ms, 50)),
    }
    report.ap = {c: ap.get(c, float("nan")) for c in labels}
    return report


def print_report(report: Report, n_gt_note: str = "") -> None:
    print(f"held-out frames: {report.frames} {n_gt_note}")
    print(
        f"{'class':<12} {'n':>5} {'AP@0.5':>7} {'n clear':>8} {'AP clear':>8} "
        f"{'size err L/W/H cm':>20} {'pos err cm':>10}"
    )
    for label, ap in report.ap.items():
        se = report.size_error_cm.get(label)
        pe = report.position_error_cm.get(label)
        se_s = "/".join(f"{v:.1f}" for v in se) if se else "-"
        pe_s = f"{pe:.1f}" if pe is not None else "-"
        print(
            f"{label:<12} {report.instances.get(label, 0):5d} {ap:7.3f} "
            f"{report.clear_instances.get(label, 0):8d} "
            f"{report.clear_ap.get(label, float('nan')):8.3f} {se_s:>20} {pe_s:>10}"
        )
    print(f"{'mAP@0.5':<12} {'':5} {report.map50:7.3f} {'':8} {report.clear_map50:8.3f}")
    print(
        f"(clear: instances under {MIN_VISIBLE_PX} visible pixels are 'difficult' and ignored, "
        "as VOC does: a detection of one is neither right nor wrong; the 0.95 target is on "
        "this column; matching and AP as the VOC devkit: best-IoU ground truth only, IoU > 0.5, "
        "all-point interpolation)"
    )
    obj = "/".join(f"{v:.2f}" for v in report.object_size_error_cm)
    print(
        f"objects ({report.matched_objects} matched, not cut by the border): median size error "
        f"L/W/H {obj} cm, median position error {report.object_position_error_cm:.2f} cm "
        f"({report.object_position_error_camera_cm:.2f} cm through the true camera pose)"
    )
    print(
        "camera: "
        + ("exact renders" if report.sensor_model is None else "D435i-class model")
        + ", pose: "
        + ("the simulator's" if report.pose_model is None else "as the robot believes it")
    )
    lat = report.latency_ms
    print(
        f"latency per frame: p50 {lat['p50_total']:.1f} ms (inference {lat['p50_inference']:.1f}, "
        f"geometry {lat['p50_geometry']:.1f}), p90 {lat['p90_total']:.1f} ms"
    )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m services.perception.evaluate", description=__doc__
    )
    parser.add_argument("--weights", type=Path, default=DEFAULT_WEIGHTS)
    parser.add_argument("--seed", type=int, default=EVAL_SEED)
    parser.add_argument("--frames", type=int, default=1000)
    parser.add_argument(
        "--sets",
        type=int,
        default=1,
        help="held-out sets to measure: seeds SEED, SEED + 1000, ... (one AP is noisy)",
    )
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument(
        "--exact-camera",
        action="store_true",
        help="exact renders and the simulator's camera pose (default: as the robot senses)",
    )
    parser.add_argument(
        "--robot",
        default="youbot",
        help="whose camera: youbot (mast) or redbot (head, both arms in view)",
    )
    parser.add_argument("--write", action="store_true", help="store the figures in the JSON")
    ns = parser.parse_args(argv)
    detector = TorchDetector(ns.weights, ns.threads)
    reports: list[tuple[int, Report]] = []
    for k in range(ns.sets):
        seed = ns.seed + SET_SEED_STEP * k
        if ns.exact_camera:
            report = evaluate(detector, seed, ns.frames, robot_model=ns.robot)
        else:
            report = evaluate(detector, seed, ns.frames, 0.3, SensorModel(), PoseModel(), ns.robot)
        print_report(report, f"(seed {seed})")
        reports.append((seed, report))
    if len(reports) > 1:
        print("mAP@0.5 per held-out set (every instance / clear):")
        for seed, r in reports:
            print(f"  seed {seed}: {r.map50:.3f} / {r.clear_map50:.3f}")
    if ns.write:
        meta_path = ns.weights.with_suffix(".json")
        meta = json.loads(meta_path.read_text())
        seed, first = reports[0]
        suffix = ("_exact_camera" if ns.exact_camera else "") + (
            f"_{ns.robot}" if ns.robot != "youbot" else ""
        )
        meta["eval" + suffix] = {"seed": seed, **first.as_json()}
        meta["eval_sets" + suffix] = [
            {
                "seed": s,
                "frames": r.frames,
                "map50": r.map50,
                "clear_map50": r.clear_map50,
                "object_size_error_cm": r.object_size_error_cm,
                "object_position_error_cm": r.object_position_error_cm,
                "object_position_error_camera_cm": r.object_position_error_camera_cm,
            }
            for s, r in reports
        ]
        meta_path.write_text(json.dumps(meta, indent=2) + "\n")
        print(f"wrote metrics into {meta_path}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
