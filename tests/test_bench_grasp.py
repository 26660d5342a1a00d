"""bench/grasp's summary: refusals are not failed grasps, and a failure is split by how far the
object was perceived from where it is."""

from __future__ import annotations

from typing import Any

import pytest

from bench.grasp.run import summarise


def row(obj: str, lifted: bool, refused: bool = False, off: float | None = 0.01) -> dict[str, Any]:
    return {
        "object": obj,
        "refused": refused,
        "refusal": "too heavy" if refused else None,
        "lifted": lifted,
        "set_down": lifted,
        "operator": "op",
        "outcome": "lifted and held 2 s" if lifted else "not lifted (nothing_grasped): ...",
        "grasp_s": 4.0 if lifted else None,
        "perceived_off_m": off,
    }


def test_refused_objects_are_left_out_of_the_rate_and_failures_are_split() -> None:
    rows = [
        row("Cup", True),
        row("Cup", True),
        row("Cup", False, off=0.08),
        row("Cup", False, off=0.01),
        row("Watermelon", False, refused=True, off=None),
    ]
    per = summarise(rows)
    cup = per["Cup"]
    assert cup["lifted"] == 2 and cup["lift_rate"] == pytest.approx(0.5)
    assert cup["failed_perceived_off"] == 1 and cup["failed_perceived_close"] == 1
    assert cup["target_met"] is False and cup["grasp_s_median"] == 4.0
    melon = per["Watermelon"]
    assert melon["refused"] == 1 and melon["lift_rate"] is None and melon["target_met"] is None
    assert melon["refusal"] == "too heavy"
