"""README benchmark rows written from the results files the benchmarks wrote, never by hand.

    .venv/bin/python bench/table.py            # print the rows
    .venv/bin/python bench/table.py --write    # replace them in README.md

Each row function reads one results file and returns the table row; `--write` replaces the
README row whose first cell is the same, and `tests/test_readme_figures.py` fails when the README
and the files disagree. Every row is written here: most from `bench/results.json` of one run of
`bench/all.py`, the long soak and the random rooms from their own files, perception's accuracy
and training from the weights' JSON.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Callable
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.knowledge.run import baselines  # noqa: E402

README = ROOT / "README.md"
SUITE = ROOT / "bench" / "results.json"
SUITE_BENCHES = ("knowledge", "load", "executor", "perception", "run", "planner", "pyrobosim")
"""What `bench/all.py` runs for the table (the soak and the random rooms run longer on their own,
each into its own file)."""
SUITE_CMD = "bench/all.py --only " + " ".join(SUITE_BENCHES)
WEIGHTS = ROOT / "services" / "perception" / "weights" / "centernet.json"


X = "\N{MULTIPLICATION SIGN}"
DASH = "\N{EN DASH}"
ARROW = "\N{RIGHTWARDS ARROW}"


def _load(path: Path) -> dict[str, Any]:
    data: dict[str, Any] = json.loads(path.read_text())
    return data


def _ms(value: float) -> str:
    return f"{value:.2f}" if value < 10 else f"{value:,.0f}"


def _x(value: float) -> str:
    return (
        f"{value:,.0f}{X}"
        if value >= 100
        else f"{value:.1f}{X}"
        if value >= 10
        else f"{value:.2f}{X}"
    )


def _source(path: Path, command: str) -> str:
    return f"`{path.relative_to(ROOT)}` of `{command}`"


def _suite(name: str) -> dict[str, Any]:
    """The figures benchmark `name` wrote in the one run of `bench/all.py` the table is of."""
    entry = _load(SUITE)["results"].get(name)
    if entry is None or not entry.get("ok") or "data" not in entry:
        raise SystemExit(f"{SUITE.relative_to(ROOT)} has no figures of {name!r}: run {SUITE_CMD}")
    data: dict[str, Any] = entry["data"]
    return data


def _suite_source() -> str:
    return _source(SUITE, SUITE_CMD)


def knowledge_rows() -> list[str]:
    r = _suite("knowledge")
    q = r["queries"]
    floor = r["zenoh_floor"]["p50_ms"]
    names = ("instances", "operator", "ask")
    p50 = [q[n]["p50_ms"] for n in names]
    p99 = [q[n]["p99_ms"] for n in names]
    upd, local = r["update_requery"]["p50_ms"], r["update_requery_in_process"]["p50_ms"]
    rows = [
        f"| knowledge query over Zenoh, p50 (instances / operator / ask; "
        f"{_suite_source()}) | {' / '.join(_ms(v) for v in p50)} ms | "
        f"Zenoh round-trip floor {_ms(floor)} ms ({min(p50) / floor:.1f}{DASH}"
        f"{max(p50) / floor:.1f}{X}); target p50 ≤ 1 ms |",
        f"| knowledge query over Zenoh, p99 | {' / '.join(_ms(v) for v in p99)} ms | "
        f"target ≤ 3 ms |",
    ]
    hermit = r.get("hermit_update")
    hermit_text = (
        f"owlready2 + HermiT (a cold Java reasoner classifying the whole ontology per update): "
        f"{_ms(hermit['p50_ms'])} ms → {_x(hermit['p50_ms'] / local)} / "
        f"{_x(hermit['p50_ms'] / upd)} faster"
        if hermit
        else "owlready2 + HermiT: not installed"
    )
    rows.append(
        f"| one ABox update + re-query | {_ms(local)} ms in process, {_ms(upd)} ms over Zenoh | "
        f"{hermit_text} |"
    )
    for name, triples, (bu, bi, bo) in baselines(r):
        rows.append(
            f"| in-process baseline: {name} (same ontology and map, "
            f"{triples:,.0f} triples) | update + re-query {_ms(bu)} ms; instances "
            f"{_ms(bi)} ms; operator (direct or superclass only, no similarity) {_ms(bo)} ms | "
            f"its time over artprof's (> 1: artprof faster): update + re-query {_x(bu / local)} "
            f"in process, {_x(bu / upd)} over Zenoh; instances {_x(bi / p50[0])} and operator "
            f"{_x(bo / p50[1])} of artprof over Zenoh (floor {_ms(floor)} ms) |"
        )
    ing = r["ingest"]
    rows.append(
        f"| detection ingest | {ing['detections_per_s']:,.0f} detections/s, {ing['lost']} of "
        f"{ing['published']:,} lost | target ≥ 2,000/s |"
    )
    sizes = list(r["scaling"])
    base, big = r["scaling"][sizes[0]], r["scaling"][sizes[-1]]
    ratios = [big[n]["p50_ms"] / base[n]["p50_ms"] for n in names]
    rows.append(
        f"| query latency at {int(sizes[-1]) // 1000}k vs {int(sizes[0]) // 1000}k ABox triples "
        f"| {min(ratios):.2f}{DASH}{max(ratios):.2f}{X} | target ≤ 2{X} |"
    )
    return rows


def load_rows() -> list[str]:
    r = _suite("load")
    single = r["single_client"]
    loaded = r["loaded"]
    return [
        f"| {r['clients']} clients {X} {r['queries_per_client']:,} queries at once | "
        f"{r['errors']} errors, {r['queries_per_s']:,.0f} queries/s, p50 "
        f"{loaded['p50_ms']:.1f} ms, p99 {loaded['p99_ms']:.1f} ms | single client p50 "
        f"{single['p50_ms']:.2f} ms |"
    ]


def executor_rows() -> list[str]:
    r = _suite("executor")
    svc = r["service"]
    fps = r["frames_per_s"]["rgbd_robot_cam"]
    ratio = r["service_x_real_time"]
    return [
        f"| executor, scene 4, two cameras at 10 Hz (frames through the camera model) | "
        f"{ratio:.1f}{X} real time ({svc['published']:.0f} frames published, "
        f"{svc['received']:.0f} received); {fps:.0f} RGB-D renders/s at 320{X}240 | target "
        f"≥ 5{X}: {'met' if ratio >= 5 else '**not met**'}; the two-pass renderer "
        f"{r['one_pass_over_two_pass']:.1f}{X} slower |"
    ]


def perception_rows() -> list[str]:
    r = _suite("perception")
    t, o = r["latency_ms"]["torch"], r["latency_ms"]["onnx"]
    budget = r["budget_ms"]
    return [
        f"| perception per 320{X}240 frame, p50 ({r['frames']} frames, {r['threads']} threads) "
        f"| torch {t['total']:.1f} ms ({t['inference']:.1f} inference + {t['geometry']:.1f} "
        f"geometry + {t['decode']:.1f} decode), ONNX {o['total']:.1f} ms | budget "
        f"{budget:.0f} ms: {'met' if t['total'] <= budget else '**not met**'} |"
    ]


def _sets(sets: list[dict[str, Any]], key: str) -> str:
    return " / ".join(f"{s[key]:.3f}" for s in sets)


def accuracy_rows() -> list[str]:
    meta = _load(WEIGHTS)
    sets = meta["eval_sets"]
    seeds = [s["seed"] for s in sets]
    frames = sets[0]["frames"]
    clear = [s["clear_map50"] for s in sets]
    size = [max(s["object_size_error_cm"]) for s in sets]
    pos = [s["object_position_error_cm"] for s in sets]
    cam = [s["object_position_error_camera_cm"] for s in sets]
    mean_clear = sum(clear) / len(clear)
    exact = meta.get("eval_sets_exact_camera")
    exact_text = ""
    if exact:
        exact_size = max(max(s["object_size_error_cm"]) for s in exact)
        exact_pos = max(s["object_position_error_cm"] for s in exact)
        exact_text = (
            f"; on exact renders and the true pose: size {exact_size * 10:.1f} mm, position "
            f"{exact_pos * 10:.1f} mm"
        )
    command = f"python -m services.perception.evaluate --sets {len(sets)} --write"
    return [
        f"| perception accuracy under the D435i-class camera model and the pose the robot "
        f"believes ({len(sets)} held-out sets of {frames} renders, seeds "
        f"{seeds[0]}{DASH}{seeds[-1]} drawn 2026-12-15 after development; "
        f"{_source(WEIGHTS, command)}) | mAP@0.5 {_sets(sets, 'clear_map50')}, mean "
        f"{mean_clear:.3f} (the VOC devkit's protocol: best-IoU match only, IoU > 0.5; "
        f"instances under 150 visible pixels difficult, border-cut ones counted); "
        f"{_sets(sets, 'map50')} over every instance; object size error (median, worst axis) "
        f"{' / '.join(f'{v:.2f}' for v in size)} cm; position "
        f"{' / '.join(f'{v:.2f}' for v in pos)} cm in the world "
        f"({' / '.join(f'{v:.2f}' for v in cam)} cm through the true camera pose)"
        f"{exact_text} | target mAP ≥ 0.95: {'met' if min(clear) >= 0.95 else '**not met**'}; "
        f"size ≤ 1 cm {'met' if max(size) <= 1.0 else '**not met**'}, position ≤ 2 cm "
        f"{'met' if max(pos) <= 2.0 else '**not met**'} |",
        *redbot_accuracy_rows(),
    ]


def redbot_accuracy_rows() -> list[str]:
    """The detector seen from the RedBot-like robot's head camera, both arms in view."""
    meta = _load(WEIGHTS)
    sets = meta.get("eval_sets_redbot")
    if not sets:
        return []
    youbot = {s["seed"]: s for s in meta["eval_sets"]}
    seeds = [s["seed"] for s in sets]
    clear = [s["clear_map50"] for s in sets]
    beside = [f"{youbot[s['seed']]['clear_map50']:.3f}" for s in sets if s["seed"] in youbot]
    command = f"python -m services.perception.evaluate --robot redbot --sets {len(sets)} --write"
    size = " / ".join(f"{max(s['object_size_error_cm']):.2f}" for s in sets)
    pos = " / ".join(f"{s['object_position_error_cm']:.2f}" for s in sets)
    as_well = bool(beside) and min(clear) >= min(float(b) for b in beside) - 0.01
    return [
        f"| perception accuracy from the RedBot's head camera, both arms in view ({len(sets)} "
        f"held-out set(s) of {sets[0]['frames']} renders, seeds {seeds[0]}{DASH}{seeds[-1]}; "
        f"{_source(WEIGHTS, command)}) | mAP@0.5 {_sets(sets, 'clear_map50')} (the youBot's "
        f"mast camera on the same seeds: {' / '.join(beside)}); {_sets(sets, 'map50')} over "
        f"every instance; object size error (median, worst axis) {size} cm; position {pos} cm "
        f"| issue 12: as well as from the youBot's camera (within 0.01): "
        f"{'met' if as_well else '**not met**'} |"
    ]


