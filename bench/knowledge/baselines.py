"""The knowledge benchmark's baselines: owlready2 + HermiT (a Java reasoner classifying the whole
ontology per update) and rdflib (SPARQL property paths, or owlrl's RDFS closure), over the same
ontology and ABox as artprof's knowledge service. All three are dev dependencies
(`pip install -e ".[dev]"`, which `scripts/setup.sh --dev` runs).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

import owlready2
import owlrl
import rdflib
from rdflib.plugins.sparql import prepareQuery

from bench.common import SCENE, percentiles_ms, timed

ROOT = Path(__file__).resolve().parents[2]


def hermit_update(runs: int) -> dict[str, float]:
    """owlready2 + HermiT: add the same apple individual, re-reason the whole ontology."""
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


def rdflib_baseline(n: int, closure: bool) -> dict[str, dict[str, float]]:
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
