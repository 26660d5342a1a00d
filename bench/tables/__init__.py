"""The tables of docs/benchmarks.md, one module per concern, each row from a results file.

`bench/table.py` renders them and writes them into the page; `TABLES` says which rows make
which table, in the page's order.
"""

from __future__ import annotations

from collections.abc import Callable

from bench.tables.common import Row
from bench.tables.goals import goals_events_rows, goals_rows
from bench.tables.grasp import friction_rows, grasp_rows
from bench.tables.knowledge import knowledge_rows, load_rows, soak_rows
from bench.tables.perception import accuracy_rows, perception_rows, training_rows
from bench.tables.profile import profile_rows
from bench.tables.rooms import rooms_events_rows, search_rows
from bench.tables.runs import (
    executor_rows,
    generalization_rows,
    planner_rows,
    pyrobosim_rows,
    recording_rows,
    run_rows,
)

TABLES: dict[str, list[Callable[[], list[Row]]]] = {
    "knowledge": [knowledge_rows, load_rows, soak_rows],
    "perception": [executor_rows, perception_rows, accuracy_rows, training_rows],
    "runs": [run_rows, recording_rows, planner_rows, pyrobosim_rows],
    "profile": [profile_rows],
    "random-rooms": [generalization_rows, search_rows, rooms_events_rows],
    "grasps": [grasp_rows, friction_rows],
    "goals": [goals_rows, goals_events_rows],
}
"""Table name (its marker in the page) -> the functions of its rows, in order."""

__all__ = ["TABLES", "Row"]
