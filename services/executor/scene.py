"""Scene files (TOML) and the template catalog, composed into one MJCF world per seed.

A scene file names furniture and objects by template and places them in the world or relative
to a parent (an apple on `table_1`, in `box_1`, in `drawer_1`). The seed jitters every pose by a
few centimetres and degrees; what is on or in what never changes.
"""

from __future__ import annotations

import math
import random
import string
from dataclasses import dataclass
from pathlib import Path

import msgspec

from services.executor import names
from services.executor.errors import SceneError

ASSETS_DIR = Path(__file__).parent / "assets"
SCENES_DIR = Path(__file__).parent / "scenes"
CATALOG_PATH = ASSETS_DIR / "catalog.toml"

FRUIT_REST_GAP_M = 0.001
"""Objects are spawned this far above their support so they settle without interpenetration."""


# --------------------------------------------------------------------------- file formats


class RobotStart(msgspec.Struct, forbid_unknown_fields=True):
    """Where the robot base starts, world frame."""

    x_m: float = 0.0
    y_m: float = 0.0
    yaw_deg: float = 0.0


class Jitter(msgspec.Struct, forbid_unknown_fields=True):
    """Uniform pose noise drawn from the seed (half-widths); zero for a seed of None."""

    furniture_position_m: float = 0.03
    furniture_yaw_deg: float = 3.0
    object_position_m: float = 0.01
    robot_position_m: float = 0.02
    robot_yaw_deg: float = 2.0


class Room(msgspec.Struct, forbid_unknown_fields=True):
    """Floor extents the base may drive in, world frame."""

    x_min_m: float = -2.5
    x_max_m: float = 3.0
    y_min_m: float = -1.5
    y_max_m: float = 3.5


class OverviewCamera(msgspec.Struct, forbid_unknown_fields=True):
    """The fixed overview camera: where it is and the point it looks at."""

    pos_m: tuple[float, float, float] = (0.3, -2.0, 3.4)
    look_at_m: tuple[float, float, float] = (0.3, 1.1, 0.0)
    fovy_deg: float = 65.0


class EntitySpec(msgspec.Struct, forbid_unknown_fields=True):
    """One piece of furniture or one object of a scene."""

    id: str
    """Map id (`table_1`, `box_1`, `apple_1`), also the MuJoCo body name."""
    cls: str = msgspec.field(name="class")
    """Ontology class (`Table`, `Box`, `Cabinet`, `Drawer`, `Plate`, `Apple`, ...)."""
    template: str
    """Catalog template (`table`, `box`, `cabinet`, `drawer`, `plate`, `apple`, ...)."""
    x_m: float = 0.0
    """Position in the parent's frame (the world when there is no parent)."""
    y_m: float = 0.0
    yaw_deg: float = 0.0
    parent: str | None = None
    """The entity it stands on or in; its z is the parent's support surface."""
    size_m: tuple[float, float, float] | None = None
    """Tables only: length x, width y, height."""
    rgba: tuple[float, float, float, float] | None = None
    """Colour override."""
    open_fraction: float = 0.0
    """Boxes and drawers: initial opening, 0 closed to 1 fully open."""


class FaultSpec(msgspec.Struct, forbid_unknown_fields=True):
    """A fault the scene injects by itself (scene 2's slipping apple)."""

    action: str
    """The action it strikes: only `pick_up` supports scene faults."""
    kind: str
    """`slip`: the grasp releases during the lift and the object falls back."""
    object: str | None = None
    """Only grasps of this object are struck (any object when None)."""
    count: int = 1
    """How many grasps it strikes before it is spent."""


class SceneFile(msgspec.Struct, forbid_unknown_fields=True):
    """A whole scene file."""

    name: str
    description: str = ""
    robot: RobotStart = msgspec.field(default_factory=RobotStart)
    jitter: Jitter = msgspec.field(default_factory=Jitter)
    room: Room = msgspec.field(default_factory=Room)
    overview_camera: OverviewCamera = msgspec.field(default_factory=OverviewCamera)
    furniture: list[EntitySpec] = msgspec.field(default_factory=list)
    objects: list[EntitySpec] = msgspec.field(default_factory=list)
    faults: list[FaultSpec] = msgspec.field(default_factory=list)


