"""Knowledge-service benchmark: query latency over Zenoh against the round-trip floor, ABox update
against two baselines (owlready2 + HermiT, a cold Java reasoner classifying the whole ontology per
update; and the in-process store a Python user would pick, rdflib with SPARQL property paths or
with owlrl's RDFS closure), detection ingest rate, and latency as the ABox grows.

    .venv/bin/python bench/knowledge/run.py [--quick] [--out results.json]

Prints figures and ratios; nothing here asserts an absolute time.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from functools import partial
from pathlib import Path
from typing import Any

import msgspec
import zenoh

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.common import PREFIX, SCENE, knowledge_alone, timed, write_results  # noqa: E402
from bench.knowledge.baselines import hermit_update, rdflib_baseline  # noqa: E402
from bench.stream import detections_publisher, publish_batch, wait_oranges_counted  # noqa: E402
from core import zenoh_helper as zh  # noqa: E402
from schemas import knowledge as kn  # noqa: E402
from schemas.common import full_key  # noqa: E402
from schemas.executor import STATE_KEY, WorldState  # noqa: E402
from schemas.perception import Detection, DetectionBatch  # noqa: E402


class Client:
    """Typed calls to the knowledge service from this process (a Zenoh client of the router)."""

    def __init__(self, session: zenoh.Session) -> None:
        self.session = session

    def call(self, suffix: str, request: Any, reply_type: type[Any]) -> Any:
        return zh.call(self.session, full_key(PREFIX, suffix), request, reply_type, timeout_s=30)


def zenoh_floor(port: int, n: int) -> dict[str, float]:
    """Round trip through the same router to a queryable that answers a constant."""
    a = zh.open_session(zh.client_options(port))
    b = zh.open_session(zh.client_options(port))
    pong = b'{"ok":true}'
    queryable = a.declare_queryable(
        "bench/echo", lambda q: q.reply(q.key_expr, pong, encoding=zenoh.Encoding.APPLICATION_JSON)
    )
    token = zh.declare_alive(a, "bench", "echo")
    try:
        zh.wait_alive(b, "bench", ["echo"], timeout_s=10)
        return timed(lambda: zh.call(b, "bench/echo", {}, dict), n)
    finally:
        token.undeclare()
        queryable.undeclare()
        a.close()
        b.close()


def publish_detection(
    session: zenoh.Session, label: str, position_m: tuple[float, float, float]
) -> None:
    batch = DetectionBatch(
        stamp_s=0.0, camera="bench", detections=[Detection(label, 0.9, (0, 0, 1, 1), position_m)]
    )
    publish_batch(session, batch)


def moved_apple(k: int) -> DetectionBatch:
    """Detection `k` of the apple the update benchmarks move: stamp `k`, a millimetre further
    along x each time (50 places in turn)."""
    return DetectionBatch(
        stamp_s=float(k),
        camera="robot",
        detections=[Detection("Apple", 0.9, (0, 0, 1, 1), (0.5 + 0.001 * (k % 50), 0.0, 0.45))],
    )


def query_latency(client: Client, n: int, cls: str = "Fruit") -> dict[str, dict[str, float]]:
    return {
        "ping": timed(lambda: client.call(kn.PING_KEY, {}, dict), n),
        "instances": timed(
            lambda: client.call(kn.INSTANCES_KEY, kn.InstancesRequest(cls=cls), kn.InstancesReply),
            n,
        ),
        "operator": timed(
            lambda: client.call(
                kn.OPERATOR_KEY, kn.OperatorRequest("PickingUpAnObject", "Apple"), kn.OperatorReply
            ),
            n,
        ),
        "ask": timed(
            lambda: client.call(
                kn.ASK_KEY, kn.AskRequest("subclass_of(X, ap:'Fruit')"), kn.AskReply
            ),
            n,
        ),
    }


def update_and_requery(client: Client, n: int) -> dict[str, float]:
    """One ABox update (a new detection of an apple) and the instance query that sees it."""
    counter = iter(range(10**9))

    def once() -> None:
        k = next(counter)
        publish_batch(client.session, moved_apple(k))
        while True:
            reply = client.call(
                kn.INSTANCES_KEY, kn.InstancesRequest(cls="Apple"), kn.InstancesReply
            )
            if reply.instances and reply.instances[0].stamp_s == float(k):
                return

    return timed(once, n, warmup=5)


@contextmanager
def prolog_in_process() -> Iterator[Any]:
    """A Prolog worker in this process with the ontology and `SCENE`, as the service holds them."""
    from services.knowledge.prolog import PrologWorker
    from services.knowledge.service import BASE_ONTOLOGIES

    worker = PrologWorker()
    worker.start()
    try:
        for path in BASE_ONTOLOGIES:
            worker.call("load_ontology", {"path": str(path)})
        worker.call("map", SCENE)
        worker.call("state", WorldState(stamp_s=0.0, base_x_m=0.0, base_y_m=0.0, base_yaw_rad=0.0))
        yield worker
    finally:
        worker.close()


def update_and_requery_in_process(n: int) -> dict[str, float]:
    """The same update and re-query on a Prolog worker in this process: the reasoning cost alone,
    measured like HermiT's below (both in-process, no network)."""
    with prolog_in_process() as worker:
        counter = iter(range(10**9))

        def once() -> None:
            k = next(counter)
            worker.call("ingest", moved_apple(k))
            reply = worker.call("instances", {"class": "Fruit"})
            assert reply["instances"][0]["stamp_s"] == float(k)

        return timed(once, n, warmup=5)


