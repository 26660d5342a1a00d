"""What PyRoboSim's action results say, and the seeded draws that decide them.

An `ExecutionResult` carries a status and a message; a failure that an action's
`success_probability` drew (PyRoboSim's simulated failures) says so in its message. The robot's
draws are seeded from the world's seed, one stream per action, so a run repeats.
"""

from __future__ import annotations

import zlib
from typing import Any

import numpy as np
from pyrobosim.planning.actions import ExecutionResult, ExecutionStatus


def message(result: ExecutionResult, fallback: str) -> str:
    """PyRoboSim's message of `result`, or `fallback` where it gave none."""
    return str(result.message) if result.message else fallback


def by_chance(result: ExecutionResult) -> bool:
    """PyRoboSim's own simulated failure (an action's `success_probability` drew a failure):
    the world says the try failed by chance, not why it cannot work."""
    return result.status == ExecutionStatus.EXECUTION_FAILURE and message(result, "").startswith(
        "Simulated"
    )


def seed_action_outcomes(robot: Any, seed: int) -> None:
    """Seed the draws of the robot's simulated action outcomes (`action_execution_options`: a
    success probability per action) from the world's seed, one stream per action, so that a run
    with the same seed fails and succeeds the same way (a seed the world file gives is replaced:
    `--seed` decides)."""
    for name, options in sorted(getattr(robot, "action_execution_options", {}).items()):
        options.rng = np.random.default_rng([seed, zlib.crc32(name.encode())])
