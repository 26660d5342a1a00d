"""Load and soak of the knowledge service.

    .venv/bin/python bench/load/run.py load [--clients 8] [--queries 10000]
    .venv/bin/python bench/load/run.py soak [--rate-hz 100] [--minutes 10]

`load`: N clients (each its own Zenoh session and thread) send queries at once; every reply is
checked; errors and latency percentiles are reported, with the single-client p50 of the same run
as the baseline. `soak`: the asynchronous detection stream at a fixed rate for a while; the
knowledge service's resident memory is sampled, and at the end every published detection must be
in the ABox. Both talk only to 127.0.0.1 and stop by themselves.
"""

from __future__ import annotations

import argparse
import sys
import threading
import time
from pathlib import Path
from typing import Any

import msgspec
import zenoh

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from artprof.system.launcher import Launcher  # noqa: E402
from bench.common import PREFIX, knowledge_alone, percentiles_ms, write_results  # noqa: E402
from bench.stream import detections_publisher, wait_oranges_counted  # noqa: E402
from core import zenoh_helper as zh  # noqa: E402
from schemas import knowledge as kn  # noqa: E402
from schemas.common import full_key  # noqa: E402
from schemas.perception import Detection, DetectionBatch  # noqa: E402

QUERIES: list[tuple[str, Any, type[Any]]] = [
    (kn.INSTANCES_KEY, kn.InstancesRequest(cls="Fruit"), kn.InstancesReply),
    (kn.OPERATOR_KEY, kn.OperatorRequest("PickingUpAnObject", "Apple"), kn.OperatorReply),
    (kn.SIMILARITY_KEY, kn.SimilarityRequest("Apple", "WaterBottle"), kn.SimilarityReply),
    (kn.ASK_KEY, kn.AskRequest("subclass_of(X, ap:'Fruit')"), kn.AskReply),
]


def client_loop(port: int, n: int, latencies: list[float], errors: list[str]) -> None:
    session = zh.open_session(zh.client_options(port))
    try:
        for i in range(n):
            suffix, request, reply_type = QUERIES[i % len(QUERIES)]
            t0 = time.perf_counter()
            try:
                reply = zh.call(session, full_key(PREFIX, suffix), request, reply_type, 30)
                if reply_type is kn.SimilarityReply and round(reply.similarity, 2) != 0.14:
                    errors.append(f"wrong similarity {reply.similarity}")
            except (zh.RemoteError, zh.NoReplyError, msgspec.MsgspecError) as exc:
                errors.append(str(exc))
            latencies.append(time.perf_counter() - t0)
    finally:
        session.close()


def load(launcher: Launcher, clients: int, queries: int) -> dict[str, Any]:
    port = launcher.config.port
    single: list[float] = []
    errors: list[str] = []
    client_loop(port, min(500, queries), single, errors)
    per_client: list[list[float]] = [[] for _ in range(clients)]
    threads = [
        threading.Thread(target=client_loop, args=(port, queries, per_client[k], errors))
        for k in range(clients)
    ]
    t0 = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    elapsed = time.perf_counter() - t0
    everything = [x for lat in per_client for x in lat]
    result: dict[str, Any] = {
        "clients": clients,
        "queries_per_client": queries,
        "errors": len(errors),
        "first_errors": errors[:5],
        "single_client": percentiles_ms(single),
        "loaded": percentiles_ms(everything),
        "queries_per_s": len(everything) / elapsed,
    }
    base = result["single_client"]["p50_ms"]
    print(
        f"load: {clients} clients x {queries} queries: {result['errors']} errors, "
        f"{result['queries_per_s']:.0f} queries/s, p50 {result['loaded']['p50_ms']:.2f} ms, "
        f"p99 {result['loaded']['p99_ms']:.2f} ms (single client p50 {base:.2f} ms: "
        f"{result['loaded']['p50_ms'] / base:.1f}x under load)"
    )
    return result


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return float("nan")


PROLOG_PROBE = (
    "statistics(atoms, Atoms), aggregate_all(count, rdf(_, _, _), Triples), "
    "statistics(table_space_used, TableBytes), statistics(codes, Codes)"
)
"""What the soak samples inside the knowledge service beside its RSS: the atom table, the
triples, the tables' memory and the compiled clauses (a leak in any shows as a slope)."""


def slope_per_hour(samples: list[tuple[float, float]]) -> float:
    """Least-squares slope of (seconds, value) samples, per hour."""
    if len(samples) < 2:
        return 0.0
    n = len(samples)
    mt = sum(t for t, _ in samples) / n
    mv = sum(v for _, v in samples) / n
    var = sum((t - mt) ** 2 for t, _ in samples)
    if var == 0:
        return 0.0
    return 3600.0 * sum((t - mt) * (v - mv) for t, v in samples) / var


