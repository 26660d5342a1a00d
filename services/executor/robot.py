"""Timed motions of the simulated robot over its actuators (`actuators.py`): the arm along planned
paths, to its carry and stowed poses, the gripper opening and closing, the base driving.

Everything here moves the robot through its actuators; objects move only because the robot
pushes, pinches or pulls them. A held object stays between the pads by friction alone: the
fingers close with the force the grasp asks for (`close_gripper(force_n=...)`, the actuators'
force limit) and the contacts' friction carries its weight.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TypeVar

import numpy as np

from services.executor.actuators import GRIP_FORCE_MAX_N, Actuators
from services.executor.floor import wrap_angle_rad
from simulator import arm
from simulator.world import FloatArray, World

ARM_SPEED_M_S = 0.25
"""Cartesian speed of the grasp point."""
PITCH_SPEED_RAD_S = 1.2
JOINT_SPEED_RAD_S = 1.2
"""Fastest joint's speed on transit moves."""
FINGER_OPEN_EACH_M = 0.06
"""Each finger's travel when fully opened (12 cm between pads)."""
STOW_TOL_RAD = 0.05
"""The arm counts as stowed while every joint's setpoint is this close to `arm.STOW_Q`."""
GRIP_FORCE_DEFAULT_N = 10.0
"""Each pad's push when a grasp names no force."""


T = TypeVar("T")


class MotionTimeoutError(Exception):
    """A motion did not converge within its time budget."""


@dataclass(frozen=True)
class Waypoint:
    """A grasp point in the world, the gripper's pitch there and its roll about its own axis
    (0: the fingers close across the arm's radial direction; see arm.solve)."""

    point_m: tuple[float, float, float]
    pitch_rad: float
    roll_rad: float = 0.0


