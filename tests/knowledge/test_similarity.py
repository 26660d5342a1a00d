"""Operation similarity (paper 4.3) reproduces Tables 3 and 4."""

from __future__ import annotations

import pytest

from tests.helpers.kb import KB
from tests.helpers.kb_world import SCENE_MAP, batch, detection, state

TABLE_3 = {
    ("Apple", "Apple"): 1.0,
    ("Apple", "Orange"): 0.95,
    ("Apple", "WaterBottle"): 0.14,
    ("Apple", "MilkBottle"): 0.23,
    ("Orange", "Orange"): 1.0,
    ("Orange", "WaterBottle"): 0.14,
    ("Orange", "MilkBottle"): 0.23,
    ("WaterBottle", "WaterBottle"): 1.0,
    ("WaterBottle", "MilkBottle"): 0.77,
    ("MilkBottle", "MilkBottle"): 1.0,
}


@pytest.mark.parametrize(("pair", "expected"), TABLE_3.items())
def test_table_3(kb: KB, pair: tuple[str, str], expected: float) -> None:
    a, b = pair
    forward = kb("similarity", {"a": a, "b": b})
    backward = kb("similarity", {"a": b, "b": a})
    assert round(forward["similarity"], 2) == expected
    assert forward["similarity"] == pytest.approx(backward["similarity"])


def test_scores_follow_tables_1_and_2(kb: KB) -> None:
    scores = kb("similarity", {"a": "Apple", "b": "WaterBottle"})["scores"]
    # category differs (0), sphere vs cylinder (-4), fruit vs plastic (-1), 512 vs 720 cm^3 (-1),
    # length 8 vs 6 = 1d (+1), width 8 vs 6 = 2d (0), height 8 vs 20 = 12d (-1)
    assert scores == {
        "category": 0,
        "shape": -4,
        "material": -1,
        "volume": -1,
        "length": 1,
        "width": 0,
        "height": -1,
    }


@pytest.mark.parametrize(
    ("obj", "operator", "exact"),
    [
        ("Orange", "pickingUpOrange", True),
        ("Cup", "pickingUpCup", True),
        ("Football", "pickingUpFootball", True),
        ("Apple", "pickingUpOrange", False),
        ("WaterBottle", "pickingUpCup", False),
        ("Watermelon", "pickingUpFootball", False),
    ],
)
def test_table_4_operators(kb: KB, obj: str, operator: str, exact: bool) -> None:
    reply = kb("operator", {"action": "PickingUpAnObject", "object": obj})
    assert reply["operator"] == operator
    assert reply["exact"] is exact
    assert reply["service_name"] == "executor/action/pick_up"
    sims = [c["similarity"] for c in reply["candidates"]]
    assert sims == sorted(sims, reverse=True)


def test_operator_of_a_superclass_is_used_without_similarity(kb: KB) -> None:
    reply = kb("operator", {"action": "PuttingDownAnObject", "object": "Apple"})
    assert reply["operator"] == "puttingDownObject"
    assert reply["exact"] is True


def test_perceived_instance_uses_its_measured_size(kb: KB) -> None:
    kb("map", SCENE_MAP)
    kb("state", state())
    # a water bottle measured as 6 x 6 x 20 cm, and a big one of 10 x 10 x 30 cm
    kb(
        "ingest",
        batch(
            detection("WaterBottle", (1.0, 0.0, 0.5), (0.06, 0.06, 0.20)),
            detection("WaterBottle", (1.0, 0.6, 0.5), (0.10, 0.10, 0.30)),
        ),
    )
    ids = sorted(i["id"] for i in kb("instances", {"class": "WaterBottle"})["instances"])
    assert ids == ["water_bottle_1", "water_bottle_2"]
    small = kb("similarity", {"a": "water_bottle_1", "b": "Cup"})
    big = kb("similarity", {"a": "water_bottle_2", "b": "Cup"})
    assert round(small["similarity"], 2) == 0.77
    assert big["similarity"] < small["similarity"]
    assert (
        kb("operator", {"action": "PickingUpAnObject", "object": "water_bottle_1"})["operator"]
        == "pickingUpCup"
    )
