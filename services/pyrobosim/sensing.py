"""What the PyRoboSim robot perceives: PyRoboSim's detect at the spawn it stands at, every
object lying there as a `Detection` of its class (by the mapping), exact, with no image box."""

from __future__ import annotations

from typing import Any

from schemas.perception import Detection
from services.pyrobosim.mapping import Mapping


def detected_objects(
    robot: Any, mapping: Mapping, class_filter: str | None = None
) -> list[Detection] | None:
    """The objects PyRoboSim's `detect_objects` found, by name (only `class_filter`'s when
    given); None when the detect failed (the robot is at no spawn)."""
    result = robot.detect_objects()
    if not result.is_success():
        return None
    detections: list[Detection] = []
    for obj in sorted(robot.last_detected_objects, key=lambda o: o.name):
        label = mapping.object_class(obj.category)
        if class_filter and label != class_filter:
            continue
        dx, dy, dz = (float(v) for v in obj.cuboid_dims)
        detections.append(
            Detection(
                label=label,
                score=1.0,
                box_px=(0.0, 0.0, 0.0, 0.0),
                position_m=(float(obj.pose.x), float(obj.pose.y), float(obj.pose.z)),
                size_m=(max(dx, dy), min(dx, dy), dz),
            )
        )
    return detections
