"""The arm's workspace for top-down grasps: the one model of reach.

A top-down pick goes straight down onto the grasp point from `SPAN_M` above it and lifts back up
the same line; a put-down comes down onto its release point the same way. Whether that is
possible depends only on the point's height and its horizontal distance from the arm's yaw axis
(and on the yaw joint's limits), so the workspace is a table: for each height, the interval of
distances at which the whole vertical segment has an IK solution within the joint limits.

The table is computed from the arm's kinematics (`simulator/arm.py`), shrunk by
`SHRINK_M`, and written into the ontology (`ontology/youbot_workspace.ttl`,
`python -m services.executor.workspace --write`) so the knowledge base's `withinReach` is the
same function the executor accepts actions by: `reaches()` here, `arm_workspace_reaches/4` in
`services/knowledge/rules/conditions.pl`. Between two rows the narrower interval holds.
"""

from __future__ import annotations

import argparse
import math
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from simulator import arm

SPAN_M = 0.15
"""Height of the vertical segment above a grasp point that must be reachable (a 12 cm approach
or a 10 cm lift, with 3 cm to spare)."""
Z_MIN_M = 0.0
Z_MAX_M = 0.80
Z_STEP_M = 0.02
SHRINK_M = 0.005
"""Each row's interval is narrowed by this much on both ends (numerical margin)."""
YAW_LIMIT_RAD = arm.JOINT_LIMITS_RAD[0][1] - arm.LIMIT_MARGIN_RAD
"""Largest bearing of the point from the base's forward axis, about the arm's yaw axis."""
PLACE_HALF_HEIGHT_M = 0.05
"""A put-down is judged at this height above the surface (a typical held object's centre)."""
ONTOLOGY_FILE = Path(__file__).resolve().parents[2] / "ontology" / "youbot_workspace.ttl"
ARM_INDIVIDUAL = "youBotArm"


@dataclass(frozen=True)
class Section:
    """One row: at grasp height `z_m`, distances from the yaw axis in [min_r_m, max_r_m] reach."""

    z_m: float
    min_r_m: float
    max_r_m: float


def _segment_ok(r_m: float, z_m: float) -> bool:
    steps = 15
    return all(
        arm.solve((arm.YAW_AXIS_X_M + r_m, 0.0, z_m + SPAN_M * k / steps), arm.PITCH_DOWN)
        is not None
        for k in range(steps + 1)
    )


def _interval(z_m: float) -> tuple[float, float] | None:
    """The reachable distance interval at height z (the segment is feasible on one interval)."""
    step = 0.002
    rs = [i * step for i in range(int(1.2 / step))]
    ok = [r for r in rs if _segment_ok(r, z_m)]
    if not ok:
        return None
    return ok[0], ok[-1]


@cache
def sections() -> tuple[Section, ...]:
    """The workspace table, from the kinematics."""
    out = []
    n = round((Z_MAX_M - Z_MIN_M) / Z_STEP_M)
    for i in range(n + 1):
        z = round(Z_MIN_M + i * Z_STEP_M, 4)
        iv = _interval(z)
        if iv is None:
            continue
        lo, hi = iv[0] + SHRINK_M if iv[0] > 0 else 0.0, iv[1] - SHRINK_M
        if hi > lo:
            out.append(Section(z, round(lo, 4), round(hi, 4)))
    return tuple(out)


def interval_at(z_m: float, table: tuple[Section, ...] | None = None) -> tuple[float, float] | None:
    """The distance interval at height z: the narrower of the two rows around it; None above
    or below the table or where a row is missing."""
    rows = table if table is not None else sections()
    below = [s for s in rows if s.z_m <= z_m]
    above = [s for s in rows if s.z_m >= z_m]
    if not below or not above:
        return None
    lo_row, hi_row = below[-1], above[0]
    if hi_row.z_m - lo_row.z_m > Z_STEP_M + 1e-9:
        return None
    lo = max(lo_row.min_r_m, hi_row.min_r_m)
    hi = min(lo_row.max_r_m, hi_row.max_r_m)
    return (lo, hi) if hi >= lo else None


def base_polar(point_base: tuple[float, float, float]) -> tuple[float, float]:
    """Distance from the arm's yaw axis and bearing from forward, of a base-frame point."""
    dx = point_base[0] - arm.YAW_AXIS_X_M
    return math.hypot(dx, point_base[1]), math.atan2(point_base[1], dx)


def reach_shortfall_m(point_base: tuple[float, float, float]) -> float | None:
    """How far the point lies inside the workspace (positive) or outside it (negative), in
    distance from the yaw axis; None when its height or bearing is out of the arm's range."""
    r, bearing = base_polar(point_base)
    if abs(bearing) > YAW_LIMIT_RAD and r > 1e-6:
        return None
    iv = interval_at(point_base[2])
    if iv is None:
        return None
    return min(r - iv[0], iv[1] - r)


def reaches(point_base: tuple[float, float, float], margin_m: float = 0.0) -> bool:
    """A top-down grasp or put-down at this base-frame point is within the workspace, with
    `margin_m` to spare."""
    inside = reach_shortfall_m(point_base)
    return inside is not None and inside >= margin_m


def reaches_world(
    point_world: tuple[float, float, float],
    base_pose: tuple[float, float, float],
    margin_m: float = 0.0,
) -> bool:
    return reaches(arm.world_to_base(point_world, base_pose), margin_m)


def to_turtle(table: tuple[Section, ...] | None = None) -> str:
    """The workspace as OWL individuals for the knowledge base."""
    rows = table if table is not None else sections()
    lines = [
        "# Generated by `python -m services.executor.workspace --write` from the arm's kinematics",
        "# (simulator/arm.py); a test fails when it and the kinematics disagree.",
        "@prefix ap: <http://artprof.org/ontology#> .",
        "@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .",
        "",
        f"ap:{ARM_INDIVIDUAL} ap:yawAxisForwardM {_d(arm.YAW_AXIS_X_M)} ;",
        f"    ap:maxBearingRad {_d(YAW_LIMIT_RAD)} ;",
        f"    ap:workspaceSpanM {_d(SPAN_M)} ;",
        f"    ap:workspaceStepM {_d(Z_STEP_M)} ;",
        f"    ap:placeHalfHeightM {_d(PLACE_HALF_HEIGHT_M)} .",
        "",
    ]
    for s in rows:
        name = f"{ARM_INDIVIDUAL}_ws_{round(s.z_m * 100):03d}"
        lines.append(
            f"ap:{name} a ap:WorkspaceSection ; ap:sectionOf ap:{ARM_INDIVIDUAL} ; "
            f"ap:heightM {_d(s.z_m)} ; ap:minReachM {_d(s.min_r_m)} ; "
            f"ap:maxReachM {_d(s.max_r_m)} ."
        )
    return "\n".join(lines) + "\n"


def _d(v: float) -> str:
    return f'"{v:.4f}"^^xsd:double'


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help=f"write {ONTOLOGY_FILE.name}")
    args = parser.parse_args(argv)
    text = to_turtle()
    if args.write:
        ONTOLOGY_FILE.write_text(text)
        print(f"wrote {ONTOLOGY_FILE} ({len(sections())} sections)")
    else:
        print(text, end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
