"""Perception's rows: latency per frame (the suite), accuracy and training (the weights' JSON)."""

from __future__ import annotations

from typing import Any

from bench.tables.common import (
    DASH,
    ROOT,
    Row,
    X,
    joined,
    load,
    met,
    provenance,
    suite,
    suite_provenance,
)

WEIGHTS = ROOT / "services" / "perception" / "weights" / "centernet.json"
EVAL_DRAWN = "seeds drawn 2026-12-15 after development"
WEIGHTS_DATE = "2026-12-21"
CAMERA_POSITION = "object_position_error_camera_cm"
"""The position error through the true camera pose rather than the believed one."""


def perception_rows() -> list[Row]:
    r = suite("perception")
    t, o = r["latency_ms"]["torch"], r["latency_ms"]["onnx"]
    budget = r["budget_ms"]
    return [
        Row(
            f"perception per 320{X}240 frame, p50 ({r['frames']} frames, {r['threads']} threads)",
            f"torch {t['total']:.1f} ms ({t['inference']:.1f} inference + {t['geometry']:.1f} "
            f"geometry + {t['decode']:.1f} decode), ONNX {o['total']:.1f} ms",
            f"budget {budget:.0f} ms: ONNX, the default backend, {met(o['total'] <= budget)}; "
            f"torch {met(t['total'] <= budget)}",
            suite_provenance(),
        )
    ]


def _weights(meta: dict[str, Any], command: str) -> str:
    """The weights' file of `command`, and which weights they are."""
    stage = len(meta.get("earlier_stages", [])) + 1
    share = meta["train"].get("redbot_share")
    trained = f", {share:.0%} of the training scenes from the RedBot's head" if share else ""
    return (
        f"{provenance(WEIGHTS, command)}; the stage-{stage} weights ({WEIGHTS_DATE}{trained}); "
        f"{EVAL_DRAWN}"
    )


def _worst_size(sets: list[dict[str, Any]]) -> list[float]:
    return [max(s["object_size_error_cm"]) for s in sets]


def accuracy_rows() -> list[Row]:
    meta = load(WEIGHTS)
    sets = meta["eval_sets"]
    seeds, clear, pos, cam = (
        [s[key] for s in sets]
        for key in ("seed", "clear_map50", "object_position_error_cm", CAMERA_POSITION)
    )
    size = _worst_size(sets)
    exact = meta.get("eval_sets_exact_camera")
    exact_text = (
        f"; on exact renders and the true pose: size {max(_worst_size(exact)) * 10:.1f} mm, "
        f"position {max(s['object_position_error_cm'] for s in exact) * 10:.1f} mm"
        if exact
        else ""
    )
    command = f"artprof perception eval --sets {len(sets)} --write"
    return [
        Row(
            f"perception accuracy under the D435i-class camera model and the pose the robot "
            f"believes ({len(sets)} held-out sets of {sets[0]['frames']} renders, seeds "
            f"{seeds[0]}{DASH}{seeds[-1]})",
            f"mAP@0.5 {joined(clear, '.3f')}, mean {sum(clear) / len(clear):.3f} (the VOC "
            f"devkit's protocol: best-IoU match only, IoU > 0.5; instances under 150 visible "
            f"pixels difficult, border-cut ones counted); "
            f"{joined([s['map50'] for s in sets], '.3f')} over every instance; object size error "
            f"(median, worst axis) {joined(size)} cm; position {joined(pos)} cm in the world "
            f"({joined(cam)} cm through the true camera pose){exact_text}",
            f"target mAP ≥ 0.95: {met(min(clear) >= 0.95)}; size ≤ 1 cm {met(max(size) <= 1.0)}, "
            f"position ≤ 2 cm {met(max(pos) <= 2.0)}",
            _weights(meta, command),
        ),
        *redbot_accuracy_rows(meta),
    ]


def redbot_accuracy_rows(meta: dict[str, Any]) -> list[Row]:
    """The detector seen from the RedBot-like robot's head camera, both arms in view."""
    sets = meta.get("eval_sets_redbot")
    if not sets:
        return []
    youbot = {s["seed"]: s for s in meta["eval_sets"]}
    seeds = [s["seed"] for s in sets]
    clear = [s["clear_map50"] for s in sets]
    beside = [youbot[s["seed"]]["clear_map50"] for s in sets if s["seed"] in youbot]
    command = f"artprof perception eval --robot redbot --sets {len(sets)} --write"
    as_well = bool(beside) and min(clear) >= min(beside) - 0.01
    return [
        Row(
            f"perception accuracy from the RedBot's head camera, both arms in view ({len(sets)} "
            f"held-out set(s) of {sets[0]['frames']} renders, seeds {seeds[0]}{DASH}{seeds[-1]})",
            f"mAP@0.5 {joined(clear, '.3f')} (the youBot's mast camera on the same seeds: "
            f"{joined(beside, '.3f')}); {joined([s['map50'] for s in sets], '.3f')} over every "
            f"instance; object size error (median, worst axis) {joined(_worst_size(sets))} cm; "
            f"position {joined([s['object_position_error_cm'] for s in sets])} cm",
            f"issue 12: as well as from the youBot's camera (within 0.01): {met(as_well)}",
            _weights(meta, command),
        )
    ]


def training_rows() -> list[Row]:
    meta = load(WEIGHTS)
    stages = [*meta.get("earlier_stages", []), {**meta["train"], **meta}]
    parts = []
    for i, st in enumerate(stages):
        how = "from scratch" if st.get("init_from") is None else "fine-tuned"
        cam = "through the camera model" if st.get("sensor") else "exact renders"
        if st.get("redbot_share"):
            cam += f", {st['redbot_share']:.0%} from the RedBot's head"
        took = (
            f"{(st['render_s'] + st['train_s']) / 60:.0f} min ({st['render_s'] / 60:.1f} min "
            f"renders + {st['train_s'] / 60:.0f} min training)"
            if "train_s" in st
            else "time not recorded"
        )
        parts.append(
            f"stage {i + 1} {how}, {st['images']:,} renders {cam} {X} {st['epochs']} epochs: {took}"
        )
    return [
        Row(
            "perception training, 2 cores",
            "; ".join(parts),
            "first weights: 50 min",
            provenance(WEIGHTS, meta["rebuild"]) + ", the last stage's command",
        )
    ]
