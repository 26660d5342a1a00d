"""Scene files, the catalog and composition (no physics beyond loading)."""

from __future__ import annotations

import math
import re
from pathlib import Path

import mujoco
import pytest

from services.executor.actions import Executor
from simulator import names
from simulator.compose import compose
from simulator.errors import SceneError
from simulator.ids import resolve_ids
from simulator.scene import SCENES_DIR, load_scene, scene_path
from simulator.world import World

MAP_CLASSES = {
    "table_1": "Table",
    "table_2": "Table",
    "plate_1": "Plate",
    "box_1": "Box",
    "cabinet_1": "Cabinet",
    "drawer_1": "Drawer",
}


@pytest.mark.parametrize("number", [1, 2, 3, 4])
def test_builtin_scenes_compile_with_every_name_resolved(number: int) -> None:
    scene = load_scene(scene_path(number))
    composed = compose(scene, seed=number)
    model = mujoco.MjModel.from_xml_string(composed.xml)
    ids = resolve_ids(model, composed)
    assert {e.id: e.cls for e in scene.furniture} == MAP_CLASSES
    assert [o.id for o in scene.objects] == ["apple_1"]
    assert scene.objects[0].cls == "Apple"
    assert set(ids.articulations) == {"box_1", "drawer_1"}
    assert len(ids.arm_qpos) >= 5


def test_scene_parents_match_the_paper() -> None:
    parents = {n: load_scene(scene_path(n)).objects[0].parent for n in (1, 2, 3, 4)}
    assert parents == {1: "table_1", 2: "table_1", 3: "box_1", 4: "drawer_1"}
    assert load_scene(scene_path(2)).faults[0].kind == "slip"
    assert not load_scene(scene_path(1)).faults


def test_seed_jitters_poses_a_little_without_changing_meaning() -> None:
    scene = load_scene(scene_path(1))
    nominal = compose(scene, seed=None)
    moved = [compose(scene, seed=s) for s in range(5)]
    for c in moved:
        for fid, placed in c.furniture.items():
            ref = nominal.furniture[fid]
            assert math.hypot(placed.x_m - ref.x_m, placed.y_m - ref.y_m) < 0.06
            assert abs(placed.yaw_rad - ref.yaw_rad) < math.radians(6.5)  # own + parent jitter
        apple, table = c.objects["apple_1"], c.furniture["table_1"]
        assert apple.z_m == pytest.approx(table.support_z_m + 0.04, abs=0.002)
    assert moved[0].objects["apple_1"].x_m != moved[1].objects["apple_1"].x_m
    assert compose(scene, seed=3).xml == compose(scene, seed=3).xml


def test_every_geom_has_a_colour_distinct_from_its_neighbours_kind() -> None:
    composed = compose(load_scene(scene_path(4)), seed=0)
    model = mujoco.MjModel.from_xml_string(composed.xml)
    body_colour: dict[str, set[tuple[float, ...]]] = {}
    for g in range(model.ngeom):
        body = model.body(model.geom_bodyid[g]).name
        body_colour.setdefault(body, set()).add(
            tuple(round(float(v), 2) for v in model.geom_rgba[g])
        )
    entity_colours = [
        body_colour[e] for e in ("table_1", "table_2", "plate_1", "box_1", "cabinet_1", "apple_1")
    ]
    firsts = [sorted(c)[0] for c in entity_colours]
    assert len(set(firsts)) == len(firsts)


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path


def test_unknown_field_is_an_error_naming_it(tmp_path: Path) -> None:
    with pytest.raises(SceneError, match="colour"):
        load_scene(_write(tmp_path, 'name = "x"\ncolour = 3\n'))


def test_unknown_template_lists_the_known_ones(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        'name = "x"\n[[furniture]]\nid = "sofa_1"\nclass = "Sofa"\ntemplate = "sofa"\n',
    )
    with pytest.raises(SceneError, match=r"known: .*box.*cabinet"):
        compose(load_scene(path), seed=0)


