"""The suite reports an executor that breaks the contract: each breach is a failed check."""

from __future__ import annotations

import pytest

from artprof import zenoh_helper as zh
from artprof.conformance.suite import SuiteOptions, failed, lines, run_suite, summary
from tests.helpers.broken_executor import broken_executor

pytestmark = pytest.mark.integration


def test_a_broken_executor_fails_the_checks_it_breaks() -> None:
    port = zh.free_port()
    with zh.embedded_router(port) as router, broken_executor(router, "artprof"):
        report = run_suite(SuiteOptions(connect=f"tcp/127.0.0.1:{port}", fetch=False))
    status = {check.name: check.status for check in report}
    assert {check.name for check in failed(report)} == {
        "state_stream",  # it publishes no state
        "keys_served",  # silence for a payload that is not JSON
        "bad_requests",
        "actions",  # a put-down with nothing held succeeded
        "busy",  # a second action ran beside the first
    }, lines(report)
    assert status["readiness"] == status["semantic_map"] == status["perception"] == "pass"
    assert status["reset"] == status["inject_fault"] == status["ground_truth"] == "skip"
    details = {check.name: check.detail for check in report}
    assert "not_holding" in details["actions"]
    assert "put_down while navigate_to ran" in details["busy"]
    assert summary(report)["ok"] is False
    assert lines(report)[-1].endswith(
        "failed: state_stream, keys_served, bad_requests, actions, busy"
    )
