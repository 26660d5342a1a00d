"""`artprof perception train`: rebuild the committed detector weights from a seed.

Renders a domain-randomised dataset (`dataset`, in parallel worker processes), trains the
CenterNet from scratch (or on from earlier weights) on CPU and writes `<out>.pt` (state dict)
and `<out>.json` (classes, input size, dataset seed, training settings, losses, the command that
rebuilds it; `artprof perception eval --write` adds metrics). Its flags are `TrainConfig`'s
fields (`core/flags.py`; the backbone's `--widths` and the camera model's `--sensor` by hand),
plus `--out` and `--cache`. Same seed, same renders; torch's CPU kernels make the weights close
to, not bit-equal with, the committed ones.
"""

from __future__ import annotations

import argparse
import copy
import json
import shlex
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import cv2
import msgspec
import numpy as np
import numpy.typing as npt
import torch
from tqdm import tqdm

from core import flags
from services.perception import model as cn
from services.perception.dataset import DEFAULT_CACHE, Boxes, render_dataset
from services.perception.detector import DEFAULT_WEIGHTS, TorchDetector, export_onnx
from services.perception.labels import CLASSES
from simulator.sensor import SensorModel

PROG = "artprof perception train"
"""The command's name, as help and the rebuild command state it."""


class TrainConfig(msgspec.Struct, forbid_unknown_fields=True):
    """What `train` does; written into the weights' JSON."""

    seed: int = 1
    """Dataset and initialisation seed (evaluation renders come from other generators).
    The defaults are the committed weights' first stage (but for `sensor`: it saw exact
    renders)."""
    images: int = 6000
    """Training renders."""
    epochs: int = 30
    """Passes over the training renders."""
    batch: int = 16
    """Crops per optimiser step."""
    lr: float = 3e-3
    """Peak learning rate of the one-cycle schedule."""
    threads: int = 2
    """torch CPU threads (and render worker processes)."""
    width_px: int = 320
    """Frame width the detector runs at (the JSON's input size)."""
    height_px: int = 240
    """Frame height the detector runs at (the JSON's input size)."""
    crop_width_px: int = 192
    """Width of the random crops training sees (with the height a third of the frame: three
    times the steps per minute; the network is fully convolutional, so it runs on whole
    frames)."""
    crop_height_px: int = 144
    """Height of the random crops training sees."""
    object_crop_p: float = 0.8
    """Share of crops placed around a random labelled instance (most of a mast-camera frame is
    the robot itself and the floor)."""
    scale_min: float = 0.8
    """Smallest random zoom of the frame before cropping."""
    scale_max: float = 1.4
    """Largest random zoom of the frame before cropping."""
    widths: tuple[int, ...] = cn.WIDTHS
    """The backbone's stage widths (the JSON keeps them: the detector builds the same net)."""
    head_width: int = cn.HEAD_WIDTH
    """The detection head's width (kept in the JSON like `widths`)."""
    init_from: str | None = None
    """Start from these weights (a fine-tuning stage) instead of from scratch; their JSON's
    training record is kept under `earlier_stages`."""
    redbot_share: float = 0.0
    """Share of the training scenes seen from the RedBot-like robot's head camera, its two arms
    in view (the rest from the youBot's mast camera)."""
    sensor: SensorModel = msgspec.field(default_factory=SensorModel)
    """The camera model the training renders are seen through (`simulator.sensor`: exposure
    and pixel noise on RGB; the detector sees no depth). The JSON records it."""


def _augment(
    rng: np.random.Generator,
    rgb: npt.NDArray[np.uint8],
    boxes: Boxes,
    config: TrainConfig,
) -> tuple[npt.NDArray[np.float32], Boxes]:
    """Zoom, flip, crop (around an instance or anywhere), gain, bias and noise."""
    s = float(rng.uniform(config.scale_min, config.scale_max))
    img = cv2.resize(rgb, None, fx=s, fy=s, interpolation=cv2.INTER_LINEAR)
    boxes = [(c, (b[0] * s, b[1] * s, b[2] * s, b[3] * s)) for c, b in boxes]
    h, w = img.shape[:2]
    if rng.random() < 0.5:
        img = img[:, ::-1]
        boxes = [(c, (w - b[2], b[1], w - b[0], b[3])) for c, b in boxes]
    ch, cw = min(config.crop_height_px, h), min(config.crop_width_px, w)
    if boxes and rng.random() < config.object_crop_p:
        _, (bx0, by0, bx1, by1) = boxes[int(rng.integers(len(boxes)))]
        cx = (bx0 + bx1) / 2 + rng.uniform(-0.4, 0.4) * cw
        cy = (by0 + by1) / 2 + rng.uniform(-0.4, 0.4) * ch
        x0 = int(np.clip(cx - cw / 2, 0, w - cw))
        y0 = int(np.clip(cy - ch / 2, 0, h - ch))
    else:
        y0, x0 = int(rng.integers(0, h - ch + 1)), int(rng.integers(0, w - cw + 1))
    out = img[y0 : y0 + ch, x0 : x0 + cw].astype(np.float32)
    cropped: Boxes = []
    for c, (bx0, by0, bx1, by1) in boxes:
        nx0, ny0 = max(bx0 - x0, 0.0), max(by0 - y0, 0.0)
        nx1, ny1 = min(bx1 - x0, float(cw)), min(by1 - y0, float(ch))
        if nx1 - nx0 >= 4 and ny1 - ny0 >= 4:  # the part in view, as the frame border cuts
            cropped.append((c, (nx0, ny0, nx1, ny1)))
    gain = rng.uniform(0.75, 1.25)
    bias = rng.uniform(-20, 20)
    out *= gain
    out += bias + rng.standard_normal(out.shape, dtype=np.float32) * rng.uniform(0.0, 4.0)
    np.clip(out, 0, 255, out=out)
    return out, cropped


