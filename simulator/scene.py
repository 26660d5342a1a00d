"""Scene files (TOML): their format, the built-in scenes (`scenes/`), loading and validation.

A scene file names furniture and objects by template (`catalog.py`) and places them in the world
or relative to a parent (an apple on `table_1`, in `box_1`, in `drawer_1`). `compose.py` turns
one into MJCF for a seed, which jitters every pose by a few centimetres and degrees; what is on
or in what never changes.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import msgspec

from simulator.catalog import Catalog
from simulator.errors import SceneError
from simulator.sensor import PoseModel, SensorModel

SCENES_DIR = Path(__file__).parent / "scenes"


# --------------------------------------------------------------------------- file formats


class BatterySpec(msgspec.Struct, forbid_unknown_fields=True):
    """The robot's battery (`[robot.battery]`; without the table the robot never runs down).
    What each action costs is the robot's specification: the executor publishes the charge in
    its state and this model in its semantic map, and the knowledge base plans charging."""

    start_pct: float = 100.0
    """Charge at the reset, percent of full."""
    use_pct_per_m: float = 0.0
    """Driving, per metre of the planned path."""
    use_pct_per_action: dict[str, float] = {}
    """Per call of an executor action by its key's last part (`pick_up`, `open`, ...)."""
    charge_pct_per_s: float = 10.0
    """How fast `charge` fills it, per simulated second."""


class RobotStart(msgspec.Struct, forbid_unknown_fields=True):
    """Which robot the scene has (`model`, an entry of the catalog's `[robots]`) and where its
    base starts, world frame."""

    model: str = "youbot"
    x_m: float = 0.0
    y_m: float = 0.0
    yaw_deg: float = 0.0
    battery: BatterySpec | None = None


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


class SensorSpec(msgspec.Struct, forbid_unknown_fields=True):
    """How the robot senses (`simulator/sensor.py`): its RGB-D camera's model (`[sensor.camera]`)
    and how well it knows where the camera is (`[sensor.pose]`). Both are on by default;
    `enabled = false` in either gives the exact render or the simulator's pose."""

    camera: SensorModel = msgspec.field(default_factory=SensorModel)
    pose: PoseModel = msgspec.field(default_factory=PoseModel)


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
    charger: bool = False
    """Furniture: a charging station stands at it; the robot charges at its stand-off."""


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
    sensor: SensorSpec = msgspec.field(default_factory=SensorSpec)
    furniture: list[EntitySpec] = msgspec.field(default_factory=list)
    objects: list[EntitySpec] = msgspec.field(default_factory=list)
    faults: list[FaultSpec] = msgspec.field(default_factory=list)
    events: list[dict[str, Any]] = msgspec.field(default_factory=list)
    """`[[events]]`: what someone does to the world while the robot works (`schemas/events.py`;
    the executor reads them, the simulator does not)."""


KNOWN_FAULT_KINDS = ("slip",)
KNOWN_FAULT_ACTIONS = ("pick_up",)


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


def validate(scene: SceneFile, catalog: Catalog) -> None:
    """Reject what would make a broken world, naming what exists instead."""
    if scene.robot.model not in catalog.robots:
        raise SceneError(
            f"{scene.name}: [robot] model {scene.robot.model!r} is not a robot the catalog has; "
            f"known: {', '.join(sorted(catalog.robots))}"
        )
    _check_entities(scene, catalog)
    _check_parents(scene, catalog)
    _check_drawers(scene, catalog)
    _check_faults(scene)


def _check_entities(scene: SceneFile, catalog: Catalog) -> None:
    """Unique well-formed ids, known templates in the right table, sizes where the scene
    gives them."""
    known_templates = sorted(catalog.templates)
    seen: set[str] = set()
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
            if template.sized_by_scene and spec.size_m is None:
                raise SceneError(
                    f"{scene.name}: {spec.id}: a {spec.template} needs size_m = [x, y, height]"
                )


def _check_parents(scene: SceneFile, catalog: Catalog) -> None:
    """Every parent exists, a drawer's parent holds drawers, and no entity is its own
    ancestor."""
    all_specs = [*scene.furniture, *scene.objects]
    by_id = {s.id: s for s in all_specs}
    ids = sorted(by_id)
    for spec in all_specs:
        if spec.parent is not None and spec.parent not in by_id:
            raise SceneError(
                f"{scene.name}: {spec.id}: unknown parent {spec.parent!r}; known: {', '.join(ids)}"
            )
        if catalog.templates[spec.template].is_drawer and (
            spec.parent is None or not catalog.templates[by_id[spec.parent].template].holds_drawer
        ):
            holders = "/".join(sorted(k for k, t in catalog.templates.items() if t.holds_drawer))
            raise SceneError(
                f"{scene.name}: {spec.id}: a {spec.template} needs a {holders} as parent"
            )
    for spec in all_specs:  # no cycles
        chain: list[str] = []
        cur: EntitySpec | None = spec
        while cur is not None and cur.parent is not None:
            if cur.id in chain:
                raise SceneError(f"{scene.name}: parent cycle through {' -> '.join(chain)}")
            chain.append(cur.id)
            cur = by_id.get(cur.parent)


def _check_drawers(scene: SceneFile, catalog: Catalog) -> None:
    """A cabinet has exactly one drawer."""
    drawers = [s for s in scene.furniture if catalog.templates[s.template].is_drawer]
    for cab in scene.furniture:
        if not catalog.templates[cab.template].holds_drawer:
            continue
        n = sum(1 for s in drawers if s.parent == cab.id)
        if n != 1:
            raise SceneError(
                f"{scene.name}: {cab.template} {cab.id} needs exactly one drawer entry, has {n}"
            )


def _check_faults(scene: SceneFile) -> None:
    """Faults of known actions and kinds, on objects the scene has."""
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
