"""Low-level control of the simulated robot: setpoints, timed motions, the gripper and its grasp.

Everything here moves the robot through its actuators; objects move only because the robot
pushes, pinches or pulls them. A held object stays between the pads by friction alone: the
fingers close with the force the grasp asks for (`close_gripper(force_n=...)`, the actuators'
force limit) and the contacts' friction carries its weight. Handles of lids and drawers are held
by a point `connect` (a pinch that lets the handle pivot between the pads), which may engage only
while both fingers touch the handle and lets go when the fingers open or lose contact.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TypeVar

import mujoco
import numpy as np

from simulator import arm
from simulator.sensor import PoseEstimate
from simulator.world import CONTROL_STEPS, FloatArray, World

ARM_SPEED_M_S = 0.25
"""Cartesian speed of the grasp point."""
PITCH_SPEED_RAD_S = 1.2
JOINT_SPEED_RAD_S = 1.2
"""Fastest joint's speed on transit moves."""
FINGER_OPEN_EACH_M = 0.06
"""Each finger's travel when fully opened (12 cm between pads)."""
STOW_TOL_RAD = 0.05
"""The arm counts as stowed while every joint's setpoint is this close to `arm.STOW_Q`."""
LOST_CONTACT_RELEASE_S = 0.15
"""A handle constraint lets go after both pads lost contact this long."""
GRIP_FORCE_MAX_N = 25.0
"""The finger actuators' force limit (each pad's push), as in world.xml."""
GRIP_FORCE_DEFAULT_N = 10.0
"""Each pad's push when a grasp names no force."""


T = TypeVar("T")


class MotionTimeoutError(Exception):
    """A motion did not converge within its time budget."""


@dataclass(frozen=True)
class Waypoint:
    """A grasp point in the world and the gripper's pitch there (see arm.solve)."""

    point_m: tuple[float, float, float]
    pitch_rad: float