def train(config: TrainConfig, out: Path, cache_dir: Path | None = None) -> dict[str, object]:
    """Render, train, save after every epoch; returns the JSON written beside the weights."""
    torch.set_num_threads(config.threads)
    torch.manual_seed(config.seed)
    started = time.monotonic()
    samples = render_dataset(
        config.seed, config.images, cache_dir, config.threads, config.sensor, config.redbot_share
    )
    render_s = time.monotonic() - started

    net = cn.CenterNet(len(CLASSES), config.widths, config.head_width)
    earlier: list[object] = []
    if config.init_from is not None:
        init = Path(config.init_from)
        net.load_state_dict(torch.load(init, map_location="cpu", weights_only=True))
        before = json.loads(init.with_suffix(".json").read_text())
        stage = {
            **before["train"],
            **{k: before[k] for k in ("render_s", "train_s", "epochs_done") if k in before},
        }
        earlier = [*before.get("earlier_stages", []), stage]
    # channels-last runs oneDNN's faster convolution kernels on CPU (about 10 % a step)
    net = net.to(memory_format=torch.channels_last)  # type: ignore[call-overload]  # torch's stubs lack it
    opt = torch.optim.AdamW(net.parameters(), lr=config.lr, weight_decay=1e-4)
    steps_per_epoch = len(samples) // config.batch
    sched = torch.optim.lr_scheduler.OneCycleLR(
        opt, max_lr=config.lr, total_steps=steps_per_epoch * config.epochs, pct_start=0.15
    )
    # an exponential moving average of the weights is what gets saved: steadier than the last
    # step's weights, and usable after any epoch
    ema = copy.deepcopy(net)
    ema.eval()
    rng = np.random.default_rng(config.seed)
    crop = (config.crop_height_px, config.crop_width_px)
    history: list[dict[str, float]] = []
    meta: dict[str, object] = {}
    net.train()
    for epoch in range(config.epochs):
        order = rng.permutation(len(samples))
        totals: dict[str, float] = {"focal": 0.0, "size": 0.0, "offset": 0.0}
        bar = tqdm(range(steps_per_epoch), desc=f"epoch {epoch + 1}/{config.epochs}", unit="step")
        for step in bar:
            idx = order[step * config.batch : (step + 1) * config.batch]
            images: list[npt.NDArray[np.float32]] = []
            batch_boxes: list[Boxes] = []
            for i in idx:
                rgb, labelled = samples[i]
                img, bx = _augment(rng, rgb, labelled, config)
                images.append(img)
                batch_boxes.append(bx)
            batch = torch.from_numpy(np.stack(images)).permute(0, 3, 1, 2)  # NHWC memory
            targets = cn.encode(batch_boxes, len(CLASSES), *crop)
            heat, box = net(batch)
            total, parts = cn.loss(heat, box, targets)
            opt.zero_grad()
            total.backward()
            opt.step()
            sched.step()
            _update_ema(ema, net, sched.last_epoch)
            for k, v in parts.items():
                totals[k] += v
            bar.set_postfix(loss=f"{float(total.detach()):.3f}")
        history.append({k: round(v / steps_per_epoch, 4) for k, v in totals.items()})
        train_s = time.monotonic() - started - render_s
        meta = _save(ema, out, config, render_s, train_s, history, earlier)
    _export(out)
    return meta


def _export(weights: Path) -> None:
    """The trained weights as ONNX beside them, for the default `onnx` backend."""
    export_onnx(TorchDetector(weights, threads=1), weights.with_suffix(".onnx"), label_map=False)


def _update_ema(ema: cn.CenterNet, net: cn.CenterNet, step: int) -> None:
    decay = min(0.998, (1 + step) / (10 + step))
    with torch.no_grad():
        for e, p in zip(ema.parameters(), net.parameters(), strict=True):
            e.mul_(decay).add_(p.detach(), alpha=1 - decay)
        for eb, b in zip(ema.buffers(), net.buffers(), strict=True):
            eb.copy_(b)


