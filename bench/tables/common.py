"""What every table of docs/benchmarks.md shares: the row, the number formats, the files.

A row is what was measured, the figure, its baseline or target, and its provenance (the results
file, the command that wrote it, the commit and the conditions of the draw) in one cell of its
own, so that the figures' cells hold figures only.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[2]

X = "\N{MULTIPLICATION SIGN}"
DASH = "\N{EN DASH}"
ARROW = "\N{RIGHTWARDS ARROW}"

SUITE = ROOT / "bench" / "results.json"
SUITE_BENCHES = ("knowledge", "load", "executor", "perception", "run", "planner", "pyrobosim")
"""What `bench/all.py` runs for the tables (the soak, the random rooms, the grasps and the goals
run longer on their own, each into its own file)."""
SUITE_CMD = "bench/all.py --only " + " ".join(SUITE_BENCHES)

NOTES = {
    "bench/results.json": "2026-12-24, commit 2e67467, the whole machine to itself",
    "bench/load/soak_30min.json": "2026-12-20, beside an earlier random-room draw",
    "bench/generalization/results.json": (
        "2026-12-24, the whole machine to itself; a fresh draw after issue 28's reused readings, "
        "way frames perceived while driving and the look not repeated once it found the apple"
    ),
    "bench/generalization/results_room_seed_261224.json": (
        "2026-12-24, the whole machine to itself; its runs an hour are under the draws before it: "
        "the oracle alone, which runs no perception, took 1.05 s a room against 0.75 s on room "
        "seed 111224, and 16 drives in scene 4 took the same wall time with and without "
        "localising on the way (2.16 s, 2.18 s; that drive, 9bf69ed, is reverted since)"
    ),
    "bench/generalization/results_room_seed_111224.json": (
        "2026-12-24, the whole machine to itself; the draw before the grasp that rolls, the look "
        "that stands elsewhere"
    ),
    "bench/generalization/results_room_seed_51224.json": (
        "2026-12-24, the whole machine to itself; the search by cost before frames on the way"
    ),
    "bench/generalization/results_room_seed_24122.json": (
        "2026-12-24, commit eed9ff5, the whole machine to itself; the development draw of issue "
        "27's search"
    ),
    "bench/generalization/results_events.json": (
        "2026-12-24, the whole machine to itself; a fresh draw after issue 28's reused readings "
        "(room 017 passed 2 of 2 reruns here and 2 of 2 at 2fa5400; room 024 failed 2 of 3 here "
        "and 2 of 2 at 2fa5400: the plate's new spot on table_1 is reached only by a lattice "
        "path that is not always found from where the pick left the base)"
    ),
    "bench/generalization/results_events_room_seed_251224.json": (
        "2026-12-24, the whole machine to itself; the draw with the drive on odometry (the "
        "reverts of 328bcb0, 5470023)"
    ),
    "bench/generalization/results_events_room_seed_241224.json": (
        "2026-12-24, the whole machine to itself; a draw after development, without the drive "
        "that localised on the way (9bf69ed, reverted)"
    ),
    "bench/generalization/results_events_room_seed_231224.json": (
        "2026-12-24, the whole machine to itself; a draw after development that missed the done "
        "target by one run (its room 007 led to commit 89adf43)"
    ),
    "bench/generalization/results_events_room_seed_131224.json": (
        "2026-12-24, the whole machine to itself; a draw after development that missed the done "
        "target (its rooms 000, 008, 025 and 026 led to commits 02087d5 and 94b64aa)"
    ),
    "bench/generalization/results_room_seed_101224.json": (
        "2026-12-24, the whole machine to itself; the first draw with frames on the way (its "
        "rooms 004 and 022 led to the looks that reach and the partly-out drawer)"
    ),
    "bench/generalization/results_events_room_seed_91224.json": (
        "2026-12-24, the whole machine to itself; the first draw after the plate could move"
    ),
    "bench/generalization/results_events_room_seed_121224.json": (
        "2026-12-24, the whole machine to itself; a draw after development that missed the done "
        "target (its room 006 led to the plate found elsewhere only once seen in two frames, and "
        "only by its detections since)"
    ),
    "bench/generalization/results_events_room_seed_71224.json": (
        "2026-12-24, the whole machine to itself; the events draw before the plate could move"
    ),
    "bench/generalization/results_events_dev_room_seed_81224.json": (
        "2026-12-24, the whole machine to itself; the development draw of the plate moved (its "
        "rooms 008 and 039 led to commit 9778d78)"
    ),
    "bench/generalization/results_events_room_seed_61224.json": (
        "2026-12-24, the whole machine to itself; the first draw after development (its room 004 "
        "led to commit 1cba884)"
    ),
    "bench/generalization/results_events_dev_room_seed_24122.json": (
        "2026-12-24, the working tree before commit bfccab5 (the search's restart counted the "
        "last reading 1 ms later), the development draw of issue 27's events"
    ),
    "bench/generalization/results_room_seed_9103.json": "beside a perception evaluation",
    "bench/profile/results.json": "2026-12-24, the whole machine to itself",
    "bench/goals/results.json": (
        "2026-12-24, the whole machine to itself; seed 16 of the apple-and-orange case said done "
        "with the apple off the plate; true in 5 of 5 reruns here and 1 of 1 at 2fa5400"
    ),
    "bench/grasp/results.json": (
        "commit 3aa66d3, beside two stray idle executors: its seconds are inflated (the rates "
        "are not times)"
    ),
    "bench/grasp/scenes.json": (
        "commit 3aa66d3, beside two stray idle executors: its seconds are inflated (the ratios "
        "are not times)"
    ),
}
"""What a results file does not say of its own draw: when, at which commit, beside what."""


@dataclass(frozen=True)
class Row:
    what: str
    figure: str
    target: str
    provenance: str

    def render(self) -> str:
        return f"| {self.what} | {self.figure} | {self.target} | {self.provenance} |"


HEADER = ("| what | figure | baseline / target | provenance |", "|---|---|---|---|")


def load(path: Path) -> dict[str, Any]:
    data: dict[str, Any] = json.loads(path.read_text())
    return data


def rel(path: Path) -> str:
    return str(path.relative_to(ROOT))


def provenance(path: Path, command: str | None = None, commit: str | None = None) -> str:
    """`path` of `command`, its commit, and what NOTES knows of that draw."""
    parts = [f"`{rel(path)}`" + (f" of `{command}`" if command else "")]
    if commit:
        parts.append(f"commit {commit}")
    if rel(path) in NOTES:
        parts.append(NOTES[rel(path)])
    return ", ".join(parts)


def suite(name: str) -> dict[str, Any]:
    """The figures benchmark `name` wrote in the one run of `bench/all.py` the tables are of."""
    entry = load(SUITE)["results"].get(name)
    if entry is None or not entry.get("ok") or "data" not in entry:
        raise SystemExit(f"{rel(SUITE)} has no figures of {name!r}: run {SUITE_CMD}")
    data: dict[str, Any] = entry["data"]
    return data


def suite_provenance() -> str:
    return provenance(SUITE, SUITE_CMD)


def met(ok: bool) -> str:
    return "met" if ok else "**not met**"


def ms(value: float) -> str:
    return f"{value:.2f}" if value < 10 else f"{value:,.0f}"


def times(value: float) -> str:
    """A ratio, to three figures at most."""
    if value >= 100:
        return f"{value:,.0f}{X}"
    return f"{value:.1f}{X}" if value >= 10 else f"{value:.2f}{X}"


def pct(value: float) -> str:
    return f"{100 * value:.{2 if 0.97 < value < 0.99 else 1}f} %"


def joined(values: list[float], fmt: str = ".2f", sep: str = " / ") -> str:
    return sep.join(f"{v:{fmt}}" for v in values)


def seeds_text(seeds: list[int], sep: str = ", ") -> str:
    return sep.join(str(s) for s in seeds)
