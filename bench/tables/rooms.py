"""Issue 27's rows of the random-room table: the search by cost (part 5) and the rooms where
someone acts meanwhile (part 4), from `bench/generalization`'s results files."""

from __future__ import annotations

from typing import Any

from bench.tables.common import ROOT, Row, X, load, met, pct, provenance, seeds_text

GENERALIZATION = ROOT / "bench" / "generalization"
SEARCH_TARGETS = {"mean": 1.3, "each_class": 2.0}
"""Issue 27 part 5: executed actions over the oracle's, on average and in every room class."""
EVENTS_TARGETS = {"done": 0.95, "nowhere_within": 20}
"""Issue 27 part 4: share of runs whose target still exists done from pixels; the actions
within which a run whose target was taken away ends with the "nowhere" failure."""


def _by_class(s: dict[str, Any]) -> str:
    return ", ".join(f"apple {k} {v:.2f}{X}" for k, v in s["ratio_by_class"].items())


def search_rows() -> list[Row]:
    """The search's figures of the newest random-room draw and of each earlier draw that has
    them (a draw per change to the search: the earlier ones say what it did then)."""
    earlier_draws = sorted(GENERALIZATION.glob("results_room_seed_*.json"))
    paths = [GENERALIZATION / "results.json", *earlier_draws]
    out = []
    for path in paths:
        r = load(path)
        s = r["summary"]
        if "ratio_by_class" not in s:
            continue
        worst = max(s["ratio_by_class"].values())
        earlier = "" if path.name == "results.json" else ", earlier draw"
        out.append(
            Row(
                f"search by cost: executed actions over the oracle's in the random rooms above, "
                f"by where the apple is (room seed {r['room_seed']}{earlier})",
                f"{s['mean_ratio']:.2f}{X} on average; {_by_class(s)}",
                f"issue 27 part 5 (≤ {SEARCH_TARGETS['mean']}{X} on average, ≤ "
                f"{SEARCH_TARGETS['each_class']:.0f}{X} in every class): average "
                f"{met(s['mean_ratio'] <= SEARCH_TARGETS['mean'])}, every class "
                f"{met(worst <= SEARCH_TARGETS['each_class'])}",
                provenance(path, commit=r.get("commit")),
            )
        )
    return out


def rooms_events_rows() -> list[Row]:
    out = []
    for path in sorted(GENERALIZATION.glob("results_events*.json")):
        r = load(path)
        s, e = r["summary"], r["summary"]["events"]
        seeds = r["seeds"]
        dev = " (development)" if "dev" in path.name else ""
        kinds = {k for run in r["runs"] for k in run.get("event_kinds", [])}
        plate = ", the plate moved" if "plate moved" in kinds else ""
        command = (
            f"bench/generalization/run.py --events --rooms {s['runs'] // len(seeds)} --room-seed "
            f"{r['room_seed']} --seeds {seeds_text(seeds, ' ')} --out {path.relative_to(ROOT)}"
        )
        done_ok = e["fetch_done_rate"] is not None and e["fetch_done_rate"] >= 0.95
        gone_ok = e["removed_answered"] == e["removed_runs"]
        out.append(
            Row(
                f"random rooms with one or two events each (`artprof scenes generate --events`: "
                f"the apple moved or taken away, a container shut after the robot opened "
                f"it{plate}), "
                f"room seed {r['room_seed']}{dev}",
                f"target still there: {e['fetch_done']} of {e['fetch_runs']} feasible runs done "
                f"from pixels and true in the world ({pct(e['fetch_done_rate'] or 0.0)}), "
                f"{s['mean_ratio']:.2f}{X} the oracle's actions in the room without events (a "
                f"lower bound); target taken away: {e['removed_answered']} of "
                f'{e["removed_runs"]} ended with the "nowhere" failure within '
                f"{EVENTS_TARGETS['nowhere_within']} actions (most {e['removed_actions_max']}); "
                f"said done but not true: {e['said_done_not_true']}",
                f"issue 27 part 4 (≥ 95 % done, every removal answered, none said done falsely): "
                f"done {met(done_ok)}, removals {met(gone_ok)}, "
                f"false done {met(e['said_done_not_true'] == 0)}",
                provenance(path, command, r.get("commit")),
            )
        )
    return out
