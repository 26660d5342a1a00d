"""The detector interface and its two backends: the committed torch CenterNet and any ONNX model.

A detector takes an RGB image and returns labelled 2D boxes with scores; the geometry does the
rest. The ONNX backend runs a model with the same outputs as `model.CenterNet` (`heat` logits
(1, C, H/4, W/4) and `box` (1, 4, H/4, W/4) from a uint8-range float (1, 3, H, W) input) and
takes its label map from a JSON file (`{"classes": [...], "input_width_px": ..,
"input_height_px": ..}`), the same JSON the torch weights carry.
"""

from __future__ import annotations

import json
import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, TypeVar

import cv2
import msgspec
import numpy as np
import numpy.typing as npt

from services.perception import heatmap
from services.perception.geometry import Box, box_iou

DEFAULT_WEIGHTS = Path(__file__).parent / "weights" / "centernet.pt"
DEFAULT_ONNX = DEFAULT_WEIGHTS.with_suffix(".onnx")
"""The committed weights exported to ONNX (`artprof perception train` writes both; the label map
is the weights' JSON): what the default `onnx` backend runs."""
LEGACY_WIDTHS = (16, 24, 48, 64, 96)
LEGACY_HEAD_WIDTH = 24
"""Stage and head widths of weights whose JSON predates its `widths` and `head_width` keys."""

F32 = npt.NDArray[np.float32]


SAME_OBJECT_IOU = 0.5
SAME_OBJECT_CENTRE = 0.15
"""Two peaks of different classes are one object (keep the better) when their boxes overlap by
SAME_OBJECT_IOU and their centres are within SAME_OBJECT_CENTRE of the smaller box's width and
height: a grey cup that might be a milk bottle. Overlap alone is not enough: a drawer fills much
of its cabinet's box, and both are there."""


class DetectorError(Exception):
    """A detector could not be built from its configuration."""


@dataclass(frozen=True)
class Box2D:
    """One 2D detection in the frame's pixels."""

    label: str
    score: float
    box_px: tuple[float, float, float, float]


class Detector(Protocol):
    """What the service needs of a detector."""

    labels: tuple[str, ...]
    """Every label it can output (ontology class names)."""

    def detect(self, rgb: npt.NDArray[np.uint8], score_threshold: float) -> list[Box2D]:
        """Boxes in `rgb` (H x W x 3, uint8) scoring at least `score_threshold`."""
        ...


class LabelMap(msgspec.Struct):
    """The JSON beside a model file: its classes and input size (other keys are ignored)."""

    classes: list[str]
    input_width_px: int = 320
    input_height_px: int = 240


class WeightsMeta(LabelMap):
    """The committed weights' JSON as the torch backend reads it: the label map plus the
    network's widths (older JSONs have none: the first weights' widths)."""

    widths: tuple[int, ...] = LEGACY_WIDTHS
    head_width: int = LEGACY_HEAD_WIDTH


M = TypeVar("M", bound=LabelMap)


def load_label_map(path: Path) -> LabelMap:
    return _load_json(path, LabelMap)


def _load_json(path: Path, kind: type[M]) -> M:
    try:
        return msgspec.json.decode(path.read_bytes(), type=kind)
    except (OSError, msgspec.DecodeError, msgspec.ValidationError) as exc:
        raise DetectorError(f"label map {path}: {exc}") from exc


