"""One model of reach: the knowledge base's withinReach and the executor's acceptance agree.

The workspace table (services/executor/workspace.py) is generated from the arm's kinematics and
loaded into the knowledge base (ontology/youbot_workspace.ttl). These tests check that the table
is current, that everything it calls reachable has IK along the whole vertical approach, and, by
sweeping an apple over table tops of two heights, that the precondition holds exactly when the
executor accepts the pick-up, that every accepted pick lifts the apple, and that an apple 0.3 m
in from a table's edge is reachable after NavigatingTo it.
"""

from __future__ import annotations

import random
from typing import Any

import msgspec
import pytest

from services.executor import workspace
from services.executor.actions import Executor
from services.executor.standoffs import EDGE_STANDOFF_M
from simulator import arm
from simulator.scene import EntitySpec, Jitter, RobotStart, SceneFile
from simulator.world import World
from tests.helpers.kb import KB
from tests.helpers.kb_world import seen

TABLE_X_M, TABLE_HALF_X_M, TABLE_HALF_Y_M = 1.0, 0.40, 0.50


def test_the_ontology_holds_the_workspace_the_kinematics_give() -> None:
    assert workspace.ONTOLOGY_FILE.read_text() == workspace.to_turtle(), (
        "ontology/youbot_workspace.ttl is stale: run python -m services.executor.workspace --write"
    )


def test_every_point_the_workspace_accepts_has_ik_along_its_approach() -> None:
    rng = random.Random(7)
    accepted = 0
    for _ in range(3000):
        p = (rng.uniform(-0.6, 1.0), rng.uniform(-0.8, 0.8), rng.uniform(0.0, 0.8))
        if not workspace.reaches(p):
            continue
        accepted += 1
        for k in range(31):
            q = (p[0], p[1], p[2] + workspace.SPAN_M * k / 30)
            assert arm.solve(q, arm.PITCH_DOWN) is not None, f"{p} accepted, no IK at {q}"
    assert accepted > 300


@pytest.mark.parametrize("top_m", [0.36, 0.44])
def test_a_point_0_3_m_in_from_a_table_edge_is_reached_with_margin(top_m: float) -> None:
    """The base stands EDGE_STANDOFF_M from the edge; an apple centre 0.3 m in, 4 cm above."""
    point = (EDGE_STANDOFF_M + 0.30, 0.0, top_m + 0.04)
    assert workspace.reaches(point, margin_m=0.04)
    assert workspace.reaches((EDGE_STANDOFF_M + 0.04, 0.0, top_m + 0.04), margin_m=0.04)


def _scene(top_m: float, apple_xy: tuple[float, float], back_m: float = 0.0) -> SceneFile:
    """A table whose -x edge the robot faces at its stand-off (`back_m` farther back)."""
    robot_x = TABLE_X_M - TABLE_HALF_X_M - EDGE_STANDOFF_M - back_m
    return SceneFile(
        name="reach_sweep",
        robot=RobotStart(x_m=robot_x, y_m=0.0, yaw_deg=0.0),
        jitter=Jitter(0.0, 0.0, 0.0, 0.0, 0.0),
        furniture=[
            EntitySpec(
                id="table_1",
                cls="Table",
                template="table",
                x_m=TABLE_X_M,
                size_m=(2 * TABLE_HALF_X_M, 2 * TABLE_HALF_Y_M, top_m),
            )
        ],
        objects=[
            EntitySpec(
                id="apple_1",
                cls="Apple",
                template="apple",
                parent="table_1",
                x_m=apple_xy[0],
                y_m=apple_xy[1],
            )
        ],
    )


def _kb_reaches(kb: KB, ex: Executor, position: tuple[float, float, float]) -> tuple[bool, str]:
    kb("map", msgspec.to_builtins(ex.semantic_map()))
    kb("state", msgspec.to_builtins(ex.snapshot()))
    det = {
        "label": "Apple",
        "score": 0.9,
        "box_px": [100.0, 100.0, 120.0, 120.0],
        "position_m": list(position),
        "size_m": [0.08, 0.08, 0.08],
    }
    # two frames of it: an instance is acted on once confirmed
    seen(kb, {"stamp_s": ex.snapshot().stamp_s, "camera": "robot", "detections": [det]})
    pick = kb("task", {"task": "PuttingSomethingSomewhere", "object": "Apple", "place": "table_1"})
    action = pick["actions"][0]["id"]
    conds = kb("preconditions", {"action": action})["conditions"]
    reach = next(c for c in conds if c["condition"] == "ObjectWithinReach")
    return bool(reach["holds"]), str(reach.get("reason") or "")


SWEEP: list[tuple[float, float, float]] = [
    (top, depth, lateral)
    for top in (0.36, 0.44)
    for depth in (0.06, 0.20, 0.30, 0.42, 0.56)
    for lateral in (0.0, 0.32)
]


@pytest.mark.slow
def test_within_reach_holds_exactly_when_the_executor_accepts_the_pick(kb: KB) -> None:
    verdicts: list[dict[str, Any]] = []
    for top, depth, lateral in SWEEP:
        local_x = -TABLE_HALF_X_M + depth  # table frame: the robot faces the -x edge
        w = World(_scene(top, (local_x, lateral)), seed=None)
        ex = Executor(w)
        try:
            position = tuple(float(v) for v in w.object_position_m("apple_1"))
            holds, reason = _kb_reaches(kb, ex, position)  # type: ignore[arg-type]
            result = ex.pick_up(position)  # type: ignore[arg-type]
            accepted = result.code != "not_reachable"
            verdicts.append(
                {"top": top, "depth": depth, "lateral": lateral, "kb": holds, "ex": accepted}
            )
            assert holds == accepted, (
                f"top {top} depth {depth} lateral {lateral}: knowledge base says {holds} "
                f"({reason}), executor {result.code}: {result.reason}"
            )
            if accepted:
                assert result.success, f"accepted but failed: {result.code}: {result.reason}"
        finally:
            w.close()
    assert sum(v["kb"] for v in verdicts) >= 8, verdicts
    assert sum(not v["kb"] for v in verdicts) >= 4, verdicts
    for v in verdicts:  # the bar: 0.3 m in from the edge in front of the robot
        if v["depth"] <= 0.30 and v["lateral"] == 0.0:
            assert v["kb"], v


@pytest.mark.slow
@pytest.mark.parametrize(("top", "depth", "lateral"), [(0.44, 0.30, 0.0), (0.40, 0.28, 0.45)])
def test_navigating_to_an_apple_0_3_m_in_puts_it_within_reach(
    kb: KB, top: float, depth: float, lateral: float
) -> None:
    """From the robot's start the apple is out of reach; NavigatingTo it makes the knowledge
    base's precondition hold and the pick succeed."""
    w = World(_scene(top, (-TABLE_HALF_X_M + depth, lateral), back_m=0.8), seed=None)
    ex = Executor(w)
    try:
        position = tuple(float(v) for v in w.object_position_m("apple_1"))
        assert _kb_reaches(kb, ex, position)[0] is False  # type: ignore[arg-type]
        nav = ex.navigate_to(position_m=position)  # type: ignore[arg-type]
        assert nav.success, nav.reason
        holds, reason = _kb_reaches(kb, ex, position)  # type: ignore[arg-type]
        assert holds, reason
        pick = ex.pick_up(position)  # type: ignore[arg-type]
        assert pick.success, f"{pick.code}: {pick.reason}"
    finally:
        w.close()
