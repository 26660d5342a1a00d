"""The benchmark suite's short version runs and reports every figure (never gated on times)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

pytestmark = pytest.mark.slow


def test_bench_all_quick_reports_every_benchmark(tmp_path: Path) -> None:
    out = tmp_path / "results.json"
    proc = subprocess.run(
        [sys.executable, "bench/all.py", "--quick", "--out", str(out)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=1200,
        check=False,
    )
    results = json.loads(out.read_text())["results"]
    failed = {k: v.get("stderr", "") for k, v in results.items() if not v["ok"]}
    assert not failed, failed
    assert set(results) == {
        "knowledge",
        "load",
        "soak",
        "executor",
        "perception",
        "run",
        "pyrobosim",
        "generalization",
        "containers",
        "range",
        "planner",
    }
    knowledge = results["knowledge"]["data"]
    assert knowledge["ingest"]["lost"] == 0
    assert knowledge["hermit_update"] is not None
    for baseline in ("rdflib_paths", "rdflib_owlrl"):  # the store a Python user would pick
        assert knowledge[baseline] is not None, baseline
        assert knowledge[baseline]["update_requery"]["n"] >= 3
    assert results["load"]["data"]["errors"] == 0
    assert results["soak"]["data"]["lost"] == 0
    assert "recording" in "\n".join(results["run"]["lines"])
    rooms = results["generalization"]["data"]
    assert len(rooms["runs"]) == 1  # a generated room, by the oracle and by the system
    assert all(r["success"] or r["reason"] for r in rooms["runs"])  # a failure says why
    cells = results["containers"]["data"]["cells"]  # recall in opened containers per wall
    assert len(cells) == 8 and all(c["of"] == 1 for c in cells.values())
    bins = results["range"]["data"]["bins"]  # recall on table tops by camera distance
    assert results["range"]["data"]["rooms"] == 1 and bins
    assert all(0 <= b["found"] <= b["in_frame"] for b in bins.values())
    pyrobosim = results["pyrobosim"]["data"]
    assert all(t["success"] == t["feasible"] for t in pyrobosim["tasks"]), pyrobosim["tasks"]
    assert all(t["ratio"] >= 1.0 for t in pyrobosim["tasks"] if t["success"])
    assert proc.returncode == 0, proc.stdout[-3000:]
