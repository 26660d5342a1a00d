"""The knowledge service's rows: query latency, updates, baselines, ingest, load and the soak."""

from __future__ import annotations

from typing import Any

from bench.knowledge.run import baselines
from bench.tables.common import (
    ARROW,
    DASH,
    ROOT,
    Row,
    X,
    load,
    ms,
    provenance,
    suite,
    suite_provenance,
    times,
)

QUERIES = ("instances", "operator", "ask")


def knowledge_rows() -> list[Row]:
    r = suite("knowledge")
    return [*_query_rows(r), *_floor_rows(r), *_baseline_rows(r), *_ingest_rows(r)]


def _floor_rows(r: dict[str, Any]) -> list[Row]:
    """What the same queries cost Prolog alone, and the least over Zenoh that leaves."""
    local = r.get("queries_in_process")
    if local is None:
        return []
    floor, ping = r["zenoh_floor"]["p50_ms"], r["queries"]["ping"]["p50_ms"]
    p50 = [local[n]["p50_ms"] for n in QUERIES]
    least = [(ping + v) / floor for v in p50]
    return [
        Row(
            "the same queries in process: Prolog and the queue to its thread, p50 (instances / "
            "operator / ask)",
            f"{' / '.join(ms(v) for v in p50)} ms; with ping's round trip over Zenoh (a Python "
            f"handler, no Prolog: {ping / floor:.2f}{X} the floor) at the least "
            f"{min(least):.2f}{DASH}{max(least):.2f}{X} the floor",
            f"issue 28 target p50 ≤ 1.3{X} the floor: "
            + (
                "**not met**, and not within reach of this design"
                if min(least) > 1.3
                else "in reach"
            ),
            suite_provenance(),
        )
    ]


def _p50(r: dict[str, Any]) -> list[float]:
    return [r["queries"][n]["p50_ms"] for n in QUERIES]


def _query_rows(r: dict[str, Any]) -> list[Row]:
    floor = r["zenoh_floor"]["p50_ms"]
    p50, p99 = _p50(r), [r["queries"][n]["p99_ms"] for n in QUERIES]
    upd, local = r["update_requery"]["p50_ms"], r["update_requery_in_process"]["p50_ms"]
    hermit = r.get("hermit_update")
    return [
        Row(
            "knowledge query over Zenoh, p50 (instances / operator / ask)",
            f"{' / '.join(ms(v) for v in p50)} ms",
            f"Zenoh round-trip floor {ms(floor)} ms ({min(p50) / floor:.1f}{DASH}"
            f"{max(p50) / floor:.1f}{X}); target p50 ≤ 1 ms",
            suite_provenance(),
        ),
        Row(
            "knowledge query over Zenoh, p99",
            f"{' / '.join(ms(v) for v in p99)} ms",
            "target ≤ 3 ms",
            suite_provenance(),
        ),
        Row(
            "one ABox update + re-query",
            f"{ms(local)} ms in process, {ms(upd)} ms over Zenoh",
            f"owlready2 + HermiT (a cold Java reasoner classifying the whole ontology per "
            f"update): {ms(hermit['p50_ms'])} ms {ARROW} {times(hermit['p50_ms'] / local)} / "
            f"{times(hermit['p50_ms'] / upd)} faster"
            if hermit
            else "owlready2 + HermiT: not installed",
            suite_provenance(),
        ),
    ]


def _baseline_rows(r: dict[str, Any]) -> list[Row]:
    """The in-process baselines beside artprof's times over Zenoh."""
    floor = r["zenoh_floor"]["p50_ms"]
    upd, local = r["update_requery"]["p50_ms"], r["update_requery_in_process"]["p50_ms"]
    instances, operator = _p50(r)[:2]
    return [
        Row(
            f"in-process baseline: {name} (same ontology and map, {triples:,.0f} triples)",
            f"update + re-query {ms(bu)} ms; instances {ms(bi)} ms; operator (direct or "
            f"superclass only, no similarity) {ms(bo)} ms",
            f"its time over artprof's (> 1: artprof faster): update + re-query "
            f"{times(bu / local)} in process, {times(bu / upd)} over Zenoh; instances "
            f"{times(bi / instances)} and operator {times(bo / operator)} of artprof over Zenoh "
            f"(floor {ms(floor)} ms)",
            suite_provenance(),
        )
        for name, triples, (bu, bi, bo) in baselines(r)
    ]


def _ingest_rows(r: dict[str, Any]) -> list[Row]:
    ing = r["ingest"]
    sizes = list(r["scaling"])
    base, big = r["scaling"][sizes[0]], r["scaling"][sizes[-1]]
    ratios = [big[n]["p50_ms"] / base[n]["p50_ms"] for n in QUERIES]
    return [
        Row(
            "detection ingest",
            f"{ing['detections_per_s']:,.0f} detections/s, {ing['lost']} of "
            f"{ing['published']:,} lost",
            "target ≥ 2,000/s",
            suite_provenance(),
        ),
        Row(
            f"query latency at {int(sizes[-1]) // 1000}k vs {int(sizes[0]) // 1000}k ABox triples",
            f"{min(ratios):.2f}{DASH}{max(ratios):.2f}{X}",
            f"target ≤ 2{X}",
            suite_provenance(),
        ),
    ]


def load_rows() -> list[Row]:
    r = suite("load")
    loaded = r["loaded"]
    return [
        Row(
            f"{r['clients']} clients {X} {r['queries_per_client']:,} queries at once",
            f"{r['errors']} errors, {r['queries_per_s']:,.0f} queries/s, p50 "
            f"{loaded['p50_ms']:.1f} ms, p99 {loaded['p99_ms']:.1f} ms",
            f"single client p50 {r['single_client']['p50_ms']:.2f} ms",
            suite_provenance(),
        )
    ]


SOAK = ROOT / "bench" / "load" / "soak_30min.json"
SOAK_CMD = "bench/load/run.py --out bench/load/soak_30min.json soak --minutes 30"


def soak_rows() -> list[Row]:
    r = load(SOAK)
    flat = ", ".join(
        f"{k.lower()} {v:+,.0f}/h" for k, v in sorted(r["prolog_slopes_per_hour"].items())
    )
    slope = r["rss_slope_mb_per_hour"]
    return [
        Row(
            f"detection stream at {r['rate_hz']:.0f} Hz for {r['seconds'] / 60:.0f} min",
            f"{r['published']:,} published, {r['ingested']:,} ingested; knowledge RSS "
            f"{r['rss_mb_first']:.0f} {ARROW} {r['rss_mb_max']:.0f} MB, slope {slope:.1f} MB/h "
            f"after warm-up; inside Prolog {flat}",
            "no growth wanted: **not met** (`docs/knowledge.md`)"
            if slope > 10
            else "no growth wanted (≤ 10 MB/h): met; a per-call leak fixed 2026-12-20 "
            "(`docs/knowledge.md`)",
            provenance(SOAK, SOAK_CMD),
        )
    ]
