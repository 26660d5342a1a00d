"""Every MuJoCo name of the robot, the cameras and the scene entities, in one place (the
composer writes them, `ids.py` resolves them to ids at load, the executor moves by them).

Scene entities use their map id as body name (`table_1`, `box_1`, `drawer_1`, `apple_1`); the
functions below derive the names of their parts.
"""

from __future__ import annotations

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


def grasp_eq(entity_id: str) -> str:
    """The (inactive at load) grasp constraint between the gripper and an object or handle."""
    return f"grasp_{entity_id}"


def lid_body(box_id: str) -> str:
    return f"{box_id}_lid"


def lid_hinge(box_id: str) -> str:
    return f"{box_id}_hinge"


def drawer_slide(drawer_id: str) -> str:
    return f"{drawer_id}_slide"


def handle_geom(container_id: str) -> str:
    """The handle of a box lid or a drawer (same scheme for both)."""
    return f"{container_id}_handle"


def handle_site(container_id: str) -> str:
    return f"{container_id}_handle_site"


def free_joint(object_id: str) -> str:
    return f"{object_id}_free"
