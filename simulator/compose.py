"""Composition: a scene file and the catalog turned into one MJCF world for a seed, with where
every entity was put (`Placed`) and how far each lid or drawer starts open.

The seed jitters every pose by a few centimetres and degrees (None: no jitter); what is on or in
what never changes. `extra_worldbody` adds static MJCF to the world body (perception's training
renders put distractor primitives there).
"""

from __future__ import annotations

import math
import random
import string
from dataclasses import dataclass

from simulator import names
from simulator.catalog import ASSETS_DIR, Catalog, TemplateSpec, load_catalog
from simulator.scene import EntitySpec, Jitter, SceneFile, validate

FRUIT_REST_GAP_M = 0.001
"""Objects are spawned this far above their support so they settle without interpenetration."""


@dataclass(frozen=True)
class Placed:
    """An entity with its world pose after jitter (body origin; furniture origins are at the floor
    or on their parent's support surface)."""

    spec: EntitySpec
    template: TemplateSpec
    x_m: float
    y_m: float
    z_m: float
    yaw_rad: float
    half_size_m: tuple[float, float, float]
    """Footprint half extents x, y (body frame) and full height."""
    support_z_m: float
    """World height of the surface children rest on."""

    @property
    def id(self) -> str:
        return self.spec.id

    def to_world_xy(self, local_x_m: float, local_y_m: float) -> tuple[float, float]:
        """A point of this entity's frame in world x, y."""
        c, s = math.cos(self.yaw_rad), math.sin(self.yaw_rad)
        return (self.x_m + c * local_x_m - s * local_y_m, self.y_m + s * local_x_m + c * local_y_m)


@dataclass(frozen=True)
class ComposedScene:
    """A scene file turned into an MJCF string for one seed, with where everything was put."""

    scene: SceneFile
    seed: int | None
    xml: str
    robot_start: tuple[float, float, float]
    """x_m, y_m, yaw_rad."""
    furniture: dict[str, Placed]
    objects: dict[str, Placed]
    open_fractions: dict[str, float]


def _quat_yaw(yaw_rad: float) -> str:
    return f"{math.cos(yaw_rad / 2):.6f} 0 0 {math.sin(yaw_rad / 2):.6f}"


def _fmt(values: tuple[float, ...] | list[float]) -> str:
    return " ".join(f"{v:.5f}" for v in values)


def _darker(rgba: tuple[float, float, float, float], factor: float = 0.7) -> str:
    return _fmt((rgba[0] * factor, rgba[1] * factor, rgba[2] * factor, rgba[3]))


def _object_rest_height_m(template: TemplateSpec) -> float:
    """Height of an object's origin above what it rests on: upright cylinders stand on their
    base (the body's half height), the rest lie on their radius."""
    if template.half_height_m > 0:
        return template.half_height_m
    return template.radius_m


def compose(
    scene: SceneFile, seed: int | None, catalog: Catalog | None = None, extra_worldbody: str = ""
) -> ComposedScene:
    """Validate a scene and compose its MJCF for `seed` (None: no jitter); `extra_worldbody`
    is MJCF appended to the world body (static geoms: nothing in the scene refers to them)."""
    catalog = catalog or load_catalog()
    validate(scene, catalog)
    placer = _Placer(scene, catalog, random.Random(seed), seed is not None)
    for spec in placer.entities.values():
        placer.place(spec)
    placed = placer.placed
    # drawn after every entity's pose: the same seed gives the same robot start as ever
    rs, jit = scene.robot, placer.jitter
    robot_start = (
        rs.x_m + placer.uniform(jit.robot_position_m),
        rs.y_m + placer.uniform(jit.robot_position_m),
        math.radians(rs.yaw_deg + placer.uniform(jit.robot_yaw_deg)),
    )
    world = _world_xml(scene, catalog, placed, extra_worldbody)
    furniture = {e.id: placed[e.id] for e in scene.furniture}
    objects = {e.id: placed[e.id] for e in scene.objects}
    opens = {
        e.id: min(max(e.open_fraction, 0.0), 1.0)
        for e in scene.furniture
        if placed[e.id].template.opens
    }
    return ComposedScene(scene, seed, world, robot_start, furniture, objects, opens)


