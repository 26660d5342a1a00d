"""Template roles are catalog fields: a template under a new name with a role's field is treated
like the template that had it, and nothing asks for a template's name."""

from __future__ import annotations

import msgspec
import mujoco
import pytest

from simulator import names
from simulator.catalog import Catalog, load_catalog
from simulator.compose import compose
from simulator.errors import SceneError
from simulator.ids import resolve_ids
from simulator.scene import EntitySpec, SceneFile, validate


def _renamed(catalog: Catalog, **renames: str) -> Catalog:
    """The catalog with templates renamed (old name -> new name) and nothing else changed."""
    templates = {renames.get(k, k): v for k, v in catalog.templates.items()}
    return Catalog(templates=templates, robots=catalog.robots)


def test_the_shipped_catalog_gives_each_role_to_the_template_that_plays_it() -> None:
    t = load_catalog().templates

    def having(role: str) -> set[str]:
        return {k for k, v in t.items() if getattr(v, role)}

    assert having("has_lid") == {"box"}
    assert having("is_drawer") == {"drawer"}
    assert having("holds_drawer") == {"cabinet"}
    assert having("support_surface") == having("sized_by_scene") == {"table"}
    assert having("dish") == {"plate"}
    assert having("fits_containers") == {"apple", "orange", "banana", "cup"}
    assert having("opens") == {"box", "drawer"}


def test_renamed_templates_compose_the_same_world_by_their_roles() -> None:
    catalog = _renamed(
        load_catalog(), box="chest", cabinet="dresser", drawer="tray", table="desk", plate="dish"
    )
    scene = SceneFile(
        name="renamed",
        furniture=[
            EntitySpec(id="desk_1", cls="Table", template="desk", x_m=1.0, size_m=(0.8, 0.6, 0.4)),
            EntitySpec(id="dish_1", cls="Plate", template="dish", parent="desk_1"),
            EntitySpec(id="chest_1", cls="Box", template="chest", y_m=1.2, open_fraction=0.5),
            EntitySpec(id="dresser_1", cls="Cabinet", template="dresser", y_m=-1.2),
            EntitySpec(
                id="tray_1", cls="Drawer", template="tray", parent="dresser_1", open_fraction=1.0
            ),
        ],
        objects=[EntitySpec(id="apple_1", cls="Apple", template="apple", parent="tray_1")],
    )
    composed = compose(scene, seed=None, catalog=catalog)
    model = mujoco.MjModel.from_xml_string(composed.xml)
    ids = resolve_ids(model, composed)
    assert {c: a.kind for c, a in ids.articulations.items()} == {
        "chest_1": "lid",
        "tray_1": "drawer",
    }
    assert composed.open_fractions == {"chest_1": 0.5, "tray_1": 1.0}
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, names.lid_body("chest_1")) > 0
    tray, dresser = composed.furniture["tray_1"], composed.furniture["dresser_1"]
    assert tray.z_m == pytest.approx(dresser.z_m + catalog.templates["tray"].origin_in_parent_m[2])
    desk = composed.furniture["desk_1"]
    assert desk.support_z_m == pytest.approx(0.4)  # its height from the scene's size_m
    slide = model.jnt_range[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "tray_1_slide")]
    assert slide[1] == pytest.approx(catalog.templates["tray"].travel_m)


def test_roles_not_names_decide_what_a_scene_may_hold() -> None:
    catalog = _renamed(load_catalog(), cabinet="dresser", table="desk")
    orphan = SceneFile(
        name="orphan",
        furniture=[
            EntitySpec(id="desk_1", cls="Table", template="desk", size_m=(0.8, 0.6, 0.4)),
            EntitySpec(id="drawer_1", cls="Drawer", template="drawer", parent="desk_1"),
        ],
    )
    with pytest.raises(SceneError, match="a drawer needs a dresser as parent"):
        validate(orphan, catalog)
    unsized = SceneFile(
        name="unsized", furniture=[EntitySpec(id="desk_1", cls="Table", template="desk")]
    )
    with pytest.raises(SceneError, match="a desk needs size_m"):
        validate(unsized, catalog)


def test_a_role_is_a_typed_field_of_the_catalog() -> None:
    with pytest.raises(msgspec.ValidationError):
        msgspec.toml.decode(
            b'[templates.x]\nfile = "x.xml"\nkind = "furniture"\nhas_lid = "yes"\n', type=Catalog
        )