class TemplateSpec(msgspec.Struct, forbid_unknown_fields=True):
    """One catalog entry (see assets/catalog.toml)."""

    file: str
    kind: str
    approach: str = "any"
    standoff_m: float = 0.0
    support_z_m: float = 0.0
    half_size_m: tuple[float, float, float] | None = None
    origin_in_parent_m: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius_m: float = 0.0
    half_height_m: float = 0.0
    mass_kg: float = 0.1
    rgba: tuple[float, float, float, float] = (0.5, 0.5, 0.5, 1.0)
    rgba_lid: tuple[float, float, float, float] | None = None
    rgba_drawer: tuple[float, float, float, float] | None = None
    travel_m: float = 0.0
    """How far a drawer slides out when fully open (its joint's range)."""
    footprint_radius_m: float = 0.0
    """Of the circle around an object's footprint where it is not round (a banana's length);
    0: its `radius_m`."""

    def footprint_m(self) -> float:
        """Radius of the circle around the object's footprint on its support."""
        return self.footprint_radius_m or self.radius_m


class Catalog(msgspec.Struct, forbid_unknown_fields=True):
    templates: dict[str, TemplateSpec]


KNOWN_FAULT_KINDS = ("slip",)
KNOWN_FAULT_ACTIONS = ("pick_up",)


def load_catalog(path: Path = CATALOG_PATH) -> Catalog:
    """Decode the template catalog."""
    try:
        return msgspec.toml.decode(path.read_bytes(), type=Catalog)
    except msgspec.ValidationError as exc:
        raise SceneError(f"{path}: {exc}") from exc


def scene_path(number: int) -> Path:
    """The file of built-in scene `number` (1..4)."""
    path = SCENES_DIR / f"scene{number}.toml"
    if not path.exists():
        known = sorted(p.stem for p in SCENES_DIR.glob("scene*.toml"))
        raise SceneError(f"no built-in scene {number}; known: {', '.join(known)}")
    return path


def load_scene(path: Path) -> SceneFile:
    """Decode a scene file; a typo in a field name is an error naming its path."""
    try:
        return msgspec.toml.decode(Path(path).read_bytes(), type=SceneFile)
    except (msgspec.ValidationError, msgspec.DecodeError) as exc:
        raise SceneError(f"{path}: {exc}") from exc
    except OSError as exc:
        raise SceneError(f"cannot read scene file {path}: {exc}") from exc


# --------------------------------------------------------------------------- composition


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


