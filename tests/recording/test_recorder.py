"""The recorder as a plain subscriber: what it writes for the executor's viewer geometry and
poses, and for the planner's reasoning, read back from the `.rrd` it wrote."""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
import zenoh
from rerun.chunk import RrdReader

from artprof.viewer.plan import PlanPages
from artprof.viewer.recorder import Recorder
from core import zenoh_helper as zh
from schemas.common import full_key, to_json
from schemas.planner import EVENTS_KEY, PlanEvent
from schemas.viz import (
    VIZ_GEOMETRY_KEY,
    VIZ_POSES_KEY,
    BodyPoses,
    SceneGeometry,
    VizBody,
    VizGeom,
    VizGeometryRequest,
)
from tests.helpers.processes import wait_until

PREFIX = "artprof"


def _unrotated(x_m: float, z_m: float) -> list[float]:
    """A pose at (x, 0, z) with no rotation: x, y, z, then the quaternion w, x, y, z."""
    return [x_m, 0.0, z_m, 1.0, 0.0, 0.0, 0.0]


def _geometry(generation: int) -> SceneGeometry:
    link = VizGeom(
        "link_geom", "capsule", [0.03, 0.1, 0.0], _unrotated(0.0, 0.1), [1.0, 0.5, 0.0, 1.0]
    )
    top = VizGeom("top", "box", [0.5, 0.4, 0.02], _unrotated(0.0, 0.4), [0.6, 0.4, 0.2, 1.0])
    return SceneGeometry(
        scene="test",
        generation=generation,
        stamp_s=0.0,
        bodies=[
            VizBody("arm_link1", "robot", True, _unrotated(0.0, 0.3), [link]),
            VizBody("table_1", "table_1", False, _unrotated(2.0, 0.0), [top]),
        ],
    )


def _events() -> list[PlanEvent]:
    conditions = [
        {"condition": "ObjectPerceived", "subject": None, "holds": False, "reason": "no apple"},
        {"condition": "GripperEmpty", "subject": "robot_1", "holds": True, "reason": ""},
    ]
    alternatives = [
        {
            "rank": 1,
            "sequence": "NavigatingTo(box_1) -> OpeningABox(box_1)",
            "score": {
                "addresses": "perceived",
                "role": "objectActedOn",
                "steps": 2,
                "habit_likelihood": 0.6,
                "distance_m": 3.2,
            },
        },
        {
            "rank": 2,
            "sequence": "NavigatingTo(drawer_1) -> OpeningADrawer(drawer_1)",
            "score": {
                "addresses": "perceived",
                "role": "objectActedOn",
                "steps": 2,
                "habit_likelihood": 0.4,
                "distance_m": 2.9,
            },
        },
    ]
    pick = {"action": "PickingUpAnObject_001", "cls": "PickingUpAnObject"}
    return [
        PlanEvent("task_started", task="T_001", message="PickingUpAnObject(apple)"),
        PlanEvent(
            "precondition_unmet",
            message="no apple",
            details={"depth": 0, "conditions": conditions},
            **pick,
        ),
        PlanEvent(
            "alternatives_ranked",
            message="2 alternative(s)",
            details={"depth": 0, "alternatives": alternatives},
            **pick,
        ),
        PlanEvent(
            "alternative_chosen",
            message=alternatives[0]["sequence"],  # type: ignore[arg-type]
            details={"alternative": 1, "of": 2, "depth": 0},
            **pick,
        ),
        PlanEvent(
            "action_started",
            message="executor/action/pick_up",
            details={"attempt": 1, "conditions": [{**conditions[0], "holds": True}]},
            **pick,
        ),
        PlanEvent(
            "action_result",
            message="succeeded",
            details={"success": True, "code": "", "duration_s": 1.5, "attempt": 1},
            **pick,
        ),
    ]


def test_plan_pages_say_what_was_checked_ranked_chosen_and_done() -> None:
    pages = PlanPages()
    page = None
    for event in _events():
        page = pages.update(event) or page
    assert page is not None
    text = page.markdown()
    assert text.startswith("## PickingUpAnObject_001")
    assert "| ObjectPerceived | — | **no** | no apple |" in text
    assert "| GripperEmpty | robot_1 | yes | — |" in text
    assert "| 1 | NavigatingTo(box_1) -> OpeningABox(box_1) | perceived (objectActedOn) " in text
    assert "| 0.60 | 3.20 m | 2 |" in text and "| 0.40 | 2.90 m | 2 |" in text
    assert "**Chosen:** alternative 1 of 2: NavigatingTo(box_1)" in text
    assert "**Result:** succeeded in 1.50 s" in text
    assert list(pages.pages) == ["PickingUpAnObject_001"]  # task events have no page


