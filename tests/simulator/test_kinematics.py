"""Arms as data (simulator/kinematics.py): mink's IK for the RedBot's 6-joint arms lands where
MuJoCo's forward kinematics says, the youBot's closed form is unchanged behind the same
interface, and the RedBot's workspace table in the ontology is what its kinematics give."""

from __future__ import annotations

import math

import numpy as np
import pytest

from services.executor import hold, workspace
from simulator import arm, kinematics


@pytest.fixture(scope="module")
def redbot() -> kinematics.RobotKinematics:
    return kinematics.for_model("redbot")


def test_the_redbot_has_two_six_joint_arms_the_right_one_primary(
    redbot: kinematics.RobotKinematics,
) -> None:
    assert [a.names.n_joints for a in redbot.arms] == [6, 6]
    right, left = redbot.arms
    assert right.names.grasp_site == "grasp_site" and left.names.grasp_site == "left_grasp_site"
    assert right.axis_base_m[1] < 0 < left.axis_base_m[1]


@pytest.mark.parametrize("pitch", [arm.PITCH_DOWN, arm.PITCH_FORWARD])
def test_mink_ik_puts_the_grasp_point_where_forward_kinematics_finds_it(
    redbot: kinematics.RobotKinematics, pitch: float
) -> None:
    right = redbot.primary
    rng = np.random.default_rng(3)
    solved = 0
    for _ in range(25):
        p = (
            float(rng.uniform(0.35, 0.6)),
            float(rng.uniform(-0.3, 0.2)),
            float(rng.uniform(0.4, 0.6)),
        )
        sol = right.solve(p, pitch)
        if sol is None:
            continue
        solved += 1
        assert np.allclose(right.forward(sol.q), p, atol=2e-3)
        assert right.pitch_of(sol.q) == pytest.approx(pitch, abs=0.02)
        for q, (lo, hi) in zip(sol.q, right.joint_limits_rad, strict=True):
            assert lo < q < hi
    assert solved >= 20, "points in front of the robot at table height are reachable"


def test_a_full_orientation_is_reached_and_a_far_point_is_not(
    redbot: kinematics.RobotKinematics,
) -> None:
    left = redbot.arms[1]
    rot = hold.hand_rotation(math.pi / 2)
    sol = left.solve_pose((0.55, 0.14, 0.47), rot)
    assert sol is not None
    assert np.allclose(left.forward(sol.q), (0.55, 0.14, 0.47), atol=2e-3)
    assert left.solve_pose((1.4, 0.14, 0.47), rot) is None


def test_the_youbot_keeps_its_closed_form() -> None:
    youbot = kinematics.for_model("youbot").primary
    p = (0.55, 0.1, 0.45)
    assert youbot.solve(p, arm.PITCH_DOWN) == arm.solve(p, arm.PITCH_DOWN)
    assert youbot.carry_q() == arm.carry_q()


def test_the_redbot_workspace_in_the_ontology_is_what_its_kinematics_give(
    redbot: kinematics.RobotKinematics,
) -> None:
    """Three rows recomputed (the whole table takes half a minute: `python -m
    services.executor.workspace --robot redbot --write`)."""
    ws = workspace.for_model("redbot")
    assert ws.file.name == "redbot_workspace.ttl"
    rows = {s.z_m: s for s in ws.rows}
    right, left = redbot.arms
    for z in (0.3, 0.46, 0.6):
        lo, hi = workspace._interval(right, z, left)
        assert rows[z].max_r_m == pytest.approx(hi - workspace.SHRINK_M, abs=2e-3)
        assert rows[z].min_r_m == pytest.approx(
            lo + workspace.SHRINK_M if lo > 0 else 0.0, abs=2e-3
        )


def test_every_point_the_redbot_workspace_accepts_has_ik_for_one_hand_and_for_both(
    redbot: kinematics.RobotKinematics,
) -> None:
    ws = workspace.for_model("redbot")
    right, left = redbot.arms
    rng = np.random.default_rng(11)
    accepted = 0
    for _ in range(200):
        r, bearing = float(rng.uniform(0.0, 0.9)), float(rng.uniform(-0.8, 0.8))
        z = float(rng.uniform(0.3, 0.65))
        p = (right.axis_base_m[0] + r * math.cos(bearing), r * math.sin(bearing), z)
        if not ws.reaches(p) or abs(bearing) > 0.05:
            continue
        accepted += 1
        for k in range(6):
            q = (p[0], p[1], p[2] + workspace.SPAN_M * k / 5)
            assert right.solve(q, arm.PITCH_DOWN) is not None, q
            down = hold.hand_rotation(math.pi / 2)
            for hand, side in ((right, -1.0), (left, 1.0)):
                beside = (q[0], side * workspace.TWO_ARM_REACH_M, q[2])
                assert hand.solve_pose(beside, down) is not None, beside
    assert accepted >= 3
    top = ws.rows[-1]
    beyond = (right.axis_base_m[0] + top.max_r_m + 0.03, 0.0, top.z_m)
    assert not ws.reaches(beyond)
