"""Start the embedded Zenoh router and the services as child processes, and stop them cleanly."""

from __future__ import annotations

import contextlib
import logging
import os
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

import zenoh

from core import zenoh_helper as zh
from core.service_base import Lifecycle
from schemas import knowledge as kn
from schemas.common import full_key
from schemas.executor import SEMANTIC_MAP_KEY, SemanticMapRequest

log = logging.getLogger(__name__)

SERVICE_MODULES = {
    "knowledge": "services.knowledge",
    "perception": "services.perception",
    "executor": "services.executor",
    "planner": "services.planner",
}
"""Service name → module run with `python -m`, in start order: every one is part of the product."""

WORLD_BACKEND_MODULE = "services.pyrobosim"
"""The backend that stands in for both the executor and perception on a PyRoboSim world."""


def world_launch(world: str, seed: int = 0) -> tuple[list[str], dict[str, str], list[str]]:
    """Services, module overrides and executor flags that run a PyRoboSim world file.

    One process (`services.pyrobosim`) serves the executor's keys and perception's, so the
    perception service is not started; knowledge, planner and recorder are the same as for
    the MuJoCo rooms.
    """
    services = [name for name in SERVICE_MODULES if name != "perception"]
    flags = ["--world-file", world, "--seed", str(seed)]
    return services, {"executor": WORLD_BACKEND_MODULE}, flags


def _path_or_none(path: Path | None) -> str | None:
    return str(path) if path is not None else None


class StartupError(RuntimeError):
    """A service exited or did not declare itself ready while the system was starting."""


@dataclass
class LaunchConfig:
    """What `artprof up` starts."""

    port: int = zh.DEFAULT_ROUTER_PORT
    """Port of the embedded router on 127.0.0.1."""
    prefix: str = "artprof"
    """Key prefix of every service."""
    services: list[str] = field(default_factory=lambda: list(SERVICE_MODULES))
    """Which services to start."""
    extra_args: dict[str, list[str]] = field(default_factory=dict)
    """Additional flags per service (e.g. the executor's `--scene 4`)."""
    log_dir: Path | None = None
    """Where each service's output goes (`<service>.log`); None inherits this terminal."""
    ready_timeout_s: float = 60.0
    """How long every service may take to declare itself ready."""
    router: bool = True
    """Run the embedded router; False connects to a router already listening on `port`."""
    router_config: Path | None = None
    """Zenoh config file of the embedded router (e.g. `deploy/zenoh/router.json5`: user/password
    authentication and access control); its listen endpoints become 127.0.0.1:`port`."""
    client_config: Path | None = None
    """Zenoh config file of the launcher's own client session (its credentials)."""
    service_configs: dict[str, Path] = field(default_factory=dict)
    """Zenoh config file per service (`--config`, e.g. its credentials)."""
    modules: dict[str, str] = field(default_factory=dict)
    """Module per service that replaces `SERVICE_MODULES` (a PyRoboSim world runs
    `services.pyrobosim` as the executor)."""