def training_rows() -> list[str]:
    meta = _load(WEIGHTS)
    stages = [*meta.get("earlier_stages", []), {**meta["train"], **meta}]
    parts = []
    for i, st in enumerate(stages):
        how = "from scratch" if st.get("init_from") is None else "fine-tuned"
        cam = "through the camera model" if st.get("sensor") else "exact renders"
        if st.get("redbot_share"):
            cam += f", {st['redbot_share']:.0%} from the RedBot's head"
        took = (
            f"{(st['render_s'] + st['train_s']) / 60:.0f} min ({st['render_s'] / 60:.1f} min "
            f"renders + {st['train_s'] / 60:.0f} min training)"
            if "train_s" in st
            else "time not recorded"
        )
        parts.append(
            f"stage {i + 1} {how}, {st['images']:,} renders {cam} {X} {st['epochs']} epochs: {took}"
        )
    return [
        f"| perception training, 2 cores ({_source(WEIGHTS, meta['rebuild'])}) | "
        f"{'; '.join(parts)} | first weights: 50 min |"
    ]


def planner_rows() -> list[str]:
    r = _suite("planner")
    cells = ", ".join(f"scene {k} {v['ratio']:.2f}{X}" for k, v in sorted(r.items()))
    return [
        f"| executed actions vs a full-knowledge optimum (pyperplan) | {cells} | the optimum "
        f"knows where the apple is |"
    ]


