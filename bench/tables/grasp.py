"""Experiment 1's grasps per Table 4 object, per robot and draw, and the scene times the
friction grasps changed (bench/grasp)."""

from __future__ import annotations

from typing import Any

from bench.tables.common import ARROW, DASH, ROOT, Row, X, load, met, pct, provenance, seeds_text

GRASP = ROOT / "bench" / "grasp"
DRAWS = (
    ("results.json", ""),
    ("results_redbot_seeds_100_119.json", "redbot"),
    ("results_redbot.json", "redbot"),
)
"""(file, --robot) of each draw, in the order they ran: the RedBot's first draw led to fixes
(`docs/executor.md`, "Robots") before the draw of `results_redbot.json`."""


def grasp_rows() -> list[Row]:
    return [_grasp_row(name, robot) for name, robot in DRAWS if (GRASP / name).exists()]


def _cell(obj: str, o: dict[str, Any]) -> str:
    if o["lift_rate"] is None:
        return f'{obj} refused {o["refused"]}/{o["trials"]} ("{o["refusal"]}")'
    tried = o["trials"] - o["refused"]
    median = f", {o['grasp_s_median']:.1f} s" if o["grasp_s_median"] is not None else ""
    cell = f"{obj} {o['lifted']}/{tried} ({pct(o['lift_rate'])}{median})"
    if o["set_down"] < o["lifted"]:
        cell += f", set down {o['set_down']}/{o['lifted']}"
    return cell


def _grasp_row(name: str, robot: str) -> Row:
    path = GRASP / name
    r = load(path)
    first, last = r["seeds"]
    flag = f"--robot {robot} " if robot else ""
    out = "results_redbot.json" if robot else name
    command = (
        f"bench/grasp/run.py {flag}--seeds {last - first + 1} --first-seed {first} "
        f"--out bench/grasp/{out}"
    )
    missed = [
        f"{obj} ({o['failed_perceived_off']} of its failures with the object perceived more "
        f"than 3 cm off, {o['failed_perceived_close']} within)"
        for obj, o in r["objects"].items()
        if o["lift_rate"] is not None and not o["target_met"]
    ]
    verdict = (
        "met for every object it lifts" if not missed else met(False) + " for " + "; ".join(missed)
    )
    kept = "" if out == name else f" (kept as `{name}`)"
    return Row(
        f"Experiment 1 grasps per Table 4 object, {r['robot_class']}, seeds {first}{DASH}{last}",
        "lifted and held 2 s / tried (median s per grasp): "
        + "; ".join(_cell(obj, o) for obj, o in r["objects"].items()),
        f"issue 12: ≥ 95 % for each object the robot is able to lift: {verdict}",
        provenance(path, command, r.get("commit")) + kept,
    )


def friction_rows() -> list[Row]:
    path = GRASP / "scenes.json"
    r = load(path)
    command = f"bench/grasp/scenes.py --before {r['before']} --out bench/grasp/scenes.json"
    cells = "; ".join(
        f"scene {n} {s['before_wall_s_median']:.1f} {ARROW} {s['after_wall_s_median']:.1f} s "
        f"({s['ratio']:.2f}{X}{'' if s['actions_same'] else ', actions differ'})"
        for n, s in r["scenes"].items()
    )
    return [
        Row(
            f"scene wall times, weld grasps ({r['before']}) {ARROW} friction grasps "
            f"({r['after']}), seeds {seeds_text(r['seeds'], ' and ')}",
            cells,
            "the same action sequences wanted: "
            + met(all(s["actions_same"] for s in r["scenes"].values())),
            provenance(path, command),
        )
    ]
