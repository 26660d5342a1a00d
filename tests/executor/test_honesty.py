"""Objects move only through physics: no executor or simulator module but the scene reset writes
poses into a world that steps (the simulator's still scenes, never stepped, are posed by hand for
training renders), and the events, a person's hands (issue 27: someone moves, takes, closes)."""

from __future__ import annotations

import ast
from pathlib import Path

import services.executor
import simulator

POSE_FIELDS = {"qpos", "qvel", "xpos", "xquat", "body_pos", "body_quat", "mocap_pos", "mocap_quat"}
PACKAGES = (Path(services.executor.__file__).parent, Path(simulator.__file__).parent)


def _pose_writes(tree: ast.AST) -> list[tuple[str, int]]:
    """(function, line) of every assignment into a pose field (`data.qpos[i] = ...`)."""
    out: list[tuple[str, int]] = []

    def visit(node: ast.AST, func: str) -> None:
        for child in ast.iter_child_nodes(node):
            name = child.name if isinstance(child, ast.FunctionDef) else func
            if isinstance(child, ast.Assign | ast.AugAssign):
                targets = child.targets if isinstance(child, ast.Assign) else [child.target]
                for t in targets:
                    for sub in ast.walk(t):
                        if (
                            isinstance(sub, ast.Subscript)
                            and isinstance(sub.value, ast.Attribute)
                            and sub.value.attr in POSE_FIELDS
                        ):
                            out.append((name, child.lineno))
            visit(child, name)

    visit(tree, "<module>")
    return out


def test_only_the_scene_reset_sets_poses() -> None:
    writes = {}
    for package in PACKAGES:
        for path in sorted(package.glob("*.py")):
            found = _pose_writes(ast.parse(path.read_text()))
            if found:
                writes[f"{package.name}/{path.name}"] = found
    assert set(writes) == {
        "simulator/world.py",
        "simulator/still.py",
        "executor/events.py",
    }, writes
    assert {func for func, _ in writes["simulator/world.py"]} == {"reset"}, writes
    # an event puts an object down at rest, sets a lid's or a drawer's joint (and what lies
    # in the drawer along with it), or carries a plate (a body without a joint) to a table;
    # nothing else in it writes a pose
    assert {func for func, _ in writes["executor/events.py"]} == {
        "_set_pose",
        "_articulate",
        "_move_dish",
    }
    still = {func for func, _ in writes["simulator/still.py"]}
    assert still == {"set_open_fraction", "pose_robot"}, writes