def pyrobosim_rows() -> list[str]:
    r = _suite("pyrobosim")
    s = r["summary"]
    missed = [t for t in r["tasks"] if t["feasible"] and not t["success"]]
    miss = "; ".join(f"{t['task']}, seed {t['seed']}: {t['reason']}" for t in missed)
    return [
        f"| PyRoboSim worlds: {s['tasks']} runs on three worlds {X} seeds "
        f"{' and '.join(str(x) for x in r['seeds'])} (`bench/pyrobosim/run.py`, per task: "
        f"`docs/pyrobosim.md`) | {s['done_of_feasible']} of {s['feasible']} feasible runs "
        f"done{' (missed: ' + miss + ')' if miss else ''}; {s['infeasible_refused']} of "
        f"{s['tasks'] - s['feasible']} infeasible ones end with a failure listing every place "
        f"looked at; executed actions {s['mean_ratio']:.2f}{X} the oracle's on average over the "
        f"runs done, at most {s['max_ratio']:.2f}{X}; median run {s['median_run_s']:.1f} s | "
        f"oracle: shortest full-knowledge plan by breadth-first search over the same world "
        f"(`bench/pyrobosim/oracle.py`) |"
    ]


def run_rows() -> list[str]:
    r = _suite("run")
    scenes = r["scenes"]
    last = {s: runs[-1] for s, runs in scenes.items()}
    walls = " / ".join(f"{last[s]['wall_s']:.1f}" for s in sorted(last))
    decide = [run["decision_s"] / run["run_s"] for run in last.values()]
    know = [run["knowledge_s"] / run["run_s"] for run in last.values()]
    det = [run["perception_s"] / run["run_s"] for run in last.values()]
    per_action = [run["decision_per_action_s"] for run in last.values()]
    s4 = last.get("4")
    s4_text = (
        f" (scene 4: {s4['decision_s']:.2f} s of a {s4['run_s']:.1f} s run, "
        f"{s4['perception_s']:.2f} s of it in detects)"
        if s4
        else ""
    )

    def pct(values: list[float]) -> str:
        return f"{100 * min(values):.1f}{DASH}{100 * max(values):.1f} %"

    rows = [
        f"| scene {' / '.join(sorted(last))}, wall time including start-up "
        f"({_suite_source()}) | {walls} s | target scene 4 < 90 s |",
        f"| share of the run spent deciding (all but executing actions), of which knowledge "
        f"queries with the detects they trigger, of which those detects | {pct(decide)}, "
        f"{pct(know)}, {pct(det)}{s4_text}; {min(per_action):.2f}{DASH}{max(per_action):.2f} s "
        f"decision time per action | target < 5 %: "
        f"{'met' if max(decide) < 0.05 else '**not met**'} |",
    ]
    rec = r.get("recording")
    if rec:
        rows.append(
            f"| Rerun recording of scene 4 (3D geometry, point cloud, plan pages, layout) | "
            f"{rec['ratio']:.2f}{X} the run time without it ({rec['rrd_mb']:.1f} MB) | "
            f"target ≤ 1.10{X}: {'met' if rec['ratio'] <= 1.10 else '**not met**'} |"
        )
    return rows


