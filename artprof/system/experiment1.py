"""Experiment 1 (paper 6.1, Figures 12 and 13): the robot grasps the six Table 4 objects with
the operators the knowledge base picks.

`artprof experiment1` starts the system on the Table 4 scene (the six objects, and a banana, on a
table in front of the robot) and, for each object in Table 4's order:

1. perceives it (`knowledge/instances` with `detect`: perception's detections from the robot
   camera's pixels become instances; the newest visible one is taken);
2. asks for the operator of `PickingUpAnObject` on that instance (`knowledge/operator`: exact,
   or by similarity from the measured size), with the robot's `refusal` when it cannot carry it
   out (too heavy for its arms, more arms than it has): then nothing moves;
3. drives within reach of it, looks again, and picks it up with the operator's grasp strategy
   (`executor/action/pick_up` with the operator's `approach`, `arms`, `opening_m`,
   `grasp_force_n`), holding it lifted two seconds (`hold_s`) by friction;
4. sets it down where it lay (`executor/action/put_down` at the perceived footprint).

It writes into `--out` (default `experiment1/`): `report.json` (every step's replies),
`report.md` (Table 4 with the measured L x W x H and volume, the chosen operator, its similarity
and the outcome), `similarity.png` (the 6 x 6 similarity matrix of the classes, Figure 13A) and
`grasps.png` (the robot camera at each grasp, Figure 13B). Simulator truth is never read.
"""

from __future__ import annotations

import collections
import json
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import msgspec
import numpy as np
import zenoh
from PIL import Image, ImageDraw

from artprof.system.runner import RunOptions, load_map, system
from core import zenoh_helper as zh
from schemas import executor as ex
from schemas import knowledge as kn
from schemas.common import full_key
from simulator.scene import SCENES_DIR

TABLE4_SCENE = SCENES_DIR / "table4.toml"
EXPERIMENT1_SCENES = {
    "youbot": TABLE4_SCENE,
    "redbot": TABLE4_SCENE.with_name("experiment1_redbot.toml"),
}
"""Experiment 1's scene for each robot model (`--robot`): the Table 4 objects on a table in
front of it."""
TABLE4_CLASSES = ("Orange", "Cup", "Football", "Apple", "WaterBottle", "Watermelon")
"""Table 4's rows, in its order: three objects with an operator, three without."""
PICK_ACTION = "PickingUpAnObject"
HOLD_S = 2.0
LOOKS = 3
"""Detections asked for to find an object from the start pose."""
LOOKS_CLOSE = 6
"""Detections asked for after driving up to an object, before picking it: the knowledge base
keeps the median of an object's last five, so six fresh ones replace what was seen from afar
(a see-through bottle measured from the start pose stands where the watermelon behind it is)."""
NAV_ROUNDS = 3
SETTLED_M = 0.05
"""Seen again from its stand-off this close to where the robot drove for it: pick it there."""
FRAME_BUFFER = 120
"""Robot camera frames kept (about 12 s of sim time at the default 10 Hz)."""
STRIP_HEIGHT_PX = 180


@dataclass
class Experiment1Options:
    scene_file: Path = TABLE4_SCENE
    seed: int = 0
    out_dir: Path = Path("experiment1")
    classes: tuple[str, ...] = TABLE4_CLASSES
    hold_s: float = HOLD_S
    port: int | None = None
    prefix: str = "artprof"
    log_dir: Path | None = None
    echo: Callable[[str], None] | None = print


@dataclass
class _Frames:
    """The newest robot camera frames, with their sim stamps (for the grasp strip)."""

    buffer: collections.deque[tuple[float, np.ndarray]] = field(
        default_factory=lambda: collections.deque(maxlen=FRAME_BUFFER)
    )
    lock: threading.Lock = field(default_factory=threading.Lock)

    def on_sample(self, sample: zenoh.Sample) -> None:
        try:
            msg = msgspec.msgpack.decode(sample.payload.to_bytes(), type=ex.CameraFrame)
        except msgspec.DecodeError:
            return
        rgb = np.frombuffer(msg.rgb, dtype=np.uint8).reshape(msg.height, msg.width, 3)
        with self.lock:
            self.buffer.append((msg.stamp_s, rgb.copy()))

    def newest(self) -> np.ndarray | None:
        with self.lock:
            return self.buffer[-1][1] if self.buffer else None

    def nearest(self, stamp_s: float) -> np.ndarray | None:
        with self.lock:
            if not self.buffer:
                return None
            return min(self.buffer, key=lambda f: abs(f[0] - stamp_s))[1]


