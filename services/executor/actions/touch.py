"""What the fingertips feel when a pick-up's descent is held up, from contacts alone (the
robot's touch): a surface under both tips, or something under one tip that tells which way to
shift the grasp."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from services.executor.robot import Robot
from simulator.world import World

DESCENT_BLOCKED_M = 0.012
"""A descent counts as held up when the grasp point lags its setpoint by this much."""
FINGERTIP_ZONE_M = 0.18
"""Contacts farther than this from the wrist along the gripper are on the fingertips (the pads
end at 0.19 m)."""


@dataclass(frozen=True)
class Touch:
    """Both tips on a surface (grasp here), or one tip on something: `direction` is the
    horizontal unit vector to shift the grasp by."""

    surface: bool
    direction: np.ndarray


def fingertip_touch(w: World, r: Robot, object_z_m: float) -> Touch | None:
    """What the fingertips rest on when a descent is held up, from contacts alone (the
    robot's touch).

    Both tips down: a surface (stop and grasp here). One tip on something no higher than the
    object's estimated top: the object lies under that finger (shift towards it). One tip on
    something higher: a rim or a wall (shift away). Contacts on the pads' inner faces (an
    object between the fingers) do not count."""
    commanded_z = r.kin.forward(tuple(r.arm_target()))[2]
    if w.grasp_site_m()[2] - commanded_z < DESCENT_BLOCKED_M:
        return None  # still following: a tip sliding down a flank centres the object itself
    rot = w.data.xmat[w.ids.gripper_body].reshape(3, 3)
    origin = w.data.xpos[w.ids.gripper_body]
    robot = w.ids.robot_bodies
    gb = w.model.geom_bodyid
    fl, fr = w.ids.finger_geoms
    tips: dict[float, float] = {}
    for k in range(w.data.ncon):
        c = w.data.contact[k]
        g1, g2 = int(c.geom1), int(c.geom2)
        for finger, sign in ((fl, 1.0), (fr, -1.0)):
            if finger not in (g1, g2):
                continue
            other = g2 if g1 == finger else g1
            if int(gb[other]) in robot:
                continue
            local = rot.T @ (np.array(c.pos) - origin)
            if local[2] > FINGERTIP_ZONE_M:
                tips[sign] = max(tips.get(sign, -1.0), float(c.pos[2]))
    if not tips:
        return None
    if len(tips) == 2:
        return Touch(surface=True, direction=np.zeros(3))
    sign, z = next(iter(tips.items()))
    y = rot[:, 1] * sign
    y[2] = 0.0
    n = float(np.linalg.norm(y))
    if n < 1e-6:
        return None
    toward = y / n
    return Touch(surface=False, direction=toward if z <= object_z_m + 0.07 else -toward)
