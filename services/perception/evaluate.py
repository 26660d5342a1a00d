"""`artprof perception eval`: accuracy on held-out renders (seeds never trained on).

Prints mAP@0.5 per class and overall (VOC all-point AP), the median size error per dimension and
the median 3D position error of detections matched to ground truth, and the per-frame latency of
the service's perceiver split into inference and geometry. `--write` stores the figures in the
weights' JSON. Its flags are `EvalConfig`'s fields (`core/flags.py`).
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import msgspec
import numpy as np
from tqdm import tqdm

from core import flags
from core.frames import RGBD, Intrinsics
from schemas.perception import DetectionBatch
from services.perception.detector import DEFAULT_WEIGHTS, Box2D, Detector, TorchDetector
from services.perception.labels import OBJECT_CLASSES
from services.perception.pipeline import Perceiver
from services.perception.voc import average_precision, voc_match
from simulator.catalog import load_catalog
from simulator.sensor import PoseModel, SensorModel

if TYPE_CHECKING:
    from services.perception.synth_labels import Sample

EVAL_SEED = 11000
"""Evaluation renders start at this seed; training draws from generators seeded "seed:chunk".
Drawn on 2026-12-15, after the detector was built: the sets from seed 1000 to 4000 were looked at
while it was developed, so they are not held out any more."""
SET_SEED_STEP = 1000
"""`--sets N` measures seeds EVAL_SEED, EVAL_SEED + 1000, ..."""

MIN_VISIBLE_PX = 150
"""The headline AP counts every instance with at least this many visible pixels (about 12 x 12,
an apple 1.1 m away); smaller ones are `difficult` (a detection of one is neither right nor
wrong). The border does not matter: an object cut by it counts when enough of it shows."""


class EvalConfig(msgspec.Struct, forbid_unknown_fields=True):
    """What `artprof perception eval` measures; each field is a flag."""

    weights: str = str(DEFAULT_WEIGHTS)
    """The detector's weights (.pt); `--write` stores the figures in the JSON beside them."""
    seed: int = EVAL_SEED
    """First held-out seed."""
    frames: int = 1000
    """Held-out renders per set."""
    sets: int = 1
    """Held-out sets to measure: seeds SEED, SEED + 1000, ... (one AP is noisy)."""
    threads: int = 2
    """torch CPU threads."""
    exact_camera: bool = False
    """Exact renders and the simulator's camera pose (off: the camera model and the pose the
    robot believes, as the robot senses)."""
    robot: str = "youbot"
    """Whose camera: youbot (mast) or redbot (head, both arms in view)."""
    write: bool = False
    """Store the figures in the weights' JSON (keys `eval`, `eval_sets`, suffixed
    `_exact_camera` and `_<robot>` where those differ from the defaults)."""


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
    tally = _Tally(list(detector.labels))
    for s in tqdm(samples, desc="evaluate", unit="frame"):
        tally.count_truth(s)
        # AP over all scores; the service's share (above its threshold) is measured from depth
        t0 = time.perf_counter()
        boxes = detector.detect(s.rgb, 0.05)
        t1 = time.perf_counter()
        tally.count_boxes(s, boxes)
        height, width = s.depth_m.shape
        fx, fy, cx, cy = s.intrinsics
        k = Intrinsics(fx, fy, cx, cy, width, height)
        frame = RGBD("robot_cam", 0.0, s.rgb, s.depth_m, k, s.world_T_camera)
        batch = perceiver.measure(frame, [b for b in boxes if b.score >= score_threshold])
        tally.infer_ms.append((t1 - t0) * 1000)
        tally.geom_ms.append(perceiver.last.geometry_s * 1000)
        tally.total_ms.append(tally.infer_ms[-1] + tally.geom_ms[-1])
        tally.count_measurements(s, batch)
    return tally.report(len(samples), sensor, pose_model)


