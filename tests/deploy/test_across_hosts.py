"""The deployment of `deploy/zenoh/` across hosts: each program on a network stack of its own.

Six Linux network namespaces stand in for six machines: the router's, one per service
(knowledge, perception, executor, planner) and the operator's. Each has its own loopback and
one address from 198.18.0.0/15 (RFC 2544's benchmarking range), and a virtual link to a bridge
in the router's namespace; these are the only addresses used (`tests/helpers/netns.py`). Nothing
reaches the router but over those links: the test's own process, in the root namespace, has no
route to it, so everything it asks goes through the operator's host.

The router is the embedded Python router loading the committed `deploy/zenoh/router.json5`
with the listen endpoint `tls/198.18.0.1:7447`, the TLS files `make-tls-certs.sh` made and the
path of `users.txt` made absolute; its logins and access control are the file's, unchanged. Each
service runs as `python -m services.NAME --config CFG --connect tls/198.18.0.1:7447`, CFG being
the committed login of its user with that endpoint and the CA added (docs/deploy.md, "Encrypt
the links with TLS"); the operator does the same with `operator.json5`.

Needs root and `ip netns`; skipped otherwise, with the reason. Each program's output is in
`logs/` of the test's tmp directory (printed when a test fails); `RUST_LOG=zenoh_transport=debug`
adds the router's view of every link it opens and closes to `logs/router.log`.
"""

from __future__ import annotations

import json
import queue
import shutil
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import IO, Any

import msgspec
import pytest
import zenoh

from schemas.executor import NAVIGATE_TO_KEY, SNAPSHOT_KEY
from schemas.planner import RunReply
from tests.helpers import netns
from tests.helpers.deploy import REPO, USERS, ZENOH_CONFIGS, client_config_path
from tests.helpers.netns_router import READY
from tests.helpers.sequences import EXPECTED, executed_steps

pytestmark = [pytest.mark.integration, pytest.mark.slow]

SERVICES = ["knowledge", "perception", "executor", "planner"]
ROLES = ["router", *SERVICES, "operator"]
ENDPOINT = f"tls/{netns.ROUTER_ADDRESS}:7447"
SERVICE_ARGS = {
    "knowledge": [],  # --journal-path is added per run, in the test's tmp directory
    "perception": [],
    "executor": ["--scene", "1"],
    "planner": ["--action-timeout-s", "60", "--query-timeout-s", "20"],
}
FACT_CLASSES = ["Object"]
"""Every object the knowledge base knows (furniture, containers, the plate, what it saw)."""
CUT_S = 4.0
"""How long the cut link stays down: a few seconds, under Zenoh's lease (10 s by default)."""
RUN_TIMEOUT_S = 150.0
"""Longest a `planner/run` may take here (one takes 7-25 s on two cores)."""


@dataclass
class Deployment:
    """The hosts, the programs running on them, and the files they were given."""

    net: netns.Network
    procs: netns.Processes
    configs: dict[str, Path]
    journal: Path
    said: list[str] = field(default_factory=list)
    """What the operator's commands printed, for the failure report."""

    def operator_command(
        self, *args: str, config: Path | None = None, endpoint: str = ENDPOINT
    ) -> list[str]:
        return self.net.hosts["operator"].exec(
            *(sys.executable, "-m", "tests.helpers.netns_operator"),
            *("--config", str(config or self.configs["operator"]), "--connect", endpoint),
            *args,
        )

    def operator(
        self,
        *args: str,
        timeout_s: float = 60.0,
        config: Path | None = None,
        endpoint: str = ENDPOINT,
    ) -> dict[str, Any]:
        """Run one operator command on its host; what it printed, one dict (errors too)."""
        proc = subprocess.run(
            self.operator_command(*args, config=config, endpoint=endpoint),
            cwd=REPO,
            capture_output=True,
            text=True,
            timeout=timeout_s,
            check=False,
        )
        self.said.append(f"$ operator {' '.join(args)}\n{proc.stdout}{proc.stderr}")
        out: dict[str, Any] = {}
        for line in proc.stdout.splitlines():
            if line.startswith("{"):
                out |= json.loads(line)
        return out

    def report(self) -> None:
        self.procs.dump()
        sys.stderr.write("\n===== operator =====\n" + "\n".join(self.said) + "\n")


