"""The semantic map a MuJoCo world starts from: its furniture, containers and plate as prior
knowledge (objects excluded, they are for perception to find), each lid's and drawer's state,
and the robot's class."""

from __future__ import annotations

from schemas.knowledge import BatteryModel, MapEntity, SemanticMap
from services.executor.actions.common import OPEN_SUCCESS_FRACTION
from simulator.catalog import load_catalog
from simulator.world import World


def semantic_map(world: World, battery: BatteryModel | None) -> SemanticMap:
    """The map of `world` now; `battery`: what the robot's actions cost, if it runs down."""
    w = world
    entities = []
    for fid, p in w.composed.furniture.items():
        hx, hy, h = p.half_size_m
        state = None
        offset = (0.0, 0.0, 0.0)
        art = w.ids.articulations.get(fid)
        if art is not None:
            frac = w.articulation_fraction(fid)
            state = "open" if frac >= OPEN_SUCCESS_FRACTION else "closed"
            if art.kind == "drawer":  # the furniture's own slide, not an object's pose
                axis = w.data.xaxis[int(w.model.dof_jntid[art.dof_adr])]
                travel = art.range_max - art.range_min
                offset = (float(axis[0] * travel), float(axis[1] * travel), 0.0)
        parent = p.spec.parent
        part_of = parent if p.template.is_drawer else None
        on = parent if parent is not None and not p.template.is_drawer else None
        z0 = p.z_m  # the origin: the floor, a support's top, a drawer's bottom
        entities.append(
            MapEntity(
                id=fid,
                cls=p.spec.cls,
                position_m=(p.x_m, p.y_m, z0 + h / 2),
                size_m=(2 * hx, 2 * hy, h),
                yaw_rad=p.yaw_rad,
                part_of=part_of,
                on=on,
                state=state,
                open_offset_m=offset,
                charger=p.spec.charger,
            )
        )
    # the robot is the scene's model; what it can do is knowledge on its ontology class
    robot_class = load_catalog().robots[w.scene.robot.model].ontology_class
    return SemanticMap(
        scene=w.scene.name,
        entities=entities,
        robot_class=robot_class,
        battery=battery,
    )
