"""`python -m services.perception.train`: rebuild the committed detector weights from a seed.

Renders a domain-randomised dataset (services/perception/synth.py, in parallel worker processes),
trains the CenterNet from scratch on CPU and writes `<out>.pt` (state dict) and `<out>.json`
(classes, input size, dataset seed, training settings, losses; `evaluate --write` adds metrics).
Same seed, same renders; torch's CPU kernels make the weights close to, not bit-equal with, the
committed ones.
"""

from __future__ import annotations

import argparse
import copy
import hashlib
import json
import multiprocessing
import random
import sys
import time
from collections.abc import Iterator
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
from services.perception.labels import CLASSES
from simulator.sensor import SensorModel

WEIGHTS_DIR = Path(__file__).parent / "weights"
DEFAULT_WEIGHTS = WEIGHTS_DIR / "centernet.pt"
DEFAULT_CACHE = Path.home() / ".cache" / "artprof" / "perception"
"""Rendered training sets are kept here between runs (delete it to render again)."""

CHUNK_IMAGES = 64
"""Renders per worker task; chunk k of seed s draws from its own generator seeded "s:k", so the
dataset is the same whatever the number of workers (and never meets the evaluation's seeds)."""


class TrainConfig(msgspec.Struct, forbid_unknown_fields=True):
    """What `train` does; written into the weights' JSON."""

    seed: int = 1
    """Dataset and initialisation seed (evaluation renders come from other generators).
    The defaults are the recipe of the committed weights."""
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
    height_px: int = 240
    """Frame size the detector runs at (the JSON's input size)."""
    crop_width_px: int = 192
    crop_height_px: int = 144
    """Training sees random crops this big (a third of the frame: three times the steps per
    minute; the network is fully convolutional, so it runs on whole frames)."""
    object_crop_p: float = 0.8
    """Share of crops placed around a random labelled instance (most of a mast-camera frame is
    the robot itself and the floor)."""
    scale_min: float = 0.8
    scale_max: float = 1.4
    """Random zoom of the frame before cropping."""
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


Boxes = list[tuple[int, tuple[float, float, float, float]]]
Dataset = list[tuple[npt.NDArray[np.uint8], Boxes]]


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


def _render_chunk(job: tuple[int, int, int, dict[str, Any], float]) -> Dataset:
    """Renders `count` training samples of chunk `k` of `seed` through the camera model
    `sensor`, a share `redbot_share` of its scenes from the RedBot's head camera (runs in a
    worker process)."""
    from services.perception import synth

    seed, k, count, sensor_fields, redbot_share = job
    sensor = msgspec.convert(sensor_fields, SensorModel)
    rng = random.Random(f"{seed}:{k}")
    # its own generator: with no RedBot share, the renders are those of earlier recipes
    robot_rng = random.Random(f"{seed}:{k}:robot")
    noise = np.random.default_rng([seed, k, 3301])
    catalog = synth.training_catalog()
    out: Dataset = []
    while len(out) < count:
        robot = "redbot" if redbot_share > 0 and robot_rng.random() < redbot_share else "youbot"
        scene = synth.SceneRenderer(rng, catalog, robot)
        try:
            for _ in range(min(4, count - len(out))):
                scene.randomise()
                s = scene.render(with_depth=False, sensor=sensor, noise=noise)
                out.append((s.rgb, [(CLASSES.index(i.label), i.box_px) for i in s.instances]))
        finally:
            scene.close()
    return out


def _chunks(
    seed: int, images: int, sensor: SensorModel, redbot_share: float = 0.0
) -> Iterator[tuple[int, int, int, dict[str, Any], float]]:
    for k, start in enumerate(range(0, images, CHUNK_IMAGES)):
        yield seed, k, min(CHUNK_IMAGES, images - start), sensor.as_json(), redbot_share


def _world_digest() -> str:
    """A digest of what the renders depend on (the renderer, the simulator's scene composer and
    its assets), so a cached dataset of an older world is never reused."""
    from services.perception import synth, synth_labels, synth_layout
    from simulator import arm, camera, catalog, compose, ids, names, scene, sensor, still

    digest = hashlib.sha256()
    # the renderer, its layouts and labels, and the simulator modules it builds on
    modules = (
        synth,
        synth_layout,
        synth_labels,
        catalog,
        scene,
        compose,
        ids,
        still,
        camera,
        sensor,
    )
    for module in (*modules, arm, names):
        digest.update(Path(module.__file__ or "").read_bytes())
    for path in sorted(catalog.ASSETS_DIR.iterdir()):
        digest.update(path.name.encode() + path.read_bytes())
    return digest.hexdigest()[:12]


