"""The whole suite in order, and its report (lines for a person, JSON for a machine)."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from artprof.conformance import acting, checks
from artprof.conformance.fetch import scripted_fetch
from artprof.conformance.probe import Check, Probe, run_check
from core import zenoh_helper as zh
from schemas.planner import RunRequest

ORDER: list[Callable[[Probe], str]] = [
    checks.readiness,
    checks.snapshot,
    checks.semantic_map,
    checks.state_stream,
    checks.keys_served,
    checks.bad_requests,
    checks.reset,
    acting.actions,
    acting.busy,
    acting.opening,
    acting.charging,
    acting.inject_fault,
    checks.ground_truth,
    checks.perception,
]
"""The checks in the order they run, each reported under its function's name; the fetch comes
last."""
OPTIONAL = {checks.reset, acting.inject_fault, checks.ground_truth, acting.charging}
"""Checks of what the contract makes optional (a simulator's keys)."""


@dataclass
class SuiteOptions:
    """What `artprof conformance` was asked."""

    connect: str
    """The endpoint of the router the executor is a client of."""
    prefix: str = "artprof"
    zenoh_config: Path | None = None
    """Zenoh client config (logins, TLS) for the suite and the services it starts."""
    fetch: bool = True
    """Run the scripted fetch through knowledge and planner."""
    run: RunRequest | None = None
    """The fetch's task (default: the ontology's TakeAnAppleToPlate)."""
    action_timeout_s: float = 120.0


def run_suite(options: SuiteOptions) -> list[Check]:
    """Every check against the executor at `options.connect`, in order."""
    session = zh.open_session(
        zh.ZenohOptions(
            mode="client",
            connect=[options.connect],
            prefix=options.prefix,
            config_path=str(options.zenoh_config) if options.zenoh_config else None,
        )
    )
    try:
        probe = Probe(session, options.prefix, action_timeout_s=options.action_timeout_s)
        report = [run_check(check.__name__, check, probe, check not in OPTIONAL) for check in ORDER]
        if options.fetch:
            request = options.run or RunRequest()

            def fetch(p: Probe) -> str:
                return scripted_fetch(p, options.connect, request, options.zenoh_config)

            report.append(run_check("fetch", fetch, probe))
        return report
    finally:
        session.close()


def failed(report: list[Check]) -> list[Check]:
    return [check for check in report if check.status == "fail"]


def summary(report: list[Check]) -> dict[str, Any]:
    """The report as `--json` prints it."""
    counts = {s: sum(1 for check in report if check.status == s) for s in ("pass", "fail", "skip")}
    return {"ok": not failed(report), **counts, "checks": [asdict(check) for check in report]}


def lines(report: list[Check]) -> list[str]:
    """One line a check, then the verdict."""
    marks = {"pass": "ok  ", "fail": "FAIL", "skip": "skip"}
    out = [f"{marks[check.status]} {check.name:<13} {check.detail}" for check in report]
    bad = failed(report)
    out.append(
        f"conformance: {len(report) - len(bad)} of {len(report)} checks without a failure"
        + (f"; failed: {', '.join(check.name for check in bad)}" if bad else "")
    )
    return out
