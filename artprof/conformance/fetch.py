"""The scripted fetch: one task through the real knowledge base and planner, judged by the world.

Knowledge and planner are used where they already run on the network (an `artprof up
--services knowledge,planner`); otherwise the suite starts them itself as clients of the same
endpoint and stops them afterwards. The executor's semantic map goes into the knowledge base
(a new world in the ABox), `planner/run` runs the task, and where the executor serves ground
truth the object must really lie where the last put-down said.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import tempfile
from collections.abc import Iterator
from pathlib import Path

from artprof.conformance.probe import CheckFailed, Probe, expect
from core import zenoh_helper as zh
from schemas import executor as ex
from schemas import knowledge as kn
from schemas.knowledge import SemanticMap
from schemas.planner import RUN_KEY, RunReply, RunRequest

PLANNING_SERVICES = ("knowledge", "planner")


@contextlib.contextmanager
def planning_services(
    probe: Probe, endpoint: str, zenoh_config: Path | None, ready_timeout_s: float = 90.0
) -> Iterator[list[str]]:
    """Knowledge and planner on the network while inside; yields the names this started."""
    alive = zh.alive_services(probe.session, probe.prefix, timeout_s=2.0)
    missing = [name for name in PLANNING_SERVICES if name not in alive]
    logs = Path(tempfile.mkdtemp(prefix="artprof-conformance-"))
    children: dict[str, subprocess.Popen[bytes]] = {}
    login = ["--config", str(zenoh_config)] if zenoh_config else []
    try:
        for name in missing:
            extra = ["--no-journal"] if name == "knowledge" else []
            command = [
                sys.executable,
                "-m",
                f"services.{name}",
                "--connect",
                endpoint,
                "--prefix",
                probe.prefix,
                *login,
                *extra,
            ]
            with (logs / f"{name}.log").open("wb") as log:
                children[name] = subprocess.Popen(
                    command, stdout=log, stderr=subprocess.STDOUT, start_new_session=True
                )
        if missing:
            try:
                zh.wait_alive(probe.session, probe.prefix, missing, ready_timeout_s)
            except zh.NoReplyError as exc:
                raise CheckFailed(
                    f"the {', '.join(missing)} this started did not get ready "
                    f"({exc}); logs in {logs}"
                ) from exc
        yield missing
    finally:
        for proc in children.values():
            with contextlib.suppress(ProcessLookupError):
                os.killpg(proc.pid, signal.SIGTERM)
        for proc in children.values():
            try:
                proc.wait(timeout=15)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                proc.wait(timeout=5)


def scripted_fetch(
    probe: Probe,
    endpoint: str,
    request: RunRequest,
    zenoh_config: Path | None = None,
    timeout_s: float = 600.0,
) -> str:
    """Run `request` on the executor through knowledge and planner; the pass detail."""
    with planning_services(probe, endpoint, zenoh_config) as started:
        if probe.has(ex.RESET_KEY):
            probe.call(ex.RESET_KEY, ex.ResetRequest(), ex.WorldState, probe.action_timeout_s)
        smap: SemanticMap = probe.call(ex.SEMANTIC_MAP_KEY, ex.SemanticMapRequest(), SemanticMap)
        probe.call(kn.MAP_KEY, smap, kn.MapReply, 30.0)
        truth = probe.has(ex.GROUND_TRUTH_KEY)
        before = _truth(probe) if truth else None
        reply: RunReply = probe.call(RUN_KEY, request, RunReply, timeout_s)
    steps = " -> ".join(f"{a.cls}({a.target or a.object or ''})" for a in reply.actions)
    expect(reply.success, f"{request.task} failed: {reply.reason}; actions: {steps or 'none'}")
    puts = [a for a in reply.actions if a.success and a.cls.startswith("PuttingDown")]
    expect(puts, f"{request.task} succeeded without a successful put-down: {steps}")
    where = puts[-1].target
    judged = "the executor serves no ground truth: judged by the run's reply only"
    if before is not None and where:
        was = {o for o, t in before.objects.items() if where in t.touching}
        now = _truth(probe).objects.items()
        lying = sorted(o for o, t in now if where in t.touching and not t.held and o not in was)
        expect(
            lying,
            f"the run put {puts[-1].object} on {where}; the world's truth has nothing new there",
        )
        judged = f"the world's truth has {', '.join(lying)} newly on {where}"
    own = f" (started {', '.join(started)})" if started else ""
    return f"{reply.task}{own}: {len(reply.actions)} actions, {steps}; {judged}"


def _truth(probe: Probe) -> ex.GroundTruth:
    truth: ex.GroundTruth = probe.call(ex.GROUND_TRUTH_KEY, ex.GroundTruthRequest(), ex.GroundTruth)
    return truth
