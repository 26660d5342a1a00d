"""The CenterNet target encoding and the peak decoding are each other's inverse."""

from __future__ import annotations

import numpy as np
import pytest

from services.perception import model as cn
from services.perception.detector import LabelMap, _HeatmapDetector


def _logit(p: np.ndarray) -> np.ndarray:
    p = np.clip(p, 1e-6, 1 - 1e-6)
    return np.log(p / (1 - p))


def test_decode_recovers_encoded_boxes() -> None:
    boxes = [
        (0, (40.0, 30.0, 62.0, 51.0)),
        (3, (100.0, 60.0, 220.0, 130.0)),
        (0, (250.0, 180.0, 262.0, 195.0)),
    ]
    t = cn.encode([boxes], num_classes=4, height_px=240, width_px=320)
    raw = t.box[0].copy()
    raw[2:] = _logit(raw[2:])
    found = cn.decode(t.heat[0], raw, score_threshold=0.5)
    assert len(found) == 3
    got = sorted((d.class_index, d.box_px) for d in found)
    for (c, want), (gc, gbox) in zip(sorted(boxes), got, strict=True):
        assert gc == c
        np.testing.assert_allclose(gbox, want, atol=0.05)
        assert all(d.score == pytest.approx(1.0) for d in found)


def test_empty_heatmap_decodes_to_nothing() -> None:
    heat = np.zeros((4, 60, 80), np.float32)
    assert cn.decode(heat, np.zeros((4, 60, 80), np.float32), 0.3) == []


def test_one_peak_per_blob_no_nms_needed() -> None:
    t = cn.encode([[(1, (10.0, 10.0, 90.0, 90.0))]], 2, 240, 320)
    raw = t.box[0].copy()
    raw[2:] = _logit(raw[2:])
    heat = t.heat[0] * 0.9  # a smooth blob: only its maximum is a peak
    assert len(cn.decode(heat, raw, 0.1)) == 1


def test_network_output_shapes_match_the_stride() -> None:
    import torch

    net = cn.CenterNet(12).eval()
    with torch.inference_mode():
        heat, box = net(torch.zeros(1, 3, 240, 320))
    assert heat.shape == (1, 12, 240 // cn.STRIDE, 320 // cn.STRIDE)
    assert box.shape == (1, 4, 240 // cn.STRIDE, 320 // cn.STRIDE)


class _Fixed(_HeatmapDetector):
    """A detector whose network output is given: encoded boxes with a score per class."""

    def __init__(self, boxes: list[tuple[int, tuple[float, float, float, float]]]) -> None:
        super().__init__(LabelMap(classes=["Cup", "MilkBottle", "Cabinet", "Drawer"]))
        t = cn.encode([boxes], num_classes=4, height_px=240, width_px=320)
        scores = np.array([0.9, 0.6, 0.8, 0.7], np.float32)[:, None, None]
        self.heat = _logit(t.heat[0] * scores)[None].astype(np.float32)
        raw = t.box[0].copy()
        raw[2:] = _logit(raw[2:])
        self.box = raw[None].astype(np.float32)

    def _run(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return self.heat, self.box


def test_one_object_keeps_one_label_but_a_drawer_stays_inside_its_cabinet() -> None:
    cup_as_milk = _Fixed([(0, (100.0, 60.0, 112.0, 92.0)), (1, (100.0, 61.0, 112.0, 92.0))])
    assert [b.label for b in cup_as_milk.detect(np.zeros((240, 320, 3), np.uint8), 0.3)] == ["Cup"]
    # the drawer is the upper 60 % of the cabinet's box: IoU 0.6, centres a fifth apart
    nested = _Fixed([(2, (40.0, 40.0, 200.0, 200.0)), (3, (40.0, 40.0, 200.0, 136.0))])
    found = nested.detect(np.zeros((240, 320, 3), np.uint8), 0.3)
    assert sorted(b.label for b in found) == ["Cabinet", "Drawer"]