def write_configs(tmp: Path, certs: Path) -> dict[str, Path]:
    """The committed configs with only the endpoints, the TLS files and the users path changed,
    as zenoh itself reads and writes them (JSON, which JSON5 includes)."""
    configs: dict[str, Path] = {}
    router = zenoh.Config.from_file(str(ZENOH_CONFIGS / "router.json5"))
    router.insert_json5("listen/endpoints", json.dumps([ENDPOINT]))
    users = str(ZENOH_CONFIGS / "users.txt")
    router.insert_json5("transport/auth/usrpwd/dictionary_file", json.dumps(users))
    tls = {
        "listen_certificate": str(certs / "router.pem"),
        "listen_private_key": str(certs / "router-key.pem"),
    }
    router.insert_json5("transport/link/tls", json.dumps(tls))
    configs["router"] = tmp / "router.json5"
    configs["router"].write_text(str(router))
    for user in USERS:
        client = zenoh.Config.from_file(str(client_config_path(user)))
        client.insert_json5("connect/endpoints", json.dumps([ENDPOINT]))
        ca = json.dumps(str(certs / "ca.pem"))
        client.insert_json5("transport/link/tls/root_ca_certificate", ca)
        configs[user] = tmp / f"{user}.json5"
        configs[user].write_text(str(client))
    # What the deployment enforces is the committed file's, unchanged.
    committed = zenoh.Config.from_file(str(ZENOH_CONFIGS / "router.json5"))
    written = zenoh.Config.from_file(str(configs["router"]))
    for key in ("access_control", "transport/auth/usrpwd/user", "mode"):
        assert written.get_json(key) == committed.get_json(key), key
    return configs


@pytest.fixture(scope="module")
def deployment(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Deployment]:
    reason = netns.unavailable()
    if reason is not None:
        pytest.skip(reason)
    if shutil.which("openssl") is None:
        pytest.skip("openssl is not installed (make-tls-certs.sh needs it)")
    tmp = tmp_path_factory.mktemp("hosts")
    certs = tmp / "tls"
    subprocess.run(
        ["bash", str(ZENOH_CONFIGS / "make-tls-certs.sh"), str(certs), netns.ROUTER_ADDRESS],
        check=True,
        capture_output=True,
        timeout=120,
    )
    configs = write_configs(tmp, certs)
    journal = tmp / "abox.jsonl"
    with netns.network(ROLES) as net:
        procs = netns.Processes(tmp / "logs")
        deployment = Deployment(net, procs, configs, journal)
        try:
            hosts = net.hosts
            procs.start(
                "router",
                hosts["router"],
                *(sys.executable, "-m", "tests.helpers.netns_router", str(configs["router"])),
                cwd=REPO,
            )
            assert procs.wait_for_line("router", READY, 30), "the router did not listen"
            for name in SERVICES:
                extra = SERVICE_ARGS[name]
                if name == "knowledge":
                    extra = [*extra, "--journal-path", str(journal)]
                procs.start(
                    name,
                    hosts[name],
                    *(sys.executable, "-m", f"services.{name}"),
                    *("--config", str(configs[name]), "--connect", ENDPOINT),
                    *extra,
                    cwd=REPO,
                )
            ready = deployment.operator("alive", *SERVICES, "--timeout", "150", timeout_s=170)
            assert ready.get("alive") == sorted(SERVICES), (ready, procs.exited())
            yield deployment
        except BaseException:
            deployment.report()
            raise
        finally:
            procs.stop()


