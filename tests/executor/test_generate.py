"""`artprof scenes generate`: random rooms that load, lay out, and say where their apple is."""

from __future__ import annotations

import json
import random
from pathlib import Path

import msgspec
import pytest

from schemas.events import check_shape
from services.executor.actions import Executor
from services.executor.generate import WALL_GAP_M, write_rooms
from services.executor.generate_events import draw_events
from services.executor.layout import check_layout
from simulator.compose import compose
from simulator.errors import SceneError
from simulator.scene import load_scene
from simulator.world import World
from tests.helpers.processes import artprof_cli


@pytest.mark.slow  # writes and checks several rooms: seconds each
def test_generated_rooms_load_lay_out_and_match_their_index(tmp_path: Path) -> None:
    index = write_rooms(12, 5, tmp_path)
    assert json.loads((tmp_path / "index.json").read_text())["rooms"] == index
    kinds = set()
    for room in index:
        scene = load_scene(tmp_path / room["file"])
        for seed in (None, *range(30)):  # any seed: the generator checked none of these
            check_layout(compose(scene, seed))
        ids = {e.id: e for e in [*scene.furniture, *scene.objects]}
        assert ids["apple_1"].parent == room["parent"]
        assert ids["plate_1"].parent is not None and ids["plate_1"].parent.startswith("table_")
        if room["kind"] in ("box", "drawer"):
            assert (ids[room["parent"]].open_fraction == 1.0) == room["open"]
        kinds.add(room["kind"])
    assert kinds == {"table", "box", "drawer"}  # twelve rooms draw every kind of place


@pytest.mark.slow  # writes and checks several rooms: seconds each
def test_the_same_seed_gives_the_same_rooms(tmp_path: Path) -> None:
    a = write_rooms(3, 9, tmp_path / "a")
    b = write_rooms(3, 9, tmp_path / "b")
    assert a == b
    for room in a:
        assert (tmp_path / "a" / room["file"]).read_text() == (
            tmp_path / "b" / room["file"]
        ).read_text()
    assert write_rooms(3, 10, tmp_path / "c") != a


@pytest.mark.slow  # writes and checks several rooms: seconds each
def test_furniture_stands_against_the_walls_facing_the_room(tmp_path: Path) -> None:
    for room in write_rooms(6, 3, tmp_path):
        scene = load_scene(tmp_path / room["file"])
        composed = compose(scene, seed=None)
        r = scene.room
        for placed in composed.furniture.values():
            if placed.spec.parent is not None:
                continue
            gaps = [
                placed.x_m - r.x_min_m,
                r.x_max_m - placed.x_m,
                placed.y_m - r.y_min_m,
                r.y_max_m - placed.y_m,
            ]
            # its back is at the nearest wall: the half depth plus the wall gap from it
            assert min(gaps) < max(placed.half_size_m[0], placed.half_size_m[1]) + WALL_GAP_M + 0.01
            # its front (local -x) points into the room, away from that wall
            fx, fy = placed.to_world_xy(-1.0, 0.0)
            assert r.x_min_m - 1 < fx < r.x_max_m + 1 and r.y_min_m - 1 < fy < r.y_max_m + 1
            inward = (fx - placed.x_m, fy - placed.y_m)
            centre = (
                (r.x_min_m + r.x_max_m) / 2 - placed.x_m,
                (r.y_min_m + r.y_max_m) / 2 - placed.y_m,
            )
            assert inward[0] * centre[0] + inward[1] * centre[1] > 0


@pytest.mark.slow  # writes and checks several rooms: seconds each
def test_the_cli_writes_rooms_and_says_what_it_wrote(tmp_path: Path) -> None:
    proc = artprof_cli(
        "scenes", "generate", "--count", "2", "--seed", "4", "--out", str(tmp_path), timeout_s=60
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.startswith(f"wrote 2 rooms to {tmp_path}")
    assert sorted(p.name for p in tmp_path.iterdir()) == [
        "index.json",
        "room_4_000.toml",
        "room_4_001.toml",
    ]


def test_drawn_events_are_one_or_two_never_two_about_the_target() -> None:
    scene = load_scene(Path("simulator/scenes/scene4.toml"))
    target = {"target": "apple_1", "kind": "drawer", "parent": "drawer_1", "open": False}
    seen: set[str] = set()
    rng = random.Random(4)
    for _ in range(200):
        drawn, kinds = draw_events(rng, scene, target, lambda _rng, table, what: (0.5, 0.25))
        assert 1 <= len(drawn) == len(kinds) <= 2
        assert not {"moved", "removed"} <= set(kinds)
        check_shape(drawn, "drawn")
        for event, kind in zip(drawn, kinds, strict=True):
            effect, what = event.effect
            effects = {"moved": "move", "closed": "close", "removed": "remove"}
            assert (effects | {"plate moved": "move"})[kind] == effect
            if kind == "moved":
                assert what == "apple_1" and event.onto not in (None, "drawer_1")
                if event.onto.startswith("table_"):  # where a person would leave it on a table
                    assert (event.x_m, event.y_m) == (0.5, 0.25)
            if kind == "closed":  # the apple's drawer, shut just before the grasp
                assert (what, event.before) == ("drawer_1", "pick_up")
            if kind == "removed":  # only once the robot has seen it: before the grasp
                assert (what, event.before) == ("apple_1", "pick_up")
            if kind == "plate moved":  # to another table, never where the apple goes
                assert (what, event.onto) == ("plate_1", "table_1")
                assert (event.x_m, event.y_m) == (0.5, 0.25)
        onto = [e.onto for e in drawn if e.onto is not None]
        assert len(onto) == len(set(onto)), drawn
        seen |= set(kinds)
    assert seen == {"moved", "closed", "removed", "plate moved"}


@pytest.mark.slow  # writes several rooms and loads them: seconds each
def test_rooms_with_events_are_the_same_rooms_and_their_events_load(tmp_path: Path) -> None:
    plain = write_rooms(4, 11, tmp_path / "plain")
    eventful = write_rooms(4, 11, tmp_path / "events", events=True)
    assert json.loads((tmp_path / "events" / "index.json").read_text())["rooms"] == eventful
    for a, b in zip(plain, eventful, strict=True):
        assert {
            k: v for k, v in b.items() if k not in ("events", "event_kinds", "target_exists")
        } == a
        assert b["target_exists"] == ("removed" not in b["event_kinds"])
        scene = load_scene(tmp_path / "events" / b["file"])
        assert scene.events == b["events"] and 1 <= len(scene.events) <= 2
        assert msgspec.structs.replace(scene, events=[]) == load_scene(
            tmp_path / "plain" / a["file"]
        )
        ex = Executor(World(tmp_path / "events" / b["file"], seed=0))  # refuses unknown ids
        try:
            assert len(ex.events.events) == len(scene.events)
        finally:
            ex.world.close()


def test_a_room_with_no_table_spot_for_the_plate_gets_another_event_never_a_second_alike() -> None:
    scene = load_scene(Path("simulator/scenes/scene4.toml"))
    target = {"target": "apple_1", "kind": "drawer", "parent": "drawer_1", "open": False}

    def no_room_for_plates(_rng: random.Random, table: str, what: str) -> tuple[float, float]:
        if what == "plate_1":
            raise SceneError(f"no spot on {table}")
        return (0.5, 0.25)

    rng = random.Random(5)
    for _ in range(200):
        drawn, kinds = draw_events(rng, scene, target, no_room_for_plates)
        assert 1 <= len(drawn) == len(kinds) == len(set(kinds)) <= 2
        assert "plate moved" not in kinds
        assert all(e.move != "plate_1" for e in drawn)
