"""The key table of docs/keys.md works with the zenoh command-line tool against a running system.

Every `zenoh get` example in that table for the knowledge and executor services is run
as written (plus `--mode client --connect ... --decoder json`), in the table's order, against a
real knowledge service and a real executor (scene 1); each reply must decode to that key's
typed reply from `schemas/`, never to an `Error`. The examples build on each other as a user
pasting them would (`preconditions` asks about the action that the `task` example created), so
run them as a module, not one by one.
"""

from __future__ import annotations

import json
import re
import shlex
from collections.abc import Iterator
from typing import Any

import msgspec
import pytest

from artprof.system.launcher import Launcher
from schemas import executor as ex
from schemas import knowledge as kn
from schemas import knowledge_planning as kp
from schemas import viz
from schemas.common import Error, Pong, full_key
from tests.helpers.deploy import REPO, run_zenoh_cli, zenoh_cli
from tests.helpers.processes import running

pytestmark = [pytest.mark.integration, pytest.mark.slow]

REPLY_TYPES: dict[str, type[Any]] = {
    kn.ASK_KEY: kn.AskReply,
    kn.INSTANCES_KEY: kn.InstancesReply,
    kn.OPERATOR_KEY: kn.OperatorReply,
    kn.SIMILARITY_KEY: kn.SimilarityReply,
    kp.TASK_KEY: kp.TaskReply,
    kp.GOAL_KEY: kp.GoalReply,
    kp.PRECONDITIONS_KEY: kp.PreconditionsReply,
    kp.ALTERNATIVES_KEY: kp.AlternativesReply,
    kp.RESOLVE_KEY: kp.ResolveReply,
    kp.OUTCOME_KEY: kp.OutcomeReply,
    kn.TELL_KEY: kn.TellReply,
    kn.PING_KEY: Pong,
    **{f"executor/action/{name}": ex.ActionResult for name in ex.ACTION_NAMES},
    ex.INJECT_FAULT_KEY: ex.InjectFaultReply,
    ex.SNAPSHOT_KEY: ex.WorldState,
    ex.SEMANTIC_MAP_KEY: kn.SemanticMap,
    ex.RESET_KEY: ex.WorldState,
    ex.PING_KEY: Pong,
    ex.GROUND_TRUTH_KEY: ex.GroundTruth,
    viz.VIZ_GEOMETRY_KEY: viz.SceneGeometry,
}
"""Key suffix -> the type its reply must decode to."""
NOT_RUNNING = ("perception/", "planner/", ex.CLOSE_KEY, ex.CHARGE_KEY)
"""Services this test does not start (their examples need perception's detector, a whole run),
and keys whose examples name a PyRoboSim world's places (closing its trash can, charging at its
dock), which scene 1 does not have."""


KEYS_PAGE = REPO / "docs" / "keys.md"
"""The page whose key table this test runs."""


def table_examples() -> list[tuple[str, list[str]]]:
    """(key suffix, zenoh CLI arguments after `zenoh`) of each `zenoh get` example in the table."""
    examples = []
    for line in KEYS_PAGE.read_text().splitlines():
        row = re.match(r"\| `artprof/([^`]+)` \|", line)
        if row is None:
            continue
        for command in re.findall(r"`(zenoh get [^`]+)`", line):
            examples.append((row.group(1), shlex.split(command)[1:]))
    return examples


EXAMPLES = [(key, args) for key, args in table_examples() if not key.startswith(NOT_RUNNING)]


@pytest.fixture(scope="module")
def system(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Launcher]:
    if zenoh_cli() is None:
        pytest.skip("zenoh-cli is not installed (pip install zenoh-cli)")
    tmp = tmp_path_factory.mktemp("cli")
    with running(
        tmp,
        ["knowledge", "executor"],
        {
            "knowledge": ["--no-journal"],
            "executor": ["--scene", "1", "--frame-rate-hz", "0", "--ground-truth"],
        },
    ) as launcher:
        launcher.load_semantic_map()
        yield launcher


