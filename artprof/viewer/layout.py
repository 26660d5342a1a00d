"""The layout every recording opens with (a Rerun blueprint): the world in 3D, the two cameras,
the planner's step documents and events, and the gripper, lid and drawer over time."""

from __future__ import annotations

import numpy as np
import rerun.blueprint as rrb

from schemas.executor import CAMERA_NAMES
from schemas.viz import SceneGeometry

ROBOT_CAMERA_ROOT = "world/cameras/robot_cam"
OVERVIEW_CAMERA_ROOT = "world/cameras/overview_cam"
PLAN_STEP_PATH = "plan/step"
PLAN_EVENTS_PATH = "plan/events"
KNOWLEDGE_PATH = "knowledge/changes"
TIME_SERIES_ROOT = "robot"


def room_bounds(geometry: SceneGeometry) -> tuple[np.ndarray, np.ndarray]:
    """Centre and half-extents (x, y) of the room: its floor plane, else where the bodies are."""
    for body in geometry.bodies:
        for geom in body.geoms:
            if geom.shape == "plane" and min(geom.size_m[:2]) > 0:
                centre = np.asarray(body.world_T_body[:3]) + np.asarray(geom.body_T_geom[:3])
                return centre, np.asarray(geom.size_m[:2])
    xyz = np.array([b.world_T_body[:3] for b in geometry.bodies] or [[0.0, 0.0, 0.0]])
    low, high = xyz.min(axis=0), xyz.max(axis=0)
    return (low + high) / 2, np.maximum((high - low)[:2] / 2, 1.0)


def eye(geometry: SceneGeometry) -> rrb.EyeControls3D:
    """Look at the room's centre from above one of its corners, the whole floor in view."""
    centre, half = room_bounds(geometry)
    target = [float(centre[0]), float(centre[1]), 0.3]
    position = [
        float(centre[0] - 0.7 * half[0]),
        float(centre[1] - 1.0 * half[1]),
        float(1.0 * max(half)),
    ]
    return rrb.EyeControls3D(
        kind=rrb.Eye3DKind.Orbital, position=position, look_target=target, eye_up=[0, 0, 1]
    )


def blueprint(geometry: SceneGeometry | None = None) -> rrb.Blueprint:
    """3D world left; cameras, the plan and the time series right.

    With the world's geometry the 3D view starts looking at the whole room; without, the viewer
    picks its own eye.
    """
    images = [f"- world/cameras/{c}/{kind}" for c in CAMERA_NAMES for kind in ("rgb", "depth")]
    world = rrb.Spatial3DView(
        name="world",
        origin="world",
        # the depth point cloud stands for the camera images in 3D; the frusta stay
        contents=["+ world/**", *images],
        eye_controls=eye(geometry) if geometry is not None else None,
    )
    robot_camera = rrb.Spatial2DView(
        name="robot camera",
        origin=ROBOT_CAMERA_ROOT,
        contents=["+ $origin/rgb", "+ $origin/rgb/**"],
    )
    overview_camera = rrb.Spatial2DView(
        name="overview camera",
        origin=OVERVIEW_CAMERA_ROOT,
        contents=["+ $origin/rgb", "+ $origin/rgb/**"],
    )
    plan = rrb.Tabs(
        rrb.TextDocumentView(name="plan step", origin=PLAN_STEP_PATH),
        rrb.TextLogView(name="plan events", origin=PLAN_EVENTS_PATH),
        rrb.TextLogView(name="knowledge changes", origin=KNOWLEDGE_PATH),
    )
    series = rrb.TimeSeriesView(name="gripper, lids and drawers", origin=TIME_SERIES_ROOT)
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Vertical(world, series, row_shares=[3, 1]),
            rrb.Vertical(
                rrb.Horizontal(robot_camera, overview_camera),
                plan,
                row_shares=[2, 3],
            ),
            column_shares=[3, 2],
        ),
        collapse_panels=True,
    )