def compose(scene: SceneFile, seed: int | None, catalog: Catalog | None = None) -> ComposedScene:
    """Validate a scene and compose its MJCF for `seed` (None: no jitter)."""
    catalog = catalog or load_catalog()
    rng = random.Random(seed)
    jit = scene.jitter if seed is not None else Jitter(0.0, 0.0, 0.0, 0.0, 0.0)

    def uniform(half: float) -> float:
        return rng.uniform(-half, half) if half > 0 else 0.0

    _validate(scene, catalog)
    entities = {e.id: e for e in [*scene.furniture, *scene.objects]}
    placed: dict[str, Placed] = {}

    def place(spec: EntitySpec) -> Placed:
        if spec.id in placed:
            return placed[spec.id]
        template = catalog.templates[spec.template]
        is_object = template.kind == "object"
        if spec.parent is None:
            dx, dy = uniform(jit.furniture_position_m), uniform(jit.furniture_position_m)
            x, y, z = spec.x_m + dx, spec.y_m + dy, 0.0
            yaw = math.radians(spec.yaw_deg + uniform(jit.furniture_yaw_deg))
        else:
            parent = place(entities[spec.parent])
            if spec.template == "drawer":
                ox, oy, oz = catalog.templates["drawer"].origin_in_parent_m
                x, y = parent.to_world_xy(ox + spec.x_m, oy + spec.y_m)
                z = parent.z_m + oz
                yaw = parent.yaw_rad
            else:
                half = jit.object_position_m
                x, y = parent.to_world_xy(spec.x_m + uniform(half), spec.y_m + uniform(half))
                z = parent.support_z_m
                yaw = parent.yaw_rad + math.radians(spec.yaw_deg + uniform(jit.furniture_yaw_deg))
        if spec.template == "table":
            assert spec.size_m is not None
            sx, sy, h = spec.size_m
            half_size = (sx / 2, sy / 2, h)
            support = z + h
        elif is_object:
            r = template.radius_m
            rest = _object_rest_height_m(template)
            half_size = (r, r, 2 * rest)
            z = z + rest + FRUIT_REST_GAP_M
            support = z + rest
        else:
            assert template.half_size_m is not None
            half_size = template.half_size_m
            support = z + template.support_z_m
        result = Placed(spec, template, x, y, z, yaw, half_size, support)
        placed[spec.id] = result
        return result

    for spec in entities.values():
        place(spec)

    bodies: list[str] = []
    equalities: list[str] = []
    drawers_of = {e.parent: e.id for e in scene.furniture if e.template == "drawer"}
    for spec in [*scene.furniture, *scene.objects]:
        p = placed[spec.id]
        if spec.template == "drawer":
            equalities.append(
                f'    <connect name="{names.grasp_eq(spec.id)}" body1="{names.GRIPPER_BODY}" '
                f'body2="{spec.id}" anchor="0 0 0" active="false"/>'
            )
            continue
        template = p.template
        rgba = spec.rgba or template.rgba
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
            "drawer_travel": f"{catalog.templates['drawer'].travel_m:.4f}",
            "radius": f"{template.radius_m:.4f}",
            "half_height": f"{template.half_height_m:.4f}",
            "cap_radius": f"{template.radius_m * 0.6:.4f}",
            "cap_z": f"{template.half_height_m:.4f}",
            "mass": f"{template.mass_kg:.4f}",
        }
        if spec.template == "table":
            hx, hy, h = p.half_size_m
            fields |= {
                "hx": f"{hx:.4f}",
                "hy": f"{hy:.4f}",
                "top_z": f"{h - 0.015:.4f}",
                "leg_x": f"{hx - 0.04:.4f}",
                "leg_y": f"{hy - 0.04:.4f}",
                "leg_hz": f"{(h - 0.03) / 2:.4f}",
            }
        text = (ASSETS_DIR / template.file).read_text()
        bodies.append(string.Template(text).substitute(fields))
        if template.kind == "object":
            equalities.append(
                f'    <weld name="{names.grasp_eq(spec.id)}" body1="{names.GRIPPER_BODY}" '
                f'body2="{spec.id}" active="false"/>'
            )
        elif spec.template == "box":
            equalities.append(
                f'    <connect name="{names.grasp_eq(spec.id)}" body1="{names.GRIPPER_BODY}" '
                f'body2="{names.lid_body(spec.id)}" anchor="0 0 0" active="false"/>'
            )

    rs = scene.robot
    robot_start = (
        rs.x_m + uniform(jit.robot_position_m),
        rs.y_m + uniform(jit.robot_position_m),
        math.radians(rs.yaw_deg + uniform(jit.robot_yaw_deg)),
    )
    cam = scene.overview_camera
    room = scene.room
    world = string.Template((ASSETS_DIR / "world.xml").read_text()).substitute(
        scene=scene.name,
        floor_half_x=f"{(room.x_max_m - room.x_min_m) / 2 + 1:.3f}",
        floor_half_y=f"{(room.y_max_m - room.y_min_m) / 2 + 1:.3f}",
        floor_pos=_fmt(((room.x_max_m + room.x_min_m) / 2, (room.y_max_m + room.y_min_m) / 2, 0.0)),
        overview_pos=_fmt(cam.pos_m),
        overview_xyaxes=_look_at_xyaxes(cam.pos_m, cam.look_at_m),
        overview_fovy=f"{cam.fovy_deg:.2f}",
        robot=(ASSETS_DIR / "robot.xml").read_text(),
        bodies="\n".join(bodies),
        equalities="\n".join(equalities),
    )
    furniture = {e.id: placed[e.id] for e in scene.furniture}
    objects = {e.id: placed[e.id] for e in scene.objects}
    opens = {
        e.id: min(max(e.open_fraction, 0.0), 1.0)
        for e in scene.furniture
        if e.template in ("box", "drawer")
    }
    return ComposedScene(scene, seed, world, robot_start, furniture, objects, opens)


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


