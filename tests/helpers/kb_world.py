"""A small world for rule tests: a semantic map like scene 4's, robot states, detections."""

from __future__ import annotations

from typing import Any

SCENE_MAP: dict[str, Any] = {
    "scene": "test",
    "entities": [
        {
            "id": "table_1",
            "class": "Table",
            "position_m": [1.0, 0.0, 0.4],
            "size_m": [0.8, 0.6, 0.4],
        },
        {
            "id": "table_2",
            "class": "Table",
            "position_m": [-2.0, 2.0, 0.4],
            "size_m": [0.8, 0.6, 0.4],
        },
        {"id": "plate_1", "class": "Plate", "position_m": [-2.0, 2.0, 0.41], "on": "table_2"},
        {"id": "box_1", "class": "Box", "position_m": [2.5, 2.0, 0.5], "state": "closed"},
        {"id": "cabinet_1", "class": "Cabinet", "position_m": [2.5, -2.0, 0.4]},
        {
            "id": "drawer_1",
            "class": "Drawer",
            "position_m": [2.2, -2.0, 0.5],
            "part_of": "cabinet_1",
            "state": "closed",
        },
    ],
}


def state(x: float = 0.0, y: float = 0.0, holding: bool = False, **arts: float) -> dict[str, Any]:
    return {
        "stamp_s": 1.0,
        "base_x_m": x,
        "base_y_m": y,
        "base_yaw_rad": 0.0,
        "gripper_holding": holding,
        "articulations": {"box_1": 0.0, "drawer_1": 0.0, **arts},
    }


def detection(
    label: str,
    pos: tuple[float, float, float],
    size: tuple[float, float, float] = (0.08, 0.08, 0.08),
) -> dict[str, Any]:
    return {
        "label": label,
        "score": 0.9,
        "box_px": [10, 10, 40, 40],
        "position_m": list(pos),
        "size_m": list(size),
    }


def camera(world_t_camera: list[float]) -> dict[str, Any]:
    """The fields a batch carries of the camera that took it: a 320 x 240 pinhole (fx = fy = 200
    px) at `world_t_camera` (row-major 4 x 4, OpenCV axes), so the knowledge base can tell what
    the frame could see."""
    return {
        "world_T_camera": world_t_camera,
        "intrinsics": [200.0, 200.0, 160.0, 120.0],
        "width_px": 320,
        "height_px": 240,
    }


def batch(*dets: dict[str, Any], stamp: float = 2.0, **extra: Any) -> dict[str, Any]:
    return {"stamp_s": stamp, "camera": "robot", "detections": list(dets), **extra}


def seen(kb: Any, frame: dict[str, Any]) -> dict[str, Any]:
    """Ingest `frame` and the same frame again 0.05 s later: what two frames of the same view
    show (an instance is acted on only once seen in two frames, or by a place-level sensor)."""
    kb("ingest", frame)
    reply: dict[str, Any] = kb("ingest", {**frame, "stamp_s": frame["stamp_s"] + 0.05})
    return reply
