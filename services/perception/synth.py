"""Domain-randomised training and evaluation renders of the executor's MuJoCo world.

Each sample is a random scene composed with the executor's own templates (tables, plate, box with
lid, cabinet with drawer, the Table 4 objects and the milk bottle), seen from the robot's mast
camera with the robot placed near a random piece of furniture. Object colours (small hue jitter
around the class colour), furniture and floor colours (anything), lights, the camera pose and
static distractor primitives are randomised. Labels come from MuJoCo's segmentation rendering;
ground-truth position and size come from the geoms. Ground truth is for training and evaluation
only: the service never imports this module.
"""

from __future__ import annotations

import colorsys
import math
import random
from dataclasses import dataclass, field

import mujoco
import numpy as np
import numpy.typing as npt

from schemas.executor import CAMERA_NAMES
from services.executor import arm, names
from services.executor.scene import (
    Catalog,
    EntitySpec,
    Jitter,
    RobotStart,
    SceneFile,
    compose,
    load_catalog,
)

WIDTH_PX = 320
HEIGHT_PX = 240
ROBOT_CAMERA = CAMERA_NAMES[0]
MIN_VISIBLE_PX = 30
"""Instances with fewer visible pixels are not labelled (nobody can tell what they are)."""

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
SMALL_TEMPLATES = ("apple", "orange", "banana", "cup")
"""Objects that fit into the box, the drawer and onto the plate."""


def training_catalog() -> Catalog:
    """The executor's template catalog: perception learns exactly the objects the world has."""
    return load_catalog()


FloatArray = npt.NDArray[np.float64]
Vec3 = tuple[float, float, float]


@dataclass
class Instance:
    """One labelled object in a render."""

    label: str
    box_px: tuple[float, float, float, float]
    position_m: tuple[float, float, float]
    size_m: tuple[float, float, float]
    visible_px: int
    entity: str


@dataclass
class Sample:
    """One render with its labels."""

    rgb: npt.NDArray[np.uint8]
    depth_m: npt.NDArray[np.float32]
    intrinsics: tuple[float, float, float, float]
    world_T_camera: npt.NDArray[np.float64]
    instances: list[Instance] = field(default_factory=list)


# --------------------------------------------------------------------------- random scenes


def _footprint_radius(catalog: Catalog, spec: EntitySpec) -> float:
    if spec.size_m is not None:
        return math.hypot(spec.size_m[0], spec.size_m[1]) / 2
    t = catalog.templates[spec.template]
    if t.half_size_m is not None:
        return math.hypot(t.half_size_m[0], t.half_size_m[1])
    if spec.template == "banana":
        return 0.1
    return t.radius_m


