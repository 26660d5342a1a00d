"""The template catalog (`assets/catalog.toml`): for each template a scene may use, its MJCF
file, the geometry the composer places it by, its default colours and its roles (a lid, a
drawer, a cabinet holding one, a support surface, a dish). Code asks a template for a role,
never for its name."""

from __future__ import annotations

from pathlib import Path

import msgspec

from simulator.errors import SceneError

ASSETS_DIR = Path(__file__).parent / "assets"
CATALOG_PATH = ASSETS_DIR / "catalog.toml"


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
    has_lid: bool = False
    """A container with a hinged lid (`names.lid_body`, `names.lid_hinge`), opened by the lid's
    handle; the grasp constraint holds the lid."""
    is_drawer: bool = False
    """A drawer: it slides out of its parent (a `holds_drawer` template, whose XML holds its
    body), at `origin_in_parent_m`; it has no XML of its own."""
    holds_drawer: bool = False
    """A cabinet: exactly one drawer entry has it as parent; things go into the drawer, not on
    the cabinet."""
    support_surface: bool = False
    """A free-standing top (a table): things are set down and found on it, and it is worked at
    from any of its sides."""
    sized_by_scene: bool = False
    """Its footprint and height come from the scene entry's `size_m`, not from the catalog."""
    dish: bool = False
    """A dish standing on a support (a plate): what lies beside it on that support must clear
    its rim."""
    fits_containers: bool = False
    """An object small enough to go into a box, a drawer and onto a plate."""

    def footprint_m(self) -> float:
        """Radius of the circle around the object's footprint on its support."""
        return self.footprint_radius_m or self.radius_m

    @property
    def opens(self) -> bool:
        """A container that opens: a lid on a hinge or a drawer on its slide."""
        return self.has_lid or self.is_drawer


class ArmModel(msgspec.Struct, forbid_unknown_fields=True):
    """One arm of a robot model (`[[robots.<model>.arms]]`, the primary arm first): how its
    MuJoCo names are prefixed, its joints, its IK solver and its named poses
    (`simulator/kinematics.py`)."""

    ontology_individual: str
    """The arm's individual in the ontology (its workspace table is `sectionOf` it)."""
    prefix: str = ""
    joints: int = 5
    solver: str = "youbot"
    """`youbot` (the closed form of simulator/arm.py) or `mink` (differential IK on the MJCF)."""
    carry_point_base_m: list[float] = msgspec.field(default_factory=list)
    """Where the grasp point rests between actions, base frame, the gripper pointing down."""
    stow_q: list[float] = msgspec.field(default_factory=list)
    """Joint angles the empty arm folds to, out of the camera's view."""
    stow_via_q: list[float] = msgspec.field(default_factory=list)
    """Joint angles passed between the carry pose and `stow_q` (default: straight there)."""
    ik_seed_q: list[float] = msgspec.field(default_factory=list)
    """Where an IK solve far from the last solution starts (default `stow_q`)."""
    start_stowed: bool = False
    """The arm starts folded (`stow_q`) instead of in its carry pose; an arm other than the
    primary one always does."""


class RobotModel(msgspec.Struct, forbid_unknown_fields=True):
    """A robot a scene may choose (`[robot] model`): its MJCF and what the knowledge base calls
    it. What it can do (arms, payload, opening) is knowledge on that ontology class, not here."""

    body_file: str
    """MJCF inserted into the world body: the base, its links, cameras and sites."""
    actuator_file: str
    """MJCF inserted into the world's `<actuator>` section."""
    ontology_class: str
    """The class the semantic map names for the robot (`SemanticMap.robot_class`)."""
    arms: list[ArmModel] = msgspec.field(default_factory=list)
    workspace_file: str = ""
    """The primary arm's workspace table (ontology/, `python -m services.executor.workspace
    --robot <model> --write`): the one model of reach, for the executor and the knowledge base."""
    workspace_max_bearing_rad: float = 0.0
    """How far off the base's forward axis the workspace table holds (0: the yaw joint's
    limit). The table is measured on the centre line; an arm beside it (a dual-arm robot's)
    reaches the same distance only near that line."""
    description: str = ""


class Catalog(msgspec.Struct, forbid_unknown_fields=True):
    templates: dict[str, TemplateSpec]
    robots: dict[str, RobotModel] = msgspec.field(default_factory=dict)


def load_catalog(path: Path = CATALOG_PATH) -> Catalog:
    """Decode the template catalog."""
    try:
        return msgspec.toml.decode(path.read_bytes(), type=Catalog)
    except msgspec.ValidationError as exc:
        raise SceneError(f"{path}: {exc}") from exc
