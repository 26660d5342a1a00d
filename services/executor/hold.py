"""The geometry of a two-arm hold that the reach table shares with the action
(`actions/two_arm.py`): where each hand comes down beside the object, and how it points."""

from __future__ import annotations

import math

import numpy as np

HAND_GAP_M = 0.03
"""Each hand's inner pad comes down this far outside the object's estimated surface."""
NARROW_EACH_M = 0.01
"""Each finger's opening while a hand comes down beside the object (pads 2 cm apart): the inner
pad then has 6 cm of travel to the object, enough for 3 cm of perception error either way."""


def hand_rotation(finger_yaw_rad: float) -> np.ndarray:
    """A hand pointing down whose finger axis is at `finger_yaw_rad` from the x axis."""
    y = np.array([math.cos(finger_yaw_rad), math.sin(finger_yaw_rad), 0.0])
    z = np.array([0.0, 0.0, -1.0])
    x = np.cross(y, z)
    return np.column_stack([x, y, z])
