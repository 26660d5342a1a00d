"""Run every benchmark and write one results file and a short table.

    .venv/bin/python bench/all.py [--quick] [--out bench/results.json]

Each benchmark prints its own figures and ratios against the baseline it measures in the same
run; this collects what they print. `--quick` is the short smoke version CI runs (it never gates
on an absolute time).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def benches(quick: bool, tmp: Path) -> list[tuple[str, list[str]]]:
    """Each benchmark's name and command line: its script, `--out tmp/NAME.json`, then its
    arguments for a quick or a full run (planner reads the run benchmark's results)."""
    run_json = str(tmp / "run.json")
    table: list[tuple[str, str, list[str], list[str]]] = [
        ("knowledge", "bench/knowledge/run.py", ["--quick"], []),
        ("load", "bench/load/run.py", ["load", "--queries", "300"], ["load", "--queries", "10000"]),
        ("soak", "bench/load/run.py", ["soak", "--minutes", "0.25"], ["soak", "--minutes", "10"]),
        ("executor", "bench/executor/run.py", ["--quick"], []),
        ("perception", "bench/perception/run.py", ["--frames", "10", "--stream-seconds", "3"], []),
        ("run", "bench/run/run.py", ["--scenes", "4", "--no-baseline"], ["--repeats", "2"]),
        ("generalization", "bench/generalization/run.py", ["--rooms", "1"], ["--rooms", "20"]),
        ("pyrobosim", "bench/pyrobosim/run.py", ["--quick"], []),
        ("containers", "bench/perception/containers.py", ["--per-cell", "1"], ["--per-cell", "25"]),
        ("range", "bench/perception/range.py", ["--rooms", "1"], ["--rooms", "20"]),
        ("planner", "bench/planner/run.py", ["--scenes", "4"], []),
    ]
    commands = []
    for name, script, quick_args, full_args in table:
        out = run_json if name == "run" else str(tmp / f"{name}.json")
        executed = ["--executed", run_json] if name == "planner" else []
        commands.append(
            (name, [script, "--out", out, *executed, *(quick_args if quick else full_args)])
        )
    return commands


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--quick", action="store_true")
    parser.add_argument("--out", type=Path, default=ROOT / "bench" / "results.json")
    parser.add_argument("--only", nargs="*", default=None, help="run only these benchmarks")
    ns = parser.parse_args(argv)
    results: dict[str, dict[str, object]] = {}
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        for name, args in benches(ns.quick, tmp):
            if ns.only and name not in ns.only:
                continue
            t0 = time.monotonic()
            proc = subprocess.run(
                [sys.executable, *args], cwd=ROOT, capture_output=True, text=True, check=False
            )
            lines = [line for line in proc.stdout.splitlines() if line.strip()]
            entry: dict[str, object] = {
                "ok": proc.returncode == 0,
                "wall_s": round(time.monotonic() - t0, 1),
                "lines": lines,
            }
            data = tmp / f"{name}.json"
            if data.exists():
                entry["data"] = json.loads(data.read_text())
            if proc.returncode != 0:
                entry["stderr"] = proc.stderr[-4000:]
            results[name] = entry
            status = "ok" if proc.returncode == 0 else f"FAILED ({proc.returncode})"
            print(f"== {name}: {status} in {entry['wall_s']} s")
            for line in lines[-12:]:
                print(f"   {line}")
    ns.out.parent.mkdir(parents=True, exist_ok=True)
    ns.out.write_text(json.dumps({"quick": ns.quick, "results": results}, indent=2))
    print(f"results: {ns.out}")
    return 0 if all(r["ok"] for r in results.values()) else 1


if __name__ == "__main__":
    sys.exit(main())
