"""The robot's actuators and its control tick: the joint setpoints of every arm, the fingers'
openings and force limits, the base setpoint in the frame the robot believes in, and the pinch
on a handle.

A handle of a lid or a drawer is held by a point `connect` (a pinch that lets the handle pivot
between the pads), which may engage only while both fingers touch the handle and lets go once
both lost contact a moment (checked every tick) or when the gripper opens. Timed motions over
these setpoints are `robot.Robot`'s.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import mujoco
import numpy as np

from simulator.sensor import PoseEstimate
from simulator.world import CONTROL_STEPS, FloatArray, World

LOST_CONTACT_RELEASE_S = 0.15
"""A handle constraint lets go after both pads lost contact this long."""
GRIP_FORCE_MAX_N = 25.0
"""The finger actuators' force limit (each pad's push), as in world.xml."""


class Actuators:
    """Setpoints and the control tick of the robot on one `World`, in the frame it believes in:
    `base_pose()` is its odometry's estimate (`simulator.sensor.PoseEstimate`, the scene's
    `[sensor.pose]`), and base setpoints are turned into where they truly drive only at the
    actuators. With the pose model off the two frames are the same."""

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
        self.on_tick: list[Callable[[], None]] = []
        """Called after every control tick (fault injection hooks)."""

    # ----------------------------------------------------------------- setpoints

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

    def set_grip_force(self, force_n: float) -> None:
        """Limit each finger's push to `force_n` (a gripper's force setting)."""
        f = min(max(force_n, 0.0), GRIP_FORCE_MAX_N)
        for act in self.world.ids.finger_act:
            self.model.actuator_forcerange[act] = (-f, f)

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
        self.data.ctrl[act[0]], self.data.ctrl[act[1]], self.data.ctrl[act[2]] = (
            tx,
            ty,
            tyaw,
        )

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

    @property
    def arms(self) -> int:
        """How many arms this robot has."""
        return len(self.world.ids.arms)

    # ----------------------------------------------------------------- the handle pinch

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