def random_scene(rng: random.Random, catalog: Catalog) -> SceneFile:
    """A random arrangement of furniture and objects (no pose jitter: the layout is random)."""
    furniture: list[EntitySpec] = []
    taken: list[tuple[float, float, float]] = [(0.0, 0.0, 0.0)]

    def free_spot(radius: float, r_min: float, r_max: float) -> tuple[float, float] | None:
        for _ in range(40):
            d = rng.uniform(r_min, r_max)
            a = rng.uniform(-math.pi, math.pi)
            x, y = d * math.cos(a), d * math.sin(a)
            if all(math.hypot(x - tx, y - ty) > radius + tr + 0.25 for tx, ty, tr in taken):
                return x, y
        return None

    def add(spec: EntitySpec, radius: float) -> None:
        furniture.append(spec)
        taken.append((spec.x_m, spec.y_m, radius))

    size = (rng.uniform(0.5, 1.0), rng.uniform(0.45, 0.9), rng.uniform(0.32, 0.75))
    taken.clear()
    add(
        EntitySpec(
            id="table_1",
            cls="Table",
            template="table",
            size_m=size,
            yaw_deg=rng.uniform(-20, 20),
            rgba=_random_rgba(rng),
        ),
        math.hypot(size[0], size[1]) / 2,
    )
    tables = ["table_1"]
    if rng.random() < 0.5:
        size2 = (rng.uniform(0.5, 1.0), rng.uniform(0.45, 0.9), rng.uniform(0.32, 0.75))
        r2 = math.hypot(size2[0], size2[1]) / 2
        spot = free_spot(r2, 1.2, 2.2)
        if spot:
            add(
                EntitySpec(
                    id="table_2",
                    cls="Table",
                    template="table",
                    x_m=spot[0],
                    y_m=spot[1],
                    size_m=size2,
                    yaw_deg=rng.uniform(-90, 90),
                    rgba=_random_rgba(rng),
                ),
                r2,
            )
            tables.append("table_2")
    box_open = -1.0
    if rng.random() < 0.75:
        spot = free_spot(0.18, 0.7, 1.8)
        if spot:
            box_open = rng.choice([0.0, 0.0, 1.0, 1.0, rng.uniform(0.2, 1.0)])
            add(
                EntitySpec(
                    id="box_1",
                    cls="Box",
                    template="box",
                    x_m=spot[0],
                    y_m=spot[1],
                    yaw_deg=rng.uniform(-180, 180),
                    rgba=_jitter_rgba(rng, (0.76, 0.6, 0.42, 1.0), hue=0.5, sat=0.4, val=0.35),
                    open_fraction=box_open,
                ),
                0.18,
            )
    drawer_open = -1.0
    if rng.random() < 0.75:
        spot = free_spot(0.33, 0.8, 2.0)
        if spot:
            drawer_open = rng.choice([0.0, 1.0, 1.0, rng.uniform(0.3, 1.0)])
            add(
                EntitySpec(
                    id="cabinet_1",
                    cls="Cabinet",
                    template="cabinet",
                    x_m=spot[0],
                    y_m=spot[1],
                    yaw_deg=rng.uniform(-180, 180),
                    rgba=_random_rgba(rng),
                ),
                0.33,
            )
            furniture.append(
                EntitySpec(
                    id="drawer_1",
                    cls="Drawer",
                    template="drawer",
                    parent="cabinet_1",
                    open_fraction=drawer_open,
                )
            )
    plate_on: str | None = None
    if rng.random() < 0.6:
        plate_on = rng.choice(tables)
        furniture.append(
            EntitySpec(
                id="plate_1",
                cls="Plate",
                template="plate",
                parent=plate_on,
                x_m=rng.uniform(-0.1, 0.1),
                y_m=rng.uniform(-0.1, 0.1),
                rgba=_jitter_rgba(rng, (0.95, 0.95, 0.92, 1.0), hue=0.5, sat=0.15, val=0.1),
            )
        )
    by_id = {f.id: f for f in furniture}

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
        if template in SMALL_TEMPLATES:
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
            xy = free_spot(radius, 0.5, 1.8)
            if xy is None:
                continue
            taken.append((xy[0], xy[1], radius))
        else:
            xy = _spot_on(rng, catalog, by_id[parent], radius, placed.setdefault(parent, []))
            if xy is None:
                continue
        counts[template] = counts.get(template, 0) + 1
        base = catalog.templates[template]
        objects.append(
            EntitySpec(
                id=f"{template}_{counts[template]}",
                cls=OBJECT_TEMPLATES[template],
                template=template,
                parent=parent,
                x_m=xy[0],
                y_m=xy[1],
                yaw_deg=rng.uniform(-180, 180),
                rgba=_jitter_rgba(rng, base.rgba, hue=0.025, sat=0.15, val=0.15),
            )
        )
    return SceneFile(
        name="synth",
        robot=RobotStart(),
        jitter=Jitter(0.0, 0.0, 0.0, 0.0, 0.0),
        furniture=furniture,
        objects=objects,
    )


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
    if parent.template == "plate":
        hx = hy = 0.04
    mx, my = max(hx - radius - 0.02, 0.0), max(hy - radius - 0.02, 0.0)
    for _ in range(30):
        x, y = rng.uniform(-mx, mx), rng.uniform(-my, my)
        if all(math.hypot(x - ox, y - oy) > radius + r + 0.01 for ox, oy, r in others):
            others.append((x, y, radius))
            return x, y
    return None


def _random_rgba(rng: random.Random) -> tuple[float, float, float, float]:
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


