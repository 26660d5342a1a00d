"""Random scenes for the training and evaluation renders: which furniture and objects, where,
in what colours, and the distractor primitives (the layout half of `synth`; no rendering)."""

from __future__ import annotations

import colorsys
import math
import random
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from simulator.catalog import Catalog, load_catalog
from simulator.scene import EntitySpec, Jitter, RobotStart, SceneFile

OBJECT_TEMPLATES: dict[str, str] = {
    "apple": "Apple",
    "orange": "Orange",
    "banana": "Banana",
    "cup": "Cup",
    "football": "Football",
    "water_bottle": "WaterBottle",
    "watermelon": "Watermelon",
    "milk_bottle": "MilkBottle",
}


CLASSES_OF_TEMPLATES: dict[str, str] = {
    "table": "Table",
    "box": "Box",
    "cabinet": "Cabinet",
    "drawer": "Drawer",
    "plate": "Plate",
    **OBJECT_TEMPLATES,
}
"""The ontology class of each catalog template these layouts place."""

RGBA = tuple[float, float, float, float]
Colour = Callable[[random.Random], RGBA]
"""Draws a colour."""


def entity(template: str, number: int = 1, **fields: Any) -> EntitySpec:
    """Entity `<template>_<number>` of a catalog template, of its class (`CLASSES_OF_TEMPLATES`)."""
    return EntitySpec(
        id=f"{template}_{number}", cls=CLASSES_OF_TEMPLATES[template], template=template, **fields
    )


def training_catalog() -> Catalog:
    """The simulator's template catalog: perception learns exactly the objects the world has."""
    return load_catalog()


def _footprint_radius(catalog: Catalog, spec: EntitySpec) -> float:
    if spec.size_m is not None:
        return math.hypot(spec.size_m[0], spec.size_m[1]) / 2
    t = catalog.templates[spec.template]
    if t.half_size_m is not None:
        return math.hypot(t.half_size_m[0], t.half_size_m[1])
    return t.footprint_m()


def random_scene(rng: random.Random, catalog: Catalog) -> SceneFile:
    """A random arrangement of furniture and objects (no pose jitter: the layout is random)."""
    layout = _Layout(rng, catalog)
    tables = layout.add_tables()
    box_open = layout.add_box()
    drawer_open = layout.add_cabinet()
    plate_on = layout.add_plate(tables)
    objects = layout.objects(tables, box_open, drawer_open, plate_on)
    return SceneFile(
        name="synth",
        robot=RobotStart(),
        jitter=Jitter(0.0, 0.0, 0.0, 0.0, 0.0),
        furniture=layout.furniture,
        objects=objects,
    )


