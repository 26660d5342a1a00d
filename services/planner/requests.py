"""Build an executor request from what the knowledge base resolved for an action instance.

The operator names the request type (`serviceReq`, a Struct in `schemas.executor`); its fields
are filled by name from the action's roles, the same way for every action and scene:

- `target`: the place the action goes to or puts onto, when it is a map entity (`plate_1`);
- `spot_xy_m`: with `target`, the free spot on it the knowledge base chose beside what
  already stands there;
- `view_xy_m`: with `target`, the part of a surface a look is to see (what earlier looks left
  uncovered);
- `position_m`: where the action's object is (or, with no object and no map target, its place);
  a put-down without a map target aims at the top of its place (a plate seen off the map);
- `<something>_id` (`box_id`, `drawer_id`, `place_id`): the individual the action acts on (its
  object, else the place it goes to: a charger);
- `grasp`: the operator's parameters (`opening_m`, ...) that the grasp type has;
- `object_size_m`: the object's size as the knowledge base knows it (perception's measurement);
- `object_class`: the object's class, for an executor that knows what it grasps;
- `object_id`, `operator`: for the record.
"""

from __future__ import annotations

from typing import Any

import msgspec

from schemas import executor as ex
from schemas import knowledge_planning as kp


class RequestBuildError(Exception):
    """The operator names a request type that does not exist, or a needed role is unresolved."""


def request_type(name: str) -> type[msgspec.Struct]:
    """The executor request Struct an operator's `serviceReq` names."""
    candidate = getattr(ex, name, None)
    if isinstance(candidate, type) and issubclass(candidate, msgspec.Struct):
        return candidate
    known = sorted(n for n in dir(ex) if n.endswith("Request"))
    raise RequestBuildError(f"serviceReq {name!r} is not an executor request; known: {known}")


def _position(
    struct: type[msgspec.Struct], obj: kp.Binding | None, place: kp.Binding | None
) -> list[float]:
    """Where an action without a map target goes: a put-down to the top of its place (known
    by position: a plate seen elsewhere than the map puts it), anything else to its object,
    else to its place."""
    if struct is ex.PutDownRequest and place is not None and place.position_m is not None:
        x, y, z = place.position_m
        top = z + place.size_m[2] / 2 if place.size_m is not None else z
        return [x, y, top]
    located = obj if obj is not None and obj.position_m is not None else place
    if located is None or located.position_m is None:
        named = obj or place
        missing = named.value if named is not None else "the action's object"
        raise RequestBuildError(f"no known position for {missing}")
    return list(located.position_m)


def build_request(resolved: kp.ResolveReply) -> dict[str, Any]:
    """The JSON object to send to the operator's executor key."""
    assert resolved.operator is not None
    operator = resolved.operator
    struct = request_type(operator.service_req)
    obj = resolved.roles.get("objectActedOn")
    place = resolved.roles.get("toLocation")
    fields = {f.encode_name: f for f in msgspec.structs.fields(struct)}
    request: dict[str, Any] = {}
    if "target" in fields and place is not None and place.entity and place.source == "map":
        request["target"] = place.entity
    if "spot_xy_m" in fields and "target" in request and place and place.spot_xy_m:
        request["spot_xy_m"] = list(place.spot_xy_m)
    if "view_xy_m" in fields and "target" in request and place and place.view_xy_m:
        request["view_xy_m"] = list(place.view_xy_m)
    if "position_m" in fields and "target" not in request:
        request["position_m"] = _position(struct, obj, place)
    acted_on = obj if obj is not None and obj.entity else place  # a charge acts on its place
    for name in fields:
        if name.endswith("_id") and name != "object_id" and acted_on and acted_on.entity:
            request[name] = acted_on.entity
    if "object_size_m" in fields and obj is not None and obj.size_m is not None:
        request["object_size_m"] = list(obj.size_m)
    if "object_id" in fields and obj is not None and obj.entity:
        request["object_id"] = obj.entity
    if "object_class" in fields and obj is not None and obj.cls:
        request["object_class"] = obj.cls
    if "operator" in fields:
        request["operator"] = operator.operator
    if "grasp" in fields and operator.parameters:
        grasp_type = fields["grasp"].type
        grasp_fields: set[str] = set()
        if isinstance(grasp_type, type) and issubclass(grasp_type, msgspec.Struct):
            grasp_fields = {f.encode_name for f in msgspec.structs.fields(grasp_type)}
        grasp = {k: v for k, v in operator.parameters.items() if k in grasp_fields}
        if grasp:
            request["grasp"] = grasp
    try:
        msgspec.convert(request, struct)
    except msgspec.ValidationError as exc:
        raise RequestBuildError(f"{operator.service_req} from {resolved.action}: {exc}") from exc
    return request
