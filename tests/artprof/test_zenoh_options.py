"""`core.zenoh_helper.options`: the shared flags, the options they make and the zenoh config
(no network)."""

from __future__ import annotations

import argparse
import json
import socket
from pathlib import Path

import msgspec
import pytest

from core import zenoh_helper as zh
from schemas.common import DEFAULT_PREFIX


def parse(*argv: str) -> argparse.Namespace:
    parser = argparse.ArgumentParser()
    zh.add_zenoh_arguments(parser)
    return parser.parse_args(list(argv))


def test_no_flags_mean_a_client_of_the_local_router() -> None:
    options = zh.options_from_args(parse())
    assert options == zh.ZenohOptions()
    assert options.mode == "client"
    assert options.connect == [zh.DEFAULT_ROUTER_ENDPOINT] == ["tcp/127.0.0.1:7447"]
    assert options.listen == []
    assert options.config_path is None
    assert options.prefix == DEFAULT_PREFIX


def test_flags_repeat_and_override_the_defaults() -> None:
    ns = parse(
        "--mode",
        "peer",
        "--connect",
        "tcp/10.0.0.1:7447",
        "--connect",
        "tcp/10.0.0.2:7447",
        "--listen",
        "tcp/127.0.0.1:7448",
        "--config",
        "client.json5",
        "--prefix",
        "artprof/robot2",
    )
    assert zh.options_from_args(ns) == zh.ZenohOptions(
        mode="peer",
        connect=["tcp/10.0.0.1:7447", "tcp/10.0.0.2:7447"],
        listen=["tcp/127.0.0.1:7448"],
        config_path="client.json5",
        prefix="artprof/robot2",
    )


def test_an_unknown_mode_is_a_usage_error(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as exc:
        parse("--mode", "server")
    assert exc.value.code == 2
    assert "invalid choice: 'server'" in capsys.readouterr().err


def test_router_and_client_options() -> None:
    assert zh.router_options(7500) == zh.ZenohOptions(
        mode="router", connect=[], listen=["tcp/127.0.0.1:7500"]
    )
    assert zh.router_options(7500, "0.0.0.0", "router.json5").config_path == "router.json5"
    client = zh.client_options(7500, prefix="artprof/r2", host="10.0.0.1", config_path="c.json5")
    assert client == zh.ZenohOptions(
        mode="client",
        connect=["tcp/10.0.0.1:7500"],
        prefix="artprof/r2",
        config_path="c.json5",
    )


def test_the_config_has_explicit_endpoints_and_no_multicast() -> None:
    config = zh.make_config(
        zh.ZenohOptions(mode="client", connect=["tcp/127.0.0.1:7501"], listen=["tcp/127.0.0.1:0"])
    )
    assert json.loads(config.get_json("mode")) == "client"
    assert json.loads(config.get_json("connect/endpoints")) == ["tcp/127.0.0.1:7501"]
    assert json.loads(config.get_json("listen/endpoints")) == ["tcp/127.0.0.1:0"]
    assert json.loads(config.get_json("scouting/multicast/enabled")) is False


def test_a_peer_gossips_and_the_config_file_comes_first(tmp_path: Path) -> None:
    path = tmp_path / "peer.json5"
    path.write_text('{ mode: "client", metadata: { name: "from the file" } }')
    config = zh.make_config(zh.ZenohOptions(mode="peer", connect=[], config_path=str(path)))
    assert json.loads(config.get_json("mode")) == "peer"  # the flag overrides the file
    assert json.loads(config.get_json("metadata")) == {"name": "from the file"}
    assert json.loads(config.get_json("scouting/gossip/enabled")) is True


def test_unknown_option_fields_are_refused() -> None:
    with pytest.raises(msgspec.ValidationError, match="conect"):
        msgspec.convert({"conect": []}, zh.ZenohOptions)


def test_free_port_can_be_bound() -> None:
    port = zh.free_port()
    assert 0 < port < 65536
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", port))
