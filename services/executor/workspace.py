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
import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path

from services.executor import hold
from simulator import arm, kinematics
from simulator.catalog import load_catalog
from simulator.kinematics import ArmKinematics, YouBotArm

SPAN_M = 0.15
"""Height of the vertical segment above a grasp point that must be reachable (a 12 cm approach
or a 10 cm lift, with 3 cm to spare)."""
Z_MIN_M = 0.0
Z_MAX_M = 0.80
Z_STEP_M = 0.02
SHRINK_M = 0.005
"""Each row's interval is narrowed by this much on both ends (numerical margin)."""
YAW_LIMIT_RAD = arm.JOINT_LIMITS_RAD[0][1] - arm.LIMIT_MARGIN_RAD
"""Largest bearing of the point from the base's forward axis, about the youBot arm's yaw axis."""
PLACE_HALF_HEIGHT_M = 0.05
"""A put-down is judged at this height above the surface (a typical held object's centre)."""
ONTOLOGY_DIR = Path(__file__).resolve().parents[2] / "ontology"
ONTOLOGY_FILE = ONTOLOGY_DIR / "youbot_workspace.ttl"
ARM_INDIVIDUAL = "youBotArm"
DEFAULT_MODEL = "youbot"
TWO_ARM_REACH_M = 0.10 + hold.HAND_GAP_M + hold.NARROW_EACH_M
"""A two-arm hold's grasp points this far either side of the centre of a ball of 10 cm radius
(Table 4's football and watermelon)."""


@dataclass(frozen=True)
class Section:
    """One row: at grasp height `z_m`, distances from the yaw axis in [min_r_m, max_r_m] reach."""

    z_m: float
    min_r_m: float
    max_r_m: float


def _segment_ok(
    kin: ArmKinematics, r_m: float, z_m: float, second: ArmKinematics | None = None
) -> bool:
    """The vertical segment at `r_m` ahead of the arm's yaw axis on the base's centre line
    (an arm beside that line, as a dual-arm robot's, reaches across to it). With a `second`
    arm, both hands must also reach either side of a ball there (`two_arm.py`'s hold)."""
    steps = 15
    ax = kin.axis_base_m[0]
    for k in range(steps + 1):
        p = (ax + r_m, 0.0, z_m + SPAN_M * k / steps)
        if kin.solve(p, arm.PITCH_DOWN) is None:
            return False
        if second is not None:
            down = hold.hand_rotation(math.pi / 2)
            for hand, side in ((kin, -1.0), (second, 1.0)):
                if hand.solve_pose((p[0], side * TWO_ARM_REACH_M, p[2]), down) is None:
                    return False
    return True


def _interval(
    kin: ArmKinematics, z_m: float, second: ArmKinematics | None = None
) -> tuple[float, float] | None:
    """The reachable distance interval at height z (the segment is feasible on one interval):
    a scan in 2 mm steps for the closed-form arm; for an iterative solver a 2 cm scan whose
    two ends are refined by bisection to 2 mm."""
    step = 0.002 if isinstance(kin, YouBotArm) else 0.02
    rs = [i * step for i in range(int(1.2 / step))]
    ok = [r for r in rs if _segment_ok(kin, r, z_m, second)]
    if not ok:
        return None
    lo, hi = ok[0], ok[-1]
    if step > 0.002:
        lo = _bisect(kin, z_m, lo, lo - step, second) if lo > 0 else 0.0
        hi = _bisect(kin, z_m, hi, hi + step, second)
    return lo, hi


def _bisect(
    kin: ArmKinematics, z_m: float, good: float, bad: float, second: ArmKinematics | None
) -> float:
    while abs(good - bad) > 0.002:
        mid = (good + bad) / 2
        if _segment_ok(kin, mid, z_m, second):
            good = mid
        else:
            bad = mid
    return good


def compute_sections(
    kin: ArmKinematics, second: ArmKinematics | None = None
) -> tuple[Section, ...]:
    """The workspace table of an arm, from its kinematics; with a `second` arm, where both
    hands also reach either side of a ball (a robot with two arms holds big things with both,
    and the one table says where it can work)."""
    out = []
    n = round((Z_MAX_M - Z_MIN_M) / Z_STEP_M)
    for i in range(n + 1):
        z = round(Z_MIN_M + i * Z_STEP_M, 4)
        iv = _interval(kin, z, second)
        if iv is None:
            continue
        lo, hi = iv[0] + SHRINK_M if iv[0] > 0 else 0.0, iv[1] - SHRINK_M
        if hi > lo:
            out.append(Section(z, round(lo, 4), round(hi, 4)))
    return tuple(out)


_ROW = re.compile(
    r"ap:heightM \"([-0-9.]+)\"\^\^xsd:double ; ap:minReachM \"([-0-9.]+)\"\^\^xsd:double ; "
    r"ap:maxReachM \"([-0-9.]+)\"\^\^xsd:double"
)


def read_sections(path: Path) -> tuple[Section, ...]:
    """The workspace table as written to the ontology (`to_turtle`)."""
    rows = [
        Section(float(m.group(1)), float(m.group(2)), float(m.group(3)))
        for m in _ROW.finditer(path.read_text())
    ]
    return tuple(sorted(rows, key=lambda s: s.z_m))


