"""Goals judged on the simulator's truth (bench/goals), in a still world and in one that
changes, each with its earlier draws."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from bench.tables.common import ROOT, Row, X, load, met, pct, provenance, seeds_text

GOALS = ROOT / "bench" / "goals"
TARGETS = f"issue 26 targets (≥ 95 % true, ≤ 1.5{X} the oracle's actions, no empty battery)"
ORACLE = (
    "oracle: the fewest actions by breadth-first search, each tried 1/p times where actions "
    "fail by chance (`bench/goals/oracle.py`)"
)


def _not_true(r: dict[str, Any]) -> str:
    """The feasible runs that did not end with their goal true in the world, and why."""
    missed = [
        f"{row['case']}, seed {row['seed']}: {row['reason'] or ', '.join(row['not_true'])}"
        for row in r["rows"]
        if row["feasible"] and not row["true_in_world"]
    ]
    return f" (not: {'; '.join(missed)})" if missed else ""


def _verdicts(o: dict[str, Any]) -> str:
    t = o["targets"]
    return (
        f"{met(t['true_rate >= 0.95'])}, {met(t['mean_ratio <= 1.5'])}, "
        f"{met(t['no empty battery'])}"
    )


def _command(r: dict[str, Any], name: str) -> str:
    events = "--events " if r.get("events") else ""
    seeds = seeds_text(r["seeds"], " ")
    return f"bench/goals/run.py {events}--seeds {seeds} --out bench/goals/{name}"


def _earlier(path: Path, what: str) -> Row:
    d = load(path)
    e = d["overall"]
    dev = " (development)" if "dev" in path.name else ""
    return Row(
        f"{what}, earlier draw{dev}: seeds {seeds_text(d['seeds'])}",
        f"{e['true_in_world']}/{e['feasible']} true, {e['mean_ratio']:.2f}{X}, "
        f"{e['battery_empty']} empty battery, said done but not true: "
        f"{e['said_done_but_not_true']}",
        f"{TARGETS}: {_verdicts(e)}",
        provenance(path, commit=d["commit"]),
    )


def goals_rows() -> list[Row]:
    path = GOALS / "results.json"
    r = load(path)
    o = r["overall"]
    infeasible = f" (infeasible: {'; '.join(o['infeasible'])})" if o["infeasible"] else ""
    what = "goals judged on the simulator's truth"
    row = Row(
        f"{what} ({o['runs']} runs: {len(r['cases'])} cases {X} seeds "
        f"{seeds_text(r['seeds'])}, drawn after development; the cases: `docs/goals.md`)",
        f"{o['feasible']} of {o['runs']} runs feasible (the oracle's plan or the system's run "
        f"made the goal hold in that world){infeasible}; {o['true_in_world']} of "
        f"{o['feasible']} feasible runs end with every condition true in the world "
        f"({pct(o['true_rate'])}){_not_true(r)}; said done but not true: "
        f"{o['said_done_but_not_true']}; executed actions {o['mean_ratio']:.2f}{X} the "
        f"oracle's expected on average over those, at most {o['max_ratio']:.2f}{X}; runs "
        f"ending with an empty battery: {o['battery_empty']}",
        f"{TARGETS}: {_verdicts(o)}; {ORACLE}",
        provenance(path, _command(r, path.name), r["commit"]),
    )
    earlier = sorted(GOALS.glob("results_seeds_*.json")) + sorted(GOALS.glob("results_dev_*.json"))
    return [row, *(_earlier(p, what) for p in earlier)]


def goals_events_rows() -> list[Row]:
    path = GOALS / "results_events.json"
    r = load(path)
    o = r["overall"]
    what = "goals in a world that changes"
    row = Row(
        f"{what} ({o['runs']} runs: {len(r['cases'])} cases {X} seeds {seeds_text(r['seeds'])}, "
        f"someone moving, taking or shutting things meanwhile; the cases: "
        f"`bench/goals/cases.py`, `docs/events.md`)",
        f"{o['true_in_world']} of {o['feasible']} feasible runs end with every condition true in "
        f"the world ({pct(o['true_rate'])}){_not_true(r)}; said done but not true: "
        f"{o['said_done_but_not_true']}; executed actions {o['mean_ratio']:.2f}{X} the oracle's "
        f"on average, at most {o['max_ratio']:.2f}{X} (the oracle plans in the world without "
        f"the events: a lower bound)",
        f"issue 27 part 6 (no numeric target): the same goals as bench/goals with events in "
        f"both worlds; {TARGETS} for comparison: {_verdicts(o)}",
        provenance(path, _command(r, path.name), r["commit"]),
    )
    earlier = sorted(GOALS.glob("results_events_seeds_*.json")) + sorted(
        GOALS.glob("results_events_dev_*.json")
    )
    return [row, *(_earlier(p, what) for p in earlier)]