def _newest_visible(reply: kn.InstancesReply) -> kn.Instance | None:
    seen = [
        i
        for i in reply.instances
        if i.source == "perception" and i.visible and i.position_m is not None
    ]
    return max(seen, key=lambda i: i.stamp_s or 0.0) if seen else None


class _Client:
    def __init__(self, session: zenoh.Session, prefix: str) -> None:
        self.session, self.prefix = session, prefix

    def call(self, key: str, request: Any, reply_type: type[Any], timeout_s: float = 60.0) -> Any:
        return zh.call(self.session, full_key(self.prefix, key), request, reply_type, timeout_s)

    def instances(self, cls: str) -> kn.InstancesReply:
        request = kn.InstancesRequest(cls=cls, detect=True)
        reply: kn.InstancesReply = self.call(kn.INSTANCES_KEY, request, kn.InstancesReply)
        return reply

    def instance(self, cls: str, entity: str) -> kn.Instance | None:
        reply = self.instances(cls)
        return next((i for i in reply.instances if i.id == entity), None)


def _grasp_params(parameters: dict[str, Any]) -> ex.GraspParams:
    fields = {f.encode_name for f in msgspec.structs.fields(ex.GraspParams)}
    return msgspec.convert({k: v for k, v in parameters.items() if k in fields}, ex.GraspParams)


def drive_up(
    client: _Client, cls: str, inst: kn.Instance
) -> tuple[kn.Instance, list[dict[str, Any]], str | None]:
    """Drive up to an object and look again, until where it is seen from there is where it was
    driven to (a far, see-through bottle is first placed where the watermelon behind it
    stands); the object as last seen, the navigations, and why it was not reached (or None)."""
    navigations: list[dict[str, Any]] = []
    for _ in range(NAV_ROUNDS):
        assert inst.position_m is not None
        goal = inst.position_m
        request_nav = ex.NavigateToRequest(position_m=goal)
        nav = client.call(ex.NAVIGATE_TO_KEY, request_nav, ex.ActionResult)
        navigations.append(msgspec.to_builtins(nav))
        if not nav.success:
            return inst, navigations, nav.reason
        for _ in range(LOOKS_CLOSE):
            again = client.instance(cls, inst.id)
            if again is not None and again.visible and again.position_m is not None:
                inst = again
        assert inst.position_m is not None
        if float(np.linalg.norm(np.subtract(inst.position_m, goal))) <= SETTLED_M:
            return inst, navigations, None
    # not settled: stand where it was last seen from
    assert inst.position_m is not None
    last = ex.NavigateToRequest(position_m=inst.position_m)
    navigations.append(msgspec.to_builtins(client.call(ex.NAVIGATE_TO_KEY, last, ex.ActionResult)))
    return inst, navigations, None


