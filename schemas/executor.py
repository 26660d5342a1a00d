"""Executor channels: primitive actions, the state snapshot, frames and the world-state stream.

Keys are suffixes under the prefix (default `artprof`); build the full key with
`schemas.common.full_key(prefix, KEY)`. Action queries take a JSON payload (or selector
parameters) and answer an `ActionResult`, or an `Error` when the request itself is wrong (bad
fields, unknown ids, another action running). An action that ran and failed in the world is an
`ActionResult` with `success = false`, a `code` and a `reason`.
"""

from __future__ import annotations

from typing import Any, Final, Literal

import msgspec

# ----------------------------------------------------------------------------- actions

NAVIGATE_TO_KEY: Final = "executor/action/navigate_to"
"""Query `NavigateToRequest` -> `ActionResult`."""
PICK_UP_KEY: Final = "executor/action/pick_up"
"""Query `PickUpRequest` -> `ActionResult`."""
PUT_DOWN_KEY: Final = "executor/action/put_down"
"""Query `PutDownRequest` -> `ActionResult`."""
OPEN_BOX_KEY: Final = "executor/action/open_box"
"""Query `OpenBoxRequest` -> `ActionResult`."""
OPEN_DRAWER_KEY: Final = "executor/action/open_drawer"
"""Query `OpenDrawerRequest` -> `ActionResult`."""
OPEN_KEY: Final = "executor/action/open"
"""Query `OpenRequest` -> `ActionResult`: open what `place_id` names, whatever its kind (MuJoCo: a
box or a drawer; PyRoboSim: the storage place or door the robot stands at)."""
CLOSE_KEY: Final = "executor/action/close"
"""Query `CloseRequest` -> `ActionResult`: close what `place_id` names (MuJoCo: a box's lid
lowered or a drawer pushed in by the arm; PyRoboSim: the storage place or door the robot stands
at)."""
CHARGE_KEY: Final = "executor/action/charge"
"""Query `ChargeRequest` -> `ActionResult`: charge the battery at the charger `place_id` the
robot stands at, until full (PyRoboSim charges on arrival at a charger; MuJoCo at the scene's
`charge_pct_per_s`). Optional: served where the robot has a battery model."""
INJECT_FAULT_KEY: Final = "executor/inject_fault"
"""Query `InjectFaultRequest` -> `InjectFaultReply`."""
SNAPSHOT_KEY: Final = "executor/snapshot"
"""Query `SnapshotRequest` (empty) -> `WorldState`."""
SEMANTIC_MAP_KEY: Final = "executor/semantic_map"
"""Query `SemanticMapRequest` (empty) -> `schemas.knowledge.SemanticMap`."""
RESET_KEY: Final = "executor/reset"
"""Query `ResetRequest` -> `WorldState` (after the scene was rebuilt for the seed)."""
PING_KEY: Final = "executor/ping"
"""Query `schemas.common.Ping` -> `schemas.common.Pong`."""

ACTION_NAMES: Final = (
    "navigate_to",
    "pick_up",
    "put_down",
    "open_box",
    "open_drawer",
    "open",
    "close",
    "charge",
)

FAILURE_CODES: Final = (
    "not_reachable",
    "slipped",
    "nothing_grasped",
    "timeout",
    "no_path",
    "blocked",
    "not_holding",
    "hands_full",
    "handle_missed",
    "not_open",
    "not_placed",
    "not_capable",
    "injected",
    "chance",
    "not_closed",
    "out_of_battery",
)
"""Every `ActionResult.code` an action that ran and failed may carry (docs/executor-contract.md
says what each means and what the planner does with it)."""


class GraspParams(msgspec.Struct, forbid_unknown_fields=True):
    """How to grasp, from the knowledge base's manipulation operator (`serviceReq`)."""

    opening_m: float = 0.10
    """Distance between the finger pads before closing (at most 0.14); wider tolerates more
    position error across the fingers."""
    approach_height_m: float = 0.12
    """The gripper comes down on the object from this far above the grasp point."""
    lift_height_m: float = 0.10
    """How far the object is lifted after closing."""
    grasp_height_offset_m: float = 0.0
    """Grasp point relative to the object's centre, up positive."""
    approach: Literal["top", "side"] = "top"
    """`top`: down onto the object, the pads closing across it at the grasp point; `side`:
    horizontally from the robot towards the object's axis (an upright cylinder), the pads
    closing across it at the grasp height."""
    arms: int = 1
    """How many arms hold the object together; an executor with fewer refuses the grasp
    (`not_capable`) before anything moves."""
    grasp_force_n: float = 10.0
    """Each finger pad's push while holding (at most 25): friction at the pads carries the
    object, so too little force for its weight lets it slip."""


class NavigateToRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Drive to a stand-off pose near a map entity or a point; exactly one of the two."""

    target: str | None = None
    """Map id (`table_1`, `plate_1`, `box_1`, `cabinet_1`, `drawer_1`)."""
    position_m: tuple[float, float, float] | None = None
    """A world point (e.g. a perceived object) to stand within the arm's reach of."""
    view_xy_m: tuple[float, float] | None = None
    """With `target`, a surface: the part of it the robot's camera is to see (world x, y; the
    knowledge base's choice when an earlier look left that part uncovered). The executor stands
    at the side of the target nearest this point. An executor with one stand-off per place may
    ignore it (PyRoboSim)."""


class PickUpRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Grasp what is at `position_m` (perception's estimate, world frame) and lift it."""

    position_m: tuple[float, float, float]
    """Object centre estimate, world frame, metres."""
    grasp: GraspParams = msgspec.field(default_factory=GraspParams)
    object_size_m: tuple[float, float, float] | None = None
    """What perception measured of the object (length, width, height): the executor sets it down
    by this height later. None: it uses the gap its fingers closed to."""
    object_id: str | None = None
    """What the caller believes it is (echoed in the result; the executor does not use it)."""
    object_class: str | None = None
    """The ontology class the caller believes the object is (`Banana`). An executor that knows
    what it grasps takes only an object of this class and fails `nothing_grasped` otherwise
    (PyRoboSim, whose sensor names each object's category); one that grasps at a point (the
    MuJoCo executor) does not use it. None: whatever is there."""
    operator: str | None = None
    """The knowledge base's operator that chose the grasp (echoed)."""
    hold_s: float = 0.0
    """Hold the object lifted this long (sim seconds) before checking it is still in the hand
    and going back to carry (Experiment 1 holds each object two seconds)."""


class PutDownRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Set the held object down on/in a map entity or at a point; exactly one of the two."""

    target: str | None = None
    """Map id of the place (`plate_1`, `table_2`, `box_1`, `drawer_1`)."""
    position_m: tuple[float, float, float] | None = None
    """Surface point the object's bottom should rest on, world frame."""
    spot_xy_m: tuple[float, float] | None = None
    """With `target`: where on it to set the object down (x, y, world frame; the target gives
    the height), a free spot beside what already stands there (the knowledge base's choice). An
    executor that places by itself may ignore it (PyRoboSim samples a free pose)."""


class OpenBoxRequest(msgspec.Struct, forbid_unknown_fields=True):
    box_id: str
    """Map id of the box (`box_1`); the robot must stand in front of it."""


class OpenDrawerRequest(msgspec.Struct, forbid_unknown_fields=True):
    drawer_id: str
    """Map id of the drawer (`drawer_1`); the robot must stand in front of its cabinet."""


class OpenRequest(msgspec.Struct, forbid_unknown_fields=True):
    place_id: str
    """Map id of a box or drawer (`box_1`), a storage place (`trash_top`) or a door
    (`hall_bedroom_kitchen`); the robot must stand in front of it or at it."""


class CloseRequest(msgspec.Struct, forbid_unknown_fields=True):
    place_id: str
    """Map id of a box or drawer, a storage place (`trash_top`) or a door; the robot must stand
    in front of it or at it."""


class ChargeRequest(msgspec.Struct, forbid_unknown_fields=True):
    place_id: str
    """Map id of a charger (a map entity with `charger` true) the robot stands at."""


class ActionResult(msgspec.Struct):
    """What an action really did, checked in the world afterwards."""

    action: str
    success: bool
    reason: str = ""
    """One sentence: why it failed, or what was achieved."""
    code: str = ""
    """Failure kind, one of `FAILURE_CODES` (`not_reachable`, `nothing_grasped`, `no_path`,
    ...); empty on success."""
    duration_s: float = 0.0
    """Wall-clock time the action took."""
    sim_time_s: float = 0.0
    """Simulated time the action took."""
    details: dict[str, Any] = {}
    stamp_s: float = 0.0
    """When the action ended, on the clock of `WorldState.stamp_s` (simulation or robot time):
    its end state carries this stamp or a later one, and a state stamped before it is older
    than the result. 0 when the executor does not say."""


class InjectFaultRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Make the next call of `action` (or of any action: `any`) fail once with `reason`."""

    action: str = "any"
    reason: str = "injected fault"


class InjectFaultReply(msgspec.Struct):
    armed: dict[str, str]
    """Pending faults: action -> reason."""


class SnapshotRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Empty."""


class SemanticMapRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Empty."""


class ResetRequest(msgspec.Struct, forbid_unknown_fields=True):
    seed: int | None = None
    """New seed; None keeps the current one."""


GROUND_TRUTH_KEY: Final = "executor/eval/ground_truth"
"""Query `GroundTruthRequest` (empty) -> `GroundTruth`. For tests and evaluation only (measuring
what really happened, scoring perception); perception and the planner must never use it.
Served only when the executor runs with `--ground-truth`."""


class GroundTruthRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Empty."""


class ObjectTruth(msgspec.Struct):
    position_m: tuple[float, float, float]
    """Centre, world frame."""
    held: bool
    """Both finger pads touch it (friction holds it)."""
    touching: list[str]
    """Map/object ids it is in contact with (`table_1`, `plate_1`, `drawer_1`, ...)."""


class AppliedEvent(msgspec.Struct):
    """An event (`schemas/events.py`) that triggered, as the evaluation key lists it."""

    index: int
    """Its place in the events list (0-based)."""
    event: str
    """`Event.describe()`: `before the 2nd pick_up: move apple_1 onto table_2`."""
    stamp_s: float
    """Simulated time it was applied."""
    applied: bool
    """False when the world did not let it happen (what it names is in the robot's hand)."""
    note: str = ""
    """What it did, or why it did not."""


class GroundTruth(msgspec.Struct):
    stamp_s: float
    objects: dict[str, ObjectTruth]
    articulations_rad_or_m: dict[str, float]
    """Raw joint positions of lid hinges (rad) and drawer slides (m)."""
    articulation_ranges: dict[str, tuple[float, float]]
    events: list[AppliedEvent] = []
    """The events that triggered since the reset, in order (none without an events file)."""
    moved_furniture_m: dict[str, tuple[float, float, float]] = {}
    """Furniture an event carried elsewhere (a plate): where its body stands now, world frame
    (the rest stands where the scene put it)."""


# ----------------------------------------------------------------------------- streams

STATE_KEY: Final = "executor/state"
"""Publication: `WorldState` at a configurable rate."""


class WorldState(msgspec.Struct, forbid_unknown_fields=True):
    """What the robot knows about itself and the articulated furniture, from its own sensors."""

    stamp_s: float
    """Simulation time, seconds."""
    base_x_m: float
    base_y_m: float
    base_yaw_rad: float
    gripper_opening_m: float = 0.0
    gripper_holding: bool = False
    """True while both fingers are in contact with something (or a handle constraint is engaged)."""
    articulations: dict[str, float] = {}
    """Opening of each articulated container as a fraction of its range, keyed by map id
    (`box_1` lid hinge, `drawer_1` slide): 0 closed, 1 fully open."""
    scene: str = ""
    """Scene name (`scene1`)."""
    busy: bool = False
    """An action is running."""
    current_action: str = ""
    location: str = ""
    """Map id of the named place the robot stands at, for backends that move between places
    (PyRoboSim: a surface, a door or a room); empty where the base moves freely (MuJoCo)."""
    room: str = ""
    """Map id of the room the base is in; empty when the backend has no rooms."""
    battery_pct: float | None = None
    """The battery's charge, percent of full; None when the robot has no battery model."""


FRAME_KEY: Final = "executor/frames/{camera}"
"""Publication: `CameraFrame` (msgpack) per camera: `robot_cam`, `overview_cam`, at the camera's
rate in simulated time, rendered only while someone subscribes."""
CAMERA_NAMES: Final = ("robot_cam", "overview_cam")
FRAME_REQUEST_KEY: Final = "executor/frame"
"""Query: `FrameRequest` → `CameraFrame` (msgpack), rendered for this request at the next
physics step (the world as it is once the request arrived)."""


class FrameRequest(msgspec.Struct, forbid_unknown_fields=True):
    """Ask for one frame of a camera, rendered now."""

    camera: str = "robot_cam"


class CameraFrame(msgspec.Struct):
    """One RGB-D frame, msgpack-encoded with raw image bytes."""

    camera: str
    stamp_s: float
    """Simulation time of the render."""
    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float
    world_T_camera: list[float]
    """4 x 4 row-major pose of the OpenCV optical frame (x right, y down, z forward) in the
    world."""
    rgb: bytes
    """height x width x 3 uint8, row-major."""
    depth_m: bytes
    """height x width float32 little-endian, metres along the optical axis."""
    self_mask: bytes = b""
    """Where the camera sees the robot's own body, from the robot's self-filter (its model drawn
    at its joint states): height x width bits, row-major, packed 8 to a byte most significant
    bit first (numpy `packbits`); empty when the sender has no self-filter."""


WAY_FRAMES_KEY: Final = "executor/way_frames"
"""Query: `WayFramesRequest` → `WayFrames` (msgpack): the frames the robot's camera took while
the base drove (`services/executor/way_frames.py`). An executor without them does not serve it
(PyRoboSim: its sensor reports what each place holds)."""


class WayFramesRequest(msgspec.Struct, forbid_unknown_fields=True):
    """The way frames of a camera numbered after `after_seq`, oldest first."""

    camera: str = "robot_cam"
    after_seq: int = 0
    """The number of the last one the caller has (0: every one kept)."""


class WayFrame(msgspec.Struct):
    seq: int
    """Its number: one more than the frame before, never restarting in the executor's process
    (a reset clears the frames kept, not the count)."""
    frame: CameraFrame


class WayFrames(msgspec.Struct):
    frames: list[WayFrame] = []
    last_seq: int = 0
    """The newest number given (below the caller's `after_seq`: the executor restarted)."""


def frame_key(camera: str) -> str:
    """The frame key suffix of one camera."""
    return FRAME_KEY.format(camera=camera)