def _validate(scene: SceneFile, catalog: Catalog) -> None:
    """Reject what would make a broken world, naming what exists instead."""
    known_templates = sorted(catalog.templates)
    seen: set[str] = set()
    all_specs = [*scene.furniture, *scene.objects]
    for group, specs, kind in (
        ("furniture", scene.furniture, "furniture"),
        ("objects", scene.objects, "object"),
    ):
        for spec in specs:
            if spec.id in seen:
                raise SceneError(f"{scene.name}: duplicate id {spec.id!r}")
            seen.add(spec.id)
            if not spec.id or not spec.id.replace("_", "").isalnum():
                raise SceneError(f"{scene.name}: id {spec.id!r} must be letters, digits and '_'")
            template = catalog.templates.get(spec.template)
            if template is None:
                raise SceneError(
                    f"{scene.name}: {spec.id}: unknown template {spec.template!r}; "
                    f"known: {', '.join(known_templates)}"
                )
            if template.kind != kind:
                raise SceneError(
                    f"{scene.name}: {spec.id}: template {spec.template!r} is a {template.kind}, "
                    f"it belongs in [[{'objects' if template.kind == 'object' else 'furniture'}]] "
                    f"not [[{group}]]"
                )
            if spec.template == "table" and spec.size_m is None:
                raise SceneError(f"{scene.name}: {spec.id}: a table needs size_m = [x, y, height]")
    ids = sorted(seen)
    by_id = {s.id: s for s in all_specs}
    for spec in all_specs:
        if spec.parent is not None and spec.parent not in by_id:
            raise SceneError(
                f"{scene.name}: {spec.id}: unknown parent {spec.parent!r}; known: {', '.join(ids)}"
            )
        if spec.template == "drawer" and (
            spec.parent is None or by_id[spec.parent].template != "cabinet"
        ):
            raise SceneError(f"{scene.name}: {spec.id}: a drawer needs a cabinet as parent")
    for spec in all_specs:  # no cycles
        chain: list[str] = []
        cur: EntitySpec | None = spec
        while cur is not None and cur.parent is not None:
            if cur.id in chain:
                raise SceneError(f"{scene.name}: parent cycle through {' -> '.join(chain)}")
            chain.append(cur.id)
            cur = by_id.get(cur.parent)
    cabinets = [s.id for s in scene.furniture if s.template == "cabinet"]
    for cab in cabinets:
        n = sum(1 for s in scene.furniture if s.template == "drawer" and s.parent == cab)
        if n != 1:
            raise SceneError(f"{scene.name}: cabinet {cab} needs exactly one drawer entry, has {n}")
    object_ids = sorted(s.id for s in scene.objects)
    for fault in scene.faults:
        if fault.action not in KNOWN_FAULT_ACTIONS:
            raise SceneError(
                f"{scene.name}: fault action {fault.action!r}; "
                f"known: {', '.join(KNOWN_FAULT_ACTIONS)}"
            )
        if fault.kind not in KNOWN_FAULT_KINDS:
            raise SceneError(
                f"{scene.name}: fault kind {fault.kind!r}; known: {', '.join(KNOWN_FAULT_KINDS)}"
            )
        if fault.object is not None and fault.object not in object_ids:
            raise SceneError(
                f"{scene.name}: fault object {fault.object!r}; known: {', '.join(object_ids)}"
            )
