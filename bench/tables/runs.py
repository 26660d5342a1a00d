"""Whole runs: the executor's stream, scene runs, the recording, the optimum, PyRoboSim worlds
(all of the suite) and the random rooms (their own draws)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from bench.tables.common import (
    DASH,
    ROOT,
    Row,
    X,
    joined,
    load,
    met,
    pct,
    provenance,
    seeds_text,
    suite,
    suite_provenance,
)


def executor_rows() -> list[Row]:
    r = suite("executor")
    svc = r["service"]
    ratio = r["service_x_real_time"]
    fps = r["frames_per_s"]
    acts = r["actions"]
    return [
        Row(
            "executor physics, scene 4 (2 ms steps, no rendering)",
            f"{r['physics_steps_per_s']:,.0f} steps/s = {r['physics_steps_per_s'] * 0.002:.0f}"
            f"{X} real time",
            "—",
            suite_provenance(),
        ),
        Row(
            f"executor RGB-D renders at 320{X}240, one pass per camera",
            f"{fps['rgbd_robot_cam']:.0f}/s robot_cam, {fps['rgbd_overview_cam']:.0f}/s "
            f"overview_cam",
            f"baseline: mujoco.Renderer, RGB then depth in a second pass: "
            f"{fps['baseline_two_pass_robot_cam']:.0f}/s robot_cam",
            suite_provenance(),
        ),
        Row(
            f"executor primitive actions, sim core, no frames ({' / '.join(acts)})",
            f"{joined([a['wall_s'] for a in acts.values()])} s wall for "
            f"{joined([a['sim_s'] for a in acts.values()], '.1f')} s simulated",
            "—",
            suite_provenance(),
        ),
        Row(
            "executor, scene 4, two cameras at 10 Hz (frames through the camera model)",
            f"{ratio:.1f}{X} real time ({svc['published']:.0f} frames published, "
            f"{svc['received']:.0f} received); {r['frames_per_s']['rgbd_robot_cam']:.0f} RGB-D "
            f"renders/s at 320{X}240",
            f"target ≥ 5{X}: {met(ratio >= 5)}; the two-pass renderer "
            f"{r['one_pass_over_two_pass']:.1f}{X} slower",
            suite_provenance(),
        ),
    ]


def _share(values: list[float]) -> str:
    return f"{100 * min(values):.1f}{DASH}{100 * max(values):.1f} %"


def run_rows() -> list[Row]:
    r = suite("run")
    last = {s: runs[-1] for s, runs in r["scenes"].items()}
    runs = list(last.values())
    decide, know, det = (
        [run[key] / run["run_s"] for run in runs]
        for key in ("decision_s", "knowledge_s", "perception_s")
    )
    per_action = [run["decision_per_action_s"] for run in runs]
    s4 = last.get("4")
    s4_text = (
        f" (scene 4: {s4['decision_s']:.2f} s of a {s4['run_s']:.1f} s run, "
        f"{s4['perception_s']:.2f} s of it in detects)"
        if s4
        else ""
    )
    walls = " / ".join(f"{last[s]['wall_s']:.1f}" for s in sorted(last))
    src = suite_provenance()
    return [
        Row(
            f"scene {' / '.join(sorted(last))}, wall time including start-up",
            f"{walls} s",
            "target scene 4 < 90 s",
            src,
        ),
        Row(
            "share of the run spent deciding (all but executing actions), of which knowledge "
            "queries with the detects they trigger, of which those detects",
            f"{_share(decide)}, {_share(know)}, {_share(det)}{s4_text}; "
            f"{min(per_action):.2f}{DASH}{max(per_action):.2f} s decision time per action",
            f"target < 5 %: {met(max(decide) < 0.05)}",
            src,
        ),
        *_pace_rows(r, s4, src),
    ]


def _pace_rows(r: dict[str, Any], s4: dict[str, Any] | None, src: str) -> list[Row]:
    """Scene 4's simulated seconds per wall second, against the pre-28 pipeline's."""
    base = r.get("baseline_before_28")
    if s4 is None or base is None:
        return []
    b = base["runs"][-1]
    return [
        Row(
            "scene 4, simulated seconds per wall second: the whole `artprof run` (start-up and "
            "stop included) / the executor's actions alone",
            f"{s4['sim_per_wall']:.1f}{X} / {s4['sim_per_action_s']:.1f}{X} ({s4['sim_s']:.1f} s "
            f"simulated; {s4['process_s']:.1f} s the whole run, {s4['executor_s']:.2f} s of "
            f"actions, deciding {s4['decision_s']:.2f} s)",
            f"targets ≥ 6{X}: {met(s4['sim_per_wall'] >= 6)} / ≥ 8{X}: "
            f"{met(s4['sim_per_action_s'] >= 8)}; baseline, the frame pipeline before issue 28 "
            f"in the same run: {b['sim_per_wall']:.1f}{X} / {b['sim_per_action_s']:.1f}{X} "
            f"({b['process_s']:.1f} s, deciding {b['decision_s']:.2f} s): "
            f"{base['sim_per_wall_ratio']:.1f}{X} / {base['sim_per_action_s_ratio']:.1f}{X} faster",
            src,
        )
    ]


def recording_rows() -> list[Row]:
    rec = suite("run").get("recording")
    if not rec:
        return []
    return [
        Row(
            "Rerun recording of scene 4 (3D geometry, point cloud, plan pages, layout)",
            f"{rec['ratio']:.2f}{X} the run time without it ({rec['rrd_mb']:.1f} MB)",
            f"target ≤ 1.10{X}: {met(rec['ratio'] <= 1.10)}; issue 28: ≤ 15 MB "
            f"{met(rec['rrd_mb'] <= 15)}",
            suite_provenance(),
        )
    ]


def planner_rows() -> list[Row]:
    r = suite("planner")
    return [
        Row(
            "executed actions vs a full-knowledge optimum (pyperplan)",
            ", ".join(f"scene {k} {v['ratio']:.2f}{X}" for k, v in sorted(r.items())),
            "the optimum knows where the apple is",
            suite_provenance(),
        )
    ]


def pyrobosim_rows() -> list[Row]:
    r = suite("pyrobosim")
    s = r["summary"]
    missed = "; ".join(
        f"{t['task']}, seed {t['seed']}: {t['reason']}"
        for t in r["tasks"]
        if t["feasible"] and not t["success"]
    )
    return [
        Row(
            f"PyRoboSim worlds: {s['tasks']} runs on three worlds {X} seeds "
            f"{seeds_text(r['seeds'], ' and ')} (`bench/pyrobosim/run.py`, per task: "
            f"`docs/pyrobosim.md`)",
            f"{s['done_of_feasible']} of {s['feasible']} feasible runs done"
            f"{' (missed: ' + missed + ')' if missed else ''}; {s['infeasible_refused']} of "
            f"{s['tasks'] - s['feasible']} infeasible ones end with a failure listing every "
            f"place looked at; executed actions {s['mean_ratio']:.2f}{X} the oracle's on "
            f"average over the runs done, at most {s['max_ratio']:.2f}{X}; median run "
            f"{s['median_run_s']:.1f} s",
            "oracle: shortest full-knowledge plan by breadth-first search over the same world "
            "(`bench/pyrobosim/oracle.py`)",
            suite_provenance(),
        )
    ]


GENERALIZATION = ROOT / "bench" / "generalization"
GEN_TARGETS = {"feasible": 0.97, "done": 0.98, "ratio": 1.5}
"""Issue 11's targets: feasible share, done share of the feasible runs, executed actions over
the oracle's."""
EXACT_SENSING = "exact renders, true pose"
"""What a random-room draw without a `sensing` key saw (every draw before the camera model,
2026-12-20)."""