def test_the_scene_chooses_its_robot_and_the_map_names_its_class(tmp_path: Path) -> None:
    text = scene_path(1).read_text()
    assert load_scene(scene_path(1)).robot.model == "youbot"  # the default
    chosen = _write(tmp_path, text.replace("[robot]\n", '[robot]\nmodel = "youbot"\n', 1))
    ex = Executor(World(load_scene(chosen), seed=0))
    try:
        assert ex.semantic_map().robot_class == "YouBot"
        assert ex.world.model.nu == 10, "the youBot's actuators come with its model"
    finally:
        ex.world.close()
    unknown = _write(tmp_path, text.replace("[robot]\n", '[robot]\nmodel = "r2d2"\n', 1))
    with pytest.raises(SceneError, match=r"model 'r2d2' is not a robot the catalog has; known: "):
        compose(load_scene(unknown), seed=0)


def test_unknown_parent_lists_the_known_ids(tmp_path: Path) -> None:
    path = _write(
        tmp_path,
        'name = "x"\n[[objects]]\nid = "apple_1"\nclass = "Apple"\ntemplate = "apple"\n'
        'parent = "table_9"\n',
    )
    with pytest.raises(SceneError, match="unknown parent 'table_9'; known: apple_1"):
        compose(load_scene(path), seed=0)


def test_a_user_scene_with_table4_objects_needs_no_python(tmp_path: Path) -> None:
    text = 'name = "table4"\n[[furniture]]\nid = "table_1"\nclass = "Table"\ntemplate = "table"\n'
    text += "x_m = 0.7\nsize_m = [0.8, 1.2, 0.38]\n"
    for i, (tpl, cls) in enumerate(
        [
            ("orange", "Orange"),
            ("cup", "Cup"),
            ("milk_bottle", "MilkBottle"),
            ("football", "Football"),
            ("water_bottle", "WaterBottle"),
            ("watermelon", "Watermelon"),
            ("banana", "Banana"),
        ]
    ):
        text += (
            f'[[objects]]\nid = "{tpl}_1"\nclass = "{cls}"\ntemplate = "{tpl}"\n'
            f'parent = "table_1"\ny_m = {-0.5 + 0.16 * i:.2f}\n'
        )
    composed = compose(load_scene(_write(tmp_path, text)), seed=1)
    model = mujoco.MjModel.from_xml_string(composed.xml)
    data = mujoco.MjData(model)
    mujoco.mj_step(model, data, nstep=250)
    for oid in composed.objects:
        body = model.body(oid).id
        assert data.xpos[body][2] > 0.38, f"{oid} fell through the table"
    # the milk bottle stands on its base: its body's centre half its 8.6 cm body above the top
    milk = model.body("milk_bottle_1").id
    assert data.xpos[milk][2] == pytest.approx(0.38 + 0.043, abs=0.005)
    assert data.xmat[milk][8] > 0.99, "the milk bottle fell over"
    # a cup is held by friction: no grasp constraint is made for it
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_EQUALITY, names.grasp_eq("cup_1")) == -1


def test_every_shipped_scene_names_classes_of_the_ontology() -> None:
    """A scene's classes are the ontology's names (the labels perception trains on, the classes
    of the semantic map): a misspelt one (`Waterbottle`) names nothing the knowledge base knows."""
    repo = Path(__file__).resolve().parents[2]
    known = {
        name
        for ttl in (repo / "ontology").glob("*.ttl")
        for name in re.findall(r"^ap:(\w+) a owl:Class", ttl.read_text(), re.MULTILINE)
    }
    scenes = [*SCENES_DIR.glob("*.toml"), *(repo / "services/perception/scenes").glob("*.toml")]
    assert len(scenes) > 5
    unknown = [
        f"{path.name}: {entity.cls}"
        for path in scenes
        for entity in (*load_scene(path).furniture, *load_scene(path).objects)
        if entity.cls not in known
    ]
    assert unknown == []
