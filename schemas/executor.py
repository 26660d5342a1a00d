"""Executor channels: primitive actions, the state snapshot, frames and the world-state stream.

(Seeded by the knowledge service's author with the state message it subscribes to; the executor
adds its action messages here.)
"""

from __future__ import annotations

from typing import Final

import msgspec

STATE_KEY: Final = "executor/state"
"""Publication: `WorldState` at a configurable rate."""


class WorldState(msgspec.Struct, forbid_unknown_fields=True):
    """What the robot knows about itself and the articulated furniture, from its own sensors."""

    stamp_s: float
    """Simulation time, seconds."""
    base_x_m: float
    base_y_m: float
    base_yaw_rad: float
    gripper_opening_m: float = 0.0
    gripper_holding: bool = False
    """True while both fingers are in contact with something (or the grasp weld is engaged)."""
    articulations: dict[str, float] = {}
    """Opening of each articulated container as a fraction of its range, keyed by map id
    (`box_1` lid hinge, `drawer_1` slide): 0 closed, 1 fully open."""
