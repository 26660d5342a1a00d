"""A recording opened in a real Rerun viewer (the web viewer in headless Chromium) shows its data
in the blueprint's layout: the 3D view with the boxes on the left, the 2D image on the right.

The fast tests check the pixel and state helpers (`artprof.evaluation.pixels`,
`artprof.evaluation.viewer_state`) without a browser.
"""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest
import rerun as rr
import rerun.blueprint as rrb

from artprof.evaluation import pixels, screenshot, viewer_state
from artprof.viewer import server as viewer

BOX_RGB = (255, 120, 0)
LEFT_RGB = (0, 200, 255)
RIGHT_RGB = (200, 0, 200)
WIDTH, HEIGHT = 1280, 800


def write_recording(path: Path) -> None:
    """Three solid boxes under `world`, a two-colour image under `camera`, and a blueprint that
    puts a 3D view of `world` left of a 2D view of `camera`, with the side panels collapsed."""
    blueprint = rrb.Blueprint(
        rrb.Horizontal(rrb.Spatial3DView(origin="world"), rrb.Spatial2DView(origin="camera")),
        collapse_panels=True,
    )
    rec = rr.RecordingStream("artprof")
    rec.save(path, default_blueprint=blueprint)
    rec.log("world", rr.ViewCoordinates.RIGHT_HAND_Z_UP, static=True)
    rec.log(
        "world/boxes",
        rr.Boxes3D(
            centers=[[-1.5, 0.0, 0.5], [0.0, 0.0, 0.5], [1.5, 0.0, 0.5]],
            half_sizes=[[0.5, 0.5, 0.5]] * 3,
            colors=[BOX_RGB],
            fill_mode="solid",
        ),
        static=True,
    )
    image = np.zeros((120, 160, 3), np.uint8)
    image[:, :80] = LEFT_RGB
    image[:, 80:] = RIGHT_RGB
    rec.log("camera/image", rr.Image(image), static=True)
    rec.flush()
    rec.disconnect()


def share_left_of(mask: np.ndarray, x: int) -> float:
    return float(mask[:, :x].sum()) / max(1, int(mask.sum()))