def grasp_one(
    client: _Client, cls: str, hold_s: float, frames: _Frames, say: Callable[[str], None]
) -> dict[str, Any]:
    """Perceive, choose, pick, hold, set down one object; what happened at each step."""
    row: dict[str, Any] = {"class": cls, "outcome": "not seen"}
    inst = None
    for _ in range(LOOKS):
        inst = _newest_visible(client.instances(cls))
        if inst is not None:
            break
    if inst is None:
        say(f"{cls}: not seen from the start pose")
        return row
    row |= {"instance": inst.id, "size_m": inst.size_m, "position_m": inst.position_m}
    op = client.call(
        kn.OPERATOR_KEY, kn.OperatorRequest(action=PICK_ACTION, object=inst.id), kn.OperatorReply
    )
    row |= {
        "operator": op.operator,
        "exact": op.exact,
        "similarity": op.similarity,
        "parameters": op.parameters,
        "refusal": op.refusal,
    }
    if op.refusal is not None:
        row["frame"] = frames.newest()
        row["outcome"] = f"refused: {op.refusal}"
        say(f"{cls} ({inst.id}): {op.operator}, refused before moving: {op.refusal}")
        return row
    inst, navigations, not_reached = drive_up(client, cls, inst)
    row["navigate"] = navigations
    if not_reached is not None:
        row["outcome"] = f"not reached: {not_reached}"
        return row
    assert inst.position_m is not None
    row |= {"size_m": inst.size_m, "position_m": inst.position_m}
    request = ex.PickUpRequest(
        position_m=inst.position_m,
        grasp=_grasp_params(op.parameters),
        object_size_m=inst.size_m,
        object_id=inst.id,
        operator=op.operator,
        hold_s=hold_s,
    )
    pick = client.call(ex.PICK_UP_KEY, request, ex.ActionResult, 120.0)
    row["pick_up"] = msgspec.to_builtins(pick)
    closed = pick.details.get("closed_at_s")
    row["frame"] = frames.nearest(float(closed)) if closed is not None else frames.newest()
    if not pick.success:
        row["outcome"] = f"not lifted ({pick.code}): {pick.reason}"
        say(f"{cls} ({inst.id}): {op.operator} did not lift it: {pick.reason}")
        return row
    row["outcome"] = f"lifted and held {hold_s:g} s"
    x, y, z = inst.position_m
    half_h = (inst.size_m[2] / 2) if inst.size_m is not None else 0.0
    put = client.call(
        ex.PUT_DOWN_KEY, ex.PutDownRequest(position_m=(x, y, z - half_h)), ex.ActionResult, 120.0
    )
    row["put_down"] = msgspec.to_builtins(put)
    row["set_down"] = put.success
    say(
        f"{cls} ({inst.id}): {op.operator} ({'exact' if op.exact else f'sim {op.similarity:.2f}'})"
        f" lifted it, held {hold_s:g} s; set down: {'yes' if put.success else put.reason}"
    )
    return row


def similarity_matrix(client: _Client, classes: tuple[str, ...]) -> list[list[float]]:
    """SIM between the classes' prior features (Table 4's objects as the ontology has them)."""

    def sim(a: str, b: str) -> float:
        reply = client.call(kn.SIMILARITY_KEY, kn.SimilarityRequest(a=a, b=b), kn.SimilarityReply)
        return float(reply.similarity)

    return [[sim(a, b) for b in classes] for a in classes]