class _Placer:
    """Puts a scene's entities in the world, parents first, each pose jittered by the seed's
    generator (the scene's `jitter`, or none)."""

    def __init__(
        self, scene: SceneFile, catalog: Catalog, rng: random.Random, jittered: bool
    ) -> None:
        self.catalog = catalog
        self.rng = rng
        self.jitter = scene.jitter if jittered else Jitter(0.0, 0.0, 0.0, 0.0, 0.0)
        self.entities = {e.id: e for e in [*scene.furniture, *scene.objects]}
        self.placed: dict[str, Placed] = {}

    def uniform(self, half: float) -> float:
        """A jitter within +-`half` (no draw for none)."""
        return self.rng.uniform(-half, half) if half > 0 else 0.0

    def place(self, spec: EntitySpec) -> Placed:
        """Where `spec` is (placing its parent first when it is not placed yet)."""
        if spec.id in self.placed:
            return self.placed[spec.id]
        template = self.catalog.templates[spec.template]
        x, y, z, yaw = self._pose(spec, template)
        z, half_size, support = _extent(spec, template, z)
        result = Placed(spec, template, x, y, z, yaw, half_size, support)
        self.placed[spec.id] = result
        return result

    def _pose(self, spec: EntitySpec, template: TemplateSpec) -> tuple[float, float, float, float]:
        """x_m, y_m, z_m (the floor or the parent's surface) and yaw_rad of `spec`."""
        jit, uniform = self.jitter, self.uniform
        if spec.parent is None:
            dx, dy = uniform(jit.furniture_position_m), uniform(jit.furniture_position_m)
            yaw = math.radians(spec.yaw_deg + uniform(jit.furniture_yaw_deg))
            return spec.x_m + dx, spec.y_m + dy, 0.0, yaw
        parent = self.place(self.entities[spec.parent])
        if template.is_drawer:
            ox, oy, oz = template.origin_in_parent_m
            x, y = parent.to_world_xy(ox + spec.x_m, oy + spec.y_m)
            return x, y, parent.z_m + oz, parent.yaw_rad
        half = jit.object_position_m
        x, y = parent.to_world_xy(spec.x_m + uniform(half), spec.y_m + uniform(half))
        yaw = parent.yaw_rad + math.radians(spec.yaw_deg + uniform(jit.furniture_yaw_deg))
        return x, y, parent.support_z_m, yaw


def _extent(
    spec: EntitySpec, template: TemplateSpec, z: float
) -> tuple[float, tuple[float, float, float], float]:
    """The body's height (an object rests a little above `z`), its half extents x, y and full
    height, and the height of the surface its children rest on."""
    if template.sized_by_scene:
        assert spec.size_m is not None
        sx, sy, h = spec.size_m
        return z, (sx / 2, sy / 2, h), z + h
    if template.kind == "object":
        r = template.radius_m
        rest = _object_rest_height_m(template)
        z = z + rest + FRUIT_REST_GAP_M
        return z, (r, r, 2 * rest), z + rest
    assert template.half_size_m is not None
    return z, template.half_size_m, z + template.support_z_m


