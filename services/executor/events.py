"""Events on the MuJoCo world (`schemas/events.py`): what a person does while the robot works.

Next to a scene's reset, this is the one other place that sets poses and joints, as a person's
hands would: an object moved is put down resting on its new support (just above it, at rest,
physics settles it), never out of the robot's hand; an object removed leaves the world (it is
parked far away, without collisions or weight, and the ground truth no longer lists it); a box's
lid or a drawer is closed or opened at once (what lies in a drawer goes along with it), never
while the robot holds its handle. A dish (a plate) may be moved as well, onto a table, with what
lies on it: the one piece of furniture a person carries. Its body has no joint, so the event sets
the body's place in the model, as a reset would; the executor's map keeps the scene's pose (what
it was told before the run), so only its sensors show where the plate went.
"""

from __future__ import annotations

import math
import random

import mujoco

from schemas.events import Event, EventError, Names, check_names
from simulator.compose import FRUIT_REST_GAP_M, Placed
from simulator.world import World

SPOT_CLEARANCE_M = 0.01
"""A free spot keeps this much between the moved object and those already there."""
EDGE_MARGIN_M = 0.02
"""And this much inside the support's edge (a box's or a drawer's walls, a plate's rim)."""
SPOT_TRIES = 400
AWAY_M = 50.0
"""Removed objects are parked this far out along x, beyond every camera's range."""


def support_ids(world: World) -> list[str]:
    """Furniture an object can be moved onto or into: tables, plates, boxes, drawers."""
    return sorted(
        fid
        for fid, p in world.composed.furniture.items()
        if p.template.support_surface or p.template.dish or p.template.opens
    )


def dish_ids(world: World) -> list[str]:
    """Furniture a person carries about: plates (moved onto a table by an event)."""
    return sorted(fid for fid, p in world.composed.furniture.items() if p.template.dish)


def check_events(events: list[Event], world: World, where: str) -> None:
    """Refuse events that name what this world does not have, with the ids it has."""
    for i, e in enumerate(events):
        if e.move in dish_ids(world) and e.onto is not None:
            onto = world.composed.furniture.get(e.onto)
            if onto is None or not onto.template.support_surface:
                raise EventError(f"{where}: event {i}: a dish moves onto a table, not {e.onto!r}")
    names = Names(
        world=f"scene {world.scene.name}",
        objects=sorted(world.composed.objects),
        movable=sorted(world.composed.objects) + dish_ids(world),
        supports=support_ids(world),
        supports_are="table, plate, box or drawer",
        openable=sorted(world.ids.articulations),
        openable_are="box or drawer",
    )
    check_names(events, names, where)