def _rows(path: Path) -> tuple[Counter[str], int]:
    rows: Counter[str] = Counter()
    reader = RrdReader(path)
    for chunk in reader.stream():
        names = chunk.to_record_batch().schema.names
        for archetype in {n.split(":")[0] for n in names if ":" in n}:
            rows[f"{chunk.entity_path}|{archetype}"] += chunk.num_rows
    views = {
        chunk.entity_path
        for store in reader.blueprints()
        for chunk in reader.stream(store=store)
        if chunk.entity_path.startswith("/view/") and chunk.entity_path.count("/") == 2
    }
    return rows, len(views)


@pytest.mark.integration
def _served(session: zenoh.Session) -> bool:
    """Whether the viewer geometry is answered on `session` now."""
    try:
        zh.call(session, full_key(PREFIX, VIZ_GEOMETRY_KEY), VizGeometryRequest(), SceneGeometry, 1)
    except zh.NoReplyError:
        return False
    return True


def test_the_recorder_draws_the_served_world_moves_it_and_writes_the_plan(tmp_path: Path) -> None:
    port = zh.free_port()
    with (
        zh.embedded_router(port),
        zh.open_session(zh.client_options(port)) as executor,
        zh.open_session(zh.client_options(port)) as viewer_side,
    ):
        served = _geometry(generation=1)

        def on_geometry(query: zenoh.Query) -> None:
            zh.reply_ok(query, served)
            query.drop()

        queryable = executor.declare_queryable(full_key(PREFIX, VIZ_GEOMETRY_KEY), on_geometry)
        poses_pub = executor.declare_publisher(full_key(PREFIX, VIZ_POSES_KEY))
        events_pub = executor.declare_publisher(full_key(PREFIX, EVENTS_KEY))
        path = tmp_path / "run.rrd"
        geometry_pub = executor.declare_publisher(full_key(PREFIX, VIZ_GEOMETRY_KEY))
        # the queryable's declaration has reached the router before the recorder asks it once
        assert wait_until(lambda: _served(viewer_side))
        with Recorder(viewer_side, PREFIX, path) as recorder:
            # the recorder's subscriptions have reached the router: nothing put is lost
            for publisher in (poses_pub, events_pub, geometry_pub):
                assert wait_until(lambda p=publisher: p.matching_status.matching)
            for i in range(5):
                poses_pub.put(
                    to_json(BodyPoses(0.1 * i, 1, ["arm_link1"], [[0.1 * i] * 3 + [1, 0, 0, 0]]))
                )
            # poses of a world the recorder has not drawn are dropped, not misapplied
            poses_pub.put(to_json(BodyPoses(1.0, 2, ["arm_link1"], [[9.0, 9.0, 9.0, 1, 0, 0, 0]])))
            for event in _events():
                events_pub.put(to_json(event))
            # each key has its own subscriber, whose samples may be handled in any order
            assert wait_until(lambda: recorder.poses_drawn == 5)
            pages = recorder._pages.pages
            assert wait_until(
                lambda: len(getattr(pages.get("PickingUpAnObject_001"), "sections", [])) == 5
            )
            # a reset: the executor publishes the new world's geometry, then its poses
            geometry_pub.put(to_json(_geometry(generation=2)))
            # each key has its own subscriber: the new world must be drawn before its poses
            assert wait_until(lambda: recorder._generation == 2)
            poses_pub.put(to_json(BodyPoses(2.0, 2, ["arm_link1"], [[1.0, 1.0, 1.0, 1, 0, 0, 0]])))
            events_pub.put(to_json(_events()[-1]))
            assert wait_until(lambda: len(pages["PickingUpAnObject_001"].sections) == 6)
            assert wait_until(lambda: recorder.poses_drawn == 6)
        queryable.undeclare()
    rows, views = _rows(path)
    # drawn once per world: the served one, then the one after the reset (the old one cleared)
    assert rows["/world/scene/robot/arm_link1/capsules|Capsules3D"] == 2
    assert rows["/world/scene/table_1/table_1/boxes|Boxes3D"] == 2
    assert rows["/world/scene|Clear"] == 1
    # the moving link: its first pose and the five of generation 1, then its first pose and the
    # one of generation 2; the generation-2 pose sent before that world was drawn is dropped
    assert rows["/world/scene/robot/arm_link1|Transform3D"] == 6 + 2
    assert rows["/world/scene/table_1/table_1|Transform3D"] == 2
    assert rows["/plan/step|TextDocument"] == 6  # every event of the one action
    assert rows["/plan/events|TextLog"] == len(_events()) + 1
    assert views == 7  # the layout: 3D, two cameras, plan step, events, knowledge, time series
