"""A reference executor to copy: a grid-world robot behind artprof's executor keys, on nothing
of artprof but `schemas/` (the wire), zenoh and msgspec. Replace `Grid`'s actions with your
robot's motion and sensing; docs/executor-contract.md is the contract, `artprof conformance`
checks it. Run: python examples/reference_executor.py --connect tcp/127.0.0.1:7447"""

import argparse
import contextlib
import math
import queue
import signal
import threading
import time
import tomllib
from collections import deque
from functools import partial
from pathlib import Path
from typing import Any

import msgspec
import zenoh

from schemas import executor as ex
from schemas import perception as pc
from schemas.common import ALIVE_KEY, Error, full_key, to_json
from schemas.knowledge import MapEntity, SemanticMap

SPEED_M_S, HAND_S, PICK_RADIUS_M = 1.0, 1.0, 0.3  # drive; a pick, place or open; pick tolerance
SPEEDUP, NO_BOX = 20.0, (0.0, 0.0, 0.0, 0.0)  # sim seconds per wall second; a symbolic detection
REQUEST_ERRORS = {"bad_request", "unknown_name"}  # an `Error` reply; other codes: a failed action


class ActionError(Exception): ...  # ends a request; args: code, message, hint


def need(ok: Any, code: str, message: str, known: Any = ()) -> None:
    if not ok:  # the hint names what exists
        raise ActionError(code, message, "known: " + ", ".join(known) if known else "")


