"""Training: deterministic parallel renders, and weights the detector loads."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from services.perception import dataset, train
from services.perception.detector import TorchDetector
from services.perception.labels import CLASSES


def test_renders_are_the_same_whatever_the_number_of_workers(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(dataset, "CHUNK_IMAGES", 3)  # 7 images: chunks of 3, 3 and 1
    serial = dataset.render_dataset(seed=7, images=7, workers=1)
    parallel = dataset.render_dataset(seed=7, images=7, workers=2)
    assert len(serial) == len(parallel) == 7
    for (rgb_a, boxes_a), (rgb_b, boxes_b) in zip(serial, parallel, strict=True):
        np.testing.assert_array_equal(rgb_a, rgb_b)
        assert boxes_a == boxes_b
    assert any(boxes for _, boxes in serial), "seven random scenes and not one labelled object"
    other = dataset.render_dataset(seed=8, images=3, workers=1)
    assert not np.array_equal(other[0][0], serial[0][0])


def test_a_short_training_run_writes_weights_the_detector_loads(tmp_path: Path) -> None:
    out = tmp_path / "tiny.pt"
    config = train.TrainConfig(seed=5, images=8, epochs=2, batch=4, threads=1)
    meta = train.train(config, out, cache_dir=tmp_path / "cache")
    assert len(list((tmp_path / "cache").glob("train_*_seed5_n8.npz"))) == 1
    written = json.loads(out.with_suffix(".json").read_text())
    assert written == json.loads(json.dumps(meta))  # what train returned is what it wrote
    assert written["classes"] == list(CLASSES)
    assert written["widths"] == list(config.widths)
    assert written["head_width"] == config.head_width
    assert written["rebuild"].endswith("--seed 5 --images 8 --epochs 2 --batch 4")
    assert written["epochs_done"] == 2 and len(written["loss_per_epoch"]) == 2
    assert all(np.isfinite(v) for epoch in written["loss_per_epoch"] for v in epoch.values())
    detector = TorchDetector(out, threads=1)  # a strict state-dict load: the widths must agree
    assert detector.net.s5[0][0].out_channels == config.widths[-1]
    assert detector.net.head[0].out_channels == config.head_width
    assert detector.detect(np.zeros((240, 320, 3), np.uint8), 0.99) == []
    # the second call reads the cached renders instead of rendering again
    again = dataset.render_dataset(5, 8, tmp_path / "cache")
    assert len(again) == 8