def _rooms_verdict(s: dict[str, Any]) -> str:
    return (
        f"issue 11 targets (≥ 97 % feasible, ≥ 98 % done, ≤ 1.5{X} the oracle's actions): "
        f"feasible {met(s['feasible_share'] >= GEN_TARGETS['feasible'])}, done "
        f"{met(s['success_rate'] >= GEN_TARGETS['done'])}, actions "
        f"{met(s['mean_ratio'] <= GEN_TARGETS['ratio'])}"
    )


def _rooms_pace(s: dict[str, Any]) -> tuple[str, str]:
    """Runs per hour (figure, verdict), against the pre-28 pipeline where the draw ran it."""
    if "runs_per_hour" not in s:
        return "", ""
    figure = f"; {s['runs_per_hour']:.0f} runs an hour (oracle and system, start-ups included)"
    if "baseline_runs_per_hour" not in s:
        return figure, ""
    figure += (
        f" against {s['baseline_runs_per_hour']:.0f} with the frame pipeline before issue 28 in "
        f"the same run ({s['runs_per_hour_ratio']:.2f}{X}; it did {s['baseline_done']} of "
        f"{s['feasible']} feasible runs)"
    )
    return figure, f"; issue 28: runs per hour doubled {met(s['runs_per_hour_ratio'] >= 2)}"