class _HeatmapDetector:
    """Shared pre- and post-processing of CenterNet-style models."""

    def __init__(self, label_map: LabelMap) -> None:
        self.labels = tuple(label_map.classes)
        self.input_size = (label_map.input_width_px, label_map.input_height_px)

    def _input(self, rgb: npt.NDArray[np.uint8]) -> tuple[F32, float, float]:
        h, w = rgb.shape[:2]
        iw, ih = self.input_size
        img = rgb if (w, h) == (iw, ih) else cv2.resize(rgb, (iw, ih), interpolation=cv2.INTER_AREA)
        x = np.ascontiguousarray(img.transpose(2, 0, 1)[None], dtype=np.float32)
        return x, w / iw, h / ih

    def _run(
        self, x: npt.NDArray[np.float32]
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        raise NotImplementedError

    def detect(self, rgb: npt.NDArray[np.uint8], score_threshold: float) -> list[Box2D]:
        x, sx, sy = self._input(rgb)
        heat_logits, box = self._run(x)
        heat = 1.0 / (1.0 + np.exp(-heat_logits[0]))
        out: list[Box2D] = []
        for d in heatmap.decode(heat, box[0], score_threshold):  # best first
            x0, y0, x1, y1 = d.box_px
            box_px = (x0 * sx, y0 * sy, x1 * sx, y1 * sy)
            # CenterNet's peaks need no suppression within a class
            if not any(_same_object(box_px, o.box_px) for o in out):
                out.append(Box2D(self.labels[d.class_index], d.score, box_px))
        return out


def _same_object(a: Box, b: Box) -> bool:
    if box_iou(a, b) < SAME_OBJECT_IOU:
        return False
    width = min(a[2] - a[0], b[2] - b[0])
    height = min(a[3] - a[1], b[3] - b[1])
    dx = abs((a[0] + a[2]) - (b[0] + b[2])) / 2
    dy = abs((a[1] + a[3]) - (b[1] + b[3])) / 2
    return dx <= SAME_OBJECT_CENTRE * width and dy <= SAME_OBJECT_CENTRE * height


class TorchDetector(_HeatmapDetector):
    """The committed CenterNet (`weights/centernet.pt` + `.json`), run by torch on CPU."""

    def __init__(self, weights: Path = DEFAULT_WEIGHTS, threads: int = 2) -> None:
        import torch

        meta = _load_json(weights.with_suffix(".json"), WeightsMeta)
        super().__init__(meta)
        torch.set_num_threads(threads)
        self._torch = torch
        try:
            from services.perception import model as cn  # torch: imported by this backend only

            self.net = cn.CenterNet(len(self.labels), meta.widths, meta.head_width)
            state = torch.load(weights, map_location="cpu", weights_only=True)
            self.net.load_state_dict(state)
        except (OSError, RuntimeError, ValueError) as exc:
            raise DetectorError(f"weights {weights}: {exc}") from exc
        self.net.eval()

    def _run(
        self, x: npt.NDArray[np.float32]
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        with self._torch.inference_mode():
            heat, box = self.net(self._torch.from_numpy(x))
        return heat.numpy(), box.numpy()


class OnnxDetector(_HeatmapDetector):
    """A CenterNet-style ONNX model run by onnxruntime, labels from its JSON label map."""

    def __init__(
        self, model_path: Path, label_map_path: Path | None = None, threads: int = 2
    ) -> None:
        import onnxruntime as ort

        super().__init__(load_label_map(label_map_path or model_path.with_suffix(".json")))
        options = ort.SessionOptions()
        options.intra_op_num_threads = threads
        options.inter_op_num_threads = 1
        try:
            self.session = ort.InferenceSession(
                str(model_path), options, providers=["CPUExecutionProvider"]
            )
        except Exception as exc:  # onnxruntime raises its own untyped errors for bad files
            raise DetectorError(f"ONNX model {model_path}: {exc}") from exc
        self.input_name = self.session.get_inputs()[0].name
        outputs = [o.name for o in self.session.get_outputs()]
        if len(outputs) != 2:
            raise DetectorError(
                f"ONNX model {model_path} has outputs {outputs}; expected heat and box"
            )
        self.output_names = ["heat", "box"] if {"heat", "box"} <= set(outputs) else outputs

    def _run(
        self, x: npt.NDArray[np.float32]
    ) -> tuple[npt.NDArray[np.float32], npt.NDArray[np.float32]]:
        heat, box = self.session.run(self.output_names, {self.input_name: x})
        return np.asarray(heat, np.float32), np.asarray(box, np.float32)


def export_onnx(detector: TorchDetector, path: Path, label_map: bool = True) -> None:
    """Write the torch model as ONNX (outputs `heat`, `box`) with its label map beside it (not
    with `label_map=False`: beside the weights, their JSON is the label map already)."""
    import torch

    w, h = detector.input_size
    dummy = torch.zeros(1, 3, h, w)
    with warnings.catch_warnings(), _without_onnx_package():
        # the TorchScript exporter: the dynamo one needs `onnxscript`, which is not installed
        warnings.simplefilter("ignore", DeprecationWarning)
        torch.onnx.export(
            detector.net,
            (dummy,),
            str(path),
            input_names=["image"],
            output_names=["heat", "box"],
            opset_version=17,
            dynamo=False,
        )
    if not label_map:
        return
    meta: dict[str, Any] = {
        "classes": list(detector.labels),
        "input_width_px": w,
        "input_height_px": h,
    }
    path.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n")


@contextmanager
def _without_onnx_package() -> Iterator[None]:
    """Let the TorchScript exporter run without the `onnx` package.

    Its last step imports `onnx` only to splice onnxscript functions into the model; this model
    has none, so when `onnx` is absent that step is skipped (the bytes are already complete).
    """
    try:
        import onnx  # noqa: F401
    except ImportError:
        from torch.onnx._internal.torchscript_exporter import onnx_proto_utils

        original = onnx_proto_utils._add_onnxscript_fn
        onnx_proto_utils._add_onnxscript_fn = lambda model_bytes, custom_opsets: model_bytes
        try:
            yield
        finally:
            onnx_proto_utils._add_onnxscript_fn = original
        return
    yield


def build_detector(
    backend: str, model_path: str | None, label_map: str | None, threads: int
) -> Detector:
    """The detector a config names: `torch` or `onnx`, the committed weights (`.pt`, `.onnx`)
    unless `model_path`."""
    if backend == "torch":
        return TorchDetector(Path(model_path) if model_path else DEFAULT_WEIGHTS, threads)
    if backend == "onnx":
        path = Path(model_path) if model_path else DEFAULT_ONNX
        return OnnxDetector(path, Path(label_map) if label_map else None, threads)
    raise DetectorError(f"unknown detector backend {backend!r}; backends: torch, onnx")