@contextmanager
def reported(deployment: Deployment) -> Iterator[None]:
    """Print every program's log and what the operator was told when the body fails."""
    try:
        yield
    except BaseException:
        deployment.report()
        raise


def test_scene_1_runs_end_to_end_across_hosts(deployment: Deployment) -> None:
    """Every channel the system uses crosses the TLS links and the access control: the map
    (operator -> executor -> operator -> knowledge), the knowledge base's detects (perception,
    which sees the executor's frames), the planner's queries and the executor's actions."""
    with reported(deployment):
        loaded = deployment.operator("load-map")
        assert loaded.get("scene") == "scene1", loaded
        assert {"plate_1", "table_1"} <= set(loaded["entities"]), loaded
        out = deployment.operator("run", "--timeout", str(RUN_TIMEOUT_S), timeout_s=200)
        assert "reply" in out, out
        run = msgspec.convert(out["reply"], RunReply)
        assert run.success, run.reason
        assert executed_steps(run) == EXPECTED[1]


def test_only_tls_with_the_projects_ca_and_the_rules_reach_the_router(
    deployment: Deployment,
) -> None:
    """Across the links, as on loopback: the router speaks TLS only, a client must trust the
    project's CA, and the operator's login gets no reply from an action (the planner's)."""
    with reported(deployment):
        snapshot = deployment.operator("raw", SNAPSHOT_KEY)
        assert snapshot.get("ok") is True and '"scene1"' in snapshot["payload"], snapshot
        action = NAVIGATE_TO_KEY
        target = '{"target":"plate_1"}'
        refused = deployment.operator("raw", action, "--payload", target, "--timeout", "2")
        assert "no reply" in refused.get("error", ""), refused
        plain = f"tcp/{netns.ROUTER_ADDRESS}:7447"
        tcp = deployment.operator("alive", "executor", endpoint=plain)
        assert tcp.get("error", "").startswith("NotConnectedError"), tcp
        untrusting = client_config_path("operator")  # the committed login, without the CA
        no_ca = deployment.operator("alive", "executor", config=untrusting)
        assert no_ca.get("error", "").startswith("NotConnectedError"), no_ca


class Lines:
    """A program's stdout, line by line, as it comes (a thread reads it)."""

    def __init__(self, stream: IO[str]) -> None:
        self.lines: queue.Queue[str | None] = queue.Queue()
        self.seen: list[str] = []
        self._thread = threading.Thread(target=self._read, args=(stream,), daemon=True)
        self._thread.start()

    def _read(self, stream: IO[str]) -> None:
        for line in stream:
            self.lines.put(line)
        self.lines.put(None)

    def until(self, keys: set[str], timeout_s: float) -> dict[str, Any] | None:
        """The first JSON line with one of `keys`, or None (end of output or `timeout_s`)."""
        deadline = time.monotonic() + timeout_s
        while (left := deadline - time.monotonic()) > 0:
            try:
                line = self.lines.get(timeout=left)
            except queue.Empty:
                return None
            if line is None:
                return None
            self.seen.append(line)
            if line.startswith("{"):
                message: dict[str, Any] = json.loads(line)
                if keys & set(message):
                    return message
        return None


def reaches_router(deployment: Deployment, role: str) -> bool:
    """Whether a TCP connection from `role`'s host reaches the router's port (1 s at most)."""
    probe = (
        "import socket,sys\n"
        "try: socket.create_connection((sys.argv[1], 7447), timeout=1).close()\n"
        "except OSError: sys.exit(1)\n"
    )
    command = deployment.net.hosts[role].exec(sys.executable, "-c", probe, netns.ROUTER_ADDRESS)
    return subprocess.run(command, capture_output=True, timeout=10, check=False).returncode == 0