def _distractors(rng: random.Random, scene: SceneFile) -> str:
    """Static primitives (boxes, flat ellipsoids, rods) on the floor and tables, random colours."""
    geoms = []
    supports = [(0.0, 0.0, 2.0, 0.0)]
    for f in scene.furniture:
        if f.template == "table" and f.size_m is not None:
            supports.append((f.x_m, f.y_m, min(f.size_m[0], f.size_m[1]) / 2 - 0.05, f.size_m[2]))
    for i in range(rng.randint(0, 5)):
        sx, sy, reach, z0 = rng.choice(supports)
        x, y = sx + rng.uniform(-reach, reach), sy + rng.uniform(-reach, reach)
        kind = rng.choice(["box", "box", "ellipsoid", "capsule"])
        r, g, b, _ = _random_rgba(rng)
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


# --------------------------------------------------------------------------- rendering


class SceneRenderer:
    """One composed random scene; renders many randomised robot-camera views of it."""

    def __init__(self, rng: random.Random, catalog: Catalog) -> None:
        self.rng = rng
        self.scene = random_scene(rng, catalog)
        composed = compose(self.scene, seed=None, catalog=catalog)
        xml = composed.xml.replace(
            "  </worldbody>", _distractors(rng, self.scene) + "\n  </worldbody>", 1
        )
        self.composed = composed
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        m = self.model
        self.camera = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, ROBOT_CAMERA))
        self.cam_pos0 = m.cam_pos[self.camera].copy()
        self.cam_quat0 = m.cam_quat[self.camera].copy()
        self.rgba0 = m.geom_rgba.copy()
        self.entity_of_geom = self._entities()
        self.base_qpos = [
            int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)])
            for j in names.BASE_JOINTS
        ]
        self.arm_qpos = [
            int(m.jnt_qposadr[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j)])
            for j in names.ARM_JOINTS
        ]
        for cid, frac in composed.open_fractions.items():
            jname = names.lid_hinge(cid) if cid.startswith("box") else names.drawer_slide(cid)
            jid = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, jname)
            lo, hi = m.jnt_range[jid]
            self.data.qpos[m.jnt_qposadr[jid]] = lo + frac * (hi - lo)
        self.renderer = mujoco.Renderer(m, HEIGHT_PX, WIDTH_PX)

    def close(self) -> None:
        self.renderer.close()

    def _entities(self) -> dict[int, tuple[str, str]]:
        """geom id -> (entity id, class) for every labelled entity."""
        m = self.model
        labelled = {
            **{k: p.spec.cls for k, p in self.composed.objects.items()},
            **{k: p.spec.cls for k, p in self.composed.furniture.items() if p.spec.cls != "Table"},
        }
        out: dict[int, tuple[str, str]] = {}
        for g in range(m.ngeom):
            body = int(m.geom_bodyid[g])
            while body > 0:
                name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, body) or ""
                if name.endswith("_lid"):
                    name = name[:-4]
                if name in labelled:
                    out[g] = (name, labelled[name])
                    break
                if name in self.composed.furniture:  # a table: not labelled
                    break
                body = int(m.body_parentid[body])
        return out

    def randomise(self) -> None:
        """New lights, colours, camera pose and robot pose; the layout stays."""
        rng, m = self.rng, self.model
        m.geom_rgba[:] = self.rgba0
        for g in range(m.ngeom):
            if g in self.entity_of_geom:
                label = self.entity_of_geom[g][1]
                if label in ("Cabinet", "Drawer", "Box"):
                    m.geom_rgba[g, :3] = np.clip(m.geom_rgba[g, :3] * rng.uniform(0.8, 1.2), 0, 1)
                continue
        for mat in range(m.nmat):
            m.mat_rgba[mat, :3] = _random_rgba(rng)[:3] if rng.random() < 0.7 else (1, 1, 1)
        m.vis.headlight.ambient[:] = rng.uniform(0.2, 0.6)
        m.vis.headlight.diffuse[:] = rng.uniform(0.2, 0.7)
        for li in range(m.nlight):
            m.light_diffuse[li] = rng.uniform(0.2, 0.8)
            d = np.array([rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), -1.0])
            m.light_dir[li] = d / np.linalg.norm(d)
        # camera pose jitter around the mast camera
        m.cam_pos[self.camera] = self.cam_pos0 + np.array(
            [rng.uniform(-0.04, 0.04), rng.uniform(-0.04, 0.04), rng.uniform(-0.12, 0.1)]
        )
        jitter = np.zeros(4)
        axis = np.array(
            [rng.uniform(-0.14, 0.14), rng.uniform(-0.14, 0.14), rng.uniform(-0.05, 0.05)]
        )
        mujoco.mju_axisAngle2Quat(
            jitter, axis / (np.linalg.norm(axis) + 1e-9), np.linalg.norm(axis)
        )
        q = np.zeros(4)
        mujoco.mju_mulQuat(q, self.cam_quat0, jitter)
        m.cam_quat[self.camera] = q
        self._place_robot()

    def _place_robot(self) -> None:
        rng, d = self.rng, self.data
        targets = [p for p in self.composed.furniture.values() if p.spec.template != "drawer"]
        targets += list(self.composed.objects.values())
        foot = [
            (p.x_m, p.y_m, math.hypot(p.half_size_m[0], p.half_size_m[1]))
            for p in self.composed.furniture.values()
        ]
        t = targets[0]
        x = y = 0.0
        for _ in range(60):
            t = rng.choice(targets)
            # approach along one of the target's own axes, as the robot parks at furniture
            side = rng.randrange(4)
            half = t.half_size_m[side % 2]
            a = t.yaw_rad + side * math.pi / 2 + rng.uniform(-0.4, 0.4)
            dist = half + rng.uniform(0.28, 0.8)
            x, y = t.x_m + dist * math.cos(a), t.y_m + dist * math.sin(a)
            if all(
                math.hypot(x - fx, y - fy) > 0.7 * fr + 0.3
                for fx, fy, fr in foot
                if (fx, fy) != (t.x_m, t.y_m)
            ):
                break
        # the camera sits right of the base centre: aim the base a little left of the target
        yaw = math.atan2(t.y_m - y, t.x_m - x) + rng.uniform(-0.35, 0.35)
        for adr, v in zip(self.base_qpos, (x, y, yaw), strict=True):
            d.qpos[adr] = v
        carry = arm.carry_q()
        spread = 0.15 if rng.random() < 0.7 else 0.8
        for i, adr in enumerate(self.arm_qpos):
            lo, hi = arm.JOINT_LIMITS_RAD[i]
            d.qpos[adr] = float(np.clip(carry[i] + rng.gauss(0.0, spread), lo, hi))
        mujoco.mj_forward(self.model, d)

    def render(self, with_depth: bool = True) -> Sample:
        """Render RGB (and depth) with labels from a segmentation pass."""
        r, m, d = self.renderer, self.model, self.data
        r.update_scene(d, camera=self.camera)
        rgb = np.array(r.render(), dtype=np.uint8)
        depth = np.zeros((HEIGHT_PX, WIDTH_PX), dtype=np.float32)
        if with_depth:
            r.enable_depth_rendering()
            r.update_scene(d, camera=self.camera)
            depth = np.array(r.render(), dtype=np.float32)
            r.disable_depth_rendering()
        r.enable_segmentation_rendering()
        r.update_scene(d, camera=self.camera)
        seg = np.array(r.render())
        r.disable_segmentation_rendering()
        fovy = math.radians(float(m.cam_fovy[self.camera]))
        f = (HEIGHT_PX / 2) / math.tan(fovy / 2)
        rot = np.array(d.cam_xmat[self.camera]).reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
        pose = np.eye(4)
        pose[:3, :3] = rot
        pose[:3, 3] = d.cam_xpos[self.camera]
        sample = Sample(rgb, depth, (f, f, WIDTH_PX / 2, HEIGHT_PX / 2), pose)
        sample.instances = self._labels(seg)
        return sample

    def _labels(self, seg: npt.NDArray[np.int32]) -> list[Instance]:
        geom_ids = np.where(seg[..., 1] == int(mujoco.mjtObj.mjOBJ_GEOM), seg[..., 0], -1)
        lut = np.full(self.model.ngeom + 1, -1, dtype=np.int32)
        entities = sorted({e for e, _ in self.entity_of_geom.values()})
        index = {e: i for i, e in enumerate(entities)}
        for g, (e, _) in self.entity_of_geom.items():
            lut[g] = index[e]
        ent_map = lut[geom_ids]  # -1 indexes the trailing -1 entry
        out = []
        for e in entities:
            ys, xs = np.nonzero(ent_map == index[e])
            if len(xs) < MIN_VISIBLE_PX:
                continue
            label = next(c for g, (en, c) in self.entity_of_geom.items() if en == e)
            pos, size = self.ground_truth(e)
            out.append(
                Instance(
                    label=label,
                    box_px=(
                        float(xs.min()),
                        float(ys.min()),
                        float(xs.max() + 1),
                        float(ys.max() + 1),
                    ),
                    position_m=pos,
                    size_m=size,
                    visible_px=len(xs),
                    entity=e,
                )
            )
        return out

    def ground_truth(
        self, entity: str
    ) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
        """Centre (world) and L x W x H of an entity's geoms, in its own yaw frame."""
        m, d = self.model, self.data
        geoms = [g for g, (e, _) in self.entity_of_geom.items() if e == entity]
        root = int(m.geom_bodyid[geoms[0]])
        while int(m.body_parentid[root]) > 0:
            root = int(m.body_parentid[root])
        frame = np.array(d.xmat[root]).reshape(3, 3)
        origin = np.array(d.xpos[root])
        local = np.concatenate([_geom_points(m, d, g, origin, frame) for g in geoms])
        lo, hi = local.min(axis=0), local.max(axis=0)
        centre = origin + frame @ ((lo + hi) / 2)
        ext = hi - lo
        length, width = max(ext[0], ext[1]), min(ext[0], ext[1])
        return (
            (float(centre[0]), float(centre[1]), float(centre[2])),
            (float(length), float(width), float(ext[2])),
        )