def draw_heat_map(classes: tuple[str, ...], matrix: list[list[float]], path: Path) -> None:
    """Figure 13A: the similarity matrix as a heat map (white 0 to dark red 1)."""
    cell, margin = 64, 110
    n = len(classes)
    img = Image.new("RGB", (margin + n * cell + 10, margin + n * cell + 10), "white")
    d = ImageDraw.Draw(img)
    for i, a in enumerate(classes):
        d.text((6, margin + i * cell + cell // 2 - 5), a, fill="black")
        d.text((margin + i * cell + 4, margin - 18 - (i % 2) * 14), a, fill="black")
        for j in range(n):
            v = max(0.0, min(1.0, matrix[i][j]))
            colour = (255, int(255 * (1 - 0.85 * v)), int(255 * (1 - v)))
            x0, y0 = margin + j * cell, margin + i * cell
            d.rectangle((x0, y0, x0 + cell - 1, y0 + cell - 1), fill=colour, outline="grey")
            d.text((x0 + 18, y0 + cell // 2 - 5), f"{matrix[i][j]:.2f}", fill="black")
    title = "Operation similarity of the Table 4 objects (SIM, class features)"
    d.text((6, 6), title, fill="black")
    img.save(path)


def draw_strip(rows: list[dict[str, Any]], path: Path) -> None:
    """Figure 13B: the robot camera when the fingers closed on each object, captioned."""
    tiles = []
    for row in rows:
        frame = row.get("frame")
        if frame is None:
            tile = Image.new("RGB", (240, STRIP_HEIGHT_PX), (40, 40, 40))
        else:
            tile = Image.fromarray(frame)
            tile = tile.resize((round(tile.width * STRIP_HEIGHT_PX / tile.height), STRIP_HEIGHT_PX))
        canvas = Image.new("RGB", (tile.width, STRIP_HEIGHT_PX + 34), "white")
        canvas.paste(tile, (0, 0))
        d = ImageDraw.Draw(canvas)
        caption = f"{row['class']}: {row.get('operator') or '-'}"
        d.text((4, STRIP_HEIGHT_PX + 2), caption, fill="black")
        d.text((4, STRIP_HEIGHT_PX + 17), row["outcome"][:40], fill="black")
        tiles.append(canvas)
    width = sum(t.width for t in tiles) + 4 * (len(tiles) + 1)
    strip = Image.new("RGB", (width, STRIP_HEIGHT_PX + 42), "white")
    x = 4
    for t in tiles:
        strip.paste(t, (x, 4))
        x += t.width + 4
    strip.save(path)


def _cm(size_m: Any) -> str:
    if size_m is None:
        return "-"
    return " x ".join(f"{v * 100:.1f}" for v in size_m)


def _volume(size_m: Any) -> str:
    return "-" if size_m is None else f"{float(np.prod(size_m)) * 1e6:.0f}"


def write_report(out: Path, rows: list[dict[str, Any]], summary: dict[str, Any]) -> None:
    lines = [
        "# Experiment 1: operators of the Table 4 objects",
        "",
        f"Scene `{summary['scene']}`, seed {summary['seed']}, robot `{summary['robot_class']}`. "
        "Sizes are perception's measures (cm); the similarity is the chosen operator's object's "
        "to the perceived instance.",
        "",
        "| object | measured L x W x H (cm) | volume (cm³) | operator | similarity | outcome |",
        "|---|---|---|---|---|---|",
    ]
    for r in rows:
        sim = "-" if r.get("similarity") is None else f"{r['similarity']:.2f}"
        if r.get("exact"):
            sim += " (exact)"
        lines.append(
            f"| {r['class']} | {_cm(r.get('size_m'))} | {_volume(r.get('size_m'))} | "
            f"{r.get('operator') or '-'} | {sim} | {r['outcome']} |"
        )
    lines += ["", "![similarity](similarity.png)", "", "![grasps](grasps.png)", ""]
    (out / "report.md").write_text("\n".join(lines))
    plain = [{k: v for k, v in r.items() if k != "frame"} for r in rows]
    (out / "report.json").write_text(json.dumps(summary | {"objects": plain}, indent=2))


def run_experiment1(options: Experiment1Options) -> dict[str, Any]:
    """Run Experiment 1 end to end and write its report; returns the summary."""
    say = options.echo or (lambda _line: None)
    started = time.monotonic()
    out = options.out_dir
    out.mkdir(parents=True, exist_ok=True)
    run = RunOptions(
        scene_file=options.scene_file,
        seed=options.seed,
        port=options.port,
        prefix=options.prefix,
        log_dir=options.log_dir,
        echo=None,
    )
    with (
        tempfile.TemporaryDirectory(prefix="artprof-exp1-") as tmp,
        system(run, Path(tmp)) as (session, _launcher),
    ):
        semantic_map = load_map(session, options.prefix)
        frames = _Frames()
        camera_key = full_key(options.prefix, ex.FRAME_KEY.format(camera="robot_cam"))
        sub = session.declare_subscriber(camera_key, frames.on_sample)
        client = _Client(session, options.prefix)
        say(
            f"artprof experiment1: {semantic_map.scene} (seed {options.seed}), robot "
            f"{semantic_map.robot_class}"
        )
        rows = [grasp_one(client, cls, options.hold_s, frames, say) for cls in options.classes]
        matrix = similarity_matrix(client, options.classes)
        sub.undeclare()
    lifted = [r["class"] for r in rows if r["outcome"].startswith("lifted")]
    refused = [r["class"] for r in rows if r["outcome"].startswith("refused")]
    summary: dict[str, Any] = {
        "success": len(lifted) + len(refused) == len(rows),
        "scene": semantic_map.scene,
        "seed": options.seed,
        "robot_class": semantic_map.robot_class,
        "hold_s": options.hold_s,
        "lifted": lifted,
        "refused": refused,
        "classes": list(options.classes),
        "similarity": matrix,
        "wall_s": time.monotonic() - started,
    }
    draw_heat_map(options.classes, matrix, out / "similarity.png")
    draw_strip(rows, out / "grasps.png")
    write_report(out, rows, summary)
    say(f"lifted {len(lifted)} of {len(rows)}; report in {out}/report.md")
    return summary
