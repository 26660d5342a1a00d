"""Deploy test helpers: the real files under `deploy/`, Zenoh clients logged in as a deployment
user, the zenoh CLI."""

from __future__ import annotations

import json
import shutil
import subprocess
import sys
from pathlib import Path

import zenoh

REPO = Path(__file__).resolve().parents[2]
DEPLOY = REPO / "deploy"
ZENOH_CONFIGS = DEPLOY / "zenoh"
USERS = ("knowledge", "perception", "executor", "planner", "operator")


def client_config_path(user: str) -> Path:
    """The committed client config (credentials) of one user."""
    return ZENOH_CONFIGS / f"{user}.json5"


def open_client(port: int, user: str | None, password: str | None = None) -> zenoh.Session:
    """A client of the router on 127.0.0.1:`port` logged in with `user`'s committed config.

    `user=None` logs in with nothing; `password` replaces the committed one (a wrong password).
    """
    config = zenoh.Config.from_file(str(client_config_path(user))) if user else zenoh.Config()
    config.insert_json5("mode", '"client"')
    config.insert_json5("connect/endpoints", json.dumps([f"tcp/127.0.0.1:{port}"]))
    config.insert_json5("scouting/multicast/enabled", "false")
    if password is not None:
        config.insert_json5("transport/auth/usrpwd/password", json.dumps(password))
    return zenoh.open(config)


def zenoh_cli() -> str | None:
    """The `zenoh` command-line tool (zenoh-cli) of this environment, if installed."""
    return shutil.which("zenoh", path=str(Path(sys.executable).parent)) or shutil.which("zenoh")


def run_zenoh_cli(
    port: int, *args: str, user: str | None = None
) -> subprocess.CompletedProcess[str]:
    """Run `zenoh --mode client --connect tcp/127.0.0.1:PORT ARGS` (as `user` if given)."""
    exe = zenoh_cli()
    assert exe is not None
    login = ["--config", str(client_config_path(user))] if user else []
    return subprocess.run(
        [
            exe,
            *login,
            "--mode",
            "client",
            "--connect",
            f"tcp/127.0.0.1:{port}",
            "--cfg",
            "scouting/multicast/enabled:false",
            *args,
        ],
        capture_output=True,
        check=False,
        text=True,
        timeout=60,
    )