def zenoh_get(launcher: Launcher, args: list[str]) -> tuple[list[Any], str]:
    """Run one `zenoh get` and return the JSON of each reply line, and what it logged."""
    proc = run_zenoh_cli(launcher.config.port, *args, "--decoder", "json")
    assert proc.returncode == 0, proc.stderr
    replies = [json.loads(line) for line in proc.stdout.splitlines() if line.startswith("{")]
    return replies, proc.stderr + proc.stdout


def test_the_table_has_examples_for_the_running_services() -> None:
    keys = {key for key, _ in EXAMPLES}
    assert {kn.SIMILARITY_KEY, kn.INSTANCES_KEY, ex.SNAPSHOT_KEY, ex.NAVIGATE_TO_KEY} <= keys
    unknown = sorted(keys - set(REPLY_TYPES))
    assert unknown == [], f"docs/keys.md keys without a reply type in this test: {unknown}"


@pytest.mark.parametrize(("key", "args"), EXAMPLES, ids=[key for key, _ in EXAMPLES])
def test_a_table_example_answers_with_its_typed_reply(
    system: Launcher, key: str, args: list[str]
) -> None:
    replies, logged = zenoh_get(system, args)
    assert len(replies) == 1, f"{shlex.join(['zenoh', *args])}: {logged}"
    reply = replies[0]
    with pytest.raises(msgspec.ValidationError):
        msgspec.convert(reply, Error)  # an Error has `code` and `message`; a typed reply has not
    typed = msgspec.convert(reply, REPLY_TYPES[key])
    match typed:
        case kn.SimilarityReply():
            assert round(typed.similarity, 2) == 0.95
        case kp.TaskReply():
            assert typed.task.startswith("TakeAnAppleToPlate_") and typed.actions
        case kp.GoalReply():
            assert [c.condition for c in typed.conditions] == ["Apple on plate_1"]
        case kn.SemanticMap():
            assert "plate_1" in msgspec.json.encode(typed).decode()
        case ex.WorldState():
            assert typed.scene == "scene1"
        case ex.ActionResult() if key == ex.NAVIGATE_TO_KEY:
            assert typed.success, typed


def test_an_error_reply_is_reported_and_nothing_printed(system: Launcher) -> None:
    replies, logged = zenoh_get(system, ["get", "-s", "artprof/knowledge/instances?class=Fruti"])
    assert replies == []
    assert "unknown_name" in logged


def test_liveliness_lists_the_running_services(system: Launcher) -> None:
    proc = run_zenoh_cli(system.config.port, "liveliness", "get", "-k", "artprof/alive/*")
    keys = {json.loads(line)["key"] for line in proc.stdout.splitlines() if line.startswith("{")}
    assert keys == {full_key("artprof", "alive/knowledge"), full_key("artprof", "alive/executor")}


def test_the_examples_are_parsed() -> None:
    """The parser reads the table's shell quoting (the ask example quotes inside quotes)."""
    ask = [args for key, args in EXAMPLES if key == kn.ASK_KEY]
    assert ask and ask[0][ask[0].index("-v") + 1] == '{"goal": "subclass_of(X, ap:\'Fruit\')"}'


def test_the_scene_map_is_handed_to_the_knowledge_base_with_the_cli(system: Launcher) -> None:
    """docs/deploy.md loads the executor's map into the knowledge base with two `zenoh get`s."""
    maps, logged = zenoh_get(system, ["get", "-s", full_key("artprof", ex.SEMANTIC_MAP_KEY)])
    assert len(maps) == 1, logged
    payload = json.dumps(maps[0])
    replies, logged = zenoh_get(
        system, ["get", "-s", full_key("artprof", kn.MAP_KEY), "-v", payload]
    )
    assert len(replies) == 1, logged
    msgspec.convert(replies[0], kn.MapReply)
    tables, _ = zenoh_get(system, ["get", "-s", "artprof/knowledge/instances?class=Table"])
    ids = {instance["id"] for instance in tables[0]["instances"]}
    assert {"table_1", "table_2"} <= ids