class Grid:
    """Rooms of square cells, places (storage opens) and doors at cells, objects on places; a
    robot that drives around closed doors and acts where it stands. One thread touches it."""

    def __init__(self, path: Path) -> None:
        s = self.spec = tomllib.loads(path.read_text())
        self.cell_m, self.time_s, self.held, self.here = float(s["cell_m"]), 0.0, "", ""
        self.at: tuple[int, int] = tuple(s["start"])
        self.spots = {p["id"]: dict(p) for p in [*s["places"], *s["doors"]]}  # places, doors
        self.objects = {o["id"]: dict(o) for o in s["objects"]}
        self.rooms = {r["id"]: r["cells"] for r in s["rooms"]}

    def xy(self, cell: Any, z: float = 0.0) -> tuple[float, float, float]:
        return ((cell[0] + 0.5) * self.cell_m, (cell[1] + 0.5) * self.cell_m, float(z))

    def room_of(self, c: Any) -> str:
        inside = [r for r, b in self.rooms.items() if b[0] <= c[0] <= b[2] and b[1] <= c[1] <= b[3]]
        return str((inside or [""])[0])

    def path(self, goal: tuple[int, int], beside: bool) -> list[tuple[int, int]] | None:  # BFS
        doors = {tuple(v["cell"]): v["open"] for v in self.spots.values() if "connects" in v}
        seen, todo = {self.at: [self.at]}, deque([self.at])
        while todo:
            c = todo.popleft()
            if c == goal or (beside and abs(c[0] - goal[0]) + abs(c[1] - goal[1]) == 1):
                return seen[c]
            for n in ((c[0] + 1, c[1]), (c[0] - 1, c[1]), (c[0], c[1] + 1), (c[0], c[1] - 1)):
                if n not in seen and doors.get(n, bool(self.room_of(n))):
                    seen[n] = [*seen[c], n]
                    todo.append(n)
        return None

    def obj_pos(self, oid: str) -> tuple[float, float, float]:
        o = self.objects[oid]  # on a place (the planner asks nothing of one in the hand)
        slot = sorted(i for i, v in self.objects.items() if v["on"] == o["on"]).index(oid)
        x, y, z = self.xy(self.spots[o["on"]]["cell"], self.spots[o["on"]]["height_m"])
        return (x - 0.3 + 0.2 * slot, y, z + o["size_m"][2] / 2)

    def openings(self) -> dict[str, float]:  # 1 open, 0 closed
        return {k: float(v["open"]) for k, v in self.spots.items() if "open" in v}

    def navigate_to(self, r: ex.NavigateToRequest) -> str:
        need((r.target is None) != (r.position_m is None), "bad_request", "target or position_m")
        target = r.target
        if target is None:  # the place at a point
            cell = [math.floor(v / self.cell_m) for v in r.position_m[:2]]  # type: ignore[index]
            target = next((p for p, v in self.spots.items() if v["cell"] == cell), "")
            need(target and "class" in self.spots[target], "not_reachable", "no place there")
        need(target in self.spots, "unknown_name", f"unknown place {target!r}", self.spots)
        spot = self.spots[target]
        route = self.path(tuple(spot["cell"]), beside=not spot.get("open", True))
        closed = [d for d, v in self.spots.items() if "connects" in v and not v["open"]]
        need(route, "no_path", f"no path to {target}; closed doors: {', '.join(closed)}")
        assert route is not None
        self.wait((len(route) - 1) * self.cell_m / SPEED_M_S)
        self.at, self.here = route[-1], target
        return f"at {target}"

    def at_open_place(self, doing: str) -> None:
        place = self.spots.get(self.here, {})
        need("class" in place, "not_reachable", f"not at a place; navigate to one before {doing}")
        need(place.get("open", True), "not_open", f"{self.here} is closed")

    def pick_up(self, r: ex.PickUpRequest) -> str:
        need(not self.held, "hands_full", f"already holding {self.held}")
        self.at_open_place("picking up")
        here = [o for o, v in self.objects.items() if v["on"] == self.here]
        near = sorted((math.dist(self.obj_pos(o)[:2], r.position_m[:2]), o) for o in here)
        need(near and near[0][0] <= PICK_RADIUS_M, "nothing_grasped", "nothing at the point")
        self.wait(HAND_S)
        self.held, self.objects[near[0][1]]["on"] = near[0][1], ""
        return f"holding {self.held}"

    def put_down(self, r: ex.PutDownRequest) -> str:
        need(r.target in (None, *self.spots), "unknown_name", f"no place {r.target}", self.spots)
        need(self.held, "not_holding", "the gripper holds nothing")
        self.at_open_place("putting down")
        need(r.target in (None, self.here), "not_reachable", f"at {self.here}, not {r.target}")
        self.wait(HAND_S)
        self.objects[self.held]["on"], self.held = self.here, ""
        return f"put down on {self.here}"

    def open(self, r: ex.OpenRequest) -> str:
        opens = self.openings()
        need(r.place_id in opens, "unknown_name", f"cannot open {r.place_id!r}", opens)
        need(self.here == r.place_id, "not_reachable", f"at {self.here}, not at {r.place_id}")
        need(not self.held, "hands_full", f"opening needs a free hand; holding {self.held}")
        self.wait(HAND_S)
        self.spots[r.place_id]["open"] = True
        return f"{r.place_id} is open"

    def wait(self, sim_s: float) -> None:
        self.time_s += sim_s
        time.sleep(sim_s / SPEEDUP)

    def detect(self, r: pc.DetectRequest) -> pc.DetectionBatch:
        place = self.spots.get(self.here, {})
        shown = [self.here] if "class" in place and place.get("open", True) else []  # no door
        objs = [(o, v) for o, v in sorted(self.objects.items()) if shown and v["on"] == self.here]
        objs = [(o, v) for o, v in objs if r.class_filter in (None, v["class"])]
        seen = [pc.Detection(v["class"], 1, NO_BOX, self.obj_pos(o), v["size_m"]) for o, v in objs]
        return pc.DetectionBatch(self.time_s, "grid", seen, observed_places=shown)

    def state(self) -> ex.WorldState:
        (x, y, _), held, room = self.xy(self.at), bool(self.held), self.room_of(self.at)
        s = ex.WorldState(self.time_s, x, y, 0, 0, held, self.openings(), self.spec["name"])
        return msgspec.structs.replace(s, location=self.here, room=room)

    def semantic_map(self, _r: Any = None) -> SemanticMap:
        c, ents = self.cell_m, []
        for k, v in self.spots.items():  # places, then doors; objects are left to perception
            state = {True: "open", False: "closed", None: None}[v.get("open")]
            h, links = v.get("height_m", 0.0), v.get("connects")
            cls, room = ("Door", None) if links else (v["class"], self.room_of(v["cell"]))
            at, size = self.xy(v["cell"], h), (c, c, h)
            ents.append(MapEntity(k, cls, at, size, room=room, state=state, connects=links))
        for r, (x0, y0, x1, y1) in self.rooms.items():
            size = ((x1 - x0 + 1) * c, (y1 - y0 + 1) * c, 0.0)
            ents.append(MapEntity(r, "Room", self.xy(((x0 + x1) / 2, (y0 + y1) / 2)), size))
        return SemanticMap(self.spec["name"], ents, robot_class=self.spec["robot_class"])


