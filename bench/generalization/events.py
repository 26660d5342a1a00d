"""Random rooms where someone acts meanwhile (`run.py --events`, issue 27 part 4).

Each room holds one or two events (`services/executor/generate_events.py`). The oracle runs in
the same room without them (its action count is a lower bound: it never pays for what someone
undid); the system runs with them, from pixels, and is judged on the simulator's truth at its end
(`executor/eval/ground_truth`, read before the services stop):

- a room whose target still exists is **done** when the system said done and the apple lies on
  the plate, out of the hand;
- a room whose target was taken away is **answered** when the run failed with the "nowhere"
  failure (the knowledge base's "is nowhere the robot looked", which says where it was last
  seen and every place looked at since) within `NOWHERE_WITHIN` executed actions;
- a run **said done but not true** said done while the truth says otherwise.
"""

from __future__ import annotations

import tomllib
from pathlib import Path
from typing import Any

import zenoh

from artprof.system.runner import RunOptions, run_task
from bench.common import ground_truth
from schemas import executor as ex

NOWHERE = "is nowhere the robot looked"
NOWHERE_WITHIN = 20


def without_events(path: Path, out_dir: Path) -> Path:
    """A copy of the room file with its `[[events]]` left out (for the oracle)."""
    kept: list[str] = []
    skipping = False
    for line in path.read_text().splitlines():
        if line.startswith("[["):
            skipping = line.strip() == "[[events]]"
        elif line.startswith("["):
            skipping = False
        if not skipping:
            kept.append(line)
    out = out_dir / f"{path.stem}.no_events.toml"
    out.write_text("\n".join(kept) + "\n")
    assert "events" not in tomllib.loads(out.read_text())
    return out


def system_run(path: Path, seed: int) -> dict[str, Any]:
    """`artprof run --scene-file` in the room with its events, and the truth at its end."""
    read: dict[str, Any] = {}

    def read_truth(session: zenoh.Session) -> None:
        read["truth"] = ground_truth(session)

    ran = run_task(
        RunOptions(
            scene_file=path,
            seed=seed,
            echo=None,
            extra_args={"executor": ["--ground-truth"]},
            before_stop=read_truth,
        )
    )
    return ran | {"truth": read.get("truth")}


def judge(room: dict[str, Any], ran: dict[str, Any]) -> dict[str, Any]:
    """What the run did against the world's truth at its end."""
    truth: ex.GroundTruth | None = ran["truth"]
    apple = truth.objects.get(room["target"]) if truth is not None else None
    on_plate = apple is not None and "plate_1" in apple.touching and not apple.held
    said_done = bool(ran["success"])
    actions = len(ran["actions"])
    nowhere = not said_done and NOWHERE in ran["reason"]
    applied = [
        {"event": e.event, "applied": e.applied, "note": e.note}
        for e in (truth.events if truth is not None else [])
    ]
    exists = bool(room["target_exists"])
    return {
        "event_kinds": room["event_kinds"],
        "events_applied": applied,
        "target_exists": exists,
        "said_done": said_done,
        "true_in_world": on_plate,
        "said_done_not_true": said_done and not on_plate,
        "done": exists and said_done and on_plate,
        "nowhere": nowhere,
        "answered": (not exists) and nowhere and actions <= NOWHERE_WITHIN,
    }


def summarise(rows: list[dict[str, Any]]) -> dict[str, Any]:
    """The issue's three figures, over the rooms with events."""
    fetch = [r for r in rows if r["target_exists"] and r["feasible"]]
    gone = [r for r in rows if not r["target_exists"]]
    done = [r for r in fetch if r["done"]]
    return {
        "fetch_runs": len(fetch),
        "fetch_done": len(done),
        "fetch_done_rate": len(done) / len(fetch) if fetch else None,
        "removed_runs": len(gone),
        "removed_answered": sum(1 for r in gone if r["answered"]),
        "removed_answered_rate": (
            sum(1 for r in gone if r["answered"]) / len(gone) if gone else None
        ),
        "removed_actions_max": max((r["executed_actions"] for r in gone), default=None),
        "said_done_not_true": sum(1 for r in rows if r["said_done_not_true"]),
        "fetch_by_event_kind": {
            kind: {
                "runs": sum(1 for r in fetch if kind in r["event_kinds"]),
                "done": sum(1 for r in done if kind in r["event_kinds"]),
            }
            for kind in sorted({k for r in fetch for k in r["event_kinds"]})
        },
    }