def _save(
    net: cn.CenterNet,
    out: Path,
    config: TrainConfig,
    render_s: float,
    train_s: float,
    history: list[dict[str, float]],
    earlier: list[object],
) -> dict[str, object]:
    """Write the weights and their JSON (after every epoch: an interrupted run leaves both)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.contiguous() for k, v in net.state_dict().items()}
    torch.save(state, out)
    meta: dict[str, object] = {
        "model": "centernet-tiny",
        "classes": list(CLASSES),
        "input_width_px": config.width_px,
        "input_height_px": config.height_px,
        "stride": cn.STRIDE,
        "widths": list(config.widths),
        "head_width": config.head_width,
        "train": msgspec.to_builtins(config),
        "sensor_model": config.sensor.as_json(),
        "rebuild": rebuild_command(config),
        "epochs_done": len(history),
        "render_s": round(render_s, 1),
        "train_s": round(train_s, 1),
        "loss_per_epoch": history,
        "parameters": sum(p.numel() for p in net.parameters()),
    }
    if earlier:
        meta["earlier_stages"] = earlier
    out.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n")
    return meta


BY_HAND = ("widths", "sensor")
"""The TrainConfig fields whose flags `add_by_hand_arguments` adds: `--widths 16 32 ...` (the
tuple) and `--sensor JSON` (the nested camera model)."""
ALWAYS_STATED = ("seed", "images", "epochs")
"""Fields the rebuild command states even at their defaults."""
NOT_STATED = ("threads",)
"""Fields the rebuild command leaves out: they change the speed, not the weights."""


def _sensor_json(text: str) -> SensorModel:
    """`--sensor`'s value: a JSON object of `SensorModel` fields, the others at their defaults."""
    try:
        return msgspec.json.decode(text, type=SensorModel)
    except (msgspec.ValidationError, msgspec.DecodeError) as exc:
        raise argparse.ArgumentTypeError(f"not a camera model: {exc}") from exc


def add_by_hand_arguments(parser: argparse.ArgumentParser) -> None:
    """The flags of the BY_HAND fields, their help the fields' docstrings."""
    docs = flags.field_docs(TrainConfig)
    default = TrainConfig()
    widths = " ".join(str(w) for w in default.widths)
    parser.add_argument(
        flags.flag_name("widths"),
        type=int,
        nargs="+",
        default=None,
        metavar="W",
        help=f"{docs['widths']} (default: {widths})".replace("%", "%%"),
    )
    parser.add_argument(
        flags.flag_name("sensor"),
        type=_sensor_json,
        default=None,
        metavar="JSON",
        help=(
            f"{docs['sensor']} A JSON object of its fields, the others at their defaults: "
            """'{"enabled": false}' renders exact (default: the D435i-class model)"""
        ).replace("%", "%%"),
    )


def parser() -> argparse.ArgumentParser:
    """`artprof perception train`'s flags: one per TrainConfig field, `--out` and `--cache`."""
    parser = argparse.ArgumentParser(prog=PROG, description=__doc__)
    flags.add_config_arguments(parser, TrainConfig, by_hand=BY_HAND)
    add_by_hand_arguments(parser)
    parser.add_argument(
        "--out",
        type=Path,
        default=DEFAULT_WEIGHTS,
        help="the weights file to write (.pt; its .json beside it) (default: the committed one)",
    )
    parser.add_argument(
        "--cache",
        type=Path,
        default=DEFAULT_CACHE,
        help=f"where rendered training sets are kept between runs (default: {DEFAULT_CACHE})",
    )
    return parser


def parse(argv: Sequence[str] | None = None) -> tuple[TrainConfig, Path, Path]:
    """The config, the weights file and the render cache from the flags."""
    ns = parser().parse_args(argv)
    values = flags.config_values(TrainConfig, ns, BY_HAND)
    if ns.widths is not None:
        values["widths"] = tuple(ns.widths)
    if ns.sensor is not None:
        values["sensor"] = ns.sensor
    return TrainConfig(**values), ns.out, ns.cache


def _flag_words(name: str, value: Any) -> list[str]:
    """A field's value as the flag words that set it."""
    if isinstance(value, bool):
        return [flags.flag_name(name) if value else "--no-" + name.replace("_", "-")]
    if isinstance(value, tuple):
        return [flags.flag_name(name), *(str(v) for v in value)]
    if isinstance(value, SensorModel):
        default = msgspec.to_builtins(SensorModel())
        changed = {k: v for k, v in msgspec.to_builtins(value).items() if default[k] != v}
        return [flags.flag_name(name), shlex.quote(json.dumps(changed))]
    return [flags.flag_name(name), shlex.quote(str(value))]


def rebuild_command(config: TrainConfig) -> str:
    """The command that trains `config` again: seed, images and epochs always, every other field
    that differs from its default (threads never)."""
    default = TrainConfig()
    words = [
        word
        for name in TrainConfig.__struct_fields__
        if name not in NOT_STATED
        and (name in ALWAYS_STATED or getattr(config, name) != getattr(default, name))
        for word in _flag_words(name, getattr(config, name))
    ]
    return f"MUJOCO_GL=egl {PROG} " + " ".join(words)


def main(argv: Sequence[str] | None = None) -> int:
    """`artprof perception train ARGS`: parse, train, say what was written; the exit code."""
    config, out, cache = parse(argv)
    meta = train(config, out, cache)
    print(
        f"wrote {out} ({meta['parameters']} parameters, render {meta['render_s']} s, "
        f"train {meta['train_s']} s)"
    )
    return 0
