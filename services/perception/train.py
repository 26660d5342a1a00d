"""`python -m services.perception.train`: rebuild the committed detector weights from a seed.

Renders a domain-randomised dataset (services/perception/synth.py), trains the CenterNet from
scratch on CPU and writes `<out>.pt` (state dict) and `<out>.json` (classes, input size, dataset
seed, training settings, losses; `eval` adds metrics). Same seed, same data; torch's CPU kernels
make the weights close to, not bit-equal with, the committed ones.
"""

from __future__ import annotations

import argparse
import copy
import json
import random
import sys
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import torch
from tqdm import tqdm

from services.perception import model as cn
from services.perception.labels import CLASSES

WEIGHTS_DIR = Path(__file__).parent / "weights"
DEFAULT_WEIGHTS = WEIGHTS_DIR / "centernet.pt"
DEFAULT_CACHE = Path.home() / ".cache" / "artprof" / "perception"
"""Rendered training sets are kept here between runs (delete it to render again)."""


@dataclass
class TrainConfig:
    """What `train` does; written into the weights' JSON."""

    seed: int = 1
    """Dataset and initialisation seed (evaluation uses seeds from 1000 on, never these)."""
    images: int = 3000
    """Training renders."""
    epochs: int = 20
    batch: int = 16
    lr: float = 3e-3
    threads: int = 2
    """torch CPU threads."""
    width_px: int = 320
    height_px: int = 240
    """Frame size the detector runs at (the JSON's input size)."""
    crop_width_px: int = 240
    crop_height_px: int = 176
    init_from: str | None = None
    """Start from these weights (a second, fine-tuning stage) instead of from scratch; their
    JSON's training record is kept under `earlier_stages`."""
    """Training sees random crops this big (about half the frame: twice the steps per minute;
    the network is fully convolutional, so it runs on whole frames)."""


Boxes = list[tuple[int, tuple[float, float, float, float]]]


def _augment(
    rng: np.random.Generator, rgb: npt.NDArray[np.uint8], boxes: Boxes, crop: tuple[int, int]
) -> tuple[npt.NDArray[np.float32], Boxes]:
    """Flip, crop (height, width), gain, bias and noise."""
    img = rgb.astype(np.float32)
    if rng.random() < 0.5:
        img = img[:, ::-1]
        w = img.shape[1]
        boxes = [(c, (w - b[2], b[1], w - b[0], b[3])) for c, b in boxes]
    h, w = img.shape[:2]
    ch, cw = min(crop[0], h), min(crop[1], w)
    y0, x0 = int(rng.integers(0, h - ch + 1)), int(rng.integers(0, w - cw + 1))
    img = img[y0 : y0 + ch, x0 : x0 + cw]
    cropped: Boxes = []
    for c, (bx0, by0, bx1, by1) in boxes:
        nx0, ny0 = max(bx0 - x0, 0.0), max(by0 - y0, 0.0)
        nx1, ny1 = min(bx1 - x0, float(cw)), min(by1 - y0, float(ch))
        if nx1 - nx0 >= 4 and ny1 - ny0 >= 4:  # the part in view, as the frame border cuts
            cropped.append((c, (nx0, ny0, nx1, ny1)))
    boxes = cropped
    gain = rng.uniform(0.75, 1.25)
    bias = rng.uniform(-20, 20)
    img = img * gain + bias + rng.normal(0, 3.0, img.shape).astype(np.float32)
    out: npt.NDArray[np.float32] = np.clip(img, 0, 255)
    return out, boxes


RECIPE: tuple[TrainConfig, ...] = (
    TrainConfig(seed=1, images=3000, epochs=20, lr=3e-3),
    TrainConfig(seed=2, images=3000, epochs=12, lr=1.5e-3),
    TrainConfig(seed=3, images=3000, epochs=12, lr=1e-3),
)
"""The stages that made the committed weights: from scratch on seed 1's renders, then
fine-tuned on seed 2's and seed 3's (new scenes each, lower rates). `--recipe` replays them."""


def train_recipe(out: Path, cache_dir: Path | None, threads: int) -> dict[str, object]:
    """Run every RECIPE stage, each starting from the last; intermediate weights go to the cache."""
    stage_dir = cache_dir or out.parent
    previous: str | None = None
    meta: dict[str, object] = {}
    for i, stage in enumerate(RECIPE, start=1):
        last = i == len(RECIPE)
        target = out if last else stage_dir / f"{out.stem}.stage{i}.pt"
        config = TrainConfig(**{**asdict(stage), "threads": threads, "init_from": previous})
        meta = train(config, target, cache_dir)
        previous = str(target)
    return meta