@dataclass(frozen=True)
class Workspace:
    """A robot's primary arm and its workspace table."""

    model: str
    kin: ArmKinematics
    rows: tuple[Section, ...]
    file: Path

    max_bearing_rad: float = 0.0
    """The robot's `workspace_max_bearing_rad` (0: the yaw joint's limit)."""

    @property
    def yaw_limit_rad(self) -> float:
        if self.max_bearing_rad > 0:
            return self.max_bearing_rad
        return self.kin.joint_limits_rad[0][1] - arm.LIMIT_MARGIN_RAD

    def base_polar(self, point_base: tuple[float, float, float]) -> tuple[float, float]:
        """Distance from the point on the base's centre line level with the arm's yaw axis,
        and bearing from forward, of a base-frame point."""
        dx = point_base[0] - self.kin.axis_base_m[0]
        return math.hypot(dx, point_base[1]), math.atan2(point_base[1], dx)

    def reach_shortfall_m(self, point_base: tuple[float, float, float]) -> float | None:
        """How far the point lies inside the workspace (positive) or outside it (negative),
        in distance from the yaw axis; None when its height or bearing is out of range."""
        r, bearing = self.base_polar(point_base)
        if abs(bearing) > self.yaw_limit_rad and r > 1e-6:
            return None
        iv = interval_at(point_base[2], self.rows)
        if iv is None:
            return None
        return min(r - iv[0], iv[1] - r)

    def reaches(self, point_base: tuple[float, float, float], margin_m: float = 0.0) -> bool:
        """A top-down grasp or put-down at this base-frame point is within the workspace,
        with `margin_m` to spare."""
        inside = self.reach_shortfall_m(point_base)
        return inside is not None and inside >= margin_m

    def reaches_world(
        self,
        point_world: tuple[float, float, float],
        base_pose: tuple[float, float, float],
        margin_m: float = 0.0,
    ) -> bool:
        return self.reaches(arm.world_to_base(point_world, base_pose), margin_m)

    def to_turtle(self, rows: tuple[Section, ...] | None = None) -> str:
        """The workspace as OWL individuals for the knowledge base."""
        rows = rows if rows is not None else self.rows
        ind = self.kin.workspace_individual
        ax = self.kin.axis_base_m[0]
        lines = [
            "# Generated by `python -m services.executor.workspace"
            + ("" if self.model == DEFAULT_MODEL else f" --robot {self.model}")
            + " --write` from the arm's kinematics",
            "# (simulator/kinematics.py); a test fails when it and the kinematics disagree.",
            "@prefix ap: <http://artprof.org/ontology#> .",
            "@prefix xsd: <http://www.w3.org/2001/XMLSchema#> .",
            "",
            f"ap:{ind} ap:yawAxisForwardM {_d(ax)} ;",
            f"    ap:maxBearingRad {_d(self.yaw_limit_rad)} ;",
            f"    ap:workspaceSpanM {_d(SPAN_M)} ;",
            f"    ap:workspaceStepM {_d(Z_STEP_M)} ;",
            f"    ap:placeHalfHeightM {_d(PLACE_HALF_HEIGHT_M)} .",
            "",
        ]
        for s in rows:
            name = f"{ind}_ws_{round(s.z_m * 100):03d}"
            lines.append(
                f"ap:{name} a ap:WorkspaceSection ; ap:sectionOf ap:{ind} ; "
                f"ap:heightM {_d(s.z_m)} ; ap:minReachM {_d(s.min_r_m)} ; "
                f"ap:maxReachM {_d(s.max_r_m)} ."
            )
        return "\n".join(lines) + "\n"


@cache
def for_model(model: str = "youbot") -> Workspace:
    """A robot model's workspace: computed from the closed form for the youBot-like arm, read
    from its ontology file (which a test checks against the kinematics) for an iterative IK."""
    robot = load_catalog().robots[model]
    kin = kinematics.for_model(model).primary
    path = ONTOLOGY_DIR / robot.workspace_file
    rows = compute_sections(kin) if isinstance(kin, YouBotArm) else read_sections(path)
    return Workspace(model, kin, rows, path, robot.workspace_max_bearing_rad)


def sections() -> tuple[Section, ...]:
    """The youBot-like arm's workspace table."""
    return for_model(DEFAULT_MODEL).rows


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
    """The youBot-like arm's `Workspace.base_polar`."""
    return for_model(DEFAULT_MODEL).base_polar(point_base)


def reach_shortfall_m(point_base: tuple[float, float, float]) -> float | None:
    return for_model(DEFAULT_MODEL).reach_shortfall_m(point_base)


def reaches(point_base: tuple[float, float, float], margin_m: float = 0.0) -> bool:
    """The youBot-like arm's `Workspace.reaches`."""
    return for_model(DEFAULT_MODEL).reaches(point_base, margin_m)


def reaches_world(
    point_world: tuple[float, float, float],
    base_pose: tuple[float, float, float],
    margin_m: float = 0.0,
) -> bool:
    return for_model(DEFAULT_MODEL).reaches_world(point_world, base_pose, margin_m)


def to_turtle(table: tuple[Section, ...] | None = None) -> str:
    """The youBot-like arm's workspace as OWL individuals."""
    return for_model(DEFAULT_MODEL).to_turtle(table)


def _d(v: float) -> str:
    return f'"{v:.4f}"^^xsd:double'


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robot", default=DEFAULT_MODEL, help="robot model of the catalog")
    parser.add_argument("--write", action="store_true", help="write the robot's workspace_file")
    args = parser.parse_args(argv)
    robot = load_catalog().robots[args.robot]
    arms = kinematics.for_model(args.robot).arms
    kin = arms[0]
    rows = compute_sections(kin, arms[1] if len(arms) > 1 else None)
    ws = Workspace(
        args.robot, kin, rows, ONTOLOGY_DIR / robot.workspace_file, robot.workspace_max_bearing_rad
    )
    text = ws.to_turtle(rows)
    if args.write:
        ws.file.write_text(text)
        print(f"wrote {ws.file} ({len(rows)} sections)")
    else:
        print(text, end="")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
