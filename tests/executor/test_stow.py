"""The stowed arm: out of the camera's view between actions, over the base on its way there,
and every action still starts from the carry pose."""

from __future__ import annotations

import itertools
import math

import mujoco
import numpy as np

from services.executor import floor, standoffs
from services.executor.actions import Executor
from simulator import arm
from simulator.world import World

UPPER_ROWS = 110
"""Rows of the 240-row image above the middle: where table tops, opened boxes and drawers at
their stand-offs appear."""


def robot_pixels_above(w: World, rows: int) -> int:
    labels, names = w.render_segmentation("robot_cam", 320, 240)
    return int((labels[:rows] == names.index("robot")).sum())


def arm_extent_in_base(w: World) -> tuple[float, float, float, float]:
    """(max |x|, max |y|, min z, max x) of every arm geom's surface, base frame."""
    m, d = w.model, w.data
    base = w.ids.base_body
    rot, origin = d.xmat[base].reshape(3, 3), d.xpos[base]
    arm_bodies = {m.body(n).id for n in ("arm_link2", "arm_link3", "arm_link4", "gripper")}
    arm_bodies |= {m.body(n).id for n in ("finger_left", "finger_right")}
    pts = []
    for g in range(m.ngeom):
        if int(m.geom_bodyid[g]) not in arm_bodies:
            continue
        frame, centre, size = d.geom_xmat[g].reshape(3, 3), d.geom_xpos[g], m.geom_size[g]
        if m.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            for corner in np.array(np.meshgrid([-1, 1], [-1, 1], [-1, 1])).T.reshape(-1, 3):
                pts.append(centre + frame @ (corner * size))
        else:  # capsules along their z axis (cylinders bounded the same way)
            for t in np.linspace(-1.0, 1.0, 9):
                axis_point = centre + frame[:, 2] * size[1] * t
                for direction in np.eye(3):
                    pts.extend([axis_point + direction * size[0], axis_point - direction * size[0]])
    local = (np.array(pts) - origin) @ rot
    return (
        float(np.abs(local[:, 0]).max()),
        float(np.abs(local[:, 1]).max()),
        float(local[:, 2].min()),
        float(local[:, 0].max()),
    )


def test_the_empty_arm_stows_after_an_action_and_hides_less_of_the_view(
    scene1: Executor,
) -> None:
    w = scene1.world
    carry_px = robot_pixels_above(w, UPPER_ROWS)  # reset leaves the arm in its carry pose
    nav = scene1.navigate_to("table_1")
    assert nav.success, nav.reason
    assert nav.details["arm_stowed"] is True and scene1.robot.stowed
    stowed_px = robot_pixels_above(w, UPPER_ROWS)
    assert carry_px > 0.01 * 320 * UPPER_ROWS, "the carry pose is in the upper image"
    assert stowed_px < 0.1 * carry_px, (stowed_px, carry_px)


def test_actions_start_from_carry_and_a_held_object_stays_in_the_carry_pose(
    scene1: Executor,
) -> None:
    w = scene1.world
    apple = tuple(float(v) for v in w.object_position_m("apple_1"))
    assert scene1.navigate_to(position_m=apple).success  # type: ignore[arg-type]
    assert scene1.robot.stowed
    pick = scene1.pick_up(tuple(float(v) for v in w.object_position_m("apple_1")))  # type: ignore[arg-type]
    assert pick.success, pick.reason
    assert w.held_object() == "apple_1"
    assert pick.details["arm_stowed"] is False and not scene1.robot.stowed
    assert np.allclose(scene1.robot.arm_target(), arm.carry_q(), atol=0.05)


def test_the_swing_to_the_stowed_pose_stays_over_the_base(scene1: Executor) -> None:
    w = scene1.world
    poses = [np.array(arm.carry_q()), np.array(arm.STOW_VIA_Q), np.array(arm.STOW_Q)]
    worst = [0.0, 0.0, math.inf, -math.inf]
    for a, b in itertools.pairwise(poses):
        for s in np.linspace(0.0, 1.0, 21):
            for adr, q in zip(w.ids.arm_qpos, a + (b - a) * s, strict=True):
                w.data.qpos[adr] = q
            mujoco.mj_kinematics(w.model, w.data)
            x, y, z, front = arm_extent_in_base(w)
            worst = [max(worst[0], x), max(worst[1], y), min(worst[2], z), max(worst[3], front)]
    # within 2 cm of the footprint the planner keeps 3 cm clear around, above the deck
    assert worst[0] <= floor.ROBOT_HALF_LENGTH_M + 0.02, worst
    assert worst[1] <= floor.ROBOT_HALF_WIDTH_M + 0.02, worst
    assert worst[2] >= 0.13, worst
    assert worst[3] < standoffs.EDGE_STANDOFF_M, "never over a table the robot stands at"
