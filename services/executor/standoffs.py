"""Where the robot stands to work at something: stand-off poses in front of a box or a cabinet,
and at the sides of a table from which the arm's workspace reaches a point, best first. Whether
a pose is free and how to get there is the floor plan's (`navigation.py`)."""

from __future__ import annotations

import math
from dataclasses import dataclass

from services.executor import workspace
from services.executor.floor import Pose, Rect
from simulator import arm
from simulator.compose import ComposedScene, Placed

EDGE_STANDOFF_M = 0.345
"""Base centre to a table edge when standing at it (chassis front 5.5 cm from the edge)."""
STANDOFF_MARGIN_M = 0.04
"""A stand-off at a table is offered only when the point lies this far inside the arm's
workspace (perception's position error and the base's stopping error stay inside it)."""
VIEW_BACKOFFS_M = (0.0, 0.15, 0.3, 0.45)
"""How far back from a table's edge stand-offs to look at it are offered (beyond
`EDGE_STANDOFF_M`)."""
EDGE_SHIFTS_M = (0.0, 0.15, -0.15, 0.3, -0.3)
"""Shifts of the base along a table's edge from level with the point, tried in this order
when the pose level with it is blocked or out of reach."""


@dataclass(frozen=True)
class Standoff:
    pose: Pose
    reach_m: float
    """Horizontal distance from the arm's yaw axis to the target point."""
    note: str


def standoffs_for_entity(
    composed: ComposedScene, entity_id: str, drawer_out_m: float = 0.0
) -> list[Standoff]:
    """Candidate poses to stand at a piece of furniture, best first; `drawer_out_m`: how far a
    drawer already sticks out of its cabinet (its handle with it: the robot stands back as far,
    so the arm meets the handle where it meets a closed drawer's)."""
    placed = composed.furniture[entity_id]
    if placed.template.is_drawer:
        assert placed.spec.parent is not None
        cabinet = composed.furniture[placed.spec.parent]
        standoff_m = placed.template.standoff_m or cabinet.template.standoff_m
        return [_front_standoff(cabinet, standoff_m + max(drawer_out_m, 0.0))]
    if placed.template.approach == "front":
        return [_front_standoff(placed, placed.template.standoff_m)]
    if placed.template.support_surface:  # any side will do: nothing in particular to reach
        return standoffs_for_point(
            composed, (placed.x_m, placed.y_m, placed.support_z_m), support=placed, reach=False
        )
    # a plate (or anything standing on a table): stand at its table, where the arm reaches it
    point = (placed.x_m, placed.y_m, placed.support_z_m + workspace.PLACE_HALF_HEIGHT_M)
    if placed.spec.parent is not None:
        support = composed.furniture.get(placed.spec.parent)
        if support is not None:
            return standoffs_for_point(composed, point, support=support)
    return standoffs_for_point(composed, point)


def _front_standoff(placed: Placed, standoff_m: float) -> Standoff:
    hx = placed.half_size_m[0]
    x, y = placed.to_world_xy(-(hx + standoff_m), 0.0)
    return Standoff((x, y, placed.yaw_rad), standoff_m + hx, f"in front of {placed.id}")


def view_standoffs(composed: ComposedScene, support_id: str) -> list[Standoff]:
    """Poses from which to look at a surface: at each of its sides and shifts along them, at
    the edge and backed off from it by `VIEW_BACKOFFS_M` (a farther stand widens what the
    camera covers), in no particular order: the caller ranks them by what its camera would
    see from each (`services/executor/viewing.py`)."""
    support = composed.furniture[support_id]
    point = (support.x_m, support.y_m, support.support_z_m)
    out: list[Standoff] = []
    for back in VIEW_BACKOFFS_M:
        out += standoffs_for_point(composed, point, support=support, reach=False, backoff_m=back)
    return out


def standoffs_for_point(
    composed: ComposedScene,
    point_m: tuple[float, float, float],
    support: Placed | None = None,
    reach: bool = True,
    backoff_m: float = 0.0,
) -> list[Standoff]:
    """Candidate poses to reach a point, best first: at each side of the furniture it lies on,
    square to that side and level with the point or shifted along the edge (the arm reaching
    sideways), or facing it on the open floor. With `reach`, only poses from which the point
    lies inside the arm's workspace with `STANDOFF_MARGIN_M` to spare (`workspace.reaches`)."""
    px, py, pz = point_m
    if support is None:
        # a point in a box or a drawer: stand where that container is opened from
        for p in composed.furniture.values():
            if p.template.approach != "front" or p.template.is_drawer:
                continue
            rect = Rect(p.x_m, p.y_m, p.half_size_m[0] + 0.3, p.half_size_m[1], p.yaw_rad)
            if rect.distance_to_point(px, py) == 0.0:
                return standoffs_for_entity(composed, p.id)
        for p in composed.furniture.values():
            if p.spec.parent is None and p.template.support_surface:
                rect = Rect(p.x_m, p.y_m, p.half_size_m[0], p.half_size_m[1], p.yaw_rad)
                if rect.distance_to_point(px, py) == 0.0:
                    support = p
                    break
    if support is None:
        out = []
        for k in range(8):
            ang = k * math.pi / 4
            d = 0.35 + 0.17
            out.append(
                Standoff(
                    (px - d * math.cos(ang), py - d * math.sin(ang), ang), 0.35, "facing the point"
                )
            )
        return out
    c, s = math.cos(support.yaw_rad), math.sin(support.yaw_rad)
    lx, ly = (
        c * (px - support.x_m) + s * (py - support.y_m),
        -s * (px - support.x_m) + c * (py - support.y_m),
    )
    hx, hy = support.half_size_m[0], support.half_size_m[1]
    ws = workspace.for_model(composed.scene.robot.model)
    scored = []
    for nx, ny, side in ((-1.0, 0.0, "-x"), (1.0, 0.0, "+x"), (0.0, -1.0, "-y"), (0.0, 1.0, "+y")):
        for shift in EDGE_SHIFTS_M:
            # base centre: outside the edge along the side's normal, level with the point
            # (shifted along the edge), facing the table
            off = EDGE_STANDOFF_M + backoff_m
            if nx != 0.0:
                bx_l, by_l = nx * (hx + off), ly + shift
            else:
                bx_l, by_l = lx + shift, ny * (hy + off)
            wx = support.x_m + c * bx_l - s * by_l
            wy = support.y_m + s * bx_l + c * by_l
            yaw = math.atan2(-(s * nx + c * ny), -(c * nx - s * ny))
            pose = (wx, wy, yaw)
            point_base = arm.world_to_base((px, py, pz), pose)
            r_m, _ = ws.base_polar(point_base)
            if reach and not ws.reaches(point_base, STANDOFF_MARGIN_M):
                continue
            note = f"at the {side} side of {support.id}"
            if backoff_m:
                note += f", {backoff_m:.2f} m back"
            if shift:
                note += f", {shift:+.2f} m along it"
            scored.append((abs(shift), r_m, Standoff(pose, r_m, note)))
    # to reach: level with the point first (the arm straight ahead); to see: nearest first
    scored.sort(key=lambda t: (t[0], t[1]) if reach else (t[1], t[0]))
    return [st for _, _, st in scored]
