"""The arms of a robot model as the controller sees them: their MuJoCo names, their inverse and
forward kinematics in the base frame, and their named poses (carry, stow).

A robot model (the catalog's `[robots.<model>]`) lists its arms (`[[robots.<model>.arms]]`), the
first one primary: one-hand grasps, handles and put-downs use it. Two solvers exist:

- `youbot`: the closed form of the youBot-like 5-joint arm (`simulator/arm.py`);
- `mink`: a differential IK (mink's frame task, QP solved by daqp) on the robot's own MJCF with
  its base fixed, for any arm; the RedBot-like robot's two 6-joint arms use it.

Both answer the same question: joint angles that put the grasp point (the site between the
fingertips) at a base-frame point with the gripper at `pitch_rad` (its direction from
vertical-up towards the target, in the vertical plane through the arm's yaw axis and the point:
`arm.PITCH_DOWN` from above, `arm.PITCH_FORWARD` level) and rolled by `roll_rad` about itself.
A 6-joint arm also takes a full orientation (`solve_pose`): the two-arm hold points each hand
down beside a ball with its fingers' axis along the line between the hands, which no radial
plane contains.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from functools import cache
from pathlib import Path

import mujoco
import numpy as np
import numpy.typing as npt

from simulator import arm
from simulator.catalog import ASSETS_DIR, ArmModel, RobotModel, load_catalog

FloatArray = npt.NDArray[np.float64]

IK_POSITION_TOL_M = 1e-3
IK_ORIENTATION_TOL_RAD = 1e-2
IK_MAX_ITERATIONS = 80
"""Iterations from a far seed; a point next to the last solution takes two or three."""
IK_WARM_START_M = 0.15
"""A solve starts from the last solution when that put the grasp point this close to the new
target, else from the arm's carry pose (deterministic for a given path)."""
IK_LIMIT_MARGIN_RAD = 0.03


@dataclass(frozen=True)
class ArmNames:
    """The MuJoCo names of one arm: the youBot's names behind a prefix (`left_` for a second
    arm)."""

    prefix: str
    n_joints: int

    @property
    def joints(self) -> tuple[str, ...]:
        return tuple(f"{self.prefix}arm_{i + 1}" for i in range(self.n_joints))

    @property
    def actuators(self) -> tuple[str, ...]:
        return self.joints

    @property
    def gripper_body(self) -> str:
        return f"{self.prefix}gripper"

    @property
    def grasp_site(self) -> str:
        return f"{self.prefix}grasp_site"

    @property
    def finger_joints(self) -> tuple[str, str]:
        return (f"{self.prefix}finger_left", f"{self.prefix}finger_right")

    @property
    def finger_actuators(self) -> tuple[str, str]:
        return self.finger_joints

    @property
    def finger_geoms(self) -> tuple[str, str]:
        return (f"{self.prefix}finger_left_geom", f"{self.prefix}finger_right_geom")


class ArmKinematics:
    """One arm's kinematics in the base frame (x forward, z up from the floor)."""

    names: ArmNames
    axis_base_m: tuple[float, float]
    """The yaw axis's x, y in the base frame: radial directions and reach are measured from it."""
    joint_limits_rad: tuple[tuple[float, float], ...]
    carry_point_base_m: tuple[float, float, float]
    stow_q: tuple[float, ...]
    stow_via_q: tuple[float, ...]
    workspace_individual: str
    """The ontology individual of this arm (its workspace table's `sectionOf`)."""
    start_stowed: bool = False
    """Whether the world resets it folded (the catalog's `start_stowed`)."""

    def solve(
        self,
        point_base: tuple[float, float, float],
        pitch_rad: float,
        roll_rad: float = 0.0,
        yaw_hint_rad: float | None = None,
    ) -> arm.ArmSolution | None:
        raise NotImplementedError

    def solve_pose(
        self, point_base: tuple[float, float, float], rot_base: FloatArray
    ) -> arm.ArmSolution | None:
        """Joint angles for a full gripper orientation (columns: its x, y (finger axis), z
        (pointing) in the base frame); None where the arm cannot (or has too few joints)."""
        del point_base, rot_base
        return None

    def forward(self, q: tuple[float, ...]) -> tuple[float, float, float]:
        raise NotImplementedError

    def pitch_of(self, q: tuple[float, ...]) -> float:
        raise NotImplementedError

    def roll_of(self, q: tuple[float, ...]) -> float:
        """The gripper's roll about its own axis (`gripper_rotation`'s) in joint pose `q`."""
        raise NotImplementedError

    def carry_q(self) -> tuple[float, ...]:
        sol = self.solve(self.carry_point_base_m, arm.PITCH_DOWN)
        assert sol is not None, "carry pose must be reachable"
        return sol.q

    def radial_bearing(self, point_base: tuple[float, float, float]) -> float | None:
        dx, dy = point_base[0] - self.axis_base_m[0], point_base[1] - self.axis_base_m[1]
        return None if math.hypot(dx, dy) < 1e-4 else math.atan2(dy, dx)