def _geom_points(
    m: mujoco.MjModel, d: mujoco.MjData, g: int, origin: FloatArray, frame: FloatArray
) -> FloatArray:
    """Points in the entity frame whose bounding box is the geom's (exact but for ellipsoids)."""
    pos = (np.array(d.geom_xpos[g]) - origin) @ frame
    rot = frame.T @ np.array(d.geom_xmat[g]).reshape(3, 3)
    size = m.geom_size[g]
    kind = int(m.geom_type[g])
    axes = np.concatenate([np.eye(3), -np.eye(3)])
    if kind == mujoco.mjtGeom.mjGEOM_SPHERE:
        sphere: FloatArray = pos + axes * size[0]
        return sphere
    if kind == mujoco.mjtGeom.mjGEOM_CAPSULE:
        ends = [pos + rot[:, 2] * size[1], pos - rot[:, 2] * size[1]]
        capsule: FloatArray = np.concatenate([e + axes * size[0] for e in ends])
        return capsule
    if kind == mujoco.mjtGeom.mjGEOM_CYLINDER:
        r, h = size[0], size[1]
        ang = np.linspace(0, 2 * math.pi, 72, endpoint=False)
        ring = np.stack([r * np.cos(ang), r * np.sin(ang), np.zeros_like(ang)], axis=1)
        up = np.array([0.0, 0.0, h])
        out: FloatArray = pos + np.concatenate([ring + up, ring - up]) @ rot.T
        return out
    half = size[:3] if kind == mujoco.mjtGeom.mjGEOM_BOX else m.geom_aabb[g][3:]
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) * half
    box: FloatArray = pos + corners @ rot.T
    return box


def generate(
    seed: int, count: int, views_per_scene: int = 4, with_depth: bool = True
) -> list[Sample]:
    """`count` samples from seed `seed` (the same seed gives the same renders)."""
    rng = random.Random(seed)
    catalog = training_catalog()
    samples: list[Sample] = []
    while len(samples) < count:
        scene = SceneRenderer(rng, catalog)
        try:
            for _ in range(min(views_per_scene, count - len(samples))):
                scene.randomise()
                samples.append(scene.render(with_depth))
        finally:
            scene.close()
    return samples
