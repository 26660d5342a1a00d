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
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import msgspec
import zenoh

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from bench.common import PREFIX, SCENE, knowledge_alone, percentiles_ms, write_results  # noqa: E402
from bench.stream import detections_publisher, publish_batch, wait_oranges_counted  # noqa: E402
from core import zenoh_helper as zh  # noqa: E402
from schemas import knowledge as kn  # noqa: E402
from schemas.common import full_key  # noqa: E402
from schemas.executor import STATE_KEY, WorldState  # noqa: E402
from schemas.perception import Detection, DetectionBatch  # noqa: E402


def timed(fn: Callable[[], object], n: int, warmup: int = 20) -> dict[str, float]:
    for _ in range(warmup):
        fn()
    samples = []
    for _ in range(n):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return percentiles_ms(samples)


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


def update_and_requery_in_process(n: int) -> dict[str, float]:
    """The same update and re-query on a Prolog worker in this process: the reasoning cost alone,
    measured like HermiT's below (both in-process, no network)."""
    from services.knowledge.prolog import PrologWorker
    from services.knowledge.service import BASE_ONTOLOGIES

    worker = PrologWorker()
    worker.start()
    try:
        for path in BASE_ONTOLOGIES:
            worker.call("load_ontology", {"path": str(path)})
        worker.call("map", SCENE)
        counter = iter(range(10**9))

        def once() -> None:
            k = next(counter)
            worker.call("ingest", moved_apple(k))
            reply = worker.call("instances", {"class": "Fruit"})
            assert reply["instances"][0]["stamp_s"] == float(k)

        return timed(once, n, warmup=5)
    finally:
        worker.close()


def hermit_update(runs: int) -> dict[str, float] | None:
    """owlready2 + HermiT: add the same apple individual, re-reason the whole ontology."""
    try:
        import owlready2
        import rdflib
    except ImportError:
        return None
    with tempfile.TemporaryDirectory() as tmp:
        owl_path = Path(tmp) / "artprof.owl"
        graph = rdflib.Graph().parse(ROOT / "ontology" / "artprof.ttl", format="turtle")
        graph.serialize(owl_path, format="xml")
        world = owlready2.World()
        onto = world.get_ontology(owl_path.as_uri()).load()
        ap = world.get_namespace("http://artprof.org/ontology#")
        samples = []
        for k in range(runs):
            t0 = time.perf_counter()
            with onto:
                apple = ap.Apple(f"apple_bench_{k}")
                apple.positionXM = [0.5]
                apple.positionYM = [0.0]
                apple.positionZM = [0.45]
                owlready2.sync_reasoner_hermit(world, infer_property_values=False, debug=0)
            _ = list(ap.Fruit.instances())
            samples.append(time.perf_counter() - t0)
        return percentiles_ms(samples)


AP = "http://artprof.org/ontology#"
POSITION = "OPTIONAL { ?i ap:positionXM ?x ; ap:positionYM ?y ; ap:positionZM ?z }"
FRUIT_BY_PATH = f"SELECT ?i ?x ?y ?z WHERE {{ ?i rdf:type/rdfs:subClassOf* ap:Fruit . {POSITION} }}"
FRUIT_BY_CLOSURE = f"SELECT ?i ?x ?y ?z WHERE {{ ?i rdf:type ap:Fruit . {POSITION} }}"
OPERATOR_QUERY = """SELECT ?op WHERE {
    ?op rdf:type ap:Algorithm ; ap:operatorAction ?a ; ap:objectActedOn ?o .
    ap:PickingUpAnObject rdfs:subClassOf* ?a . ap:Orange rdfs:subClassOf* ?o }"""


def rdflib_baseline(n: int, closure: bool) -> dict[str, dict[str, float]] | None:
    """The in-process store a Python user would pick: rdflib over the same ontology and ABox
    (the bench map's entities and one apple), timing an update (the apple's new position, as a
    detection moves it) with the instances-of-Fruit query that must see it, and the two queries
    alone (the instances with their positions, as artprof's instances reply carries them, though
    artprof's also carries size, visibility and more). With `closure`, owlrl's RDFS closure is
    recomputed after every update and the query reads the inferred types; without, a SPARQL
    property path walks `subClassOf*` at query time.

    The operator query asks for picking up an Orange, which has an operator of its own: the
    baseline finds an action's and object's operator directly or through superclasses, and has no
    counterpart of artprof's similarity fallback (the Apple that artprof's operator query asks
    for has no operator of its own), so the baseline does less work than artprof here.
    """
    try:
        import owlrl
        import rdflib
        from rdflib.plugins.sparql import prepareQuery
    except ImportError:
        return None
    ap = rdflib.Namespace(AP)
    graph = rdflib.Graph().parse(ROOT / "ontology" / "artprof.ttl", format="turtle")
    for entity in SCENE.entities:
        graph.add((ap[entity.id], rdflib.RDF.type, ap[entity.cls]))
    apple = ap["apple_1"]
    graph.add((apple, rdflib.RDF.type, ap.Apple))
    for prop, value in (("positionYM", 0.0), ("positionZM", 0.45)):
        graph.add((apple, ap[prop], rdflib.Literal(value, datatype=rdflib.XSD.double)))
    ns = {"ap": ap, "rdf": rdflib.RDF, "rdfs": rdflib.RDFS}
    fruit = prepareQuery(FRUIT_BY_CLOSURE if closure else FRUIT_BY_PATH, initNs=ns)
    operator = prepareQuery(OPERATOR_QUERY, initNs=ns)
    reason = owlrl.DeductiveClosure(owlrl.RDFS_Semantics)
    if closure:
        reason.expand(graph)
    counter = iter(range(10**9))

    def update() -> None:
        x = rdflib.Literal(float(next(counter)), datatype=rdflib.XSD.double)
        graph.set((apple, ap.positionXM, x))
        if closure:
            reason.expand(graph)
        found = {row[0] for row in graph.query(fruit) if isinstance(row, tuple)}
        assert apple in found and graph.value(apple, ap.positionXM) == x

    def fruits() -> None:
        assert any(isinstance(row, tuple) and row[0] == apple for row in graph.query(fruit))

    def op() -> None:
        assert len(graph.query(operator)) >= 1

    runs = max(3, n // 20) if closure else n
    return {
        "update_requery": timed(update, runs, warmup=2),
        "instances": timed(fruits, n, warmup=5),
        "operator": timed(op, n, warmup=5),
        "triples": {"n": float(len(graph))},
    }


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
    for name, q in r["queries"].items():
        print(
            f"{name:<10} p50 {q['p50_ms']:.3f} ms  p99 {q['p99_ms']:.3f} ms  "
            f"({q['p50_ms'] / floor:.2f}x the floor)"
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