SOAK = ROOT / "bench" / "load" / "soak_30min.json"
SOAK_CMD = "bench/load/run.py --out bench/load/soak_30min.json soak --minutes 30"


def soak_rows() -> list[str]:
    r = _load(SOAK)
    minutes = r["seconds"] / 60
    flat = ", ".join(
        f"{k.lower()} {v:+,.0f}/h" for k, v in sorted(r["prolog_slopes_per_hour"].items())
    )
    slope = r["rss_slope_mb_per_hour"]
    verdict = (
        "no growth wanted: **not met** (`docs/knowledge.md`)"
        if slope > 10
        else "no growth wanted (≤ 10 MB/h): met; a per-call leak fixed 2026-12-20 "
        "(`docs/knowledge.md`)"
    )
    return [
        f"| detection stream at {r['rate_hz']:.0f} Hz for {minutes:.0f} min "
        f"({_source(SOAK, SOAK_CMD)}) | {r['published']:,} published, {r['ingested']:,} "
        f"ingested; knowledge RSS {r['rss_mb_first']:.0f} {ARROW} {r['rss_mb_max']:.0f} MB, "
        f"slope {slope:.1f} MB/h after warm-up; inside Prolog {flat} | {verdict} |"
    ]


GENERALIZATION = ROOT / "bench" / "generalization"
GEN_TARGETS = {"feasible": 0.97, "done": 0.98, "ratio": 1.5}
"""Issue 11's targets: feasible share, done share of the feasible runs, executed actions over
the oracle's."""


