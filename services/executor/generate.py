"""Random rooms in the scene format, for measuring how the system does in rooms nobody wrote.

`generate_room(rng, name)` lays out the default room the way people furnish one: two or three
tables, a box and a cabinet with its drawer against the walls, their fronts to the room; a plate
on one table; the target apple where a person could leave it (on any table, in the box, in the
drawer, each open or closed), and distractor fruit and cups on the tables. Things on a table lie
within `WITHIN_EDGE_M` of its front or a side (the arm's reach from a free edge). The robot
starts on free floor anywhere, facing anywhere. Every room is checked by `check_layout` and
`check_reachable` (a path from the start to a stand-off of every piece of furniture, of the
plate and of every object on a table, with the drawers as they start and open) for no jitter and
for `JITTER_CHECKS` random jitter seeds, and drawn again until it passes. The layout itself
(no overlaps, inside the room, room in front of every box and cabinet) is checked once more with
every footprint grown by what the jitter can move it (`check_layout(any_jitter=True)`), so it
holds for every seed; things on a table keep their spacing and edge margin for the same reason.

`write_rooms(count, seed, out)` writes `room_NNN.toml` files and `index.json`: where each
room's target is (kind, parent, open or closed), the ground truth a benchmark scores against.
"""

from __future__ import annotations

import json
import math
import random
from collections.abc import Callable
from pathlib import Path
from typing import Any

import msgspec

from services.executor.generate_events import draw_events
from services.executor.layout import check_layout, check_reachable, drawer_openings_m
from services.executor.navigation import FloorPlan
from services.executor.standoffs import standoffs_for_point
from services.executor.workspace import PLACE_HALF_HEIGHT_M
from simulator.catalog import load_catalog
from simulator.compose import compose
from simulator.errors import SceneError
from simulator.scene import EntitySpec, RobotStart, Room, SceneFile

WALL_GAP_M = 0.09
"""Furniture stands this far from its wall (more than its jitter can move a corner: 3 cm on each
axis and 3 deg of yaw, `layout.jitter_slack_m`)."""
JITTER_CHECKS = 4
"""A room must lay out with no jitter and with this many jitter seeds drawn for it (at random,
not the benchmark's: a room must survive the jitter, not particular draws of it)."""
TARGET_PLACES = ("table", "box", "drawer")
WITHIN_EDGE_M = 0.28
"""Things on a table lie at most this far in from one of its free edges (the arm reaches 0.3 m
in, with perception's and the base's errors to spare; the back edge is against the wall)."""
DISTRACTORS = ("orange", "banana", "cup")
EDGE_MARGIN_M = 0.01
"""Things drawn onto a table top stay this far inside its edge, beyond their own radius (the
object jitter moves them 1 cm)."""
SPACING_M = 0.04
"""Least gap between the footprints of two things drawn onto one table top: layout's 1 cm
(`OBJECT_GAP_M`) plus twice the objects' 1 cm jitter, with 1 cm to spare."""
MAX_TRIES = 400
SPOT_TRIES = 20
"""Spots drawn on a table for an event before it counts as having none a stand-off reaches."""


def _against_wall(
    rng: random.Random, room: Room, depth_half_m: float, width_half_m: float
) -> tuple[float, float, float]:
    """A pose with the piece's back to a random wall and its front (local -x) to the room."""
    wall = rng.choice(("west", "east", "south", "north"))
    off = depth_half_m + WALL_GAP_M
    if wall in ("west", "east"):
        y = rng.uniform(room.y_min_m + width_half_m + 0.1, room.y_max_m - width_half_m - 0.1)
        if wall == "west":
            return room.x_min_m + off, y, 180.0
        return room.x_max_m - off, y, 0.0
    x = rng.uniform(room.x_min_m + width_half_m + 0.1, room.x_max_m - width_half_m - 0.1)
    if wall == "south":
        return x, room.y_min_m + off, -90.0
    return x, room.y_max_m - off, 90.0


def _spec(id_: str, cls: str, template: str, **fields: Any) -> EntitySpec:
    return EntitySpec(id=id_, cls=cls, template=template, **fields)


def _on_top(
    rng: random.Random,
    half_x: float,
    half_y: float,
    r: float,
    taken: list[tuple[float, float, float]] | None = None,
) -> tuple[float, float]:
    """A spot on a wall table's top (back, local +x, to the wall) within `WITHIN_EDGE_M` of a
    free edge: the front or either side, and clear of what already stands there (`taken`:
    x, y, radius; by `SPACING_M` more than layout's least gap, so the jitter cannot close it).
    The spot is added to `taken`."""
    inset = r + EDGE_MARGIN_M
    for _ in range(MAX_TRIES):
        x, y = (
            rng.uniform(-half_x + inset, half_x - inset),
            rng.uniform(-half_y + inset, half_y - inset),
        )
        if min(x + half_x, half_y - abs(y)) > WITHIN_EDGE_M:
            continue
        if any(math.hypot(x - tx, y - ty) < r + tr + SPACING_M for tx, ty, tr in taken or []):
            continue
        if taken is not None:
            taken.append((x, y, r))
        return x, y
    raise SceneError("no free spot on a table top")