@pytest.mark.slow
@pytest.mark.integration
@pytest.mark.timeout(300)
@pytest.mark.parametrize("via", ["http", "grpc"])
def test_recording_shows_in_web_viewer(tmp_path: Path, via: viewer.Via) -> None:
    if screenshot.chromium_executable() is None:
        pytest.skip("chromium is not installed (scripts/setup.sh --dev installs it)")
    rrd = tmp_path / "boxes.rrd"
    write_recording(rrd)
    out = tmp_path / "viewer.png"

    with viewer.serve_web(rrd, via=via) as url:
        shot = screenshot.screenshot(
            url, out, screenshot.Shot(WIDTH, HEIGHT, timeout_s=240, expect_views=2)
        )

    log = "\n".join(shot.history)
    img = pixels.read_png(out)
    assert img.shape == (HEIGHT, WIDTH, 3), f"{out}: {img.shape}"
    assert shot.state is not None, log
    views = {(v.view_class, v.origin) for v in shot.state.views}
    assert views == {("3D", "/world"), ("2D", "/camera")}, log
    assert all(not v.reports for v in shot.state.views), shot.state.views

    assert not pixels.looks_like_loading_screen(img), f"{out} is the loading screen"
    stats = pixels.busyness(img)
    assert stats.distinct_colours > 100 and stats.background_fraction < 0.8, f"{out}: {stats}"

    # The 3D view (left half) draws the boxes, lit and shaded; the 2D view (right half) the image.
    frame = WIDTH * HEIGHT
    boxes = pixels.shade_mask(img, BOX_RGB)
    assert boxes.sum() > 0.02 * frame, f"{out}: only {boxes.sum()} box pixels"
    assert share_left_of(boxes, WIDTH // 2) > 0.97, f"{out}: boxes not in the left view"
    assert pixels.count_colour(img, BOX_RGB) > 0.001 * frame, f"{out}: no lit box face"
    for rgb in (LEFT_RGB, RIGHT_RGB):
        image = pixels.colour_mask(img, rgb, tolerance=6)
        assert image.sum() > 0.05 * frame, f"{out}: only {image.sum()} pixels of {rgb}"
        assert share_left_of(image, WIDTH // 2) < 0.01, f"{out}: {rgb} not in the right view"
    # The image's left half is left of its right half.
    cyan_x = np.nonzero(pixels.colour_mask(img, LEFT_RGB, 6))[1].mean()
    magenta_x = np.nonzero(pixels.colour_mask(img, RIGHT_RGB, 6))[1].mean()
    assert cyan_x < magenta_x, out


def test_loading_screen_is_told_apart() -> None:
    loading = np.empty((1000, 1600, 3), np.uint8)
    loading[:] = pixels.LOADING_SCREEN_RGB
    loading[:44] = (20, 20, 20)
    assert pixels.looks_like_loading_screen(loading)
    assert pixels.busyness(loading).distinct_colours == 2

    rng = np.random.default_rng(0)
    busy = rng.integers(0, 256, (1000, 1600, 3), dtype=np.uint8)
    assert not pixels.looks_like_loading_screen(busy)
    assert pixels.busyness(busy).background_fraction < 0.01


def test_colour_counts() -> None:
    img = np.full((10, 20, 3), 255, np.uint8)
    img[:, :5] = BOX_RGB
    img[:, 5:8] = (128, 60, 0)  # the same orange in shade
    img[0, 19] = (250, 125, 5)
    assert pixels.count_colour(img, BOX_RGB) == 51
    assert pixels.count_colour(img, BOX_RGB, tolerance=0) == 50
    assert pixels.count_shades(img, BOX_RGB) == 81
    assert pixels.changed_fraction(img, img) == 0.0
    png = cv2.imencode(".png", img[..., ::-1])[1].tobytes()
    assert np.array_equal(pixels.read_png(png), img)


def test_parse_viewer_state() -> None:
    field = viewer_state.encode_field
    view = field(1, "7cc3") + field(2, "3D") + field(3, "world") + field(4, "/world")
    view += bytes([5 << 3, 1])  # visible = true
    report = field(1, "warning") + field(2, "no data")
    span = bytes([1 << 3, 5, 2 << 3]) + b"\xe8\x07"  # 5 to 1000
    wall_time = field(1, field(1, "wall_time")) + bytes([2 << 3, 3]) + field(3, span)
    recording = field(1, "Recording:artprof:1807") + field(2, wall_time) + bytes([5 << 3, 2])
    data = (
        field(1, "about:recording")
        + field(2, "Recording:artprof:1807")
        + field(3, field(1, "Recording:other") + field(2, field(1, field(1, "log_time"))))
        + field(3, recording)
        + field(5, view)
        + field(5, field(2, "2D") + field(4, "/camera") + field(6, report))
        + field(6, "0.41.0")
    )
    state = viewer_state.parse_viewer_state(data)
    assert state.active_store_id == "Recording:artprof:1807"
    assert state.viewer_version == "0.41.0"
    assert state.views == (
        viewer_state.ViewInfo("3D", "world", "/world", True),
        viewer_state.ViewInfo("2D", "", "/camera", False, ("warning: no data",)),
    )
    assert state.timelines == (viewer_state.TimelineInfo("wall_time", 5, 1000),)
    assert state.loaded
    still_loading = viewer_state.parse_viewer_state(data + field(7, field(2, "Loading boxes.rrd")))
    assert still_loading.loading == ("Loading boxes.rrd",)
    assert not still_loading.loaded


def test_encode_field_long_payload() -> None:
    encoded = viewer_state.encode_field(11, "x" * 200)
    assert dict(viewer_state._fields(encoded)) == {11: b"x" * 200}
    request = viewer_state.run_command_request("recording.seek_to_end_and_follow")
    command = dict(viewer_state._fields(request))[11]
    assert isinstance(command, bytes)
    assert dict(viewer_state._fields(command)) == {1: b"recording.seek_to_end_and_follow"}


def test_viewer_url() -> None:
    url = viewer.viewer_url(9090, "rerun+http://127.0.0.1:9876/proxy", theme="dark")
    assert url == (
        "http://127.0.0.1:9090/?url=rerun%2Bhttp%3A%2F%2F127.0.0.1%3A9876%2Fproxy"
        "&theme=dark&hide_welcome_screen"
    )
