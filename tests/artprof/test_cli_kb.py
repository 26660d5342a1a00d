"""`artprof kb` and `artprof detect` without a network: the request each command sends, the
zenoh client config it logs in with, what it prints, and its usage errors.

`zh.open_session` and `zh.call` are replaced by stand-ins that record what they are given.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import msgspec
import pytest
import typer
from typer.testing import CliRunner

from artprof.cli import app as cli
from artprof.cli.client import Client
from core import zenoh_helper as zh
from schemas import knowledge as kn
from schemas.perception import DETECT_KEY, DetectionBatch, DetectRequest


class _Session:
    def __init__(self) -> None:
        self.closed = False

    def close(self) -> None:
        self.closed = True


@dataclass
class Wire:
    """What the commands sent: the options of each session, each call, the reply to give."""

    reply: Any = None
    options: list[zh.ZenohOptions] = field(default_factory=list)
    calls: list[tuple[str, Any, type[Any], float]] = field(default_factory=list)
    sessions: list[_Session] = field(default_factory=list)


@pytest.fixture()
def wire(monkeypatch: pytest.MonkeyPatch) -> Wire:
    recorded = Wire()

    def open_session(options: zh.ZenohOptions) -> _Session:
        recorded.options.append(options)
        recorded.sessions.append(_Session())
        return recorded.sessions[-1]

    def call(
        _session: object, key: str, request: Any, reply_type: type[Any], timeout_s: float
    ) -> Any:
        recorded.calls.append((key, request, reply_type, timeout_s))
        return recorded.reply

    monkeypatch.setattr(zh, "open_session", open_session)
    monkeypatch.setattr(zh, "call", call)
    return recorded


def invoke(*args: str) -> Any:
    return CliRunner().invoke(cli.app, list(args))


def test_ask_sends_the_goal_and_prints_each_solution(wire: Wire) -> None:
    wire.reply = kn.AskReply(solutions=[{"X": "ap:Apple"}, {"X": "ap:Pear"}], truncated=True)
    result = invoke("kb", "ask", "instance_of(X, ap:'Fruit')", "--limit", "2", "--timeout", "3")
    assert result.exit_code == 0, result.output
    assert result.output.splitlines() == [
        '{"X": "ap:Apple"}',
        '{"X": "ap:Pear"}',
        "... (first 2 solutions)",
    ]
    ((key, request, reply_type, timeout_s),) = wire.calls
    assert key == "artprof/knowledge/ask"
    assert request == kn.AskRequest(goal="instance_of(X, ap:'Fruit')", limit=2, timeout_s=2.0)
    assert (reply_type, timeout_s) == (kn.AskReply, 3.0)
    assert wire.options == [
        zh.ZenohOptions(mode="client", connect=[zh.DEFAULT_ROUTER_ENDPOINT], prefix="artprof")
    ]
    assert wire.sessions[0].closed


def test_no_solutions_print_false_and_json_prints_the_reply(wire: Wire) -> None:
    wire.reply = kn.AskReply(solutions=[])
    assert invoke("kb", "ask", "fail").output == "false.\n"
    result = invoke("kb", "ask", "fail", "--json")
    assert msgspec.json.decode(result.output) == {"solutions": [], "truncated": False}


def test_connect_and_prefix_reach_the_session_and_the_key(wire: Wire) -> None:
    wire.reply = kn.TellReply(asserted=1)
    result = invoke(
        "kb",
        "tell",
        "ap:cup_9",
        "ap:weight",
        "0.2",
        "--connect",
        "tcp/10.0.0.1:7447",
        "--prefix",
        "artprof/robot2",
    )
    assert result.output == "asserted 1 fact(s)\n"
    ((key, request, _, _),) = wire.calls
    assert key == "artprof/robot2/knowledge/tell"
    assert request == kn.TellRequest(triples=[kn.Triple(s="ap:cup_9", p="ap:weight", o=0.2)])
    assert wire.options[0].connect == ["tcp/10.0.0.1:7447"]
    assert wire.options[0].prefix == "artprof/robot2"


def test_tell_keeps_a_literal_as_text(wire: Wire) -> None:
    wire.reply = kn.TellReply(asserted=1)
    invoke("kb", "tell", "ap:cup_9", "rdfs:label", "0.2", "--literal")
    ((_, request, _, _),) = wire.calls
    assert request.triples == [kn.Triple(s="ap:cup_9", p="rdfs:label", o="0.2", literal=True)]


def test_the_kb_config_file_is_passed_to_its_command_and_not_kept(
    wire: Wire, tmp_path: Path
) -> None:
    config = tmp_path / "client.json5"
    config.write_text("{}")
    wire.reply = kn.AskReply(solutions=[])
    assert invoke("kb", "--config", str(config), "ask", "true").exit_code == 0
    assert invoke("kb", "ask", "true").exit_code == 0
    assert [o.config_path for o in wire.options] == [str(config), None]


def test_detect_takes_its_own_config_file(wire: Wire, tmp_path: Path) -> None:
    config = tmp_path / "perception.json5"
    config.write_text("{}")
    wire.reply = DetectionBatch(stamp_s=0.0, camera="robot_cam")
    result = invoke("detect", "--config", str(config), "--class", "apple", "--no-fresh")
    assert result.output == "nothing detected\n"
    ((key, request, reply_type, _),) = wire.calls
    assert (key, reply_type) == (f"artprof/{DETECT_KEY}", DetectionBatch)
    assert request == DetectRequest(class_filter="apple", camera="robot_cam", fresh=False)
    assert wire.options[0].config_path == str(config)


def test_a_map_file_that_does_not_decode_is_exit_1_before_connecting(
    wire: Wire, tmp_path: Path
) -> None:
    path = tmp_path / "map.json"
    path.write_text('{"scene": 3}')
    result = invoke("kb", "map", str(path))
    assert result.exit_code == 1
    assert result.output.startswith(f"error: {path}: ")
    assert wire.calls == []


@pytest.mark.parametrize(
    "args",
    [
        ["kb", "ask"],  # the goal is missing
        ["kb", "ask", "true", "--limit", "many"],
        ["kb", "operator", "PickingUpAnObject"],
        ["kb", "--config", "/no/such/client.json5", "ask", "true"],
        ["kb", "nosuch"],
        ["detect", "--timeout", "soon"],
    ],
)
def test_usage_errors_exit_2_without_connecting(wire: Wire, args: list[str]) -> None:
    result = invoke(*args)
    assert result.exit_code == 2, result.output
    assert wire.options == []


def test_client_of_a_context_without_one_is_a_plain_client() -> None:
    command = typer.main.get_command(cli.app)
    ctx = typer.Context(command)
    assert Client.of(ctx) == Client()
    ctx.obj = Client(Path("c.json5"))
    assert Client.of(typer.Context(command, parent=ctx)) == Client(Path("c.json5"))