def _draw(rng: random.Random, name: str) -> tuple[SceneFile, dict[str, Any]]:
    catalog = load_catalog()
    room = Room()
    furniture: list[EntitySpec] = []
    tables: list[tuple[str, float, float]] = []
    for k in range(rng.choice((2, 3))):
        sx, sy = rng.uniform(0.6, 0.9), rng.uniform(0.5, 0.8)
        h = rng.uniform(0.36, 0.44)
        x, y, yaw = _against_wall(rng, room, sx / 2, sy / 2)
        tid = f"table_{k + 1}"
        furniture.append(
            _spec(tid, "Table", "table", x_m=x, y_m=y, yaw_deg=yaw, size_m=(sx, sy, h))
        )
        tables.append((tid, sx / 2, sy / 2))
    box = catalog.templates["box"].half_size_m
    cab = catalog.templates["cabinet"].half_size_m
    assert box is not None and cab is not None
    box_open = rng.random() < 0.5
    drawer_open = rng.random() < 0.5
    x, y, yaw = _against_wall(rng, room, box[0], box[1])
    furniture.append(
        _spec("box_1", "Box", "box", x_m=x, y_m=y, yaw_deg=yaw, open_fraction=float(box_open))
    )
    x, y, yaw = _against_wall(rng, room, cab[0], cab[1])
    furniture.append(_spec("cabinet_1", "Cabinet", "cabinet", x_m=x, y_m=y, yaw_deg=yaw))
    furniture.append(
        _spec("drawer_1", "Drawer", "drawer", parent="cabinet_1", open_fraction=float(drawer_open))
    )
    taken: dict[str, list[tuple[float, float, float]]] = {tid: [] for tid, _, _ in tables}
    plate_table, phx, phy = rng.choice(tables)
    plate_r = catalog.templates["plate"].half_size_m
    assert plate_r is not None
    px, py = _on_top(rng, phx, phy, plate_r[0] + 0.01, taken[plate_table])
    furniture.append(_spec("plate_1", "Plate", "plate", parent=plate_table, x_m=px, y_m=py))
    objects: list[EntitySpec] = []
    where = rng.choice(TARGET_PLACES)
    if where == "table":
        tid, hx, hy = rng.choice(tables)
        ax, ay = _on_top(rng, hx, hy, catalog.templates["apple"].footprint_m(), taken[tid])
        objects.append(_spec("apple_1", "Apple", "apple", parent=tid, x_m=ax, y_m=ay))
        target = {"kind": "table", "parent": tid, "open": True}
    elif where == "box":
        objects.append(_spec("apple_1", "Apple", "apple", parent="box_1"))
        target = {"kind": "box", "parent": "box_1", "open": box_open}
    else:
        objects.append(_spec("apple_1", "Apple", "apple", parent="drawer_1"))
        target = {"kind": "drawer", "parent": "drawer_1", "open": drawer_open}
    for k in range(rng.choice((0, 1, 2))):
        template = rng.choice(DISTRACTORS)
        tid, hx, hy = rng.choice(tables)
        r = catalog.templates[template].footprint_m()
        dx, dy = _on_top(rng, hx, hy, r, taken[tid])
        cls = {"orange": "Orange", "banana": "Banana", "cup": "Cup"}[template]
        objects.append(_spec(f"{template}_{k + 1}", cls, template, parent=tid, x_m=dx, y_m=dy))
    robot = RobotStart(
        x_m=rng.uniform(room.x_min_m + 0.6, room.x_max_m - 0.6),
        y_m=rng.uniform(room.y_min_m + 0.6, room.y_max_m - 0.6),
        yaw_deg=rng.uniform(-180.0, 180.0),
    )
    scene = SceneFile(
        name=name,
        description=f"generated: apple {target['kind']} {target['parent']}",
        robot=robot,
        room=room,
        furniture=furniture,
        objects=objects,
    )
    return scene, target


def generate_room(rng: random.Random, name: str) -> tuple[SceneFile, dict[str, Any]]:
    """One valid random room and where its target is; raises SceneError after many tries."""
    for _ in range(MAX_TRIES):
        try:
            scene, target = _draw(rng, name)
        except SceneError:  # a table too full for what was drawn onto it: draw again
            continue
        seeds = [None, *(rng.randrange(1 << 30) for _ in range(JITTER_CHECKS))]
        try:
            check_layout(compose(scene, None), any_jitter=True)  # lays out for every seed
            for seed in seeds:
                composed = compose(scene, seed)
                check_layout(composed)
                check_reachable(composed)
        except SceneError:
            continue
        return scene, target
    raise SceneError(f"{name}: no valid layout in {MAX_TRIES} draws")


