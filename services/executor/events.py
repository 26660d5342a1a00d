"""Events on the MuJoCo world (`schemas/events.py`): what a person does while the robot works.

Next to a scene's reset, this is the one other place that sets poses and joints, as a person's
hands would: an object moved is put down resting on its new support (just above it, at rest,
physics settles it), never out of the robot's hand; an object removed leaves the world (it is
parked far away, without collisions or weight, and the ground truth no longer lists it); a box's
lid or a drawer is closed or opened at once (what lies in a drawer goes along with it), never
while the robot holds its handle. Only objects move; furniture (plates included) stays where the
scene put it.
"""

from __future__ import annotations

import math
import random

import mujoco

from schemas.events import Event, Names, check_names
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


def check_events(events: list[Event], world: World, where: str) -> None:
    """Refuse events that name what this world does not have, with the ids it has."""
    names = Names(
        world=f"scene {world.scene.name}",
        objects=sorted(world.composed.objects),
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
        self, oid: str, support: Placed, radius: float, shift: tuple[float, float, float]
    ) -> tuple[float, float] | None:
        w = self.world
        others = [
            w.object_position_m(o)[:2]
            for o in w.ids.object_body
            if o != oid and o not in self.removed
        ]
        hx, hy = self._half_extent(support)
        for _ in range(SPOT_TRIES):
            lx, ly = self._rng.uniform(-hx, hx), self._rng.uniform(-hy, hy)
            if not self._inside_local(support, lx, ly, radius):
                continue
            x, y = support.to_world_xy(lx, ly)
            x, y = x + shift[0], y + shift[1]
            near = 2 * radius + SPOT_CLEARANCE_M
            if all(math.dist((x, y), (float(o[0]), float(o[1]))) >= near for o in others):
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
