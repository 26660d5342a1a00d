"""A tiny CenterNet: a five-stage conv backbone, a light top-down neck and one head at stride 4.

The head predicts a per-class centre heatmap and, per cell, the log box size and the sub-cell
centre offset. Decoding (`heatmap.decode`, re-exported here) is a 3x3 peak search in numpy, so
the ONNX backend shares it without torch.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import torch
from torch import nn
from torch.nn import functional

from services.perception.heatmap import STRIDE, RawDetection, decode

__all__ = ["STRIDE", "CenterNet", "RawDetection", "Targets", "decode", "encode", "loss"]

WIDTHS = (16, 32, 64, 128, 192)
"""Channels of the five backbone stages. The stride-16 and stride-32 stages are wide (they cost
little at their resolution and carry what tells a grey cup from a grey box); the stride-2 and
stride-4 ones, where most of the arithmetic is, stay narrow."""
HEAD_WIDTH = 32
"""Channels of the stride-4 neck and head (24 in the first weights; 32 localises the small
objects a little better for 10 % more time a step)."""

FloatArray = npt.NDArray[np.float32]


def _cbr(cin: int, cout: int, stride: int = 1) -> nn.Sequential:
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, stride, 1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True)
    )


class CenterNet(nn.Module):
    """RGB uint8-range input (N, 3, H, W) -> heatmap logits (N, C, H/4, W/4), box (N, 4, ...)."""

    def __init__(
        self, num_classes: int, widths: tuple[int, ...] = WIDTHS, head: int = HEAD_WIDTH
    ) -> None:
        super().__init__()
        c1, c2, c3, c4, c5 = widths
        self.num_classes = num_classes
        self.s1 = _cbr(3, c1, 2)
        self.s2 = nn.Sequential(_cbr(c1, c2, 2), _cbr(c2, c2))
        self.s3 = nn.Sequential(_cbr(c2, c3, 2), _cbr(c3, c3))
        self.s4 = nn.Sequential(_cbr(c3, c4, 2), _cbr(c4, c4))
        self.s5 = nn.Sequential(_cbr(c4, c5, 2), _cbr(c5, c5))
        self.p4 = _cbr(c5 + c4, c3)
        self.p3 = _cbr(c3 + c3, c2)
        self.p2 = _cbr(c2 + c2, head)
        self.head = _cbr(head, head)
        self.heat = nn.Conv2d(head, num_classes, 1)
        self.box = nn.Conv2d(head, 4, 1)
        assert self.heat.bias is not None
        nn.init.constant_(self.heat.bias, -2.19)  # prior 0.1: stable focal loss at the start

    def forward(self, image: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        x = image / 255.0 - 0.5
        f2 = self.s2(self.s1(x))
        f3 = self.s3(f2)
        f4 = self.s4(f3)
        f5 = self.s5(f4)
        p = self.p4(torch.cat([functional.interpolate(f5, size=f4.shape[-2:]), f4], 1))
        p = self.p3(torch.cat([functional.interpolate(p, size=f3.shape[-2:]), f3], 1))
        p = self.p2(torch.cat([functional.interpolate(p, size=f2.shape[-2:]), f2], 1))
        h = self.head(p)
        return self.heat(h), self.box(h)


# --------------------------------------------------------------------------- targets and loss


@dataclass
class Targets:
    """Training targets of a batch at stride 4."""

    heat: FloatArray
    """(N, C, h, w) elliptical Gaussians, 1 at each centre cell."""
    box: FloatArray
    """(N, 4, h, w): log width, log height (cells), offset x, offset y at centre cells."""
    mask: FloatArray
    """(N, 1, h, w): 1 where a box target is set."""


def encode(
    boxes: list[list[tuple[int, tuple[float, float, float, float]]]],
    num_classes: int,
    height_px: int,
    width_px: int,
) -> Targets:
    """Targets for each image's (class index, box_px) list."""
    h, w = height_px // STRIDE, width_px // STRIDE
    n = len(boxes)
    heat = np.zeros((n, num_classes, h, w), np.float32)
    box = np.zeros((n, 4, h, w), np.float32)
    mask = np.zeros((n, 1, h, w), np.float32)
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float32)
    for i, items in enumerate(boxes):
        # big boxes first, so a small object's centre target wins a shared cell
        for c, (x0, y0, x1, y1) in sorted(items, key=lambda it: -(it[1][2] - it[1][0])):
            bw, bh = (x1 - x0) / STRIDE, (y1 - y0) / STRIDE
            cx, cy = (x0 + x1) / 2 / STRIDE, (y0 + y1) / 2 / STRIDE
            ix, iy = min(int(cx), w - 1), min(int(cy), h - 1)
            sx, sy = max(bw / 6, 0.6), max(bh / 6, 0.6)
            g = np.exp(-((xs - ix) ** 2) / (2 * sx * sx) - ((ys - iy) ** 2) / (2 * sy * sy))
            np.maximum(heat[i, c], g, out=heat[i, c])
            heat[i, c, iy, ix] = 1.0
            box[i, :, iy, ix] = (np.log(max(bw, 0.25)), np.log(max(bh, 0.25)), cx - ix, cy - iy)
            mask[i, 0, iy, ix] = 1.0
    return Targets(heat, box, mask)


def loss(
    heat_logits: torch.Tensor, box_pred: torch.Tensor, targets: Targets
) -> tuple[torch.Tensor, dict[str, float]]:
    """CenterNet focal loss on the heatmap plus L1 on log size and offset at centres."""
    gt = torch.from_numpy(targets.heat)
    pred = torch.sigmoid(heat_logits).clamp(1e-4, 1 - 1e-4)
    pos = gt.eq(1.0).float()
    neg_w = torch.pow(1 - gt, 4)
    pos_loss = torch.log(pred) * torch.pow(1 - pred, 2) * pos
    neg_loss = torch.log(1 - pred) * torch.pow(pred, 2) * neg_w * (1 - pos)
    n_pos = pos.sum().clamp(min=1.0)
    focal = -(pos_loss.sum() + neg_loss.sum()) / n_pos
    mask = torch.from_numpy(targets.mask)
    target_box = torch.from_numpy(targets.box)
    offset_pred = torch.sigmoid(box_pred[:, 2:])
    l1_size = (torch.abs(box_pred[:, :2] - target_box[:, :2]) * mask).sum() / n_pos
    l1_off = (torch.abs(offset_pred - target_box[:, 2:]) * mask).sum() / n_pos
    total = focal + l1_size + l1_off
    return total, {
        "focal": float(focal.detach()),
        "size": float(l1_size.detach()),
        "offset": float(l1_off.detach()),
    }