def render_dataset(
    seed: int,
    images: int,
    cache_dir: Path | None = None,
    workers: int = 2,
    sensor: SensorModel | None = None,
    redbot_share: float = 0.0,
) -> Dataset:
    """The training renders of `seed` (from the cache when an earlier run left them there)."""
    sensor = sensor if sensor is not None else SensorModel()
    tag = hashlib.sha256(msgspec.json.encode(sensor)).hexdigest()[:8]
    robots = f"_redbot{redbot_share:.2f}" if redbot_share > 0 else ""
    name = f"train_{_world_digest()}_{tag}{robots}_seed{seed}_n{images}.npz"
    cache = cache_dir / name if cache_dir else None
    if cache is not None and cache.exists():
        data = np.load(cache, allow_pickle=False)
        rgb, labels = data["rgb"], data["labels"]
        per_image: list[Boxes] = [[] for _ in range(len(rgb))]
        for n, c, a, b, x, y in labels:
            per_image[int(n)].append((int(c), (float(a), float(b), float(x), float(y))))
        return [(rgb[i], per_image[i]) for i in range(len(rgb))]
    samples: Dataset = []
    bar = tqdm(total=images, desc="render", unit="img")
    jobs = list(_chunks(seed, images, sensor, redbot_share))
    if workers > 1:
        # spawned, not forked: each worker opens its own EGL context
        with multiprocessing.get_context("spawn").Pool(workers) as pool:
            for chunk in pool.imap(_render_chunk, jobs):
                samples.extend(chunk)
                bar.update(len(chunk))
    else:
        for job in jobs:
            chunk = _render_chunk(job)
            samples.extend(chunk)
            bar.update(len(chunk))
    bar.close()
    if cache is not None:
        cache.parent.mkdir(parents=True, exist_ok=True)
        rows = [(n, c, *b) for n, (_, bx) in enumerate(samples) for c, b in bx]
        np.savez(
            cache,
            rgb=np.stack([r for r, _ in samples]),
            labels=np.array(rows, dtype=np.float64).reshape(-1, 6),
        )
    return samples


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
    return meta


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


CLI_FIELDS = (
    "seed",
    "images",
    "epochs",
    "batch",
    "lr",
    "object_crop_p",
    "head_width",
    "init_from",
    "redbot_share",
)
"""The TrainConfig fields the rebuild command states (`--object-crop-p` for object_crop_p)."""
NO_FLAG_FIELDS = tuple(
    name for name in TrainConfig.__struct_fields__ if name not in (*CLI_FIELDS, "threads")
)
"""The TrainConfig fields `main` takes no flag for: `main`'s flags are CLI_FIELDS and
`--threads` (which changes the speed, not the weights), derived by `core.flags`."""


def rebuild_command(config: TrainConfig) -> str:
    """The command that trains `config` again: seed, images and epochs always, the other
    flags where they differ from the defaults."""
    default = TrainConfig()
    flags = [
        f"{flags.flag_name(name)} {getattr(config, name)}"
        for name in CLI_FIELDS
        if name in ("seed", "images", "epochs") or getattr(config, name) != getattr(default, name)
    ]
    return "MUJOCO_GL=egl python -m services.perception.train " + " ".join(flags)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m services.perception.train", description=__doc__
    )
    flags.add_config_arguments(parser, TrainConfig, by_hand=NO_FLAG_FIELDS)
    parser.add_argument("--out", type=Path, default=DEFAULT_WEIGHTS)
    parser.add_argument(
        "--cache",
        type=Path,
        default=DEFAULT_CACHE,
        help="where rendered training sets are kept between runs",
    )
    ns = parser.parse_args(argv)
    config = TrainConfig(**flags.config_values(TrainConfig, ns, NO_FLAG_FIELDS))
    meta = train(config, ns.out, ns.cache)
    print(
        f"wrote {ns.out} ({meta['parameters']} parameters, render {meta['render_s']} s, "
        f"train {meta['train_s']} s)"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