@pytest.mark.parametrize("role", ["executor", "knowledge"])
def test_a_link_cut_during_a_run_loses_no_fact(deployment: Deployment, role: str) -> None:
    """The host of `role` is unplugged for `CUT_S` seconds while the robot carries out the
    first action of a run (the grasp), then plugged back in.

    What is measured, and why it is what it is:
    - the cut is real: during it that host reaches nothing (a TCP connection to the router
      fails), and it is in the middle of the run: the grasp had started just before, and the
      run had not ended when the link came back;
    - the run does not hang: it ends within `RUN_TIMEOUT_S`, either completed (pick up, go to
      the plate, put down) or failed with a reason that says why (a non-empty `reason`);
    - the system is whole again: all four services are alive and answer afterwards (a session
      the cut closed has been opened again);
    - no object is forgotten: every object the knowledge base held when the link went down (the
      map's and the apple it perceived) is still there after, and its journal only grew (the
      lines it had are the first lines it has), so a restart would replay all of them;
    - what the robot holds: the knowledge base's belief agrees with the gripper's own sensing.
      The grasp ends during the cut, so its reply, its outcome and the robot's states cross the
      network after it. This is what the first runs of this test lost: the executor's session
      was closed after 5 s of a blocked send (Zenoh's default; the deployment's configs now wait
      as long as the lease, 10 s) and the grasp's reply was lost with it; and states sent before
      the grasp ended reached the knowledge base after its outcome and released the apple (they
      are older than the outcome now, by the executor's clock, and lose).
    """
    with reported(deployment):
        reset = deployment.operator("reset")
        assert reset.get("reset") == {"holding": False}, reset
        loaded = deployment.operator("load-map")
        assert loaded.get("scene") == "scene1", loaded

        running = subprocess.Popen(
            deployment.operator_command(
                "run", "--timeout", str(RUN_TIMEOUT_S), "--facts", *FACT_CLASSES
            ),
            cwd=REPO,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
        )
        assert running.stdout is not None
        out = Lines(running.stdout)
        try:
            before = out.until({"facts", "reply", "error"}, RUN_TIMEOUT_S)
            assert before is not None and "facts" in before, f"no action started: {before}"
            assert out.until({"mark"}, 5) is not None
            journal_before = deployment.journal.read_text().splitlines()
            deployment.net.cut(role)
            try:
                cut_at = time.monotonic()
                assert not reaches_router(deployment, role), "the cut cut nothing"
                time.sleep(max(0.0, CUT_S - (time.monotonic() - cut_at)))
            finally:
                deployment.net.mend(role)
            assert running.poll() is None, "the run ended during the cut: nothing was cut"
            ended = out.until({"reply", "error"}, RUN_TIMEOUT_S + 10)
            running.wait(timeout=30)
        finally:
            if running.poll() is None:
                running.kill()
                running.wait(timeout=10)
            deployment.said.append("$ operator run (cut)\n" + "".join(out.seen))

        assert ended is not None and "reply" in ended, ended
        run = msgspec.convert(ended["reply"], RunReply)
        if run.success:
            assert executed_steps(run)[-3:] == EXPECTED[1], run
        else:
            assert run.reason.strip(), "the run failed without saying why"

        alive = deployment.operator("alive", *SERVICES, "--timeout", "30", timeout_s=60)
        assert alive.get("alive") == sorted(SERVICES), alive
        after = deployment.operator("facts", *FACT_CLASSES)
        assert "facts" in after, after
        lost = set(before["facts"]) - set(after["facts"])
        assert not lost, f"facts lost across the cut: {sorted(lost)}"
        assert any(cls == "Apple" for cls in before["facts"].values()), before
        journal_after = deployment.journal.read_text().splitlines()
        assert journal_after[: len(journal_before)] == journal_before, "the journal was rewritten"

        beliefs = deployment.operator("held")
        assert "held" in beliefs, beliefs
        assert bool(beliefs["held"]) == beliefs["gripper_holding"], (
            f"the knowledge base and the gripper disagree: {beliefs}"
        )