@dataclass
class _Layout:
    """A random scene as it is drawn, piece by piece in a fixed order (the same seed, the same
    scene): the furniture so far and the floor it takes."""

    rng: random.Random
    catalog: Catalog
    furniture: list[EntitySpec] = field(default_factory=list)
    taken: list[tuple[float, float, float]] = field(default_factory=list)
    """(x_m, y_m, radius_m) of every footprint on the floor."""

    def free_spot(self, radius: float, r_min: float, r_max: float) -> tuple[float, float] | None:
        """A floor spot `r_min`..`r_max` from the origin, 0.25 m clear of every footprint."""
        rng, taken = self.rng, self.taken
        for _ in range(40):
            d = rng.uniform(r_min, r_max)
            a = rng.uniform(-math.pi, math.pi)
            x, y = d * math.cos(a), d * math.sin(a)
            if all(math.hypot(x - tx, y - ty) > radius + tr + 0.25 for tx, ty, tr in taken):
                return x, y
        return None

    def add_at(
        self,
        spot: tuple[float, float],
        radius: float,
        template: str,
        number: int,
        yaw_max_deg: float,
        colour: Colour,
        **fields: Any,
    ) -> None:
        """Furniture `<template>_<number>` at `spot`, its footprint `radius` taken: its yaw
        drawn within +-`yaw_max_deg`, then its colour (in that order: the same seed, the same
        scene)."""
        yaw_deg = self.rng.uniform(-yaw_max_deg, yaw_max_deg)
        self.furniture.append(
            entity(
                template,
                number,
                x_m=spot[0],
                y_m=spot[1],
                yaw_deg=yaw_deg,
                rgba=colour(self.rng),
                **fields,
            )
        )
        self.taken.append((spot[0], spot[1], radius))

    def add_tables(self) -> list[str]:
        """A table at the origin and, half the time, a second one 1.2-2.2 m away; their ids."""
        rng = self.rng
        size = (rng.uniform(0.5, 1.0), rng.uniform(0.45, 0.9), rng.uniform(0.32, 0.75))
        self.add_at(
            (0.0, 0.0), math.hypot(size[0], size[1]) / 2, "table", 1, 20, random_rgba, size_m=size
        )
        tables = ["table_1"]
        if rng.random() < 0.5:
            size2 = (rng.uniform(0.5, 1.0), rng.uniform(0.45, 0.9), rng.uniform(0.32, 0.75))
            r2 = math.hypot(size2[0], size2[1]) / 2
            spot = self.free_spot(r2, 1.2, 2.2)
            if spot:
                self.add_at(spot, r2, "table", 2, 90, random_rgba, size_m=size2)
                tables.append("table_2")
        return tables

    def add_box(self) -> float:
        """Three times in four a box on the floor; its open fraction (-1: no box)."""
        box_open = -1.0
        if self.rng.random() < 0.75:
            spot = self.free_spot(0.18, 0.7, 1.8)
            if spot:
                box_open = self.rng.choice([0.0, 0.0, 1.0, 1.0, self.rng.uniform(0.2, 1.0)])
                self.add_at(spot, 0.18, "box", 1, 180, _box_rgba, open_fraction=box_open)
        return box_open

    def add_cabinet(self) -> float:
        """Three times in four a cabinet with its drawer; the drawer's open fraction (-1: none)."""
        drawer_open = -1.0
        if self.rng.random() < 0.75:
            spot = self.free_spot(0.33, 0.8, 2.0)
            if spot:
                drawer_open = self.rng.choice([0.0, 1.0, 1.0, self.rng.uniform(0.3, 1.0)])
                self.add_at(spot, 0.33, "cabinet", 1, 180, random_rgba)
                self.furniture.append(
                    entity("drawer", parent="cabinet_1", open_fraction=drawer_open)
                )
        return drawer_open

    def add_plate(self, tables: list[str]) -> str | None:
        """Six times in ten a plate on one of `tables`; the table's id (None: no plate)."""
        rng = self.rng
        if rng.random() >= 0.6:
            return None
        plate_on = rng.choice(tables)
        self.furniture.append(
            entity(
                "plate",
                parent=plate_on,
                x_m=rng.uniform(-0.1, 0.1),
                y_m=rng.uniform(-0.1, 0.1),
                rgba=_jitter_rgba(rng, (0.95, 0.95, 0.92, 1.0), hue=0.5, sat=0.15, val=0.1),
            )
        )
        return plate_on

    def objects(
        self, tables: list[str], box_open: float, drawer_open: float, plate_on: str | None
    ) -> list[EntitySpec]:
        """Two to eight objects on the tables, the floor, in an open box or drawer, on the plate
        (a draw that finds no room is dropped)."""
        rng, catalog = self.rng, self.catalog
        by_id = {f.id: f for f in self.furniture}
        objects: list[EntitySpec] = []
        placed: dict[str | None, list[tuple[float, float, float]]] = {}
        if plate_on is not None:
            p = by_id["plate_1"]
            placed.setdefault(plate_on, []).append((p.x_m, p.y_m, 0.12))
        n_objects = rng.randint(2, 8)
        counts: dict[str, int] = {}
        for _ in range(n_objects):
            template = rng.choice(list(OBJECT_TEMPLATES))
            parents: list[tuple[str | None, float]] = [(t, 3.0) for t in tables] + [(None, 1.0)]
            if catalog.templates[template].fits_containers:
                if box_open > 0.6:
                    parents.append(("box_1", 1.5))
                if drawer_open > 0.5:
                    parents.append(("drawer_1", 1.5))
                if plate_on is not None:
                    parents.append(("plate_1", 1.0))
            parent = rng.choices([p for p, _ in parents], weights=[w for _, w in parents])[0]
            spec = EntitySpec(id="tmp", cls="", template=template)
            radius = _footprint_radius(catalog, spec)
            if parent is None:
                xy = self.free_spot(radius, 0.5, 1.8)
                if xy is None:
                    continue
                self.taken.append((xy[0], xy[1], radius))
            else:
                xy = _spot_on(rng, catalog, by_id[parent], radius, placed.setdefault(parent, []))
                if xy is None:
                    continue
            counts[template] = counts.get(template, 0) + 1
            base = catalog.templates[template]
            objects.append(
                entity(
                    template,
                    counts[template],
                    parent=parent,
                    x_m=xy[0],
                    y_m=xy[1],
                    yaw_deg=rng.uniform(-180, 180),
                    rgba=_jitter_rgba(rng, base.rgba, hue=0.025, sat=0.15, val=0.15),
                )
            )
        return objects


