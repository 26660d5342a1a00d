"""Hosts of their own on one machine: Linux network namespaces joined by virtual links.

`network(roles)` makes one namespace per role, each with its own loopback and one address. The
first role (the router's) holds a Linux bridge with the address `ROUTER_ADDRESS`; every other
namespace gets a veth pair whose inside end is its `eth0` and whose other end is a port of that
bridge. The links are created inside the namespaces (`ip -n NS link add ... netns OTHER`), so the
root namespace's interfaces are never touched, and the only addresses are the ones made here,
from 198.18.0.0/15 (RFC 2544's benchmarking range, never routed on a real network). Deleting the
namespaces on the way out deletes their links with them.

Needs root and `ip netns` (iproute2); `unavailable()` says why not when they are missing.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO

SUBNET = "198.18.0"
"""The /24 every namespace's address is in (inside 198.18.0.0/15, RFC 2544)."""
ROUTER_ADDRESS = f"{SUBNET}.1"
"""The address of the first role's namespace (the bridge's)."""
DEVICE = "eth0"
"""A host's own end of its link, inside its namespace."""
IP_TIMEOUT_S = 10.0


class NetnsError(RuntimeError):
    """An `ip` command failed."""


def ip(*args: str) -> None:
    """Run `ip ARGS`; raise NetnsError with its message when it fails."""
    try:
        proc = subprocess.run(
            ["ip", *args], capture_output=True, text=True, timeout=IP_TIMEOUT_S, check=False
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        raise NetnsError(f"ip {' '.join(args)}: {exc}") from exc
    if proc.returncode != 0:
        raise NetnsError(f"ip {' '.join(args)}: {proc.stderr.strip() or proc.returncode}")


def unavailable() -> str | None:
    """Why namespaces cannot be made here (not root, no `ip`, `ip netns add` refused), or None.

    Tries what `network` does on a namespace of its own: a bridge and a veth inside it.
    """
    if os.geteuid() != 0:
        return "needs root for ip netns"
    probe = f"ap{os.getpid()}-probe"
    try:
        ip("netns", "add", probe)
    except NetnsError as exc:
        return f"ip netns add does not work here: {exc}"
    try:
        ip("-n", probe, "link", "set", "lo", "up")
        ip("-n", probe, "link", "add", "br0", "type", "bridge")
        ip("-n", probe, "link", "add", "a0", "type", "veth", "peer", "name", "b0")
        ip("-n", probe, "link", "set", "a0", "master", "br0")
    except NetnsError as exc:
        return f"no bridge or veth in a namespace here: {exc}"
    finally:
        with contextlib.suppress(NetnsError):
            ip("netns", "del", probe)
    return None


@dataclass(frozen=True)
class Host:
    """One namespace: its role, its name, its address and (but for the router's) its link."""

    role: str
    netns: str
    address: str
    port: str | None
    """The bridge port of its link, in the router's namespace (None for the router itself)."""

    def exec(self, *command: str) -> list[str]:
        """`command` run inside this host's namespace."""
        return ["ip", "netns", "exec", self.netns, *command]


@dataclass
class Network:
    """The namespaces `network` made, by role; the first role is the router's."""

    tag: str
    hosts: dict[str, Host]

    def cut(self, role: str) -> None:
        """Unplug one host: its own end of its link goes down (its routes go with it)."""
        ip("-n", self.hosts[role].netns, "link", "set", DEVICE, "down")

    def mend(self, role: str) -> None:
        """Plug it back in: the link comes up and the kernel restores its route."""
        ip("-n", self.hosts[role].netns, "link", "set", DEVICE, "up")


def _make(tag: str, roles: Sequence[str], made: list[str]) -> Network:
    router, *others = roles
    hosts: dict[str, Host] = {}
    for index, role in enumerate(roles, start=1):
        name = f"{tag}-{role}"
        ip("netns", "add", name)
        made.append(name)
        ip("-n", name, "link", "set", "lo", "up")
        port = None if role == router else f"p-{role}"[:15]
        hosts[role] = Host(role, name, f"{SUBNET}.{index}", port)
    top = hosts[router].netns
    ip("-n", top, "link", "add", "br0", "type", "bridge")
    ip("-n", top, "addr", "add", f"{ROUTER_ADDRESS}/24", "dev", "br0")
    ip("-n", top, "link", "set", "br0", "up")
    for role in others:
        host = hosts[role]
        assert host.port is not None
        # both ends are made where they live: the port here, the peer in the host's namespace
        ip(
            *("-n", top, "link", "add", host.port, "type", "veth"),
            *("peer", "name", DEVICE, "netns", host.netns),
        )
        ip("-n", top, "link", "set", host.port, "master", "br0")
        ip("-n", top, "link", "set", host.port, "up")
        ip("-n", host.netns, "addr", "add", f"{host.address}/24", "dev", DEVICE)
        ip("-n", host.netns, "link", "set", DEVICE, "up")
    return Network(tag, hosts)


@contextmanager
def network(roles: Sequence[str], tag: str | None = None) -> Iterator[Network]:
    """One namespace per role (`{tag}-{role}`, tag `ap<pid>` by default), linked as the module
    says; every one of them is deleted on the way out, whatever happened."""
    made: list[str] = []
    try:
        yield _make(tag or f"ap{os.getpid()}", roles, made)
    finally:
        for name in reversed(made):
            with contextlib.suppress(NetnsError):
                ip("netns", "del", name)


@dataclass
class Processes:
    """Programs started inside namespaces, each in its own process group with its own log."""

    log_dir: Path
    children: dict[str, subprocess.Popen[bytes]] = field(default_factory=dict)
    _logs: list[IO[bytes]] = field(default_factory=list)

    def start(self, name: str, host: Host, *command: str, cwd: Path | None = None) -> None:
        """Start `command` in `host`'s namespace; its stdout and stderr go to `name`.log."""
        self.log_dir.mkdir(parents=True, exist_ok=True)
        handle = (self.log_dir / f"{name}.log").open("ab")
        self._logs.append(handle)
        self.children[name] = subprocess.Popen(
            host.exec(*command),
            stdout=handle,
            stderr=subprocess.STDOUT,
            stdin=subprocess.DEVNULL,
            cwd=cwd,
            start_new_session=True,
        )

    def log(self, name: str) -> str:
        path = self.log_dir / f"{name}.log"
        return path.read_text(errors="replace") if path.exists() else ""

    def exited(self) -> dict[str, int]:
        """The programs that have stopped, with their exit codes."""
        return {n: p.returncode for n, p in self.children.items() if p.poll() is not None}

    def wait_for_line(self, name: str, text: str, timeout_s: float) -> bool:
        """Whether `text` appeared in `name`'s log within `timeout_s` (False at once if it
        exited without)."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            if text in self.log(name):
                return True
            if self.children[name].poll() is not None:
                return text in self.log(name)
            time.sleep(0.05)
        return False

    def stop(self) -> None:
        """SIGTERM every group, SIGKILL what is left after a grace period."""
        for proc in self.children.values():
            if proc.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGTERM)
        for proc in self.children.values():
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                with contextlib.suppress(ProcessLookupError):
                    os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=5)
        for handle in self._logs:
            handle.close()
        self._logs.clear()

    def dump(self) -> None:
        """Print every log (a failing test shows what the programs said)."""
        for path in sorted(self.log_dir.glob("*.log")):
            text = path.read_text(errors="replace")[-20000:]
            sys.stderr.write(f"\n===== {path.name} =====\n{text}\n")