class WorldEvents:
    """Makes events happen in one world; `removed` lists the objects taken away."""

    def __init__(self, world: World, seed: int | None) -> None:
        self.world = world
        self.removed: set[str] = set()
        self.moved_dishes: dict[str, tuple[float, float, float]] = {}
        """Dishes an event moved: their body's world position now (the scene's no longer)."""
        self._rng = random.Random(seed)

    def apply(self, e: Event) -> tuple[bool, str]:
        kind, target = e.effect
        if kind in ("move", "remove"):
            if target in self.removed:
                return False, f"{target} was removed before"
            if self.world.held_object() == target:
                return False, f"{target} is in the robot's hand"
        if kind == "move":
            assert e.onto is not None
            if target in self.world.composed.furniture:
                return self._move_dish(target, e.onto, e.x_m, e.y_m)
            return self._move(target, e.onto, e.x_m, e.y_m)
        if kind == "remove":
            self._park(target)
            return True, f"{target} taken away"
        return self._articulate(target, opening=kind == "open")

    # ----------------------------------------------------------------- objects

    def _move(self, oid: str, onto: str, x: float | None, y: float | None) -> tuple[bool, str]:
        w = self.world
        support = w.composed.furniture[onto]
        radius = w.composed.objects[oid].template.footprint_m()
        shift = self._displacement(onto)
        if x is None or y is None:
            spot = self._free_spot(oid, support, radius, shift)
            if spot is None:
                return False, f"no free spot for {oid} on {onto}"
            x, y = spot
        elif not self._inside(support, x - shift[0], y - shift[1], radius):
            return False, f"({x:.2f}, {y:.2f}) is not on {onto}"
        template = w.composed.objects[oid].template
        rest = template.half_height_m if template.half_height_m > 0 else template.radius_m
        z = support.support_z_m + shift[2] + rest + FRUIT_REST_GAP_M
        self._set_pose(oid, (x, y, z))
        return True, f"{oid} moved onto {onto} at ({x:.2f}, {y:.2f})"

    def _move_dish(self, did: str, onto: str, x: float | None, y: float | None) -> tuple[bool, str]:
        """Carry a plate, with what lies on it, to a free spot on a table (or x, y on it)."""
        w = self.world
        dish, support = w.composed.furniture[did], w.composed.furniture[onto]
        body = mujoco.mj_name2id(w.model, mujoco.mjtObj.mjOBJ_BODY, did)
        before = w.data.xpos[body].copy()
        on_it = [o for o in self._objects_on_dish(did, before) if w.held_object() != o]
        radius = min(dish.half_size_m[0], dish.half_size_m[1])
        if x is None or y is None:
            spot = self._free_spot(None, support, radius, (0.0, 0.0, 0.0), skip=set(on_it))
            if spot is None:
                return False, f"no free spot for {did} on {onto}"
            x, y = spot
        elif not self._inside(support, x, y, radius):
            return False, f"({x:.2f}, {y:.2f}) is not on {onto}"
        w.model.body_pos[body] = (x, y, support.support_z_m)
        mujoco.mj_forward(w.model, w.data)
        shift = w.data.xpos[body] - before
        for oid in on_it:
            q = w.ids.object_qpos[oid]
            pos = w.data.qpos[q : q + 3] + shift
            self._set_pose(oid, (float(pos[0]), float(pos[1]), float(pos[2])))
        self.moved_dishes[did] = (float(x), float(y), float(support.support_z_m))
        return True, f"{did} moved onto {onto} at ({x:.2f}, {y:.2f})"

    def _objects_on_dish(self, did: str, centre: object) -> list[str]:
        """Objects resting on the dish now (within its rim, at most 15 cm above it)."""
        w = self.world
        dish = w.composed.furniture[did]
        c = w.data.xpos[mujoco.mj_name2id(w.model, mujoco.mjtObj.mjOBJ_BODY, did)]
        rim = min(dish.half_size_m[0], dish.half_size_m[1])
        out = []
        for oid in w.ids.object_body:
            if oid in self.removed:
                continue
            p = w.object_position_m(oid)
            if math.hypot(float(p[0] - c[0]), float(p[1] - c[1])) <= rim and (
                0.0 <= float(p[2] - c[2]) <= 0.15
            ):
                out.append(oid)
        return out

    def _park(self, oid: str) -> None:
        w = self.world
        body = w.ids.object_body[oid]
        k = len(self.removed)
        self.removed.add(oid)
        for g in range(w.model.ngeom):
            if w.model.geom_bodyid[g] == body:
                w.model.geom_contype[g] = 0
                w.model.geom_conaffinity[g] = 0
        w.model.body_gravcomp[body] = 1.0
        self._set_pose(oid, (AWAY_M + k, AWAY_M, 1.0))

    def _set_pose(self, oid: str, xyz: tuple[float, float, float]) -> None:
        w = self.world
        q = w.ids.object_qpos[oid]
        body = w.ids.object_body[oid]
        dof = w.model.jnt_dofadr[w.model.body_jntadr[body]]
        w.data.qpos[q : q + 3] = xyz
        w.data.qpos[q + 3 : q + 7] = (1.0, 0.0, 0.0, 0.0)
        w.data.qvel[dof : dof + 6] = 0.0
        mujoco.mj_forward(w.model, w.data)

    def _free_spot(
        self,
        oid: str | None,
        support: Placed,
        radius: float,
        shift: tuple[float, float, float],
        skip: set[str] | None = None,
    ) -> tuple[float, float] | None:
        """A spot on `support` clear of every other object (each taken as `radius` wide) and
        of every dish by its rim; `skip`: objects that go along (what lies on a moved plate)."""
        w = self.world
        gone = self.removed | (skip or set()) | {oid}
        others = [
            (float(p[0]), float(p[1]), radius)
            for o in w.ids.object_body
            if o not in gone
            for p in [w.object_position_m(o)]
        ]
        for did in dish_ids(w):
            if did not in (oid, support.id):
                c = w.data.xpos[mujoco.mj_name2id(w.model, mujoco.mjtObj.mjOBJ_BODY, did)]
                d = w.composed.furniture[did]
                others.append((float(c[0]), float(c[1]), min(d.half_size_m[0], d.half_size_m[1])))
        hx, hy = self._half_extent(support)
        for _ in range(SPOT_TRIES):
            lx, ly = self._rng.uniform(-hx, hx), self._rng.uniform(-hy, hy)
            if not self._inside_local(support, lx, ly, radius):
                continue
            x, y = support.to_world_xy(lx, ly)
            x, y = x + shift[0], y + shift[1]
            if all(
                math.dist((x, y), (ox, oy)) >= radius + r + SPOT_CLEARANCE_M for ox, oy, r in others
            ):
                return x, y
        return None

    @staticmethod
    def _half_extent(support: Placed) -> tuple[float, float]:
        return support.half_size_m[0], support.half_size_m[1]

    def _inside(self, support: Placed, x: float, y: float, radius: float) -> bool:
        c, s = math.cos(support.yaw_rad), math.sin(support.yaw_rad)
        dx, dy = x - support.x_m, y - support.y_m
        return self._inside_local(support, c * dx + s * dy, -s * dx + c * dy, radius)

    @staticmethod
    def _inside_local(support: Placed, lx: float, ly: float, radius: float) -> bool:
        hx, hy = support.half_size_m[0], support.half_size_m[1]
        m = radius + EDGE_MARGIN_M
        if support.template.dish:  # a round plate
            return math.hypot(lx, ly) <= min(hx, hy) - m
        return abs(lx) <= hx - m and abs(ly) <= hy - m

    def _displacement(self, fid: str) -> tuple[float, float, float]:
        """How far a drawer's slide has carried its inside from where the scene put it (the
        drawer's body sits at its placed position when closed)."""
        w = self.world
        art = w.ids.articulations.get(fid)
        if art is None or art.kind != "drawer":
            return (0.0, 0.0, 0.0)
        placed = w.composed.furniture[fid]
        now = w.data.xpos[art.moving_body]
        return (float(now[0]) - placed.x_m, float(now[1]) - placed.y_m, 0.0)

    # ----------------------------------------------------------------- lids and drawers

    def _articulate(self, cid: str, opening: bool) -> tuple[bool, str]:
        w = self.world
        art = w.ids.articulations[cid]
        eq = w.held_eq()
        if eq is not None and eq == art.eq_id:
            return False, f"the robot holds {cid}'s handle"
        before = w.data.xpos[art.moving_body].copy()
        inside = self._objects_in_drawer(cid) if art.kind == "drawer" else []
        w.data.qpos[art.qpos_adr] = art.qpos_at(1.0 if opening else 0.0)
        w.data.qvel[art.dof_adr] = 0.0
        mujoco.mj_forward(w.model, w.data)
        moved = w.data.xpos[art.moving_body] - before
        for oid in inside:
            q = w.ids.object_qpos[oid]
            w.data.qpos[q] += moved[0]
            w.data.qpos[q + 1] += moved[1]
        mujoco.mj_forward(w.model, w.data)
        return True, f"{cid} {'opened' if opening else 'closed'}"

    def _objects_in_drawer(self, cid: str) -> list[str]:
        w = self.world
        art = w.ids.articulations[cid]
        placed = w.composed.furniture[cid]
        centre = w.data.xpos[art.moving_body]
        c, s = math.cos(placed.yaw_rad), math.sin(placed.yaw_rad)
        out = []
        for oid in w.ids.object_body:
            if oid in self.removed or w.held_object() == oid:
                continue
            p = w.object_position_m(oid)
            dx, dy = float(p[0] - centre[0]), float(p[1] - centre[1])
            lx, ly = c * dx + s * dy, -s * dx + c * dy
            top = placed.support_z_m + placed.half_size_m[2] * 2
            if (
                abs(lx) <= placed.half_size_m[0]
                and abs(ly) <= placed.half_size_m[1]
                and placed.support_z_m - 0.02 <= float(p[2]) <= top
            ):
                out.append(oid)
        return out