def queries_in_process(n: int) -> dict[str, dict[str, float]]:
    """The queries of `query_latency` on a Prolog worker in this process, through its queue as
    the service calls it (`PrologWorker.submit`), without Zenoh or the reply's decoding: what the
    service's own Python cannot make shorter."""
    requests = {
        "instances": ("instances", kn.InstancesRequest(cls="Fruit")),
        "operator": ("operator", kn.OperatorRequest("PickingUpAnObject", "Apple")),
        "ask": ("ask", kn.AskRequest("subclass_of(X, ap:'Fruit')")),
    }
    with prolog_in_process() as worker:
        out = {}
        for name, (api, request) in requests.items():
            out[name] = timed(partial(_submit, worker, api, msgspec.json.encode(request)), n)
        return out


def _submit(worker: Any, api: str, payload: bytes) -> bytes:
    reply: bytes = worker.submit(api, payload).result()
    return reply


def ingest_rate(client: Client, total: int, per_batch: int = 10) -> dict[str, float]:
    """Publish `total` detections as fast as the stream takes them; count what the ABox holds."""
    objects = 100
    frames = total // per_batch
    publisher = detections_publisher(client.session)
    encoder = msgspec.json.Encoder()
    t0 = time.perf_counter()
    for f in range(frames):
        dets = []
        for j in range(per_batch):
            obj = (f * per_batch + j) % objects
            dets.append(Detection("Orange", 0.9, (0, 0, 1, 1), (10.0 + obj, 10.0, 0.4)))
        batch = DetectionBatch(stamp_s=1000.0 + f, camera="bench", detections=dets)
        publisher.put(encoder.encode(batch), encoding=zenoh.Encoding.APPLICATION_JSON)
    count = wait_oranges_counted(
        client.session, frames * per_batch, timeout_s=300, poll_s=0.05, goal_timeout_s=10
    )
    elapsed = time.perf_counter() - t0
    publisher.undeclare()
    return {
        "published": frames * per_batch,
        "ingested": count,
        "lost": frames * per_batch - count,
        "detections_per_s": count / elapsed,
        "elapsed_s": elapsed,
    }


def abox_triples(client: Client) -> int:
    graphs = "[map, perception, state, tasks, user]"
    goal = f"aggregate_all(count, (member(G, {graphs}), rdf(_, _, _, G)), N)"
    return int(
        client.call(kn.ASK_KEY, kn.AskRequest(goal=goal, timeout_s=10), kn.AskReply).solutions[0][
            "N"
        ]
    )