def _pct(value: float) -> str:
    return f"{100 * value:.{2 if 0.97 < value < 0.99 else 1}f} %"


def _draw(path: Path) -> str:
    r = _load(path)
    s = r["summary"]
    kind = " (development)" if "dev" in path.name else ""
    if r.get("commit"):
        kind += f" (commit {r['commit']})"
    kind += f" ({r.get('sensing', EXACT_SENSING)})"
    return (
        f"room seed {r['room_seed']}{kind} (`{path.name}`) {s['feasible']}/{s['runs']} feasible, "
        f"{s['done_of_feasible']}/{s['feasible']} done ({_pct(s['success_rate'])}), "
        f"{s['mean_ratio']:.2f}{X}"
    )


EXACT_SENSING = "exact renders, true pose"
"""What a random-room draw without a `sensing` key saw (every draw before the camera model)."""


def generalization_rows() -> list[str]:
    path = GENERALIZATION / "results.json"
    r = _load(path)
    s = r["summary"]
    seeds = r["seeds"]
    rooms = s["runs"] // len(seeds)
    command = (
        f"bench/generalization/run.py --rooms {rooms} --room-seed {r['room_seed']} --seeds "
        f"{' '.join(str(x) for x in seeds)} --out bench/generalization/results.json"
    )
    failures = "; ".join(f'{n}{X} "{why}"' for why, n in s["failures_by_reason"].items())
    infeasible = "; ".join(f'{n}{X} "{why}"' for why, n in s["infeasible_by_reason"].items())
    feasible, done, ratio = s["feasible_share"], s["success_rate"], s["mean_ratio"]

    def verdict(ok: bool) -> str:
        return "met" if ok else "**not met**"

    earlier = "; ".join(
        _draw(p)
        for p in sorted(GENERALIZATION.glob("results_*.json"))
        if _load(p)["room_seed"] != r["room_seed"]
    )
    return [
        f"| random rooms from `artprof scenes generate` ({rooms} rooms of room seed "
        f"{r['room_seed']} {X} jitter seeds {' and '.join(str(x) for x in seeds)}"
        f"{', commit ' + r['commit'] if r.get('commit') else ''}"
        f", {r.get('sensing', EXACT_SENSING)}; "
        f"{_source(path, command)}) | {s['feasible']} of {s['runs']} runs feasible for a "
        f"full-knowledge oracle ({_pct(feasible)}); {s['done_of_feasible']} of {s['feasible']} "
        f"feasible runs done from pixels ({_pct(done)}); executed actions {ratio:.2f}{X} the "
        f"oracle's on average. System failures: {failures or 'none'}. Oracle infeasible: "
        f"{infeasible or 'none'} | issue 11 targets (≥ 97 % feasible, ≥ 98 % done, ≤ 1.5{X} "
        f"the oracle's actions): feasible {verdict(feasible >= GEN_TARGETS['feasible'])}, done "
        f"{verdict(done >= GEN_TARGETS['done'])}, actions "
        f"{verdict(ratio <= GEN_TARGETS['ratio'])}. Earlier draws: {earlier or 'none'} |"
    ]


GRASP = ROOT / "bench" / "grasp"


def grasp_rows() -> list[str]:
    """One row per robot: the youBot's `results.json`, the RedBot's `results_redbot.json`."""
    rows = []
    for name, robot in (("results.json", ""), ("results_redbot.json", "redbot")):
        if (GRASP / name).exists() or not robot:
            rows += _grasp_row(name, robot)
    return rows


