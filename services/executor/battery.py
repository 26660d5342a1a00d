"""The robot's battery on the MuJoCo executor: a model of what driving and each action use (the
scene's `[robot.battery]`; without it the robot never runs down), and charging at a charger."""

from __future__ import annotations

import itertools
import math
from typing import Any

from schemas.executor import ACTION_NAMES
from schemas.knowledge import BatteryModel
from simulator.errors import SceneError
from simulator.scene import BatterySpec


class Battery:
    """The charge, spent by every action the executor runs: its use per call plus, for a drive,
    its use per metre along the path it planned."""

    def __init__(self, spec: BatterySpec) -> None:
        unknown = sorted(set(spec.use_pct_per_action) - set(ACTION_NAMES))
        if unknown:
            raise SceneError(
                f"[robot.battery] use_pct_per_action names no action: {', '.join(unknown)} "
                f"(actions: {', '.join(ACTION_NAMES)})"
            )
        if not 0.0 <= spec.start_pct <= 100.0 or spec.charge_pct_per_s <= 0.0:
            raise SceneError(
                "[robot.battery] start_pct must lie in 0..100 and charge_pct_per_s be positive"
            )
        self.spec = spec
        self.level_pct = spec.start_pct

    @property
    def empty(self) -> bool:
        return self.level_pct <= 0.0

    def spend(self, action: str, details: dict[str, Any]) -> float:
        """Take what `action` used (its `details["path"]` for a drive) off the charge; the use."""
        path = details.get("path") or []
        length_m = sum(math.dist(a[:2], b[:2]) for a, b in itertools.pairwise(path))
        use = self.spec.use_pct_per_action.get(action, 0.0) + self.spec.use_pct_per_m * length_m
        self.level_pct = max(0.0, self.level_pct - use)
        return use

    def charge_s(self) -> float:
        """Simulated seconds that charging to full takes from now."""
        return (100.0 - self.level_pct) / self.spec.charge_pct_per_s

    def model(self) -> BatteryModel:
        return BatteryModel(
            use_pct_per_m=self.spec.use_pct_per_m,
            use_pct_per_action=dict(self.spec.use_pct_per_action),
        )
