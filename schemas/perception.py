"""Perception channels: the synchronous `detect` queryable and the asynchronous detection stream.

Both carry `DetectionBatch`: what one camera frame showed, each detection with its 2D box, its
3D position in the world frame and its measured size, so the knowledge base can create and track
instances (paper Figure 7) and the similarity model can use measured sizes (paper 4.3).
"""

from __future__ import annotations

from typing import Final

import msgspec

DETECT_KEY: Final = "perception/detect"
"""Queryable: detect in the newest frame (the paper's `comp_object_detect`). `DetectRequest` →
`DetectionBatch`."""

DETECTIONS_KEY: Final = "perception/detections"
"""Publication: a `DetectionBatch` per processed frame (the paper's `object_detect_listener`)."""

DETECT_WAY_KEY: Final = "perception/detect_way"
"""Queryable: detect in each frame the robot's camera took while the base drove since a number
(the executor's `executor/way_frames`), oldest first. `DetectWayRequest` → `DetectWayReply`; a
`no_way_frames` error when the executor keeps none (PyRoboSim)."""

PING_KEY: Final = "perception/ping"
"""Queryable: `schemas.common.Ping` -> `schemas.common.Pong`."""


class DetectRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Ask for the detections in the newest frame of a camera."""

    class_filter: str | None = None
    """Keep only labels that are this ontology class (the detector's label space)."""
    camera: str = "robot_cam"
    """Which camera's newest frame to use (an executor camera name; `robot` is accepted for
    `robot_cam`)."""
    fresh: bool = False
    """Wait for a frame newer than the request instead of using the newest one held."""


class Detection(msgspec.Struct, forbid_unknown_fields=True):
    """One detected object in one frame."""

    label: str
    """Ontology class name of the detected object (UpperCamelCase, e.g. `Apple`)."""
    score: float
    """Detector confidence in [0, 1]."""
    box_px: tuple[float, float, float, float]
    """Image box (x_min, y_min, x_max, y_max) in pixels."""
    position_m: tuple[float, float, float] | None = None
    """Centre of the object in the world frame, metres (None when depth gave no support)."""
    size_m: tuple[float, float, float] | None = None
    """Length (largest horizontal extent), width, height in metres."""


class DetectionBatch(msgspec.Struct, forbid_unknown_fields=True):
    """Everything one camera frame showed."""

    stamp_s: float
    """Simulation (or robot) time of the frame, seconds."""
    camera: str
    detections: list[Detection] = []
    frame_id: int = 0
    width_px: int = 0
    height_px: int = 0
    intrinsics: tuple[float, float, float, float] | None = None
    """Camera fx, fy, cx, cy in pixels, so a consumer can tell what the frame could see."""
    world_T_camera: list[float] | None = None
    """Row-major 4x4 pose of the camera in the world (OpenCV axes: x right, y down, z forward)."""
    inference_ms: float = 0.0
    """Time the detector took on this frame (0 when unknown)."""
    geometry_ms: float = 0.0
    """Time the depth geometry took for all detections of this frame."""
    occluded_px: list[tuple[float, float, float, float]] = []
    """Image boxes (x0, y0, x1, y1 px) where the robot's own body hid the view (from the
    sender's self-filter): what projects there was not seen, so it is neither missed nor
    observed. Empty when the sender has no self-filter."""
    observed_places: list[str] = []
    """Map ids of the places whose surface or inside this sensor reading covered, when the
    sensor itself knows (a place-level sensor such as PyRoboSim's detect). For camera frames the
    knowledge base works it out from `world_T_camera` and `intrinsics`."""


class DetectWayRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Detections in the way frames numbered after `after_seq`."""

    camera: str = "robot_cam"
    after_seq: int = 0
    """The number of the last way frame the caller has had (0: every one the executor keeps)."""


class DetectWayReply(msgspec.Struct):
    batches: list[DetectionBatch] = []
    """One per way frame, oldest first."""
    last_seq: int = 0
    """The executor's newest way-frame number (below `after_seq`: the executor restarted)."""
