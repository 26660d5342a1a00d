"""The OWL files: they parse, and HermiT (through owlready2) finds them consistent."""

from __future__ import annotations

import shutil
from pathlib import Path

import owlready2
import pytest
import rdflib

from services.knowledge.service import BASE_ONTOLOGY, ONTOLOGY_DIR

PAPER_NAMES = [
    "objectActedOn",
    "performedBy",
    "fromLocation",
    "fromState",
    "outputs",
    "toLocation",
    "toState",
    "preActors",
    "postActors",
    "operatorAction",
    "serviceName",
    "serviceReq",
    "serviceRes",
    "serviceSrv",
    "shapeOfObject",
    "materialOfObject",
    "latestDetection",
    "subAction",
]
CLASSES = [
    "Environment",
    "Object",
    "State",
    "Map",
    "Time",
    "Math",
    "Algorithm",
    "User",
    "Task",
    "Robot",
    "Capability",
    "Component",
    "RobotType",
    "Status",
    "Apple",
    "Orange",
    "Banana",
    "Cup",
    "Football",
    "WaterBottle",
    "Watermelon",
    "MilkBottle",
    "Plate",
    "Box",
    "Cabinet",
    "Drawer",
    "Table",
    "Fruit",
    "NavigatingTo",
    "PickingUpAnObject",
    "PuttingDownAnObject",
    "OpeningABox",
    "OpeningADrawer",
    "TakeAnAppleToPlate",
    "PuttingSomethingSomewhere",
]


def _rdfxml(tmp_path: Path) -> Path:
    graph = rdflib.Graph()
    for path in sorted(ONTOLOGY_DIR.glob("*.ttl")):
        graph.parse(path, format="turtle")
    out = tmp_path / "artprof.owl"
    graph.serialize(out, format="xml")
    return out


def test_the_paper_vocabulary_is_declared() -> None:
    graph = rdflib.Graph().parse(BASE_ONTOLOGY, format="turtle")
    ap = rdflib.Namespace("http://artprof.org/ontology#")
    owl = rdflib.OWL
    for name in PAPER_NAMES:
        kinds = set(graph.objects(ap[name], rdflib.RDF.type))
        assert kinds & {owl.ObjectProperty, owl.DatatypeProperty}, name
    for name in CLASSES:
        assert (ap[name], rdflib.RDF.type, owl.Class) in graph, name
    for name in ["pickingUpOrange", "pickingUpCup", "pickingUpFootball"]:
        assert (ap[name], rdflib.RDF.type, ap.Algorithm) in graph


@pytest.mark.slow
def test_hermit_finds_the_ontology_consistent(tmp_path: Path) -> None:
    if shutil.which("java") is None:
        pytest.skip("Java is not installed: HermiT cannot run")
    world = owlready2.World()
    onto = world.get_ontology(_rdfxml(tmp_path).as_uri()).load()
    with onto:
        owlready2.sync_reasoner_hermit(world, infer_property_values=False, debug=0)
    inconsistent = list(world.inconsistent_classes())
    assert inconsistent == []
    ap = world.get_namespace("http://artprof.org/ontology#")
    assert ap.Apple in ap.Fruit.descendants()
    assert ap.TakeAnAppleToPlate in ap.PuttingSomethingSomewhere.descendants()
