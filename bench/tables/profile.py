"""Where a scene-4 run's time goes: every process sampled by py-spy (bench/profile), now and with
the frame pipeline before issue 28."""

from __future__ import annotations

from typing import Any

from bench.tables.common import ROOT, Row, load, provenance

PROFILE = ROOT / "bench" / "profile" / "results.json"
COMMAND = "bench/profile/run.py --scene 4 --baseline --out bench/profile/results.json"


def _categories(p: dict[str, Any]) -> str:
    return ", ".join(f"{name} {s:.2f}" for name, s in p["categories_s"].items() if s >= 0.02)


def _rows(r: dict[str, Any], label: str, src: str) -> list[Row]:
    run = r["run"]
    head = Row(
        f"scene {r['scene']}, {label}, under py-spy ({r['rate_hz']:.0f} samples a second, every "
        "process, on-CPU only)",
        f"wall {run['wall_s']:.1f} s (start-up {run['startup_s']:.1f} s, run {run['run_s']:.1f} "
        f"s: actions {run['executor_s']:.2f} s, deciding {run['decision_s']:.2f} s); "
        f"{run['sim_s']:.1f} s simulated",
        "a profile describes; the sampler's own cost is in the wall times",
        src,
    )
    return [head] + [
        Row(
            f"{label}: CPU seconds of `{name}` by what it ran",
            f"{p['cpu_s']:.2f} s: {_categories(p)}",
            "busiest frame: " + (f"`{p['top_frames_s'][0][0]}`" if p["top_frames_s"] else "—"),
            src,
        )
        for name, p in r["processes"].items()
    ]


def profile_rows() -> list[Row]:
    r = load(PROFILE)
    src = provenance(PROFILE, COMMAND, r.get("commit"))
    rows = _rows(r, "now", src)
    if "baseline_before_28" in r:
        rows += _rows(r["baseline_before_28"], "the frame pipeline before issue 28", src)
    return rows
