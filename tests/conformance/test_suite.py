"""The suite reports an executor that breaks the contract: each breach is a failed check, and
the command line exits 1 with the report as JSON."""

from __future__ import annotations

import json
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

from artprof.conformance.suite import SuiteOptions, failed, lines, run_suite, summary
from core import zenoh_helper as zh
from tests.helpers.broken_executor import broken_executor

pytestmark = pytest.mark.integration

BREACHES = {
    "state_stream",  # it publishes no state
    "keys_served",  # silence for a payload that is not JSON
    "bad_requests",
    "actions",  # a put-down with nothing held succeeded
    "busy",  # a second action ran beside the first
}


@pytest.fixture(scope="module")
def broken() -> Iterator[str]:
    port = zh.free_port()
    with zh.embedded_router(port) as router, broken_executor(router, "artprof"):
        yield f"tcp/127.0.0.1:{port}"


def test_a_broken_executor_fails_the_checks_it_breaks(broken: str) -> None:
    report = run_suite(SuiteOptions(connect=broken, fetch=False))
    status = {check.name: check.status for check in report}
    assert {check.name for check in failed(report)} == BREACHES, lines(report)
    assert status["readiness"] == status["semantic_map"] == status["perception"] == "pass"
    assert status["reset"] == status["inject_fault"] == status["ground_truth"] == "skip"
    assert status["opening"] == "skip"  # nothing in its map is closed
    details = {check.name: check.detail for check in report}
    assert "not_holding" in details["actions"]
    assert "put_down while navigate_to ran" in details["busy"]
    assert summary(report)["ok"] is False
    assert lines(report)[-1].endswith(
        "failed: state_stream, keys_served, bad_requests, actions, busy"
    )


def test_the_command_exits_1_with_the_report_as_json(broken: str) -> None:
    cli = Path(sys.executable).parent / "artprof"
    done = subprocess.run(
        [str(cli), "conformance", "--connect", broken, "--no-fetch", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
        check=False,
    )
    assert done.returncode == 1, done.stderr
    report = json.loads(done.stdout)
    assert report["ok"] is False and report["fail"] == len(BREACHES)
    assert {c["name"] for c in report["checks"] if c["status"] == "fail"} == BREACHES


def test_nothing_to_talk_to_exits_2() -> None:
    cli = Path(sys.executable).parent / "artprof"
    port = zh.free_port()
    done = subprocess.run(
        [str(cli), "conformance", "--connect", f"tcp/127.0.0.1:{port}"],
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert done.returncode == 2
    assert "no artprof system" in done.stderr
