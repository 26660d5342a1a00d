"""What the Rerun web viewer says about itself: its Viewer Control answers decoded (the active
recording, the blueprint's views, what is still loading, each timeline's range), and the
JavaScript that asks it through the page.

The API (`rerun.viewer_control.v1alpha1`) answers encoded protobuf; the few fields used here are
decoded by hand with rerun 0.41's field numbers, checked against its answers (rerun marks the API
as in flux; `artprof.evaluation.screenshot` falls back to the pixels when it cannot be read).
"""

from __future__ import annotations

import base64
import binascii
import contextlib
import json
from collections.abc import Iterator
from dataclasses import dataclass

# --------------------------------------------------------------------------- the viewer's state
#
# The web viewer answers the Viewer Control API (`rerun.viewer_control.v1alpha1`, the same one
# `rerun.experimental.ViewerClient` speaks to a native viewer over gRPC) with encoded protobuf.
# This decodes and encodes the few fields used here by hand: the field numbers are rerun
# 0.41's, checked against its answers (the API is marked as in flux).


@dataclass(frozen=True)
class ViewInfo:
    """One view of the viewer's blueprint, as the Viewer Control state reports it."""

    view_class: str
    """`3D`, `2D`, `TimeSeries`, ..."""
    name: str
    origin: str
    visible: bool
    reports: tuple[str, ...] = ()
    """`severity: summary` of what the view failed to show, empty when healthy."""


@dataclass(frozen=True)
class TimelineInfo:
    """One timeline of the active recording with the range of times it holds so far."""

    name: str
    start: int | None = None
    end: int | None = None
    """Nanoseconds for time-like timelines, ticks for sequences; None while it holds no data."""


@dataclass(frozen=True)
class ViewerState:
    """What the viewer shows: the decoded `GetViewerStateResponse` of its Viewer Control API."""

    active_store_id: str | None = None
    views: tuple[ViewInfo, ...] = ()
    loading: tuple[str, ...] = ()
    """Sources still loading (a file over HTTP until it is read to the end; never the gRPC
    proxy, which could always send more)."""
    viewer_version: str | None = None
    timelines: tuple[TimelineInfo, ...] = ()
    """The active recording's timelines; their ranges stop growing once all data is in."""

    @property
    def loaded(self) -> bool:
        """A recording is active, nothing is left loading, and the blueprint has views."""
        return self.active_store_id is not None and not self.loading and bool(self.views)


def _varint(data: bytes, i: int) -> tuple[int, int]:
    value = shift = 0
    while True:
        if i >= len(data):
            raise ValueError("truncated varint")
        b = data[i]
        i += 1
        value |= (b & 0x7F) << shift
        if not b & 0x80:
            return value, i
        shift += 7


def _fields(data: bytes) -> Iterator[tuple[int, int | bytes]]:
    """The (field number, value) pairs of one protobuf message: ints for varints (and fixed
    widths, unread), bytes for length-delimited fields."""
    i = 0
    while i < len(data):
        key, i = _varint(data, i)
        number, wire = key >> 3, key & 7
        if wire == 0:
            value, i = _varint(data, i)
            yield number, value
        elif wire == 2:
            n, i = _varint(data, i)
            if i + n > len(data):
                raise ValueError("truncated field")
            yield number, data[i : i + n]
            i += n
        elif wire == 1:
            i += 8
            yield number, 0
        elif wire == 5:
            i += 4
            yield number, 0
        else:
            raise ValueError(f"unsupported wire type {wire}")


def _str(value: int | bytes) -> str:
    return value.decode(errors="replace") if isinstance(value, bytes) else str(value)


def _int64(value: int | bytes) -> int | None:
    if isinstance(value, bytes):
        return None
    return value - (1 << 64) if value >= 1 << 63 else value


def _message(value: int | bytes) -> dict[int, int | bytes]:
    """The fields of a sub-message, the last value of each number."""
    return dict(_fields(value)) if isinstance(value, bytes) else {}


def _encode_varint(value: int) -> bytes:
    out = bytearray()
    while True:
        b = value & 0x7F
        value >>= 7
        if value:
            out.append(b | 0x80)
        else:
            out.append(b)
            return bytes(out)


def encode_field(number: int, payload: bytes | str) -> bytes:
    """One length-delimited protobuf field."""
    data = payload.encode() if isinstance(payload, str) else payload
    return _encode_varint(number << 3 | 2) + _encode_varint(len(data)) + data


def run_command_request(command_id: str) -> bytes:
    """An encoded `ViewerControlRequest` running the command palette command `command_id`,
    e.g. `recording.seek_to_end_and_follow`."""
    return encode_field(11, encode_field(1, command_id))


def parse_viewer_logs(response: bytes) -> list[str]:
    """`LEVEL target: message` lines from an encoded `ViewerControlResponse` to
    `GetViewerLogs` (2 {1 entries {1 sequence, 2 level, 3 target, 4 message}})."""
    lines: list[str] = []
    logs = _message(response).get(2, b"")
    for n, entry in _fields(logs if isinstance(logs, bytes) else b""):
        if n != 1:
            continue
        e = _message(entry)
        lines.append(f"{_str(e.get(2, b''))} {_str(e.get(3, b''))}: {_str(e.get(4, b''))}")
    return lines