def prolog_probe(session: zenoh.Session) -> dict[str, float]:
    reply = zh.call(
        session, full_key(PREFIX, kn.ASK_KEY), kn.AskRequest(PROLOG_PROBE), kn.AskReply, 30
    )
    return {k: float(v) for k, v in reply.solutions[0].items()}


def soak(launcher: Launcher, rate_hz: float, seconds: float, objects: int = 5) -> dict[str, Any]:
    assert launcher.session is not None
    pid = launcher.children["knowledge"].pid
    publisher = detections_publisher(launcher.session)
    encoder = msgspec.json.Encoder()
    samples: list[tuple[float, float]] = []
    probes: list[tuple[float, dict[str, float]]] = []
    period = 1.0 / rate_hz
    started = time.monotonic()
    published = 0
    next_sample = started
    while (now := time.monotonic()) - started < seconds:
        dets = [
            Detection("Orange", 0.9, (0, 0, 1, 1), (5.0 + obj, 5.0 + 0.001 * (published % 7), 0.4))
            for obj in range(objects)
        ]
        batch = DetectionBatch(stamp_s=now - started, camera="soak", detections=dets)
        publisher.put(encoder.encode(batch), encoding=zenoh.Encoding.APPLICATION_JSON)
        published += len(dets)
        if now >= next_sample:
            samples.append((now - started, rss_mb(pid)))
            probes.append((now - started, prolog_probe(launcher.session)))
            next_sample = now + max(1.0, seconds / 60)
        time.sleep(max(0.0, started + (published / objects) * period - time.monotonic()))
    publisher.undeclare()
    ingested = wait_oranges_counted(
        launcher.session, published, timeout_s=120, poll_s=0.2, goal_timeout_s=2.0
    )
    samples.append((time.monotonic() - started, rss_mb(pid)))
    warm_from_s = min(30.0, seconds / 4)
    warm = [m for t, m in samples if t >= warm_from_s] or [m for _, m in samples]
    warm_samples = [(t, m) for t, m in samples if t >= warm_from_s] or samples
    warm_probes = [(t, p) for t, p in probes if t >= warm_from_s] or probes
    probe_slopes = {
        k: slope_per_hour([(t, p[k]) for t, p in warm_probes])
        for k in (warm_probes[0][1] if warm_probes else {})
    }
    result = {
        "rate_hz": rate_hz,
        "seconds": seconds,
        "published": published,
        "ingested": ingested,
        "lost": published - ingested,
        "rss_mb_first": samples[0][1],
        "rss_mb_warm_min": min(warm),
        "rss_mb_max": max(m for _, m in samples),
        "rss_growth_after_warmup_mb": max(warm) - min(warm),
        "rss_slope_mb_per_hour": slope_per_hour(warm_samples),
        "prolog_slopes_per_hour": probe_slopes,
        "samples": samples,
        "prolog_samples": probes,
    }
    print(
        f"soak: {rate_hz:.0f} Hz x {seconds:.0f} s: {published} detections published, "
        f"{ingested} ingested, {result['lost']} lost; "
        f"knowledge RSS {result['rss_mb_first']:.0f} MB -> max {result['rss_mb_max']:.0f} MB "
        "(growth after warm-up "
        f"{result['rss_growth_after_warmup_mb']:.1f} MB, slope "
        f"{result['rss_slope_mb_per_hour']:.1f} MB/h after {warm_from_s:.0f} s); per hour: "
        + ", ".join(f"{k} {v:+.0f}" for k, v in probe_slopes.items())
    )
    return result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    sub = parser.add_subparsers(dest="what", required=True)
    p_load = sub.add_parser("load")
    p_load.add_argument("--clients", type=int, default=8)
    p_load.add_argument("--queries", type=int, default=10_000)
    p_soak = sub.add_parser("soak")
    p_soak.add_argument("--rate-hz", type=float, default=100.0)
    p_soak.add_argument("--minutes", type=float, default=10.0)
    parser.add_argument("--out", type=Path, default=None)
    ns = parser.parse_args(argv)
    with knowledge_alone() as launcher:
        if ns.what == "load":
            result = load(launcher, ns.clients, ns.queries)
        else:
            result = soak(launcher, ns.rate_hz, ns.minutes * 60)
    write_results(ns.out, result)
    return 0


if __name__ == "__main__":
    sys.exit(main())