def serve(grid: Grid, session: zenoh.Session, prefix: str) -> None:
    """Declare every key, run queries on one worker thread, stream the state until SIGTERM."""
    key = partial(full_key, prefix)
    jobs: queue.SimpleQueue[Any] = queue.SimpleQueue()
    busy, lock, last = [""], threading.Lock(), [grid.state()]
    state_pub = session.declare_publisher(key(ex.STATE_KEY))

    def reply(q: zenoh.Query, msg: Any) -> None:
        out = q.reply_err if isinstance(msg, Error) else partial(q.reply, q.key_expr)
        out(to_json(msg), encoding=zenoh.Encoding.APPLICATION_JSON)
        q.drop()  # the reply stream ends now, not at garbage collection

    def on_query(q: zenoh.Query, rtype: type, handler: Any, action: str, quick: bool) -> None:
        try:
            req: Any = msgspec.json.decode(q.payload.to_bytes() if q.payload else b"{}", type=rtype)
        except msgspec.MsgspecError as e:
            hint = "fields: " + ", ".join(f.encode_name for f in msgspec.structs.fields(rtype))
            return reply(q, Error("bad_request", f"bad request: {e}", hint))
        with lock:
            running, busy[0] = busy[0], busy[0] or action
        if action and running:
            return reply(q, Error("busy", f"cannot start {action}: {running} is running"))
        return reply(q, handler(req)) if quick else jobs.put((q, req, handler, action))

    def work() -> None:  # the one thread that touches the world
        while (job := jobs.get()) is not None:
            q, req, handler, action = job
            t0, sim0 = time.monotonic(), grid.time_s
            try:
                out, ok, code = handler(req), True, ""
            except ActionError as e:
                (code, out, hint), ok = e.args, False
            took = (time.monotonic() - t0, grid.time_s - sim0)  # the end state has its stamp
            if action and code not in REQUEST_ERRORS:
                out = ex.ActionResult(action, ok, out, code, *took, stamp_s=grid.time_s)
            elif not ok:
                out = Error(code, out, hint)
            if action:
                with lock:
                    busy[0], last[0] = "", grid.state()
                state_pub.put(to_json(last[0]))  # subscribers see the end state before the reply
            reply(q, out)

    def snapshot(_r: Any) -> ex.WorldState:
        doing = busy[0]  # one read: busy and current_action agree
        return msgspec.structs.replace(last[0], busy=bool(doing), current_action=doing)

    routes = [  # key, request type, handler, action name ("" for a query), answered at once
        (ex.NAVIGATE_TO_KEY, ex.NavigateToRequest, grid.navigate_to, "navigate_to", False),
        (ex.PICK_UP_KEY, ex.PickUpRequest, grid.pick_up, "pick_up", False),
        (ex.PUT_DOWN_KEY, ex.PutDownRequest, grid.put_down, "put_down", False),
        (ex.OPEN_KEY, ex.OpenRequest, grid.open, "open", False),
        (pc.DETECT_KEY, pc.DetectRequest, grid.detect, "", False),
        (ex.SEMANTIC_MAP_KEY, ex.SemanticMapRequest, grid.semantic_map, "", False),
        (ex.SNAPSHOT_KEY, ex.SnapshotRequest, snapshot, "", True),
    ]
    held: list[Any] = [  # kept: a dropped queryable or token is undeclared
        session.declare_queryable(key(k), partial(on_query, rtype=t, handler=h, action=a, quick=q))
        for k, t, h, a, q in routes
    ]
    threading.Thread(target=work, daemon=True).start()
    for service in ("executor", "perception"):  # ready: every key is served
        held.append(session.liveliness().declare_token(key(ALIVE_KEY.format(service=service))))
    print(f"reference executor ready: {grid.spec['name']}, prefix {prefix}", flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        while True:  # the state stream while idle, 5 Hz
            time.sleep(0.2)
            if not busy[0]:
                state_pub.put(to_json(last[0]))


def main() -> None:
    ap = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    ap.add_argument("--connect", default="tcp/127.0.0.1:7447", help="the router's endpoint")
    ap.add_argument("--prefix", default="artprof", help="key prefix of this robot")
    ap.add_argument("--config", help="zenoh JSON5 config file applied first (logins, TLS)")
    ap.add_argument("--world", type=Path, default=Path(__file__).with_name("grid_world.toml"))
    args = ap.parse_args()
    signal.signal(signal.SIGTERM, signal.default_int_handler)  # SIGTERM stops like Ctrl-C
    conf = zenoh.Config.from_file(args.config) if args.config else zenoh.Config()
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", f'["{args.connect}"]')
    conf.insert_json5("scouting/multicast/enabled", "false")
    with zenoh.open(conf) as session:  # closing it undeclares every key and token
        serve(Grid(args.world), session, args.prefix)


if __name__ == "__main__":
    main()