def _parse_view(data: bytes) -> ViewInfo:
    view: dict[int, int | bytes] = {}
    reports: list[str] = []
    for n, v in _fields(data):
        if n == 6:
            r = _message(v)
            reports.append(f"{_str(r.get(1, b''))}: {_str(r.get(2, b''))}")
        else:
            view[n] = v
    return ViewInfo(
        view_class=_str(view.get(2, b"")),
        name=_str(view.get(3, b"")),
        origin=_str(view.get(4, b"")),
        visible=bool(view.get(5, 0)),
        reports=tuple(reports),
    )


def _parse_timelines(recording: bytes) -> tuple[str, tuple[TimelineInfo, ...]]:
    store_id = ""
    timelines: list[TimelineInfo] = []
    for n, v in _fields(recording):
        if n == 1:
            store_id = _str(v)
        elif n == 2 and isinstance(v, bytes):
            timeline = _message(v)
            span = _message(timeline.get(3, b""))
            timelines.append(
                TimelineInfo(
                    name=_str(_message(timeline.get(1, b"")).get(1, b"")),
                    start=_int64(span[1]) if 1 in span else None,
                    end=_int64(span[2]) if 2 in span else None,
                )
            )
    return store_id, tuple(timelines)


def parse_viewer_state(data: bytes) -> ViewerState:
    """Decode an encoded `GetViewerStateResponse`: 2 active_store_id, 3 recordings (1 store_id,
    2 timelines: 1 timeline {1 name}, 3 range {1 start, 2 end}), 5 views (2 class, 3 name,
    4 origin, 5 visible, 6 reports {1 severity, 2 summary}), 6 viewer_version, 7 loading
    (1 name, 2 status)."""
    active: str | None = None
    version: str | None = None
    views: list[ViewInfo] = []
    loading: list[str] = []
    timelines: dict[str, tuple[TimelineInfo, ...]] = {}
    for number, value in _fields(data):
        if not isinstance(value, bytes):
            continue
        if number == 2:
            active = _str(value)
        elif number == 3:
            store_id, recording_timelines = _parse_timelines(value)
            timelines[store_id] = recording_timelines
        elif number == 5:
            views.append(_parse_view(value))
        elif number == 6:
            version = _str(value)
        elif number == 7:
            src = _message(value)
            loading.append(_str(src.get(2) or src.get(1, b"?")))
    return ViewerState(
        active_store_id=active,
        views=tuple(views),
        loading=tuple(loading),
        viewer_version=version,
        timelines=timelines.get(active or "", ()),
    )


PAGE_PROBE_JS = """(() => {
  const h = window._handle;
  if (!h) {
    const c = document.getElementById("center_text");
    return JSON.stringify({started: false, text: c ? c.innerText : ""});
  }
  if (h.has_panicked()) {
    return JSON.stringify({started: true, panicked: true, text: String(h.panic_message())});
  }
  let state = null;
  try {
    const bytes = h.viewer_state();
    let s = "";
    for (let i = 0; i < bytes.length; i++) s += String.fromCharCode(bytes[i]);
    state = btoa(s);
  } catch (e) {
    state = null;
  }
  return JSON.stringify({started: true, panicked: false, state: state});
})()"""

VIEWER_CONTROL_JS = """(async () => {
  const h = window._handle;
  if (!h) return "ERR the viewer app has not started";
  const request = Uint8Array.from(atob("%s"), (c) => c.charCodeAt(0));
  try {
    const r = await h.viewer_control(request);
    let s = "";
    for (let i = 0; i < r.length; i++) s += String.fromCharCode(r[i]);
    return btoa(s);
  } catch (e) {
    return "ERR " + e + (e.code ? " (" + e.code + ")" : "");
  }
})()"""


@dataclass
class PageProbe:
    """One look at the page: has the Wasm app started, has it crashed, its state."""

    started: bool = False
    panicked: bool = False
    text: str = ""
    """The page's centre text (loading progress or a load error), or the panic message."""
    state: ViewerState | None = None
    """None before the app starts, or where the viewer has no `viewer_state()`."""

    @property
    def error(self) -> bool:
        return self.panicked or "error occurred" in self.text

    def describe(self) -> str:
        if not self.started:
            return f"viewer app not started (page says {' '.join(self.text.split())!r})"
        if self.panicked:
            return f"viewer crashed: {self.text}"
        if self.state is None:
            return "viewer started (no Viewer Control state)"
        s = self.state
        views = ", ".join(f"{v.view_class} {v.origin}" for v in s.views) or "no views"
        times = ", ".join(f"{t.name} to {t.end}" for t in s.timelines) or "no timelines"
        return (
            f"viewer {s.viewer_version}: recording {s.active_store_id}, views: {views}; "
            f"{times}; loading: {list(s.loading) or 'nothing'}"
        )


def parse_probe(raw: str) -> PageProbe:
    data = json.loads(raw)
    probe = PageProbe(
        started=bool(data.get("started")),
        panicked=bool(data.get("panicked")),
        text=str(data.get("text") or ""),
    )
    encoded = data.get("state")
    if isinstance(encoded, str):
        with contextlib.suppress(ValueError, binascii.Error):
            probe.state = parse_viewer_state(base64.b64decode(encoded))
    return probe
