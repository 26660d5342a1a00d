"""Where to stand to look at a surface: the stand-offs ranked by how much of its top the robot's
camera would cover from each (a look, `navigate_to` with `view_xy_m`).

The camera rides on the base, so its pose at a candidate base pose is the base pose times where
it sits on the base now, and the arm in its carry pose hides the same part of the image from
every pose (the robot's self-filter drawn now, in cells of `HIDDEN_CELL_PX` as perception
reports it). A point of the top counts as covered when it projects into the image in front of
the camera, not where the arm is, and lies within `VIEW_RANGE_M`. The stand-offs that cover
the part to see (the top within `PART_RADIUS_M` of `view_xy_m`) within `COVER_SLACK` of the
best come first; of those, the ones not looked from yet since the reset (a frame from where the
robot already looked is what perception had: a second look that stood there again would see
the same, arm and all), then the ones from which the arm reaches most of the top (a thing the
look finds is then picked from where the robot stands, without another drive), then the ones
that cover most of the whole top, then the nearest. The knowledge base still judges coverage
from the frames themselves.
"""

from __future__ import annotations

import math

import numpy as np

from services.executor import workspace
from services.executor.floor import Pose
from services.executor.standoffs import STANDOFF_MARGIN_M, Standoff
from simulator import arm, names
from simulator.compose import Placed
from simulator.world import World

VIEW_RANGE_M = 1.4
"""Farthest a covered point may be from the camera: a little inside the detection range the
knowledge base credits the robot's camera with (the ontology's detectionRangeM, 1.5 m), so
what the executor plans to see, the knowledge base counts as seen."""
PART_RADIUS_M = 0.25
"""The part of the top a look is for: within this of its view point (at least the grid point
nearest it)."""
GRID = 5
"""Points per side of the grid over the top that is checked for coverage."""
INSET_M = 0.03
"""The grid keeps this far inside the top's edges (as the knowledge base's cells do)."""
COVER_SLACK = 0.1
"""Stand-offs covering this much less of the part to see than the best one count as good."""
LOOKED_FROM_M, LOOKED_FROM_RAD = 0.1, 0.2
"""A stand-off this near a pose a look was taken from counts as looked from."""
WIDTH_PX, HEIGHT_PX = 320, 240
HIDDEN_CELL_PX = 16
HIDDEN_SHARE = 0.25
"""A cell of the image counts as hidden by the arm when this share of it is the robot (as
perception's self-filter reports occlusion, `services/perception/pipeline.py`)."""


def rank_for_view(
    world: World,
    base_pose: Pose,
    cands: list[Standoff],
    support: Placed,
    view_xy_m: tuple[float, float],
    looked_from: list[Pose] | None = None,
) -> list[Standoff]:
    """`cands`, best first to see the top of `support` around `view_xy_m`; `base_pose`: where
    the base is now (the camera's pose on it is read from the world); `looked_from`: the poses
    earlier looks at it stood at."""
    base_t_cam = np.linalg.inv(_world_t(base_pose)) @ world.world_T_camera(names.ROBOT_CAMERA)
    intr = world.intrinsics(names.ROBOT_CAMERA, WIDTH_PX, HEIGHT_PX)
    hidden = _hidden_cells(world.render_self_mask(names.ROBOT_CAMERA, WIDTH_PX, HEIGHT_PX))
    points = _top_grid(support)

    gap = np.hypot(points[:, 0] - view_xy_m[0], points[:, 1] - view_xy_m[1])
    part = points[gap <= max(PART_RADIUS_M, float(gap.min()))]

    ws = workspace.for_model(world.composed.scene.robot.model)

    def scores(c: Standoff) -> tuple[float, float, float, float]:
        world_t_cam = _world_t(c.pose) @ base_t_cam
        of_part = _covered_share(world_t_cam, intr.pinhole, part, hidden)
        of_all = _covered_share(world_t_cam, intr.pinhole, points, hidden)
        reach = float(
            np.mean(
                [ws.reaches(arm.world_to_base(tuple(p), c.pose), STANDOFF_MARGIN_M) for p in points]
            )
        )
        near = math.hypot(c.pose[0] - view_xy_m[0], c.pose[1] - view_xy_m[1])
        return of_part, of_all, reach, near

    scored = [(scores(c), c) for c in cands]
    best = max((sc[0] for sc, _ in scored), default=0.0)

    def looked(c: Standoff) -> float:
        return float(
            any(
                math.hypot(c.pose[0] - p[0], c.pose[1] - p[1]) <= LOOKED_FROM_M
                and abs(math.remainder(c.pose[2] - p[2], math.tau)) <= LOOKED_FROM_RAD
                for p in looked_from or []
            )
        )

    def key(item: tuple[tuple[float, float, float, float], Standoff]) -> tuple[float, ...]:
        (of_part, of_all, reach, near), c = item
        if of_part >= best - COVER_SLACK:
            return (0.0, looked(c), -reach, -of_all, near)
        return (1.0, -of_part, -of_all, near)

    return [c for _, c in sorted(scored, key=key)]


def _world_t(pose: Pose) -> np.ndarray:
    x, y, yaw = pose
    c, s = math.cos(yaw), math.sin(yaw)
    out = np.eye(4)
    out[:2, :2] = [[c, -s], [s, c]]
    out[:2, 3] = (x, y)
    return out


def _top_grid(support: Placed) -> np.ndarray:
    hx = max(support.half_size_m[0] - INSET_M, 0.01)
    hy = max(support.half_size_m[1] - INSET_M, 0.01)
    pts = []
    for u in np.linspace(-hx, hx, GRID):
        for v in np.linspace(-hy, hy, GRID):
            x, y = support.to_world_xy(float(u), float(v))
            pts.append((x, y, support.support_z_m))
    return np.array(pts)


def _hidden_cells(mask: np.ndarray) -> np.ndarray:
    c = HIDDEN_CELL_PX
    rows, cols = -(-mask.shape[0] // c), -(-mask.shape[1] // c)
    padded = np.zeros((rows * c, cols * c), dtype=np.float32)
    padded[: mask.shape[0], : mask.shape[1]] = mask
    return np.asarray(padded.reshape(rows, c, cols, c).mean(axis=(1, 3)) >= HIDDEN_SHARE)


def _covered_share(
    world_t_cam: np.ndarray,
    pinhole: tuple[float, float, float, float],
    points: np.ndarray,
    hidden: np.ndarray,
) -> float:
    fx, fy, cx, cy = pinhole
    d = points - world_t_cam[:3, 3]
    c = d @ world_t_cam[:3, :3]  # camera-frame coordinates (x right, y down, z forward)
    z = c[:, 2]
    ahead = z > 0.05
    u = np.where(ahead, fx * c[:, 0] / np.where(ahead, z, 1.0) + cx, -1.0)
    v = np.where(ahead, fy * c[:, 1] / np.where(ahead, z, 1.0) + cy, -1.0)
    inside = ahead & (u >= 0) & (u < WIDTH_PX) & (v >= 0) & (v < HEIGHT_PX)
    rows = np.clip(v // HIDDEN_CELL_PX, 0, hidden.shape[0] - 1).astype(int)
    cols = np.clip(u // HIDDEN_CELL_PX, 0, hidden.shape[1] - 1).astype(int)
    seen = inside & ~hidden[rows, cols]
    near = np.linalg.norm(d, axis=1) <= VIEW_RANGE_M
    return float(np.mean(seen & near))
