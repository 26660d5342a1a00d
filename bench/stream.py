"""The detection stream as the benchmarks feed it: publishing batches, and waiting until the
knowledge service has counted what was published."""

from __future__ import annotations

import time

import msgspec
import zenoh

from bench.common import PREFIX
from core import zenoh_helper as zh
from schemas import knowledge as kn
from schemas.common import full_key
from schemas.perception import DETECTIONS_KEY, DetectionBatch


def detections_publisher(session: zenoh.Session) -> zenoh.Publisher:
    """A publisher on the detection stream that blocks rather than drops when it is behind."""
    return session.declare_publisher(
        full_key(PREFIX, DETECTIONS_KEY), congestion_control=zenoh.CongestionControl.BLOCK
    )


def publish_batch(session: zenoh.Session, batch: DetectionBatch) -> None:
    """Put one batch on the detection stream (blocking rather than dropping)."""
    session.put(
        full_key(PREFIX, DETECTIONS_KEY),
        msgspec.json.encode(batch),
        encoding=zenoh.Encoding.APPLICATION_JSON,
        congestion_control=zenoh.CongestionControl.BLOCK,
    )


ORANGES_COUNTED = (
    "aggregate_all(sum(N), (instance_of(I, ap:'Orange'), "
    "rdf(I, ap:detectionCount, L), literal_value(L, N)), S)"
)
"""How many detections of oranges the ABox has counted, as `S`."""


def wait_oranges_counted(
    session: zenoh.Session, expected: int, timeout_s: float, poll_s: float, goal_timeout_s: float
) -> int:
    """Ask `ORANGES_COUNTED` every `poll_s` until it reaches `expected` or `timeout_s` has
    passed; the last count."""
    request = kn.AskRequest(goal=ORANGES_COUNTED, timeout_s=goal_timeout_s)
    deadline = time.monotonic() + timeout_s
    count = 0
    while time.monotonic() < deadline:
        reply = zh.call(session, full_key(PREFIX, kn.ASK_KEY), request, kn.AskReply, 30)
        count = int(reply.solutions[0]["S"])
        if count >= expected:
            break
        time.sleep(poll_s)
    return count