def grow_abox(client: Client, target: int) -> int:
    """Tell cups (4 triples each) until the ABox holds about `target` triples."""
    have = abox_triples(client)
    start = have
    k = start
    while have < target:
        triples = []
        for _ in range(min(250, (target - have) // 4 + 1)):
            s = f"ap:cup_fill_{k}"
            k += 1
            triples += [
                kn.Triple(s, "rdf:type", "ap:Cup"),
                kn.Triple(s, "ap:positionXM", float(k % 97)),
                kn.Triple(s, "ap:positionYM", float(k % 89)),
                kn.Triple(s, "ap:positionZM", 0.4),
            ]
        client.call(kn.TELL_KEY, kn.TellRequest(triples), kn.TellReply)
        have += len(triples)
    return abox_triples(client)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawTextHelpFormatter
    )
    parser.add_argument("--quick", action="store_true", help="a short smoke run (CI)")
    parser.add_argument("--out", type=Path, default=None, help="write the results as JSON")
    ns = parser.parse_args(argv)
    n = 200 if ns.quick else 2000
    results: dict[str, Any] = {"quick": ns.quick}
    with knowledge_alone() as launcher:
        assert launcher.session is not None
        client = Client(launcher.session)
        zh.publish_json(
            launcher.session.declare_publisher(full_key(PREFIX, STATE_KEY)),
            WorldState(stamp_s=0.0, base_x_m=0.0, base_y_m=0.0, base_yaw_rad=0.0),
        )
        results["zenoh_floor"] = zenoh_floor(launcher.config.port, n)
        results["queries"] = query_latency(client, n)
        results["queries_in_process"] = queries_in_process(n)
        results["update_requery"] = update_and_requery(client, 50 if ns.quick else 300)
        results["update_requery_in_process"] = update_and_requery_in_process(
            50 if ns.quick else 300
        )
        results["hermit_update"] = hermit_update(2 if ns.quick else 5)
        results["rdflib_paths"] = rdflib_baseline(20 if ns.quick else 200, closure=False)
        results["rdflib_owlrl"] = rdflib_baseline(20 if ns.quick else 200, closure=True)
        results["ingest"] = ingest_rate(client, 2000 if ns.quick else 20000)
        # a fresh world with one apple, then the ABox grows with unrelated objects
        client.call(kn.MAP_KEY, SCENE, kn.MapReply)
        publish_detection(launcher.session, "Apple", (0.5, 0.0, 0.45))
        scaling = {}
        for target in [1_000, 10_000] + ([] if ns.quick else [100_000]):
            triples = grow_abox(client, target)
            scaling[str(target)] = {
                "abox_triples": triples,
                **query_latency(client, n // 2, "Apple"),
            }
        results["scaling"] = scaling
    report(results)
    write_results(ns.out, results)
    return 0


BASELINES = {
    "rdflib_paths": "rdflib, SPARQL `subClassOf*` paths at query time",
    "rdflib_owlrl": "rdflib + owlrl's RDFS closure recomputed per update",
}
"""The in-process baselines' result keys and names."""


def baselines(r: dict[str, Any]) -> list[tuple[str, float, tuple[float, float, float]]]:
    """(name, triples, p50 ms of update + re-query, instances, operator) of each baseline run."""
    return [
        (
            name,
            r[key]["triples"]["n"],
            tuple(r[key][k]["p50_ms"] for k in ("update_requery", "instances", "operator")),
        )
        for key, name in BASELINES.items()
        if r.get(key) is not None
    ]


def report(r: dict[str, Any]) -> None:
    floor = r["zenoh_floor"]["p50_ms"]
    print(
        f"zenoh round-trip floor (same router)  p50 {floor:.3f} ms  "
        f"p99 {r['zenoh_floor']['p99_ms']:.3f} ms"
    )
    ping = r["queries"]["ping"]["p50_ms"]
    for name, q in r["queries"].items():
        print(
            f"{name:<10} p50 {q['p50_ms']:.3f} ms  p99 {q['p99_ms']:.3f} ms  "
            f"({q['p50_ms'] / floor:.2f}x the floor)"
        )
        local = r.get("queries_in_process", {}).get(name)
        if local is not None:
            print(
                f"{'':<10} in process (Prolog and its queue) p50 {local['p50_ms']:.3f} ms: with "
                f"ping's round trip (a Python handler, no Prolog) "
                f"{(ping + local['p50_ms']) / floor:.2f}x the floor at the least"
            )
    upd = r["update_requery"]
    local = r["update_requery_in_process"]
    print(
        f"ABox update + re-query over Zenoh  p50 {upd['p50_ms']:.3f} ms  p99 {upd['p99_ms']:.3f} ms"
    )
    print(
        f"ABox update + re-query in process  p50 {local['p50_ms']:.3f} ms  "
        f"p99 {local['p99_ms']:.3f} ms"
    )
    if r["hermit_update"] is not None:
        h = r["hermit_update"]["p50_ms"]
        print(
            f"owlready2 + HermiT (a cold Java reasoner classifying the whole ontology per "
            f"update) p50 {h:.1f} ms  -> artprof "
            f"{h / local['p50_ms']:.0f}x faster in process, {h / upd['p50_ms']:.0f}x over Zenoh"
        )
    for name, triples, (bu, bi, bo) in baselines(r):
        print(
            f"{name} ({triples:.0f} triples; ratios are its time / artprof's, > 1: "
            f"artprof faster)  update + re-query p50 {bu:.2f} ms: {bu / local['p50_ms']:.2f}x "
            f"artprof in process, {bu / upd['p50_ms']:.2f}x artprof over Zenoh; instances p50 "
            f"{bi:.2f} ms: {bi / r['queries']['instances']['p50_ms']:.2f}x artprof over Zenoh, "
            f"{bi / floor:.2f}x the Zenoh floor; operator p50 {bo:.2f} ms: "
            f"{bo / r['queries']['operator']['p50_ms']:.2f}x artprof over Zenoh, "
            f"{bo / floor:.2f}x the floor"
        )
    ing = r["ingest"]
    print(
        f"detection ingest  {ing['detections_per_s']:.0f} detections/s, "
        f"{ing['ingested']}/{ing['published']} ingested, {ing['lost']} lost"
    )
    sizes = list(r["scaling"])
    base = r["scaling"][sizes[0]]
    for size in sizes:
        s = r["scaling"][size]
        ratios = ", ".join(
            f"{k} {s[k]['p50_ms']:.3f} ms ({s[k]['p50_ms'] / base[k]['p50_ms']:.2f}x)"
            for k in ("instances", "operator", "ask")
        )
        print(f"ABox {s['abox_triples']:>7} triples: {ratios}")


if __name__ == "__main__":
    sys.exit(main())
