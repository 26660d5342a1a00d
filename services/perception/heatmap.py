"""Decoding a CenterNet's output, in numpy alone: the 3x3 peak search (no NMS) both backends
share, so the ONNX backend runs without torch."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
import numpy.typing as npt

STRIDE = 4
"""Output cells per input pixel: a 320 x 240 frame gives an 80 x 60 heatmap."""

FloatArray = npt.NDArray[np.float32]


@dataclass(frozen=True)
class RawDetection:
    """A decoded peak: class index, score, box in input pixels."""

    class_index: int
    score: float
    box_px: tuple[float, float, float, float]


def decode(
    heat: FloatArray,
    box: FloatArray,
    score_threshold: float,
    max_detections: int = 50,
) -> list[RawDetection]:
    """Peaks of one image's heatmap (C, h, w, probabilities) with their boxes (4, h, w, raw)."""
    num_classes, _h, _w = heat.shape
    kernel = np.ones((3, 3), np.uint8)
    peaks = np.zeros_like(heat, dtype=bool)
    for c in range(num_classes):
        plane = heat[c]
        if plane.max() < score_threshold:
            continue
        peaks[c] = (plane >= cv2.dilate(plane, kernel)) & (plane >= score_threshold)
    cs, ys, xs = np.nonzero(peaks)
    if len(cs) == 0:
        return []
    scores = heat[cs, ys, xs]
    order = np.argsort(-scores)[:max_detections]
    out = []
    for k in order:
        c, y, x = int(cs[k]), int(ys[k]), int(xs[k])
        bw = float(np.exp(box[0, y, x])) * STRIDE
        bh = float(np.exp(box[1, y, x])) * STRIDE
        ox = 1.0 / (1.0 + float(np.exp(-box[2, y, x])))
        oy = 1.0 / (1.0 + float(np.exp(-box[3, y, x])))
        cx, cy = (x + ox) * STRIDE, (y + oy) * STRIDE
        out.append(
            RawDetection(c, float(scores[k]), (cx - bw / 2, cy - bh / 2, cx + bw / 2, cy + bh / 2))
        )
    return out
