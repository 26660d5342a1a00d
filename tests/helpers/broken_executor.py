"""An executor that breaks the contract on purpose, served inside the test process: the
conformance suite must report each breach."""

from __future__ import annotations

import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import msgspec
import zenoh

from schemas import executor as ex
from schemas import perception as pc
from schemas.common import Pong, full_key, to_json
from schemas.knowledge import MapEntity, SemanticMap

SMAP = SemanticMap(
    scene="broken",
    entities=[
        MapEntity(id="table_a", cls="Table", position_m=(1.0, 0.0, 0.7)),
        MapEntity(id="table_b", cls="Table", position_m=(9.0, 0.0, 0.7)),
    ],
)


@contextmanager
def broken_executor(session: zenoh.Session, prefix: str) -> Iterator[None]:
    """Serves the keys with four breaches: silence for a payload that is not JSON, success for
    a put-down with an empty hand, no `busy` (a second action runs beside the first), and no
    state stream. Everything else answers as the contract says."""
    state = ex.WorldState(stamp_s=0.0, base_x_m=0.0, base_y_m=0.0, base_yaw_rad=0.0)
    running: list[str] = []

    def answer(q: zenoh.Query, message: Any) -> None:
        q.reply(q.key_expr, to_json(message), encoding=zenoh.Encoding.APPLICATION_JSON)
        q.drop()

    def action(name: str, rtype: type[Any]) -> Any:
        def on_query(q: zenoh.Query) -> None:
            try:
                req = msgspec.json.decode(q.payload.to_bytes() if q.payload else b"{}", type=rtype)
            except msgspec.MsgspecError:
                q.drop()  # breach: silence instead of a bad_request Error
                return

            def run() -> None:
                nonlocal state
                running.append(name)  # breach: never refused busy
                if name == "navigate_to":
                    target = next(e for e in SMAP.entities if e.id == req.target)
                    time.sleep(0.5)
                    state = msgspec.structs.replace(
                        state, base_x_m=target.position_m[0], base_y_m=target.position_m[1]
                    )
                running.remove(name)
                success = name != "pick_up"  # breach: a put-down with nothing held succeeds
                code = "" if success else "not_reachable"
                answer(q, ex.ActionResult(action=name, success=success, code=code))

            threading.Thread(target=run, daemon=True).start()

        return session.declare_queryable(full_key(prefix, ACTIONS[name]), on_query)

    def snapshot() -> ex.WorldState:
        doing = running[0] if running else ""
        return msgspec.structs.replace(state, busy=bool(doing), current_action=doing)

    def quick(suffix: str, reply: Any) -> Any:
        return session.declare_queryable(full_key(prefix, suffix), lambda q: answer(q, reply()))

    ACTIONS = {
        "navigate_to": ex.NAVIGATE_TO_KEY,
        "pick_up": ex.PICK_UP_KEY,
        "put_down": ex.PUT_DOWN_KEY,
    }
    held = [
        action("navigate_to", ex.NavigateToRequest),
        action("pick_up", ex.PickUpRequest),
        action("put_down", ex.PutDownRequest),
        quick(ex.SNAPSHOT_KEY, snapshot),
        quick(ex.SEMANTIC_MAP_KEY, lambda: SMAP),
        quick(ex.PING_KEY, lambda: Pong(service="executor", pid=0, uptime_s=0.0)),
        quick(pc.DETECT_KEY, lambda: pc.DetectionBatch(stamp_s=0.0, camera="none")),
        session.liveliness().declare_token(full_key(prefix, "alive/executor")),
    ]
    try:
        yield
    finally:
        for entity in held:
            entity.undeclare()
