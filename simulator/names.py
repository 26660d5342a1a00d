"""Every MuJoCo name of the robot, the cameras and the scene entities, in one place (the
composer writes them, `ids.py` resolves them to ids at load, the executor moves by them).

Scene entities use their map id as body name (`table_1`, `box_1`, `drawer_1`, `apple_1`); the
`PartName`s below derive the names of their parts.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Final

BASE_BODY: Final = "base"
BASE_JOINTS: Final = ("base_x", "base_y", "base_yaw")
BASE_ACTUATORS: Final = ("base_x", "base_y", "base_yaw")
BASE_CHASSIS_GEOM: Final = "base_chassis"

ARM_JOINTS: Final = ("arm_1", "arm_2", "arm_3", "arm_4", "arm_5")
ARM_ACTUATORS: Final = ("arm_1", "arm_2", "arm_3", "arm_4", "arm_5")
ARM_BODIES: Final = ("arm_link1", "arm_link2", "arm_link3", "arm_link4", "gripper")
SHOULDER_BODY: Final = "arm_link2"

GRIPPER_BODY: Final = "gripper"
GRASP_SITE: Final = "grasp_site"
FINGER_JOINTS: Final = ("finger_left", "finger_right")
FINGER_ACTUATORS: Final = ("finger_left", "finger_right")
FINGER_GEOMS: Final = ("finger_left_geom", "finger_right_geom")
FINGER_BODIES: Final = ("finger_left", "finger_right")
PALM_GEOM: Final = "gripper_palm"

ROBOT_CAMERA: Final = "robot_cam"
OVERVIEW_CAMERA: Final = "overview_cam"
CAMERAS: Final = (ROBOT_CAMERA, OVERVIEW_CAMERA)

FLOOR_GEOM: Final = "floor"


@dataclass(frozen=True)
class PartName:
    """How the MuJoCo name of one part of a scene entity derives from the entity's id: the id
    between a prefix and a suffix (`lid_body("box_1")` is `box_1_lid`)."""

    suffix: str = ""
    prefix: str = ""

    def __call__(self, entity_id: str) -> str:
        return f"{self.prefix}{entity_id}{self.suffix}"


grasp_eq: Final = PartName(prefix="grasp_")
"""The (inactive at load) grasp constraint between the gripper and an object or handle."""
lid_body: Final = PartName("_lid")
"""A box's lid."""
lid_hinge: Final = PartName("_hinge")
"""The hinge of a box's lid."""
drawer_slide: Final = PartName("_slide")
"""A drawer's slide joint."""
handle_geom: Final = PartName("_handle")
"""The handle of a box lid or a drawer (same scheme for both)."""
handle_site: Final = PartName("_handle_site")
"""The site on a box lid's or a drawer's handle."""
free_joint: Final = PartName("_free")
"""An object's free joint."""
