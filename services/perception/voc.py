"""The PASCAL VOC devkit's detection protocol: matching in one image, all-point average precision.

Boxes are continuous pixel coordinates (x0, y0, x1, y1), so IoU has none of the devkit's +1 for
pixel-inclusive corners.
"""

from __future__ import annotations

import numpy as np

from services.perception.geometry import box_iou

Box = tuple[float, float, float, float]
VOC_IOU = 0.5
"""A detection is right when its IoU with a ground truth is above this (VOC: strictly)."""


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
