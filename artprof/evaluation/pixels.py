"""Pictures of the viewer as a test reads them: PNGs to arrays, colour and shade masks, how busy
a picture is, and whether it is still the loading screen."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
import numpy.typing as npt

from artprof.viewer.server import ViewerError

RGB = tuple[int, int, int]
Image = npt.NDArray[np.uint8]
"""An RGB picture, height x width x 3."""

LOADING_SCREEN_RGB: RGB = (13, 16, 17)
"""The page background (`#0d1011`) shown until the Wasm app paints; the top 44 px are `#141414`."""


# --------------------------------------------------------------------------- pixels


def read_png(png: Path | Image | bytes) -> Image:
    """An RGB uint8 array from a PNG file, PNG bytes, or an array (returned as is)."""
    if isinstance(png, np.ndarray):
        return png
    if isinstance(png, bytes):
        bgr = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    else:
        bgr = cv2.imread(str(png), cv2.IMREAD_COLOR)
    if bgr is None:
        raise ViewerError(f"not a readable image: {png if isinstance(png, Path) else 'bytes'}")
    rgb: Image = np.ascontiguousarray(bgr[..., ::-1], dtype=np.uint8)
    return rgb


def colour_mask(png: Path | Image | bytes, rgb: RGB, tolerance: int = 12) -> npt.NDArray[np.bool_]:
    """Where the picture is `rgb`, each channel within `tolerance`."""
    img = read_png(png).astype(np.int16)
    diff = np.abs(img - np.array(rgb, np.int16)).max(axis=2)
    mask: npt.NDArray[np.bool_] = diff <= tolerance
    return mask


def count_colour(png: Path | Image | bytes, rgb: RGB, tolerance: int = 12) -> int:
    """How many pixels are `rgb`, each channel within `tolerance`."""
    return int(colour_mask(png, rgb, tolerance).sum())


def shade_mask(
    png: Path | Image | bytes,
    rgb: RGB,
    hue_tolerance_deg: float = 8.0,
    min_saturation: float = 0.5,
    min_value: float = 0.15,
) -> npt.NDArray[np.bool_]:
    """Where the picture shows `rgb` lit or shaded: the same hue (within `hue_tolerance_deg`),
    saturated, not black. A 3D view shades each face of a solid differently, so this finds
    all of a coloured object where `colour_mask` finds only its faces lit head-on."""
    img = read_png(png)
    hsv = cv2.cvtColor(img, cv2.COLOR_RGB2HSV_FULL).astype(np.float32)  # channels 0..255
    target = cv2.cvtColor(np.array([[rgb]], np.uint8), cv2.COLOR_RGB2HSV_FULL)[0, 0]
    hue_diff = np.abs(hsv[..., 0] - float(target[0]))
    hue_diff = np.minimum(hue_diff, 256.0 - hue_diff) * (360.0 / 256.0)
    mask: npt.NDArray[np.bool_] = (
        (hue_diff <= hue_tolerance_deg)
        & (hsv[..., 1] >= min_saturation * 255.0)
        & (hsv[..., 2] >= min_value * 255.0)
    )
    return mask


def count_shades(png: Path | Image | bytes, rgb: RGB, hue_tolerance_deg: float = 8.0) -> int:
    """How many pixels show `rgb` lit or shaded (see `shade_mask`)."""
    return int(shade_mask(png, rgb, hue_tolerance_deg).sum())


@dataclass(frozen=True)
class Busyness:
    """How much a picture shows: a loading screen is one colour, a loaded viewer hundreds."""

    distinct_colours: int
    background_rgb: RGB
    """The most common colour."""
    background_fraction: float
    """The share of pixels in the most common colour."""

    def __str__(self) -> str:
        return (
            f"{self.distinct_colours} colours, {self.background_fraction:.0%} "
            f"background {self.background_rgb}"
        )


def busyness(png: Path | Image | bytes) -> Busyness:
    img = read_png(png)
    packed = (
        (img[..., 0].astype(np.uint32) << 16)
        | (img[..., 1].astype(np.uint32) << 8)
        | img[..., 2].astype(np.uint32)
    ).ravel()
    colours, counts = np.unique(packed, return_counts=True)
    top = int(colours[int(np.argmax(counts))])
    return Busyness(
        distinct_colours=len(colours),
        background_rgb=((top >> 16) & 255, (top >> 8) & 255, top & 255),
        background_fraction=float(counts.max()) / packed.size,
    )


def looks_like_loading_screen(png: Path | Image | bytes) -> bool:
    """The page before the viewer paints: nearly all `#0d1011` under a `#141414` bar, or any
    near-uniform picture (blank, or the centred "Loading Application Bundle…" text)."""
    b = busyness(png)
    if b.distinct_colours < 40 or b.background_fraction > 0.9:
        return True
    return count_colour(png, LOADING_SCREEN_RGB, tolerance=2) > 0.85 * read_png(png)[..., 0].size


def changed_fraction(a: Path | Image | bytes, b: Path | Image | bytes, tolerance: int = 8) -> float:
    """The share of pixels that differ by more than `tolerance` in some channel (1.0 if the
    sizes differ)."""
    x, y = read_png(a), read_png(b)
    if x.shape != y.shape:
        return 1.0
    diff = np.abs(x.astype(np.int16) - y.astype(np.int16)).max(axis=2)
    return float((diff > tolerance).mean())