def _world_xml(
    scene: SceneFile, catalog: Catalog, placed: dict[str, Placed], extra_worldbody: str
) -> str:
    """The world's MJCF: the room, the overview camera, the robot, every entity's body and the
    grasp constraints of drawers and lids."""
    bodies: list[str] = []
    equalities: list[str] = []
    drawers_of = {e.parent: e.id for e in scene.furniture if placed[e.id].template.is_drawer}
    for spec in [*scene.furniture, *scene.objects]:
        p = placed[spec.id]
        if p.template.is_drawer:
            equalities.append(_grasp_connect(spec.id, spec.id))
            continue
        fields = _body_fields(p, drawers_of, placed)
        text = (ASSETS_DIR / p.template.file).read_text()
        bodies.append(string.Template(text).substitute(fields))
        # objects have no grasp constraint: a held object stays between the pads by friction
        if p.template.has_lid:
            equalities.append(_grasp_connect(spec.id, names.lid_body(spec.id)))
    robot = catalog.robots[scene.robot.model]
    cam = scene.overview_camera
    room = scene.room
    return string.Template((ASSETS_DIR / "world.xml").read_text()).substitute(
        scene=scene.name,
        floor_half_x=f"{(room.x_max_m - room.x_min_m) / 2 + 1:.3f}",
        floor_half_y=f"{(room.y_max_m - room.y_min_m) / 2 + 1:.3f}",
        floor_pos=_fmt(((room.x_max_m + room.x_min_m) / 2, (room.y_max_m + room.y_min_m) / 2, 0.0)),
        overview_pos=_fmt(cam.pos_m),
        overview_xyaxes=_look_at_xyaxes(cam.pos_m, cam.look_at_m),
        overview_fovy=f"{cam.fovy_deg:.2f}",
        robot=(ASSETS_DIR / robot.body_file).read_text(),
        robot_actuators=(ASSETS_DIR / robot.actuator_file).read_text(),
        bodies="\n".join(bodies),
        extra_worldbody=extra_worldbody,
        equalities="\n".join(equalities),
    )


def _grasp_connect(entity_id: str, body: str) -> str:
    """The (inactive) constraint that holds `body` of `entity_id` to the gripper when grasped."""
    return (
        f'    <connect name="{names.grasp_eq(entity_id)}" body1="{names.GRIPPER_BODY}" '
        f'body2="{body}" anchor="0 0 0" active="false"/>'
    )


def _body_fields(
    p: Placed, drawers_of: dict[str | None, str], placed: dict[str, Placed]
) -> dict[str, str]:
    """The substitutions of an entity's template file: pose, colours, sizes, its drawer."""
    spec, template = p.spec, p.template
    rgba = spec.rgba or template.rgba
    drawer = placed.get(drawers_of.get(spec.id, ""))
    fields: dict[str, str] = {
        "id": spec.id,
        "pos": _fmt((p.x_m, p.y_m, p.z_m)),
        "quat": _quat_yaw(p.yaw_rad),
        "rgba": _fmt(rgba),
        "rgba_dark": _darker(rgba),
        "rgba_lid": _fmt(template.rgba_lid or rgba),
        "rgba_drawer": _fmt(template.rgba_drawer or rgba),
        "rgba_drawer_dark": _darker(template.rgba_drawer or rgba, 0.8),
        "drawer_id": drawers_of.get(spec.id, f"{spec.id}_drawer"),
        "drawer_travel": f"{drawer.template.travel_m if drawer else 0.0:.4f}",
        "radius": f"{template.radius_m:.4f}",
        "half_height": f"{template.half_height_m:.4f}",
        "cap_radius": f"{template.radius_m * 0.6:.4f}",
        "cap_z": f"{template.half_height_m:.4f}",
        "mass": f"{template.mass_kg:.4f}",
    }
    if template.sized_by_scene:
        hx, hy, h = p.half_size_m
        fields |= {
            "hx": f"{hx:.4f}",
            "hy": f"{hy:.4f}",
            "top_z": f"{h - 0.015:.4f}",
            "leg_x": f"{hx - 0.04:.4f}",
            "leg_y": f"{hy - 0.04:.4f}",
            "leg_hz": f"{(h - 0.03) / 2:.4f}",
        }
    return fields


def _look_at_xyaxes(pos: tuple[float, float, float], target: tuple[float, float, float]) -> str:
    fx, fy, fz = (target[0] - pos[0], target[1] - pos[1], target[2] - pos[2])
    n = math.sqrt(fx * fx + fy * fy + fz * fz)
    fx, fy, fz = fx / n, fy / n, fz / n
    # right = forward x up(z)
    rx, ry, rz = fy, -fx, 0.0
    rn = math.hypot(rx, ry) or 1.0
    rx, ry = rx / rn, ry / rn
    # camera up = right x forward
    ux, uy, uz = ry * fz - rz * fy, rz * fx - rx * fz, rx * fy - ry * fx
    return _fmt((rx, ry, rz, ux, uy, uz))