def _grasp_row(name: str, robot: str) -> list[str]:
    path = GRASP / name
    r = _load(path)
    first, last = r["seeds"]
    flag = f"--robot {robot} " if robot else ""
    command = (
        f"bench/grasp/run.py {flag}--seeds {last - first + 1} --first-seed {first} "
        f"--out bench/grasp/{name}"
    )
    cells = []
    missed = []
    for obj, o in r["objects"].items():
        if o["lift_rate"] is None:
            cells.append(f'{obj} refused {o["refused"]}/{o["trials"]} ("{o["refusal"]}")')
            continue
        tried = o["trials"] - o["refused"]
        cells.append(
            f"{obj} {o['lifted']}/{tried} ({_pct(o['lift_rate'])}, {o['grasp_s_median']:.1f} s)"
            if o["grasp_s_median"] is not None
            else f"{obj} {o['lifted']}/{tried} ({_pct(o['lift_rate'])})"
        )
        if o["set_down"] < o["lifted"]:
            cells[-1] += f", set down {o['set_down']}/{o['lifted']}"
        if not o["target_met"]:
            missed.append(
                f"{obj} ({o['failed_perceived_off']} of its failures with the object perceived "
                f"more than 3 cm off, {o['failed_perceived_close']} within)"
            )
    verdict = (
        "met for every object it lifts" if not missed else "**not met** for " + "; ".join(missed)
    )
    at = f", commit {r['commit']}" if r.get("commit") else ""
    return [
        f"| Experiment 1 grasps per Table 4 object, {r['robot_class']}, seeds {first}{DASH}{last} "
        f"({_source(path, command)}{at}) | lifted and held 2 s / tried (median s per grasp): "
        f"{'; '.join(cells)} | issue 12: ≥ 95 % for each object the robot is able to lift: "
        f"{verdict} |"
    ]


def friction_rows() -> list[str]:
    path = GRASP / "scenes.json"
    r = _load(path)
    command = f"bench/grasp/scenes.py --before {r['before']} --out bench/grasp/scenes.json"
    cells = "; ".join(
        f"scene {n} {s['before_wall_s_median']:.1f} {ARROW} {s['after_wall_s_median']:.1f} s "
        f"({s['ratio']:.2f}{X}{'' if s['actions_same'] else ', actions differ'})"
        for n, s in r["scenes"].items()
    )
    same = all(s["actions_same"] for s in r["scenes"].values())
    return [
        f"| scene wall times, weld grasps ({r['before']}) {ARROW} friction grasps "
        f"({r['after']}), seeds {' and '.join(str(x) for x in r['seeds'])} "
        f"({_source(path, command)}) | {cells} | the same action sequences wanted: "
        f"{'met' if same else '**not met**'} |"
    ]


GOALS = ROOT / "bench" / "goals" / "results.json"
GOALS_DEV = ("results_dev_seeds_0_2.json", "results_dev_seeds_3_5.json")
"""Earlier draws of bench/goals, development data since."""


def goals_rows() -> list[str]:
    r = _load(GOALS)
    o = r["overall"]
    t = o["targets"]

    def met(ok: bool) -> str:
        return "met" if ok else "**not met**"

    missed = [
        f"{row['case']}, seed {row['seed']}: {row['reason'] or ', '.join(row['not_true'])}"
        for row in r["rows"]
        if row["feasible"] and not row["true_in_world"]
    ]
    infeasible = f" (infeasible: {'; '.join(o['infeasible'])})" if o["infeasible"] else ""
    seeds = " ".join(str(x) for x in r["seeds"])
    command = f"bench/goals/run.py --seeds {seeds} --out bench/goals/results.json"
    earlier = []
    for name in GOALS_DEV:
        d = _load(GOALS.parent / name)
        e = d["overall"]
        earlier.append(
            f"seeds {', '.join(str(x) for x in d['seeds'])} (`{name}`, commit {d['commit']}) "
            f"{e['true_in_world']}/{e['feasible']} true, {e['mean_ratio']:.2f}{X}, "
            f"{e['battery_empty']} empty battery"
        )
    not_true = f" (not: {'; '.join(missed)})" if missed else ""
    return [
        f"| goals judged on the simulator's truth ({o['runs']} runs: {len(r['cases'])} cases {X} "
        f"seeds {', '.join(str(x) for x in r['seeds'])}, drawn after development; "
        f"{_source(GOALS, command)}, commit {r['commit']}; the cases and the development "
        f"draws: `docs/goals.md`) | "
        f"{o['feasible']} of {o['runs']} runs feasible (the oracle's plan or the system's run "
        f"made the goal hold in that world){infeasible}; "
        f"{o['true_in_world']} of {o['feasible']} feasible runs end with every condition true in "
        f"the world ({_pct(o['true_rate'])}){not_true}; "
        f"said done but not true: {o['said_done_but_not_true']}; executed actions "
        f"{o['mean_ratio']:.2f}{X} the oracle's expected on average over those, at most "
        f"{o['max_ratio']:.2f}{X}; runs ending with an empty battery: {o['battery_empty']} | "
        f"issue 26 targets (≥ 95 % true, ≤ 1.5{X} the oracle's actions, no empty battery): "
        f"{met(t['true_rate >= 0.95'])}, {met(t['mean_ratio <= 1.5'])}, "
        f"{met(t['no empty battery'])}; oracle: the fewest actions by breadth-first search, "
        f"each tried 1/p times where actions fail by chance (`bench/goals/oracle.py`). "
        f"Earlier draws (development): {'; '.join(earlier)} |"
    ]