class Launcher(Lifecycle):
    """Owns the router session and the child processes; a context manager."""

    def __init__(self, config: LaunchConfig) -> None:
        self.config = config
        self.router: zenoh.Session | None = None
        self.session: zenoh.Session | None = None
        self.children: dict[str, subprocess.Popen[bytes]] = {}
        self._logs: list[object] = []

    @property
    def endpoint(self) -> str:
        return f"tcp/127.0.0.1:{self.config.port}"

    def start(self) -> None:
        """Start the router, spawn every service, and wait until each is ready."""
        if self.config.router:
            self.router = zh.open_session(
                zh.router_options(
                    self.config.port, config_path=_path_or_none(self.config.router_config)
                )
            )
        self.session = zh.open_session(
            zh.client_options(
                self.config.port,
                self.config.prefix,
                config_path=_path_or_none(self.config.client_config),
            )
        )
        for name in self.config.services:
            self.spawn(name)
        self.wait_ready(self.config.services)

    def command(self, name: str) -> list[str]:
        """The command line of one service."""
        if name not in SERVICE_MODULES:
            raise ValueError(f"unknown service {name!r}; services: {', '.join(SERVICE_MODULES)}")
        return [
            sys.executable,
            "-m",
            self.config.modules.get(name, SERVICE_MODULES[name]),
            "--connect",
            self.endpoint,
            "--prefix",
            self.config.prefix,
            *(
                ["--config", str(self.config.service_configs[name])]
                if name in self.config.service_configs
                else []
            ),
            *self.config.extra_args.get(name, []),
        ]

    def spawn(self, name: str) -> subprocess.Popen[bytes]:
        """Start one service in its own process group."""
        stdout: int | object | None = None
        if self.config.log_dir is not None:
            self.config.log_dir.mkdir(parents=True, exist_ok=True)
            handle = (self.config.log_dir / f"{name}.log").open("ab")
            self._logs.append(handle)
            stdout = handle
        proc = subprocess.Popen(
            self.command(name),
            stdout=stdout,  # type: ignore[arg-type]
            stderr=subprocess.STDOUT if stdout is not None else None,
            start_new_session=True,
        )
        self.children[name] = proc
        log.info("started %s (pid %d)", name, proc.pid)
        return proc

    def wait_ready(self, names: list[str]) -> None:
        """Wait for the liveliness tokens of `names`; fail early when a child exits."""
        assert self.session is not None
        deadline = time.monotonic() + self.config.ready_timeout_s
        pending = set(names)
        while pending:
            for name in list(pending):
                proc = self.children.get(name)
                if proc is not None and proc.poll() is not None:
                    raise StartupError(
                        f"{name} exited with code {proc.returncode} while starting"
                        + self._log_tail(name)
                    )
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                raise StartupError(
                    f"not ready after {self.config.ready_timeout_s:.0f} s: "
                    + ", ".join(sorted(pending))
                    + "".join(self._log_tail(name) for name in sorted(pending))
                )
            try:
                zh.wait_alive(
                    self.session, self.config.prefix, sorted(pending), min(1.0, remaining)
                )
                pending.clear()
            except zh.NoReplyError:
                pending -= zh.alive_services(self.session, self.config.prefix, timeout_s=0.5)

    def load_semantic_map(self, timeout_s: float = 30.0) -> kn.SemanticMap:
        """Hand the executor's prior map of the scene to the knowledge base (a new world)."""
        assert self.session is not None
        semantic_map = zh.call(
            self.session,
            full_key(self.config.prefix, SEMANTIC_MAP_KEY),
            SemanticMapRequest(),
            kn.SemanticMap,
            timeout_s=timeout_s,
        )
        zh.call(
            self.session,
            full_key(self.config.prefix, kn.MAP_KEY),
            semantic_map,
            kn.MapReply,
            timeout_s=timeout_s,
        )
        return semantic_map

    def _log_tail(self, name: str, lines: int = 5) -> str:
        if self.config.log_dir is None:
            return ""
        path = self.config.log_dir / f"{name}.log"
        if not path.exists():
            return ""
        tail = path.read_text(errors="replace").splitlines()[-lines:]
        return f"\n--- last lines of {path}:\n" + "\n".join(tail)

    def kill(self, name: str, sig: int = signal.SIGKILL) -> None:
        """Signal one service's process group (tests use SIGKILL to simulate a crash)."""
        proc = self.children[name]
        os.killpg(proc.pid, sig)
        proc.wait(timeout=30)

    def close(self) -> None:
        """Stop every child (SIGTERM, then SIGKILL after a grace period) and the router."""
        for proc in self.children.values():
            if proc.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGTERM)
        for name, proc in self.children.items():
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                log.warning("%s did not stop; killing it", name)
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=5)
        self.children.clear()
        for handle in self._logs:
            handle.close()  # type: ignore[attr-defined]
        self._logs.clear()
        if self.session is not None:
            self.session.close()
            self.session = None
        if self.router is not None:
            self.router.close()
            self.router = None