def render_dataset(
    seed: int, images: int, cache_dir: Path | None = None
) -> list[tuple[npt.NDArray[np.uint8], Boxes]]:
    """The training renders of `seed` (from the cache when an earlier run left them there)."""
    from services.perception import synth

    cache = cache_dir / f"train_seed{seed}_n{images}.npz" if cache_dir else None
    if cache is not None and cache.exists():
        data = np.load(cache, allow_pickle=False)
        rgb, labels = data["rgb"], data["labels"]
        return [
            (
                rgb[i],
                [
                    (int(c), (float(a), float(b), float(x), float(y)))
                    for n, c, a, b, x, y in labels
                    if n == i
                ],
            )
            for i in range(len(rgb))
        ]
    samples: list[tuple[npt.NDArray[np.uint8], Boxes]] = []
    bar = tqdm(total=images, desc="render", unit="img")
    rng_scene = random.Random(seed)
    catalog = synth.training_catalog()
    while len(samples) < images:
        scene = synth.SceneRenderer(rng_scene, catalog)
        try:
            for _ in range(min(4, images - len(samples))):
                scene.randomise()
                s = scene.render(with_depth=False)
                labelled: Boxes = [(CLASSES.index(i.label), i.box_px) for i in s.instances]
                samples.append((s.rgb, labelled))
                bar.update()
        finally:
            scene.close()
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
    samples = render_dataset(config.seed, config.images, cache_dir)
    render_s = time.monotonic() - started

    net = cn.CenterNet(len(CLASSES))
    earlier: list[object] = []
    if config.init_from is not None:
        init = Path(config.init_from)
        net.load_state_dict(torch.load(init, map_location="cpu", weights_only=True))
        before = json.loads(init.with_suffix(".json").read_text())
        earlier = [*before.get("earlier_stages", []), before["train"]]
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
                img, bx = _augment(rng, rgb, labelled, crop)
                images.append(img)
                batch_boxes.append(bx)
            batch = torch.from_numpy(np.stack(images).transpose(0, 3, 1, 2).copy())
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
            bar.set_postfix(loss=f"{float(total):.3f}")
        history.append({k: round(v / steps_per_epoch, 4) for k, v in totals.items()})
        meta = _save(ema, out, config, render_s, time.monotonic() - started - render_s, history)
        if earlier:
            meta["earlier_stages"] = earlier
            out.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n")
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
) -> dict[str, object]:
    """Write the weights and their JSON (after every epoch: an interrupted run leaves both)."""
    out.parent.mkdir(parents=True, exist_ok=True)
    torch.save(net.state_dict(), out)
    meta: dict[str, object] = {
        "model": "centernet-tiny",
        "classes": list(CLASSES),
        "input_width_px": config.width_px,
        "input_height_px": config.height_px,
        "stride": cn.STRIDE,
        "train": asdict(config),
        "epochs_done": len(history),
        "render_s": round(render_s, 1),
        "train_s": round(train_s, 1),
        "loss_per_epoch": history,
        "parameters": sum(p.numel() for p in net.parameters()),
    }
    out.with_suffix(".json").write_text(json.dumps(meta, indent=2) + "\n")
    return meta


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m services.perception.train", description=__doc__
    )
    d = TrainConfig()
    parser.add_argument("--seed", type=int, default=d.seed)
    parser.add_argument("--images", type=int, default=d.images)
    parser.add_argument("--epochs", type=int, default=d.epochs)
    parser.add_argument("--batch", type=int, default=d.batch)
    parser.add_argument("--lr", type=float, default=d.lr)
    parser.add_argument("--threads", type=int, default=d.threads)
    parser.add_argument("--out", type=Path, default=DEFAULT_WEIGHTS)
    parser.add_argument("--init-from", default=None, help="weights to fine-tune instead")
    parser.add_argument(
        "--recipe",
        action="store_true",
        help="replay every stage that made the committed weights (the other settings are ignored)",
    )
    parser.add_argument(
        "--cache",
        type=Path,
        default=DEFAULT_CACHE,
        help="where rendered training sets are kept between runs",
    )
    ns = parser.parse_args(argv)
    config = TrainConfig(
        seed=ns.seed,
        images=ns.images,
        epochs=ns.epochs,
        batch=ns.batch,
        lr=ns.lr,
        threads=ns.threads,
        init_from=ns.init_from,
    )
    meta = (
        train_recipe(ns.out, ns.cache, ns.threads) if ns.recipe else train(config, ns.out, ns.cache)
    )
    print(f"wrote {ns.out} ({meta['parameters']} parameters, train {meta['train_s']} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