class YouBotArm(ArmKinematics):
    """The youBot-like arm's closed form (`simulator/arm.py`)."""

    def __init__(self, spec: ArmModel) -> None:
        self.names = ArmNames(spec.prefix, 5)
        self.axis_base_m = (arm.YAW_AXIS_X_M, 0.0)
        self.joint_limits_rad = arm.JOINT_LIMITS_RAD
        self.carry_point_base_m = arm.CARRY_POINT_BASE_M
        self.stow_q = arm.STOW_Q
        self.stow_via_q = arm.STOW_VIA_Q
        self.workspace_individual = spec.ontology_individual

    def solve(
        self,
        point_base: tuple[float, float, float],
        pitch_rad: float,
        roll_rad: float = 0.0,
        yaw_hint_rad: float | None = None,
    ) -> arm.ArmSolution | None:
        return arm.solve(point_base, pitch_rad, roll_rad, yaw_hint_rad)

    def forward(self, q: tuple[float, ...]) -> tuple[float, float, float]:
        return arm.forward(q)

    def pitch_of(self, q: tuple[float, ...]) -> float:
        return float(q[1] + q[2] + q[3])

    def roll_of(self, q: tuple[float, ...]) -> float:
        return float(q[4])

    def carry_q(self) -> tuple[float, ...]:
        return arm.carry_q()


def gripper_rotation(bearing_rad: float, pitch_rad: float, roll_rad: float = 0.0) -> FloatArray:
    """The gripper's orientation for a bearing about the yaw axis, a pitch in that vertical
    plane and a roll about the gripper's axis: Rz(bearing) Ry(pitch) Rz(roll), the youBot
    arm's frames (its finger axis horizontal at roll 0)."""

    def rz(a: float) -> FloatArray:
        c, s = math.cos(a), math.sin(a)
        return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])

    c, s = math.cos(pitch_rad), math.sin(pitch_rad)
    ry = np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])
    out: FloatArray = rz(bearing_rad) @ ry @ rz(roll_rad)
    return out


def _fixed_base_xml(robot: RobotModel) -> str:
    """The robot's MJCF with its base joints removed, alone in a world: the IK model."""
    body = (ASSETS_DIR / robot.body_file).read_text()
    body = re.sub(r'<joint name="base_[^"]*"[^>]*/>', "", body)
    return (
        '<mujoco><compiler angle="radian" autolimits="true"/><worldbody>'
        f"{body}</worldbody></mujoco>"
    )