class Robot(Actuators):
    """Timed motions of base, arm and gripper on one `World`.

    The robot plans in the frame it believes in (`Actuators`): world points it is given
    (perception's positions, the map's) are taken in that frame."""

    def __init__(self, world: World) -> None:
        super().__init__(world)
        self.kin = world.kinematics.primary
        """The primary arm's kinematics: every motion below moves that arm."""
        self.carry_pitch_rad = arm.PITCH_DOWN
        """The gripper's pitch in the carry pose: down, or forward while it holds an object
        taken from the side (an upright cup stays upright)."""
        self.holding_with_arms = 1
        """2 while a two-arm hold carries something (`actions/two_arm.py`): the carry and stow
        moves of the primary arm then leave both arms where they hold it."""

    def settle_arm(self, tol_rad: float = 0.02, timeout_s: float = 1.5) -> bool:
        """Wait until the arm joints reach their setpoints."""
        target = self.arm_target()
        for _ in range(max(1, round(timeout_s / self.tick_s))):
            if float(np.max(np.abs(self.world.arm_q() - target))) < tol_rad:
                return True
            self.tick()
        return False

    # ----------------------------------------------------------------- arm motions

    def current_pitch_rad(self) -> float:
        return self.kin.pitch_of(tuple(float(v) for v in self.world.arm_q()))

    def current_waypoint(self) -> Waypoint:
        p = self.to_believed(self.world.grasp_site_m())
        q = tuple(float(v) for v in self.world.arm_q())
        pitch, roll = self.kin.pitch_of(q), self.kin.roll_of(q)
        return Waypoint((float(p[0]), float(p[1]), float(p[2])), pitch, roll)

    def carry_waypoint(self, pitch_rad: float | None = None) -> Waypoint:
        """The carry pose's grasp point in the world for the current base pose, the gripper at
        `pitch_rad` (default `carry_pitch_rad`: what is held is carried as it was taken)."""
        bx, by, yaw = self.base_pose()
        cx, cy, cz = self.kin.carry_point_base_m
        c, s = math.cos(yaw), math.sin(yaw)
        pitch = self.carry_pitch_rad if pitch_rad is None else pitch_rad
        return Waypoint((bx + c * cx - s * cy, by + s * cx + c * cy, cz), pitch)

    def solve_world(self, wp: Waypoint) -> arm.ArmSolution | None:
        p = arm.world_to_base(wp.point_m, self.base_pose())
        return self.kin.solve(p, wp.pitch_rad, wp.roll_rad)

    def plan_path(
        self,
        waypoints: list[Waypoint],
        start: Waypoint | None = None,
        step_m: float = 0.01,
    ) -> list[tuple[float, ...]] | None:
        """Joint setpoints, one per control tick, along straight lines between waypoints.

        None when any point on the way has no IK solution (nothing has moved yet).
        """
        cur = start or self.current_waypoint()
        out: list[tuple[float, ...]] = []
        for wp in waypoints:
            p0, p1 = np.array(cur.point_m), np.array(wp.point_m)
            dist = float(np.linalg.norm(p1 - p0))
            dturn = max(abs(wp.pitch_rad - cur.pitch_rad), abs(wp.roll_rad - cur.roll_rad))
            duration = max(dist / ARM_SPEED_M_S, dturn / PITCH_SPEED_RAD_S, 2 * self.tick_s)
            n = max(1, math.ceil(duration / self.tick_s))
            for i in range(1, n + 1):
                s = 0.5 - 0.5 * math.cos(math.pi * i / n)  # smooth start and stop
                p = p0 + (p1 - p0) * s
                pitch = cur.pitch_rad + (wp.pitch_rad - cur.pitch_rad) * s
                roll = cur.roll_rad + (wp.roll_rad - cur.roll_rad) * s
                point = (float(p[0]), float(p[1]), float(p[2]))
                sol = self.solve_world(Waypoint(point, pitch, roll))
                if sol is None:
                    return None
                out.append(sol.q)
            cur = wp
        del step_m
        return out

    def plan_joint(
        self, target: Waypoint, start_q: tuple[float, ...] | None = None
    ) -> list[tuple[float, ...]] | None:
        """Joint setpoints interpolated in joint space to `target` (transit moves between the
        carry pose and pre-grasp poses high above things); None when `target` is unreachable."""
        sol = self.solve_world(target)
        if sol is None:
            return None
        return self._joint_path(start_q if start_q is not None else self.arm_target(), sol.q)

    def _joint_path(
        self,
        start_q: Sequence[float] | FloatArray,
        goal_q: Sequence[float] | FloatArray,
    ) -> list[tuple[float, ...]]:
        """Setpoints, one per tick, straight in joint space with a smooth start and stop."""
        q0, q1 = np.array(start_q, dtype=float), np.array(goal_q, dtype=float)
        duration = max(float(np.max(np.abs(q1 - q0))) / JOINT_SPEED_RAD_S, 2 * self.tick_s)
        n = max(1, math.ceil(duration / self.tick_s))
        out = []
        for i in range(1, n + 1):
            s = 0.5 - 0.5 * math.cos(math.pi * i / n)
            out.append(tuple(float(v) for v in q0 + (q1 - q0) * s))
        return out

    def follow(
        self,
        path: list[tuple[float, ...]],
        during: Callable[[int, int], None] | None = None,
        settle: bool = True,
    ) -> bool:
        """Stream a planned path to the arm, one setpoint per tick; `during(i, n)` each tick."""
        n = len(path)
        for i, q in enumerate(path):
            self.set_arm(q)
            self.tick()
            if during is not None:
                during(i, n)
        return self.settle_arm() if settle else True

    def follow_until(self, path: list[tuple[float, ...]], stop: Callable[[], T | None]) -> T | None:
        """Stream a path until `stop()` returns something (returned; the arm holds where it is),
        else settle and return None."""
        for q in path:
            self.set_arm(q)
            self.tick()
            hit = stop()
            if hit is not None:
                self.set_arm(tuple(float(v) for v in self.world.arm_q()))
                return hit
        if not self.settle_arm():
            raise MotionTimeoutError("arm did not reach its setpoint")
        return None

    def move_arm_through(
        self,
        waypoints: list[Waypoint],
        during: Callable[[int, int], None] | None = None,
    ) -> bool:
        """Plan and follow; False (without moving) when unreachable, raises on no convergence."""
        path = self.plan_path(waypoints)
        if path is None:
            return False
        if not self.follow(path, during):
            raise MotionTimeoutError("arm did not reach its setpoint")
        return True

    def arrive(self, target: Waypoint) -> bool:
        """Swing the arm to `target` in joint space, then re-aim at it from where the base now
        stands: a long swing nudges the base by millimetres and milliradians, enough to miss a
        handle. False (without moving) when `target` is unreachable; raises on no convergence."""
        for _ in range(2):
            path = self.plan_joint(target)
            if path is None:
                return False
            if not self.follow(path):
                raise MotionTimeoutError("arm did not reach its setpoint")
        return True

    def go_carry(self) -> bool:
        """To the carry pose; from the stowed pose by the way it came (the arm's `stow_via_q`).
        A two-arm hold is its own carry pose: nothing moves."""
        if self.holding_with_arms > 1:
            return True
        if self.stowed:
            self._follow_joints([self.kin.stow_via_q, self.kin.carry_q()], "its carry pose")
        path = self.plan_joint(self.carry_waypoint())
        if path is None:
            return False
        if not self.follow(path):
            raise MotionTimeoutError("arm did not reach its carry pose")
        return True

    @property
    def stowed(self) -> bool:
        """Whether the arm is set to rest at (or on its way to) its `stow_q`."""
        return float(np.max(np.abs(self.arm_target() - np.array(self.kin.stow_q)))) < STOW_TOL_RAD

    def go_stow(self) -> bool:
        """Fold the empty arm out of the camera's view (its `stow_q`) through the carry pose;
        False, without moving, while the gripper holds something (a held object would hit the
        deck)."""
        if self.world.hand_busy():
            return False
        if self.stowed:
            return True
        if not self.go_carry():
            return False
        self._follow_joints([self.kin.stow_via_q, self.kin.stow_q], "its stowed pose")
        return True

    def _follow_joints(self, poses: list[tuple[float, ...]], what: str) -> None:
        """Straight joint-space moves through `poses` from the current setpoint."""
        q0: Sequence[float] | FloatArray = self.arm_target()
        for q1 in poses:
            if not self.follow(self._joint_path(q0, q1)):
                raise MotionTimeoutError(f"arm did not reach {what}")
            q0 = q1

    # ----------------------------------------------------------------- gripper

    def open_gripper(self, each_m: float = FINGER_OPEN_EACH_M, wait_s: float = 0.4) -> None:
        """Open the fingers (at full force); any handle constraint lets go first. An open hand
        holds nothing: the carry pose points the gripper down again."""
        self.release()
        self.carry_pitch_rad = arm.PITCH_DOWN
        self.set_grip_force(GRIP_FORCE_MAX_N)
        self.set_fingers(each_m)
        self.wait(wait_s)

    def close_gripper(self, timeout_s: float = 1.2, force_n: float | None = None) -> None:
        """Close the fingers until they stop (on an object or fully closed), each pad pushing
        with at most `force_n` (default `GRIP_FORCE_DEFAULT_N`); the force stays set while the
        fingers hold, until the gripper opens."""
        self.set_grip_force(GRIP_FORCE_DEFAULT_N if force_n is None else force_n)
        self.set_fingers(0.0)
        last = self.world.gripper_opening_m()
        still = 0
        for _ in range(max(1, round(timeout_s / self.tick_s))):
            self.tick()
            now = self.world.gripper_opening_m()
            still = still + 1 if abs(now - last) < 2e-5 else 0
            last = now
            if still >= 5:
                break

    # ----------------------------------------------------------------- base

    def drive(
        self,
        path_xy_yaw: list[tuple[float, float, float]],
        speed_m_s: float = 0.5,
        yaw_rate_rad_s: float = 1.0,
    ) -> None:
        """Stream base setpoints along a polyline of poses at bounded speeds."""
        cur = self.base_target()
        for goal in path_xy_yaw:
            dist = math.hypot(goal[0] - cur[0], goal[1] - cur[1])
            dyaw = wrap_angle_rad(goal[2] - cur[2])
            duration = max(dist / speed_m_s, abs(dyaw) / yaw_rate_rad_s, self.tick_s)
            n = max(1, math.ceil(duration / self.tick_s))
            for i in range(1, n + 1):
                s = i / n
                self.set_base(
                    cur[0] + (goal[0] - cur[0]) * s,
                    cur[1] + (goal[1] - cur[1]) * s,
                    cur[2] + dyaw * s,
                )
                self.tick()
            cur = (goal[0], goal[1], cur[2] + dyaw)
