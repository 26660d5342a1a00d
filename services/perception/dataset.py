"""The training renders: a domain-randomised dataset of a seed, rendered in parallel worker
processes (services/perception/synth.py) and kept in a cache between runs.

Chunk k of seed s draws from its own generators (seeded "s:k"), so the dataset is the same
whatever the number of workers, and never meets the evaluation's seeds. A cached dataset is keyed
by a digest of everything the renders depend on (the renderer, the simulator's scene composer and
its assets), the camera model, the RedBot share, the seed and the count.
"""

from __future__ import annotations

import hashlib
import multiprocessing
import random
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import msgspec
import numpy as np
import numpy.typing as npt
from tqdm import tqdm

from services.perception.labels import CLASSES
from simulator.sensor import SensorModel

DEFAULT_CACHE = Path.home() / ".cache" / "artprof" / "perception"
"""Rendered training sets are kept here between runs (delete it to render again)."""

CHUNK_IMAGES = 64
"""Renders per worker task; chunk k of seed s draws from its own generator seeded "s:k", so the
dataset is the same whatever the number of workers (and never meets the evaluation's seeds)."""

Boxes = list[tuple[int, tuple[float, float, float, float]]]
"""(class index, box in pixels) of every labelled instance of a render."""
Dataset = list[tuple[npt.NDArray[np.uint8], Boxes]]
"""Renders (RGB) with their boxes."""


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