class MinkArm(ArmKinematics):
    """Any arm of the robot's MJCF, by mink's differential IK on the model with a fixed base."""

    def __init__(self, robot: RobotModel, spec: ArmModel) -> None:
        import mink  # the solver is needed only by robots that use it

        self._mink = mink
        self.names = ArmNames(spec.prefix, spec.joints)
        self.model = mujoco.MjModel.from_xml_string(_fixed_base_xml(robot))
        self.config = mink.Configuration(self.model)
        jid = [self.model.joint(n).id for n in self.names.joints]
        self._qadr = np.array([int(self.model.jnt_qposadr[j]) for j in jid])
        self.joint_limits_rad = tuple(
            (float(self.model.jnt_range[j][0]), float(self.model.jnt_range[j][1])) for j in jid
        )
        self._site = self.model.site(self.names.grasp_site).id
        self.task = mink.FrameTask(
            self.names.grasp_site, "site", position_cost=1.0, orientation_cost=0.3
        )
        self.limits = [mink.ConfigurationLimit(self.model, min_distance_from_limits=0.0)]
        shoulder = self.model.body(f"{spec.prefix}arm_link1").pos
        self.axis_base_m = (float(shoulder[0]), float(shoulder[1]))
        self.carry_point_base_m = tuple(spec.carry_point_base_m)  # type: ignore[assignment]
        self.stow_q = tuple(spec.stow_q)
        self.stow_via_q = tuple(spec.stow_via_q) if spec.stow_via_q else self.stow_q
        self.workspace_individual = spec.ontology_individual
        self.start_stowed = spec.start_stowed
        self._seed_q = np.array(self.stow_q, dtype=float)
        self._last: tuple[FloatArray, FloatArray] | None = None
        self._nominal = np.array(spec.ik_seed_q or self.stow_q, dtype=float)

    def _fk(self, q: FloatArray) -> tuple[FloatArray, FloatArray]:
        qpos = self.config.data.qpos
        qpos[:] = 0.0
        qpos[self._qadr] = q
        self.config.update(qpos)
        d = self.config.data
        return np.array(d.site_xpos[self._site]), np.array(d.site_xmat[self._site]).reshape(3, 3)

    def forward(self, q: tuple[float, ...]) -> tuple[float, float, float]:
        p, _ = self._fk(np.array(q, dtype=float))
        return (float(p[0]), float(p[1]), float(p[2]))

    def pitch_of(self, q: tuple[float, ...]) -> float:
        p, rot = self._fk(np.array(q, dtype=float))
        z = rot[:, 2]
        b = self.radial_bearing((float(p[0]), float(p[1]), float(p[2])))
        bearing = b if b is not None else float(q[0])
        along = z[0] * math.cos(bearing) + z[1] * math.sin(bearing)
        pitch = math.atan2(along, z[2])
        # in [-pi/2, 3pi/2), as the youBot's: pointing down is pi, never -pi
        return pitch + 2 * math.pi if pitch < -math.pi / 2 else pitch

    def roll_of(self, q: tuple[float, ...]) -> float:
        p, rot = self._fk(np.array(q, dtype=float))
        b = self.radial_bearing((float(p[0]), float(p[1]), float(p[2])))
        bearing = b if b is not None else float(q[0])
        pitch = self.pitch_of(q)
        # the finger axis Rz(bearing) Ry(pitch) Rz(roll) e_y, read in the bearing's frame:
        # (-sin r cos p, cos r, sin r sin p)
        y = rot[:, 1]
        c, s = math.cos(bearing), math.sin(bearing)
        radial, tangential = y[0] * c + y[1] * s, -y[0] * s + y[1] * c
        return math.atan2(-radial * math.cos(pitch) + y[2] * math.sin(pitch), tangential)

    def solve(
        self,
        point_base: tuple[float, float, float],
        pitch_rad: float,
        roll_rad: float = 0.0,
        yaw_hint_rad: float | None = None,
    ) -> arm.ArmSolution | None:
        b = self.radial_bearing(point_base)
        bearing = b if b is not None else (yaw_hint_rad or 0.0)
        return self.solve_pose(point_base, gripper_rotation(bearing, pitch_rad, roll_rad))

    def solve_pose(
        self, point_base: tuple[float, float, float], rot_base: FloatArray
    ) -> arm.ArmSolution | None:
        mink = self._mink
        target = np.array(point_base, dtype=float)
        seed = self._nominal
        if self._last is not None and np.linalg.norm(self._last[1] - target) < IK_WARM_START_M:
            seed = self._last[0]
        qpos = np.zeros(self.model.nq)
        qpos[self._qadr] = seed
        self.config.update(qpos)
        self.task.set_target(
            mink.SE3.from_rotation_and_translation(mink.SO3.from_matrix(rot_base), target)
        )
        for _ in range(IK_MAX_ITERATIONS):
            err = self.task.compute_error(self.config)
            if (
                float(np.linalg.norm(err[:3])) < IK_POSITION_TOL_M
                and float(np.linalg.norm(err[3:])) < IK_ORIENTATION_TOL_RAD
            ):
                q = np.array(self.config.q[self._qadr])
                if any(
                    v < lo + IK_LIMIT_MARGIN_RAD - 1e-9 or v > hi - IK_LIMIT_MARGIN_RAD + 1e-9
                    for v, (lo, hi) in zip(q, self.joint_limits_rad, strict=True)
                ):
                    return None
                self._last = (q, target)
                shoulder = np.array([*self.axis_base_m, 0.0])
                return arm.ArmSolution(
                    q=tuple(float(v) for v in q),  # type: ignore[arg-type]
                    reach_m=float(np.linalg.norm((target - shoulder)[:2])),
                )
            vel = mink.solve_ik(
                self.config, [self.task], 1.0, "daqp", damping=1e-3, limits=self.limits
            )
            self.config.integrate_inplace(vel, 1.0)
        return None


@dataclass(frozen=True)
class RobotKinematics:
    """A robot model's arms, the primary one first."""

    model: str
    arms: tuple[ArmKinematics, ...]

    @property
    def primary(self) -> ArmKinematics:
        return self.arms[0]


@cache
def for_model(model: str, catalog_path: Path | None = None) -> RobotKinematics:
    """The kinematics of the catalog's robot `model` (built once per process)."""
    catalog = load_catalog() if catalog_path is None else load_catalog(catalog_path)
    robot = catalog.robots[model]
    arms: list[ArmKinematics] = []
    for spec in robot.arms:
        if spec.solver == "youbot":
            arms.append(YouBotArm(spec))
        elif spec.solver == "mink":
            arms.append(MinkArm(robot, spec))
        else:
            raise ValueError(f"robot {model!r}: unknown arm solver {spec.solver!r}")
    return RobotKinematics(model, tuple(arms))