class Robot:
    """Setpoint-level control of base, arm and gripper on one `World`.

    The robot plans in the frame it believes in: `base_pose()` is its odometry's estimate
    (`simulator.sensor.PoseEstimate`, the scene's `[sensor.pose]`), world points it is given
    (perception's positions, the map's) are taken in that frame, and base setpoints are turned
    into where they truly drive only at the actuators. With the pose model off the two frames
    are the same."""

    def __init__(self, world: World) -> None:
        self.world = world
        self.pose = PoseEstimate(world.scene.sensor.pose, world.seed)
        self.pose.reset(world.base_pose(), world.seed)
        self.sensor_noise = np.random.default_rng(
            None if world.seed is None else [world.seed, 4111]
        )
        """Draws the camera's noise (`sense`)."""
        self._lost_contact_s = 0.0
        self._grasp_geoms: set[int] = set()
        self.kin = world.kinematics.primary
        """The primary arm's kinematics: every motion below moves that arm."""
        self.carry_pitch_rad = arm.PITCH_DOWN
        """The gripper's pitch in the carry pose: down, or forward while it holds an object
        taken from the side (an upright cup stays upright)."""
        self.holding_with_arms = 1
        """2 while a two-arm hold carries something (`actions/two_arm.py`): the carry and stow
        moves of the primary arm then leave both arms where they hold it."""
        self.on_tick: list[Callable[[], None]] = []
        """Called after every control tick (fault injection hooks)."""

    # ----------------------------------------------------------------- basic control

    @property
    def model(self) -> mujoco.MjModel:
        return self.world.model

    @property
    def data(self) -> mujoco.MjData:
        return self.world.data

    def tick(self) -> None:
        """One control tick of physics, with the grasp monitor."""
        self.world.step(CONTROL_STEPS)
        self.pose.update(self.world.base_pose())
        self._monitor_grasp()
        for hook in list(self.on_tick):
            hook()

    def wait(self, duration_s: float) -> None:
        for _ in range(max(1, round(duration_s / (CONTROL_STEPS * self.world.timestep_s)))):
            self.tick()

    @property
    def tick_s(self) -> float:
        return CONTROL_STEPS * self.world.timestep_s

    def set_arm(self, q: tuple[float, ...]) -> None:
        for act, value in zip(self.world.ids.arm_act, q, strict=True):
            self.data.ctrl[act] = value

    def arm_target(self) -> FloatArray:
        return np.array([self.data.ctrl[a] for a in self.world.ids.arm_act])

    def set_arm_of(self, arm_index: int, q: tuple[float, ...]) -> None:
        """Joint setpoints of any arm (0 is the primary one, which `set_arm` moves)."""
        for act, value in zip(self.world.ids.arms[arm_index].act, q, strict=True):
            self.data.ctrl[act] = value

    def arm_target_of(self, arm_index: int) -> FloatArray:
        return np.array([self.data.ctrl[a] for a in self.world.ids.arms[arm_index].act])

    def set_fingers_of(self, arm_index: int, each_m: float) -> None:
        for act in self.world.ids.arms[arm_index].finger_act:
            self.data.ctrl[act] = each_m

    def set_grip_force_of(self, arm_index: int, force_n: float) -> None:
        f = min(max(force_n, 0.0), GRIP_FORCE_MAX_N)
        for act in self.world.ids.arms[arm_index].finger_act:
            self.model.actuator_forcerange[act] = (-f, f)

    def set_fingers(self, each_m: float) -> None:
        """Command each finger's opening (0 = closed on the centre line)."""
        for act in self.world.ids.finger_act:
            self.data.ctrl[act] = each_m

    def base_pose(self) -> tuple[float, float, float]:
        """x_m, y_m, yaw_rad of the base as the robot believes (its odometry)."""
        return self.pose.base_pose()

    def localise(self) -> None:
        """A localisation fix against the map (the base has arrived): the estimate's drift
        since the last fix is replaced by the fix's residual error (`PoseModel`)."""
        self.pose.localise(self.world.base_pose())

    def to_believed(self, point_m: Sequence[float] | FloatArray) -> FloatArray:
        """A point of the simulator's world (the robot's own grasp site, read from its joints
        through the true base pose) in the frame the robot believes in."""
        return self.pose.point_to_believed(point_m)

    def set_base(self, x_m: float, y_m: float, yaw_rad: float) -> None:
        """Base setpoint in the believed frame."""
        tx, ty, tyaw = self.pose.to_true((x_m, y_m, yaw_rad))
        act = self.world.ids.base_act
        self.data.ctrl[act[0]], self.data.ctrl[act[1]], self.data.ctrl[act[2]] = tx, ty, tyaw

    def base_target(self) -> tuple[float, float, float]:
        """The base setpoint in the believed frame."""
        act = self.world.ids.base_act
        return self.pose.to_believed(
            (
                float(self.data.ctrl[act[0]]),
                float(self.data.ctrl[act[1]]),
                float(self.data.ctrl[act[2]]),
            )
        )

    def settle_arm(self, tol_rad: float = 0.02, timeout_s: float = 1.5) -> bool:
        """Wait until the arm joints reach their setpoints."""
        target = self.arm_target()
        for _ in range(max(1, round(timeout_s / self.tick_s))):
            if float(np.max(np.abs(self.world.arm_q() - target))) < tol_rad:
                return True
            self.tick()
        return False

    # ----------------------------------------------------------------- arm motions

    @property
    def arms(self) -> int:
        """How many arms this robot has."""
        return len(self.world.ids.arms)

    def current_pitch_rad(self) -> float:
        return self.kin.pitch_of(tuple(float(v) for v in self.world.arm_q()))

    def current_waypoint(self) -> Waypoint:
        p = self.to_believed(self.world.grasp_site_m())
        return Waypoint((float(p[0]), float(p[1]), float(p[2])), self.current_pitch_rad())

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
        return self.kin.solve(p, wp.pitch_rad)

    def plan_path(
        self, waypoints: list[Waypoint], start: Waypoint | None = None, step_m: float = 0.01
    ) -> list[tuple[float, ...]] | None:
        """Joint setpoints, one per control tick, along straight lines between waypoints.

        None when any point on the way has no IK solution (nothing has moved yet).
        """
        cur = start or self.current_waypoint()
        out: list[tuple[float, ...]] = []
        for wp in waypoints:
            p0, p1 = np.array(cur.point_m), np.array(wp.point_m)
            dist = float(np.linalg.norm(p1 - p0))
            dpitch = abs(wp.pitch_rad - cur.pitch_rad)
            duration = max(dist / ARM_SPEED_M_S, dpitch / PITCH_SPEED_RAD_S, 2 * self.tick_s)
            n = max(1, math.ceil(duration / self.tick_s))
            for i in range(1, n + 1):
                s = 0.5 - 0.5 * math.cos(math.pi * i / n)  # smooth start and stop
                p = p0 + (p1 - p0) * s
                pitch = cur.pitch_rad + (wp.pitch_rad - cur.pitch_rad) * s
                sol = self.solve_world(Waypoint((float(p[0]), float(p[1]), float(p[2])), pitch))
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
        self, start_q: Sequence[float] | FloatArray, goal_q: Sequence[float] | FloatArray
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
        self, waypoints: list[Waypoint], during: Callable[[int, int], None] | None = None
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

    def set_grip_force(self, force_n: float) -> None:
        """Limit each finger's push to `force_n` (a gripper's force setting)."""
        f = min(max(force_n, 0.0), GRIP_FORCE_MAX_N)
        for act in self.world.ids.finger_act:
            self.model.actuator_forcerange[act] = (-f, f)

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

    def touching(self, geoms: set[int]) -> tuple[bool, bool]:
        left, right = self.world.finger_contacts()
        return bool(left & geoms), bool(right & geoms)

    def engage(self, eq_id: int, geoms: set[int]) -> bool:
        """Engage handle constraint `eq_id` at the current relative pose, only if both fingers
        touch one of `geoms`."""
        left, right = self.touching(geoms)
        if not (left and right):
            return False
        m, d = self.model, self.data
        b1, b2 = int(m.eq_obj1id[eq_id]), int(m.eq_obj2id[eq_id])
        p1, p2 = d.xpos[b1], d.xpos[b2]
        r1 = d.xmat[b1].reshape(3, 3)
        r2 = d.xmat[b2].reshape(3, 3)
        # connect: the grasp point, in both bodies' frames
        site = d.site_xpos[self.world.ids.grasp_site]
        m.eq_data[eq_id][0:3] = r1.T @ (site - p1)
        m.eq_data[eq_id][3:6] = r2.T @ (site - p2)
        d.eq_active[eq_id] = 1
        self._grasp_geoms = set(geoms)
        self._lost_contact_s = 0.0
        return True

    def release(self) -> None:
        """Let go of a handle the constraint holds (an object is let go by opening)."""
        for eq in range(self.model.neq):
            self.data.eq_active[eq] = 0
        self._grasp_geoms = set()

    def _monitor_grasp(self) -> None:
        if self.world.held_eq() is None:
            return
        left, right = self.touching(self._grasp_geoms)
        if left or right:
            self._lost_contact_s = 0.0
            return
        self._lost_contact_s += self.tick_s
        if self._lost_contact_s >= LOST_CONTACT_RELEASE_S:
            self.release()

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
            dyaw = _wrap(goal[2] - cur[2])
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


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2 * math.pi) - math.pi
