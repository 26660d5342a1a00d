"""Every operator in the ontology names an executor key and request type that exist."""

from __future__ import annotations

import msgspec
import pytest

from schemas import executor as ex
from schemas import knowledge as kn
from schemas import knowledge_planning as kp
from services.planner.requests import RequestBuildError, build_request, request_type
from tests.helpers.kb import KB

EXECUTOR_KEYS = {getattr(ex, n) for n in dir(ex) if n.endswith("_KEY")}


def test_operators_name_real_executor_keys_and_requests(kb: KB) -> None:
    goal = (
        "rdf(Op, rdf:type, ap:'Algorithm'), rdf(Op, ap:serviceName, literal(K)), "
        "rdf(Op, ap:serviceReq, literal(R))"
    )
    rows = kb("ask", {"goal": goal})["solutions"]
    assert len(rows) >= 7
    for row in rows:
        assert row["K"] in EXECUTOR_KEYS, row
        assert issubclass(request_type(row["R"]), msgspec.Struct)


def resolved_pick_up(apple: kp.Binding, operator: str) -> kp.ResolveReply:
    """`PickingUpAnObject_001` resolved: `apple` the object it acts on, by `operator`."""
    return kp.ResolveReply(
        action="PickingUpAnObject_001",
        cls="PickingUpAnObject",
        roles={"objectActedOn": apple},
        operator=kn.OperatorInfo(
            operator=operator, service_name=ex.PICK_UP_KEY, service_req="PickUpRequest"
        ),
    )


def test_unknown_request_type_lists_the_known_ones() -> None:
    with pytest.raises(RequestBuildError, match="PickUpRequest"):
        request_type("TeleportRequest")


def test_a_pick_up_without_a_located_object_is_not_sent() -> None:
    resolved = resolved_pick_up(kp.Binding(value="Apple", entity=None), "pickingUpOrange")
    with pytest.raises(RequestBuildError, match="no known position for Apple"):
        build_request(resolved)


def test_a_pick_up_carries_the_objects_size_the_knowledge_base_has() -> None:
    apple = kp.Binding(
        value="Apple",
        entity="apple_1",
        position_m=(1.0, 0.0, 0.45),
        size_m=(0.08, 0.08, 0.081),
        source="perception",
        cls="Apple",
    )
    resolved = resolved_pick_up(apple, "pickingUpApple")
    request = msgspec.convert(build_request(resolved), ex.PickUpRequest)
    assert request.object_class == "Apple"
    assert request.position_m == (1.0, 0.0, 0.45)
    assert request.object_size_m == (0.08, 0.08, 0.081)
    assert request.object_id == "apple_1"


def test_a_put_down_on_a_plate_seen_off_the_map_aims_at_its_top_not_at_the_held_object() -> None:
    """The plate someone carried to another table is known by where it was seen (source
    perception): the put-down goes there, onto its top, by position instead of by map id."""
    apple = kp.Binding(
        value="Apple", entity="apple_1", position_m=(0.2, 0.0, 0.7), source="perception"
    )
    plate = kp.Binding(
        value="Plate",
        entity="plate_1",
        position_m=(1.1, 0.1, 0.41),
        size_m=(0.22, 0.22, 0.02),
        source="perception",
    )
    resolved = kp.ResolveReply(
        action="PuttingDownAnObject_001",
        cls="PuttingDownAnObject",
        roles={"objectActedOn": apple, "toLocation": plate},
        operator=kn.OperatorInfo(
            operator="puttingDown", service_name=ex.PUT_DOWN_KEY, service_req="PutDownRequest"
        ),
    )
    request = msgspec.convert(build_request(resolved), ex.PutDownRequest)
    assert request.target is None
    assert request.position_m == pytest.approx((1.1, 0.1, 0.42))
    resolved.roles["toLocation"] = msgspec.structs.replace(plate, source="map")
    assert build_request(resolved)["target"] == "plate_1"
