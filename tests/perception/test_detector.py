"""The committed detector on executor renders, and the same model through the ONNX backend."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from core.frames import RGBD
from services.perception.detector import (
    DEFAULT_WEIGHTS,
    DetectorError,
    OnnxDetector,
    TorchDetector,
    build_detector,
    export_onnx,
)
from services.perception.labels import CLASSES
from services.perception.pipeline import Perceiver

SCENES = Path(__file__).resolve().parents[2] / "services" / "perception" / "scenes"


@pytest.fixture(scope="module")
def torch_detector() -> TorchDetector:
    return TorchDetector(threads=1)


def render(scene: Path) -> RGBD:
    from simulator.world import World

    world = World(scene, seed=0)
    frame = world.render("robot_cam", 320, 240)
    world.close()
    return frame


def test_committed_weights_carry_their_label_map_and_seed() -> None:
    meta = json.loads(DEFAULT_WEIGHTS.with_suffix(".json").read_text())
    assert meta["classes"] == list(CLASSES)
    assert isinstance(meta["train"]["seed"], int)


def test_scene1_apple_is_found_and_measured(torch_detector: TorchDetector) -> None:
    from simulator.scene import scene_path

    frame = render(scene_path(1))
    batch = Perceiver(torch_detector).perceive(frame)
    apples = [d for d in batch.detections if d.label == "Apple"]
    assert len(apples) == 1
    assert apples[0].position_m is not None and apples[0].size_m is not None
    np.testing.assert_allclose(apples[0].size_m, (0.08, 0.08, 0.08), atol=0.01)


def test_the_committed_onnx_model_is_the_committed_weights(torch_detector: TorchDetector) -> None:
    """The default backend runs weights/centernet.onnx: it must be the .pt beside it, exported
    (`artprof perception train` writes both), and give its boxes on a render."""
    onnx = build_detector("onnx", None, None, threads=1)
    assert isinstance(onnx, OnnxDetector)
    assert onnx.labels == torch_detector.labels == tuple(CLASSES)
    for scene in (SCENES / "table4.toml", SCENES / "figure8.toml"):
        rgb = render(scene).rgb
        want = torch_detector.detect(rgb, 0.3)
        got = onnx.detect(rgb, 0.3)
        assert want and [b.label for b in got] == [b.label for b in want]
        for g, w in zip(got, want, strict=True):
            assert g.score == pytest.approx(w.score, abs=1e-3)
            np.testing.assert_allclose(g.box_px, w.box_px, atol=0.05)


def test_onnx_backend_gives_the_torch_boxes(torch_detector: TorchDetector, tmp_path: Path) -> None:
    path = tmp_path / "centernet.onnx"
    export_onnx(torch_detector, path)
    onnx = build_detector("onnx", str(path), None, threads=1)
    assert isinstance(onnx, OnnxDetector)
    assert onnx.labels == torch_detector.labels
    frame = render(SCENES / "table4.toml")
    want = torch_detector.detect(frame.rgb, 0.3)
    got = onnx.detect(frame.rgb, 0.3)
    assert [b.label for b in got] == [b.label for b in want]
    for g, w in zip(got, want, strict=True):
        assert g.score == pytest.approx(w.score, abs=1e-3)
        np.testing.assert_allclose(g.box_px, w.box_px, atol=0.05)


def test_onnx_backend_takes_another_label_map(
    torch_detector: TorchDetector, tmp_path: Path
) -> None:
    path = tmp_path / "model.onnx"
    export_onnx(torch_detector, path)
    renamed = tmp_path / "labels.json"
    renamed.write_text(json.dumps({"classes": [f"Thing{i}" for i in range(len(CLASSES))]}))
    onnx = OnnxDetector(path, renamed, threads=1)
    assert onnx.labels[0] == "Thing0"


def test_bad_detector_configs_say_what_is_wrong(tmp_path: Path) -> None:
    with pytest.raises(DetectorError, match="backends: torch, onnx"):
        build_detector("yolo", None, None, 1)
    with pytest.raises(DetectorError, match=r"missing\.(onnx|json)"):
        build_detector("onnx", str(tmp_path / "missing.onnx"), None, 1)
    bad = tmp_path / "bad.onnx"
    bad.write_bytes(b"not a model")
    (tmp_path / "bad.json").write_text(json.dumps({"classes": ["Apple"]}))
    with pytest.raises(DetectorError, match=r"bad\.onnx"):
        build_detector("onnx", str(bad), None, 1)