def to_toml(scene: SceneFile) -> str:
    """The scene as a TOML scene file (the format `load_scene` reads)."""

    def value(v: Any) -> str:
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return json.dumps(v)
        if isinstance(v, float):
            return f"{v:.4f}"
        if isinstance(v, int):
            return str(v)
        if isinstance(v, list | tuple):
            return "[" + ", ".join(value(x) for x in v) + "]"
        raise TypeError(f"cannot write {v!r} as TOML")

    def table(d: dict[str, Any]) -> list[str]:
        return [f"{k} = {value(v)}" for k, v in d.items() if v is not None]

    lines = [f"name = {value(scene.name)}", f"description = {value(scene.description)}", ""]
    for section, struct in (("robot", scene.robot), ("room", scene.room)):
        lines += [f"[{section}]", *table(_fields(struct)), ""]
    for group, specs in (("furniture", scene.furniture), ("objects", scene.objects)):
        for spec in specs:
            fields = _fields(spec)
            fields["class"] = fields.pop("cls")
            if not fields.get("open_fraction"):
                fields.pop("open_fraction", None)
            lines += [f"[[{group}]]", *table(fields), ""]
    for event in scene.events:
        lines += ["[[events]]", *table(dict(event)), ""]
    return "\n".join(lines)


def _fields(struct: Any) -> dict[str, Any]:
    return {f: getattr(struct, f) for f in struct.__struct_fields__}


def _spot_on(scene: SceneFile) -> Callable[[random.Random, str, str], tuple[float, float]]:
    """Where on each table of `scene` a thing may be left (`generate_events.SpotOn`): a spot
    `_on_top` draws beside what already stands there, in world x, y, from which a stand-off
    the robot can drive to from its start reaches it (the layout's own rule for things on
    tables: `layout.check_reachable`, with every drawer open)."""
    catalog = load_catalog()
    entities = {e.id: e for e in [*scene.furniture, *scene.objects]}
    composed = compose(scene, None, catalog)
    plan = FloorPlan(composed, drawer_openings_m(composed, 1.0))
    start = (scene.robot.x_m, scene.robot.y_m, math.radians(scene.robot.yaw_deg))

    def radius_of(e: EntitySpec) -> float:
        template = catalog.templates[e.template]
        if template.dish and template.half_size_m:
            return template.half_size_m[0] + 0.01
        return template.footprint_m()

    def workable(table_id: str, x: float, y: float) -> bool:
        support = composed.furniture[table_id]
        point = (x, y, support.support_z_m + PLACE_HALF_HEIGHT_M)
        cands = standoffs_for_point(composed, point, support=support)
        free = [c.pose for c in cands if plan.pose_free(c.pose)]
        return any(plan.plan(start, f, lattice=False) for f in free) or any(
            plan.plan(start, f) for f in free
        )

    def spot(rng: random.Random, table_id: str, what: str) -> tuple[float, float]:
        table = next(f for f in scene.furniture if f.id == table_id)
        assert table.size_m is not None
        taken = [
            (e.x_m, e.y_m, radius_of(e))
            for e in entities.values()
            if e.parent == table_id and e.id != what
        ]
        # beyond the thing's own radius, what the room's jitter can move a spot near a table's
        # edge (3 cm and 3 deg) and the event's own margin (2 cm), so the spot is on the table
        # for every seed
        radius = radius_of(entities[what]) + 0.06
        c, s = math.cos(math.radians(table.yaw_deg)), math.sin(math.radians(table.yaw_deg))
        for _ in range(SPOT_TRIES):
            lx, ly = _on_top(rng, table.size_m[0] / 2, table.size_m[1] / 2, radius, list(taken))
            x, y = table.x_m + c * lx - s * ly, table.y_m + s * lx + c * ly
            if workable(table_id, x, y):
                return x, y
        raise SceneError(f"no spot on {table_id} that a stand-off reaches")

    return spot


def write_rooms(count: int, seed: int, out: Path, events: bool = False) -> list[dict[str, Any]]:
    """Write `count` rooms drawn from `seed` into `out`, with `index.json`; return the index.
    With `events`, each room also holds one or two events (`generate_events.draw_events`,
    drawn from a generator of their own so the rooms are the same with or without), and its
    index entry lists them and whether its target still exists at the end."""
    rng = random.Random(seed)
    event_rng = random.Random(f"events {seed}")
    out.mkdir(parents=True, exist_ok=True)
    index = []
    for k in range(count):
        name = f"room_{seed}_{k:03d}"
        scene, target = generate_room(rng, name)
        entry = {"scene": name, "file": f"{name}.toml", "target": "apple_1", **target}
        if events:
            drawn, kinds = draw_events(event_rng, scene, entry, _spot_on(scene))
            scene = msgspec.structs.replace(scene, events=[msgspec.to_builtins(e) for e in drawn])
            entry |= {
                "events": [msgspec.to_builtins(e) for e in drawn],
                "event_kinds": kinds,
                "target_exists": "removed" not in kinds,
            }
        (out / entry["file"]).write_text(to_toml(scene))
        index.append(entry)
    (out / "index.json").write_text(json.dumps({"seed": seed, "rooms": index}, indent=2))
    return index