@dataclass
class _Tally:
    """What `evaluate` counts frame by frame, per label."""

    labels: list[str]
    scored: dict[str, list[tuple[float, bool]]] = field(default_factory=dict)
    """(score, true positive) of every detection, against every instance."""
    n_gt: dict[str, int] = field(default_factory=dict)
    clear_scored: dict[str, list[tuple[float, bool]]] = field(default_factory=dict)
    """The same where instances under MIN_VISIBLE_PX visible pixels are difficult."""
    clear_gt: dict[str, int] = field(default_factory=dict)
    size_err: dict[str, list[np.ndarray]] = field(default_factory=dict)
    pos_err: dict[str, list[float]] = field(default_factory=dict)
    cam_err: list[float] = field(default_factory=list)
    """Objects' position errors through the true camera pose (cm)."""
    total_ms: list[float] = field(default_factory=list)
    infer_ms: list[float] = field(default_factory=list)
    geom_ms: list[float] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.scored = {c: [] for c in self.labels}
        self.n_gt = dict.fromkeys(self.labels, 0)
        self.clear_scored = {c: [] for c in self.labels}
        self.clear_gt = dict.fromkeys(self.labels, 0)

    def count_truth(self, s: Sample) -> None:
        """The frame's ground-truth instances."""
        for i in s.instances:
            self.n_gt[i.label] = self.n_gt.get(i.label, 0) + 1

    def count_boxes(self, s: Sample, boxes: list[Box2D]) -> None:
        """The detector's boxes of the frame matched VOC's way, with and without the
        difficult instances."""
        gts = [(i.label, i.box_px) for i in s.instances]
        dets = [(b.label, b.score, b.box_px) for b in boxes]
        clear = [i.visible_px >= MIN_VISIBLE_PX for i in s.instances]
        for di, _, outcome in voc_match(dets, gts, [False] * len(gts)):
            self.scored.setdefault(dets[di][0], []).append((dets[di][1], outcome == "tp"))
        for di, _, outcome in voc_match(dets, gts, [not c for c in clear]):
            if outcome != "ignored":
                self.clear_scored.setdefault(dets[di][0], []).append((dets[di][1], outcome == "tp"))
        for (label, _), c in zip(gts, clear, strict=True):
            self.clear_gt[label] = self.clear_gt.get(label, 0) + int(c)

    def count_measurements(self, s: Sample, batch: DetectionBatch) -> None:
        """Size and position errors of the measured detections matched to an instance the
        image border does not cut."""
        gts = [(i.label, i.box_px) for i in s.instances]
        h, w = s.depth_m.shape
        sdets = [(d.label, d.score, d.box_px) for d in batch.detections]
        for di, gi, _ in voc_match(sdets, gts, [False] * len(gts)):
            d = batch.detections[di]
            if gi is None or d.size_m is None or d.position_m is None:
                continue
            inst = s.instances[gi]
            x0, y0, x1, y1 = inst.box_px
            if x0 <= 0 or y0 <= 0 or x1 >= w or y1 >= h:
                continue  # cut by the image border: its far side was never in view
            self.size_err.setdefault(d.label, []).append(
                np.abs(np.array(d.size_m) - np.array(inst.size_m)) * 100
            )
            self.pos_err.setdefault(d.label, []).append(
                float(np.linalg.norm(np.array(d.position_m) - np.array(inst.position_m))) * 100
            )
            if d.label in OBJECT_CLASSES:
                true_t = s.true_world_T_camera
                p = np.append(np.array(d.position_m), 1.0)
                if true_t is not None:
                    p = true_t @ np.linalg.inv(s.world_T_camera) @ p
                self.cam_err.append(float(np.linalg.norm(p[:3] - np.array(inst.position_m))) * 100)

    def report(
        self, frames: int, sensor: SensorModel | None, pose_model: PoseModel | None
    ) -> Report:
        """The figures of every frame counted."""
        labels, n_gt, clear_gt = self.labels, self.n_gt, self.clear_gt
        ap = {c: average_precision(self.scored[c], n_gt[c]) for c in labels if n_gt[c] > 0}
        clear_ap = {
            c: average_precision(self.clear_scored[c], clear_gt[c])
            for c in labels
            if clear_gt[c] > 0
        }
        report = Report(
            frames=frames,
            ap=ap,
            map50=float(np.mean(list(ap.values()))),
            clear_ap=clear_ap,
            clear_map50=float(np.mean(list(clear_ap.values()))),
            instances=n_gt,
            clear_instances=clear_gt,
        )
        size_err, pos_err = self.size_err, self.pos_err
        for label, errs in size_err.items():
            report.size_error_cm[label] = [float(v) for v in np.median(np.stack(errs), axis=0)]
            report.position_error_cm[label] = statistics.median(pos_err[label])
        obj_size = [e for c in OBJECT_CLASSES for e in size_err.get(c, [])]
        obj_pos = [e for c in OBJECT_CLASSES for e in pos_err.get(c, [])]
        if obj_size:
            report.object_size_error_cm = [float(v) for v in np.median(np.stack(obj_size), axis=0)]
            report.object_position_error_cm = statistics.median(obj_pos)
            report.object_position_error_camera_cm = statistics.median(self.cam_err)
            report.matched_objects = len(obj_size)
        report.sensor_model = sensor.as_json() if sensor is not None else None
        report.pose_model = pose_model.as_json() if pose_model is not None else None
        report.latency_ms = {
            "p50_total": float(np.percentile(self.total_ms, 50)),
            "p90_total": float(np.percentile(self.total_ms, 90)),
            "p50_inference": float(np.percentile(self.infer_ms, 50)),
            "p50_geometry": float(np.percentile(self.geom_ms, 50)),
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


def parse(argv: Sequence[str] | None = None) -> EvalConfig:
    """`artprof perception eval`'s flags (one per `EvalConfig` field) into an `EvalConfig`."""
    parser = argparse.ArgumentParser(prog="artprof perception eval", description=__doc__)
    robots = sorted(load_catalog().robots)
    flags.add_config_arguments(parser, EvalConfig, choices={"robot": robots})
    return EvalConfig(**flags.config_values(EvalConfig, parser.parse_args(argv)))


def run(config: EvalConfig) -> list[tuple[int, Report]]:
    """Measure every held-out set `config` asks for, print each report (and write them into
    the weights' JSON with `write`); the seeds and reports."""
    detector = TorchDetector(Path(config.weights), config.threads)
    reports: list[tuple[int, Report]] = []
    for k in range(config.sets):
        seed = config.seed + SET_SEED_STEP * k
        if config.exact_camera:
            report = evaluate(detector, seed, config.frames, robot_model=config.robot)
        else:
            sensor, pose = SensorModel(), PoseModel()
            report = evaluate(detector, seed, config.frames, 0.3, sensor, pose, config.robot)
        print_report(report, f"(seed {seed})")
        reports.append((seed, report))
    if len(reports) > 1:
        print("mAP@0.5 per held-out set (every instance / clear):")
        for seed, r in reports:
            print(f"  seed {seed}: {r.map50:.3f} / {r.clear_map50:.3f}")
    if config.write:
        meta_path = write_figures(config, reports)
        print(f"wrote metrics into {meta_path}")
    return reports


def write_figures(config: EvalConfig, reports: list[tuple[int, Report]]) -> Path:
    """Store the first set's report and every set's headline figures in the weights' JSON;
    its path."""
    meta_path = Path(config.weights).with_suffix(".json")
    meta = json.loads(meta_path.read_text())
    seed, first = reports[0]
    suffix = ("_exact_camera" if config.exact_camera else "") + (
        f"_{config.robot}" if config.robot != "youbot" else ""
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
    return meta_path


def main(argv: Sequence[str] | None = None) -> int:
    """`artprof perception eval ARGS`: parse, measure, report; the exit code."""
    run(parse(argv))
    return 0