def generalization_rows() -> list[Row]:
    path = GENERALIZATION / "results.json"
    r = load(path)
    s = r["summary"]
    seeds = r["seeds"]
    rooms = s["runs"] // len(seeds)
    command = (
        f"bench/generalization/run.py --rooms {rooms} --room-seed {r['room_seed']} --seeds "
        f"{seeds_text(seeds, ' ')}{' --baseline' if 'baseline_done' in s else ''} --out "
        "bench/generalization/results.json"
    )
    pace, pace_verdict = _rooms_pace(s)
    failures = "; ".join(f'{n}{X} "{why}"' for why, n in s["failures_by_reason"].items())
    infeasible = "; ".join(f'{n}{X} "{why}"' for why, n in s["infeasible_by_reason"].items())
    row = Row(
        f"random rooms from `artprof scenes generate` ({rooms} rooms of room seed "
        f"{r['room_seed']} {X} jitter seeds {seeds_text(seeds, ' and ')}, "
        f"{r.get('sensing', EXACT_SENSING)})",
        f"{s['feasible']} of {s['runs']} runs feasible for a full-knowledge oracle "
        f"({pct(s['feasible_share'])}); {s['done_of_feasible']} of {s['feasible']} feasible runs "
        f"done from pixels ({pct(s['success_rate'])}); executed actions {s['mean_ratio']:.2f}{X} "
        f"the oracle's on average{pace}. System failures: {failures or 'none'}. Oracle "
        f"infeasible: {infeasible or 'none'}",
        _rooms_verdict(s) + pace_verdict,
        provenance(path, command, r.get("commit")),
    )
    earlier = [
        _earlier_rooms(p)
        for p in sorted(GENERALIZATION.glob("results_*.json"))
        if load(p)["room_seed"] != r["room_seed"] and not load(p).get("events")
    ]
    return [row, *earlier]


def _earlier_rooms(path: Path) -> Row:
    r = load(path)
    s = r["summary"]
    dev = " (development)" if "dev" in path.name else ""
    return Row(
        f"random rooms, earlier draw: room seed {r['room_seed']}{dev}, "
        f"{r.get('sensing', EXACT_SENSING)}",
        f"{s['feasible']}/{s['runs']} feasible, {s['done_of_feasible']}/{s['feasible']} done "
        f"({pct(s['success_rate'])}), {s['mean_ratio']:.2f}{X}{_rooms_pace(s)[0]}",
        _rooms_verdict(s) + _rooms_pace(s)[1],
        provenance(path, commit=r.get("commit")),
    )