def _spot_on(
    rng: random.Random,
    catalog: Catalog,
    parent: EntitySpec,
    radius: float,
    others: list[tuple[float, float, float]],
) -> tuple[float, float] | None:
    if parent.size_m is not None:
        hx, hy = parent.size_m[0] / 2, parent.size_m[1] / 2
    else:
        half = catalog.templates[parent.template].half_size_m
        assert half is not None
        hx, hy = half[0], half[1]
    if catalog.templates[parent.template].dish:  # things lie on its flat centre, off its rim
        hx = hy = 0.04
    mx, my = max(hx - radius - 0.02, 0.0), max(hy - radius - 0.02, 0.0)
    for _ in range(30):
        x, y = rng.uniform(-mx, mx), rng.uniform(-my, my)
        if all(math.hypot(x - ox, y - oy) > radius + r + 0.01 for ox, oy, r in others):
            others.append((x, y, radius))
            return x, y
    return None


def _box_rgba(rng: random.Random) -> RGBA:
    """Cardboard, hue, saturation and value jittered."""
    return _jitter_rgba(rng, (0.76, 0.6, 0.42, 1.0), hue=0.5, sat=0.4, val=0.35)


def random_rgba(rng: random.Random) -> tuple[float, float, float, float]:
    r, g, b = colorsys.hsv_to_rgb(rng.random(), rng.uniform(0.0, 0.8), rng.uniform(0.2, 0.95))
    return (r, g, b, 1.0)


def _jitter_rgba(
    rng: random.Random,
    rgba: tuple[float, float, float, float],
    hue: float,
    sat: float,
    val: float,
) -> tuple[float, float, float, float]:
    h, s, v = colorsys.rgb_to_hsv(*rgba[:3])
    h = (h + rng.uniform(-hue, hue)) % 1.0
    s = min(max(s + rng.uniform(-sat, sat), 0.0), 1.0)
    v = min(max(v + rng.uniform(-val, val), 0.05), 1.0)
    r, g, b = colorsys.hsv_to_rgb(h, s, v)
    return (r, g, b, rgba[3])


def distractors_xml(rng: random.Random, scene: SceneFile, catalog: Catalog) -> str:
    """Static primitives (boxes, flat ellipsoids, rods) on the floor and tables, random colours."""
    geoms = []
    supports = [(0.0, 0.0, 2.0, 0.0)]
    for f in scene.furniture:
        if catalog.templates[f.template].support_surface and f.size_m is not None:
            supports.append((f.x_m, f.y_m, min(f.size_m[0], f.size_m[1]) / 2 - 0.05, f.size_m[2]))
    for i in range(rng.randint(0, 5)):
        sx, sy, reach, z0 = rng.choice(supports)
        x, y = sx + rng.uniform(-reach, reach), sy + rng.uniform(-reach, reach)
        kind = rng.choice(["box", "box", "ellipsoid", "capsule"])
        r, g, b, _ = random_rgba(rng)
        yaw = rng.uniform(0, math.pi)
        if kind == "box":
            hx, hy, hz = (rng.uniform(0.015, 0.07) for _ in range(3))
            size, z = f"{hx:.3f} {hy:.3f} {hz:.3f}", z0 + hz
        elif kind == "ellipsoid":
            a, c = rng.uniform(0.04, 0.09), rng.uniform(0.01, 0.025)
            size, z = f"{a:.3f} {a * rng.uniform(0.3, 0.6):.3f} {c:.3f}", z0 + c
        else:
            rad = rng.uniform(0.006, 0.015)
            size, z = f"{rad:.3f} {rng.uniform(0.04, 0.12):.3f}", z0 + rad
        quat = (
            f"{math.cos(yaw / 2):.4f} 0 0 {math.sin(yaw / 2):.4f}"
            if kind != "capsule"
            else f"{math.cos(yaw / 2) * 0.7071:.4f} {math.sin(yaw / 2) * 0.7071:.4f} "
            f"{math.cos(yaw / 2) * 0.7071:.4f} {math.sin(yaw / 2) * 0.7071:.4f}"
        )
        geoms.append(
            f'<geom name="distractor_{i}" type="{kind}" size="{size}" pos="{x:.3f} {y:.3f} '
            f'{z:.3f}" quat="{quat}" rgba="{r:.3f} {g:.3f} {b:.3f} 1" contype="0" conaffinity="0"/>'
        )
    return "\n".join(geoms)