GOALS_EVENTS = ROOT / "bench" / "goals" / "results_events.json"


def goals_events_rows() -> list[str]:
    r = _load(GOALS_EVENTS)
    o = r["overall"]
    seeds = " ".join(str(x) for x in r["seeds"])
    command = f"bench/goals/run.py --events --seeds {seeds} --out bench/goals/results_events.json"
    missed = [
        f"{row['case']}, seed {row['seed']}: {row['reason'] or ', '.join(row['not_true'])}"
        for row in r["rows"]
        if row["feasible"] and not row["true_in_world"]
    ]
    not_true = f" (not: {'; '.join(missed)})" if missed else ""
    return [
        f"| goals in a world that changes ({o['runs']} runs: {len(r['cases'])} cases {X} seeds "
        f"{', '.join(str(x) for x in r['seeds'])}, someone moving, taking or shutting things "
        f"meanwhile; {_source(GOALS_EVENTS, command)}, commit {r['commit']}; the cases: "
        f"`bench/goals/cases.py`, `docs/events.md`) | "
        f"{o['true_in_world']} of {o['feasible']} feasible runs end with every condition true in "
        f"the world ({_pct(o['true_rate'])}){not_true}; said done but not true: "
        f"{o['said_done_but_not_true']}; executed actions {o['mean_ratio']:.2f}{X} the oracle's "
        f"on average, at most {o['max_ratio']:.2f}{X} (the oracle plans in the world without "
        f"the events: a lower bound) | issue 27 part 6 (no numeric target): the same goals as "
        f"bench/goals with events in both worlds; issue 26's targets for comparison: "
        f"≥ 95 % true, ≤ 1.5{X} |"
    ]


ROWS: list[Callable[[], list[str]]] = [
    knowledge_rows,
    load_rows,
    soak_rows,
    executor_rows,
    perception_rows,
    accuracy_rows,
    training_rows,
    run_rows,
    planner_rows,
    generalization_rows,
    grasp_rows,
    friction_rows,
    pyrobosim_rows,
    goals_rows,
    goals_events_rows,
]


def first_cell(row: str) -> str:
    """The row's name: its first cell up to any parenthesis (sources change, names do not)."""
    return row.split("|")[1].split("(", maxsplit=1)[0].strip()


def rendered() -> list[str]:
    return [row for rows in ROWS for row in rows()]


def write(readme: Path = README) -> int:
    """Replace each rendered row in the README (by its name), or insert it after the last
    rendered row of its group. Returns how many rows changed."""
    lines = readme.read_text().splitlines()
    changed = 0
    for group in ROWS:
        anchor = None
        for row in group():
            name = first_cell(row)
            at = next(
                (
                    i
                    for i, line in enumerate(lines)
                    if line.startswith("|") and first_cell(line) == name
                ),
                None,
            )
            if at is None:
                if anchor is None:
                    raise SystemExit(f"no README row to place {name!r} after")
                at = anchor + 1
                lines.insert(at, row)
                changed += 1
            elif lines[at] != row:
                lines[at] = row
                changed += 1
            anchor = at
    readme.write_text("\n".join(lines) + "\n")
    return changed


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--write", action="store_true", help="replace the rows in README.md")
    ns = parser.parse_args(argv)
    if ns.write:
        print(f"{write()} README rows written")
    else:
        print("\n".join(rendered()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
