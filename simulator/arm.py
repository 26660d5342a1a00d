"""The robot model's 5-joint arm (yaw, shoulder, elbow, wrist pitch, roll): its dimensions and
joint limits, its analytic kinematics and its named poses (carry, stow).

The arm is planar once its yaw is set, so a grasp point and the gripper's pitch in that plane
give a closed-form, elbow-up solution. Lengths match assets/robot.xml; a unit test checks them
against MuJoCo's forward kinematics. The world resets the arm to the carry pose; the executor's
controller moves it by these kinematics; perception's training renders pose it around them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

YAW_AXIS_X_M = 0.17
"""Arm yaw axis in the base frame (x forward)."""
SHOULDER_Z_M = 0.25
"""Shoulder pitch axis above the floor."""
UPPER_ARM_M = 0.38
FOREARM_M = 0.38
HAND_M = 0.16
"""Wrist pitch axis to the grasp point between the fingertips."""

JOINT_LIMITS_RAD: tuple[tuple[float, float], ...] = (
    (-2.9, 2.9),
    (-1.7, 1.7),
    (-2.6, 2.6),
    (-2.7, 2.7),
    (-2.9, 2.9),
)
LIMIT_MARGIN_RAD = 0.03

PITCH_DOWN = math.pi
"""Gripper pointing straight down (angle from vertical-up in the arm plane)."""
PITCH_FORWARD = math.pi / 2
"""Gripper pointing horizontally away from the robot."""


@dataclass(frozen=True)
class ArmSolution:
    q: tuple[float, float, float, float, float]
    reach_m: float
    """Shoulder-to-wrist distance the solution uses (max UPPER_ARM_M + FOREARM_M)."""


def world_to_base(
    point_world: tuple[float, float, float], base_pose: tuple[float, float, float]
) -> tuple[float, float, float]:
    """A world point in the base frame (base_pose = x_m, y_m, yaw_rad)."""
    bx, by, yaw = base_pose
    dx, dy = point_world[0] - bx, point_world[1] - by
    c, s = math.cos(yaw), math.sin(yaw)
    return (c * dx + s * dy, -s * dx + c * dy, point_world[2])


def solve(
    point_base: tuple[float, float, float],
    pitch_rad: float,
    roll_rad: float = 0.0,
    yaw_hint_rad: float | None = None,
) -> ArmSolution | None:
    """Joint angles putting the grasp point at `point_base` with the gripper at `pitch_rad`.

    `pitch_rad` is the gripper's direction in the arm plane, from vertical-up towards the target
    (PITCH_DOWN for top-down grasps, PITCH_FORWARD for horizontal). None when out of reach or
    beyond a joint limit.
    """
    x, y, z = point_base
    dx = x - YAW_AXIS_X_M
    r = math.hypot(dx, y)
    q1 = (yaw_hint_rad or 0.0) if r < 1e-4 else math.atan2(y, dx)
    wr = r - HAND_M * math.sin(pitch_rad)
    wz = (z - SHOULDER_Z_M) - HAND_M * math.cos(pitch_rad)
    d2 = wr * wr + wz * wz
    c3 = (d2 - UPPER_ARM_M**2 - FOREARM_M**2) / (2 * UPPER_ARM_M * FOREARM_M)
    if c3 > 1.0 or c3 < -1.0:
        return None
    q3 = math.acos(c3)
    q2 = math.atan2(wr, wz) - math.atan2(
        FOREARM_M * math.sin(q3), UPPER_ARM_M + FOREARM_M * math.cos(q3)
    )
    q4 = pitch_rad - (q2 + q3)
    q4 = (q4 + math.pi) % (2 * math.pi) - math.pi
    q = (q1, q2, q3, q4, roll_rad)
    for value, (lo, hi) in zip(q, JOINT_LIMITS_RAD, strict=True):
        if value < lo + LIMIT_MARGIN_RAD or value > hi - LIMIT_MARGIN_RAD:
            return None
    return ArmSolution(q=q, reach_m=math.sqrt(d2))


def forward(q: tuple[float, ...]) -> tuple[float, float, float]:
    """Grasp point in the base frame for joint angles `q` (the inverse of `solve`)."""
    q1, q2, q3, q4 = q[0], q[1], q[2], q[3]
    a1, a2, a3 = q2, q2 + q3, q2 + q3 + q4
    r = UPPER_ARM_M * math.sin(a1) + FOREARM_M * math.sin(a2) + HAND_M * math.sin(a3)
    z = SHOULDER_Z_M + UPPER_ARM_M * math.cos(a1) + FOREARM_M * math.cos(a2) + HAND_M * math.cos(a3)
    return (YAW_AXIS_X_M + r * math.cos(q1), r * math.sin(q1), z)


CARRY_POINT_BASE_M = (0.17, 0.17, 0.50)
"""Where the grasp point rests between actions, base frame: low on the left, inside the base
footprint. The folded arm crosses part of the mast camera's view (with the 0.38 m links it hides
12 % of the image's upper-central region, and part of an opened box seen from its stand-off; see
docs/executor.md, "Reach"). Poses that hide less (behind the mast) were tried: the long swing to
and from them hit furniture beside the robot and nudged the base."""


def carry_q() -> tuple[float, float, float, float, float]:
    """Joint angles of the carry pose (also the pose at reset)."""
    sol = solve(CARRY_POINT_BASE_M, PITCH_DOWN)
    assert sol is not None, "carry pose must be reachable"
    return sol.q


STOW_Q: tuple[float, float, float, float, float] = (0.0, -1.5, 2.55, math.pi + 1.5 - 2.55, 0.0)
"""Where the empty arm rests while the robot stands and looks: the upper arm lies back along
the base deck towards the mast, the forearm folds forward over it, the gripper points down
above the deck (grasp point about 15 cm above the plate, behind the yaw axis). Everything stays
below the rays of the mast camera's lower half: the arm covers 2 % of the image's upper two
thirds instead of the carry pose's 10 %, and nothing above its centre row (the carry pose
reaches up to row 63 of 240), so table tops and opened boxes and drawers at their stand-offs
are seen whole."""
STOW_VIA_Q: tuple[float, float, float, float, float] = (
    0.9,
    -0.6,
    2.55,
    math.pi + 0.5 + 0.6 - 2.55,
    0.0,
)
"""The pose passed between the carry pose and `STOW_Q`, both ways. Straight joint paths through
it keep every arm geom within 1.6 cm of the base's footprint (the carry pose itself is 1.5 cm
out at its elbow); the direct path swung the elbow 7 cm out to the right."""
