"""Experiment 1 end to end (paper 6.1): `artprof experiment1` on the Table 4 scene perceives each
object from pixels, takes the operator Table 4 names (exact or by similarity), and lifts and
holds what the youBot can lift; what it cannot (the football needs two arms, the watermelon is
too heavy) is refused before anything moves."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from PIL import Image

from artprof.system.experiment1 import (
    EXPERIMENT1_SCENES,
    TABLE4_CLASSES,
    Experiment1Options,
    run_experiment1,
)

pytestmark = [pytest.mark.integration, pytest.mark.slow]

TABLE4_OPERATORS = {
    "Orange": "pickingUpOrange",
    "Cup": "pickingUpCup",
    "Football": "pickingUpFootball",
    "Apple": "pickingUpOrange",
    "WaterBottle": "pickingUpCup",
    "Watermelon": "pickingUpFootball",
}
"""Table 4's last column: the operator each object is grasped with."""


def test_experiment1_lifts_with_table4s_operators_and_refuses_what_the_youbot_cannot(
    tmp_path: Path,
) -> None:
    out = tmp_path / "exp1"
    summary = run_experiment1(
        Experiment1Options(seed=0, out_dir=out, log_dir=tmp_path / "logs", echo=None)
    )
    report = json.loads((out / "report.json").read_text())
    rows = {r["class"]: r for r in report["objects"]}
    assert list(rows) == list(TABLE4_CLASSES)
    for cls, op in TABLE4_OPERATORS.items():
        assert rows[cls]["operator"] == op, cls
        assert rows[cls]["size_m"] is not None, f"{cls} was measured"
    for cls in ("Orange", "Cup", "Apple"):
        row = rows[cls]
        assert row["outcome"] == "lifted and held 2 s", f"{cls}: {row['outcome']}"
        assert row["pick_up"]["details"]["held_s"] == 2.0
        assert row["set_down"], f"{cls} was set down: {row['put_down']['reason']}"
    assert rows["Orange"]["exact"] and rows["Cup"]["exact"] and not rows["Apple"]["exact"]
    assert rows["Football"]["refusal"] == "pickingUpFootball holds with 2 arms; a YouBot has 1"
    assert "weighs 3.00 kg" in rows["Watermelon"]["refusal"]
    for cls in ("Football", "Watermelon"):
        assert "pick_up" not in rows[cls] and "navigate" not in rows[cls], "nothing moved"
    assert summary["refused"] == ["Football", "Watermelon"]
    # the transparent water bottle's position is perception's weakest (its depth is what stands
    # behind it): its outcome is reported, whichever it is
    assert rows["WaterBottle"]["outcome"]
    # Figure 13A and 13B, and Table 4
    assert len(summary["similarity"]) == 6 and summary["similarity"][0][3] == pytest.approx(
        0.95, abs=0.01
    )
    heat = Image.open(out / "similarity.png")
    strip = Image.open(out / "grasps.png")
    assert heat.size[0] > 400 and strip.size[0] > 6 * 200
    table = (out / "report.md").read_text()
    assert table.count("\n| ") == 7  # header and six objects


def test_experiment1_on_the_dual_arm_redbot_lifts_all_six_with_table4s_operators(
    tmp_path: Path,
) -> None:
    """Paper 6.1 as Figure 13B shows it: the RedBot-like robot lifts every Table 4 object with
    the operator Table 4 names, the football and the watermelon between its two hands."""
    out = tmp_path / "exp1_redbot"
    summary = run_experiment1(
        Experiment1Options(
            scene_file=EXPERIMENT1_SCENES["redbot"],
            seed=0,
            out_dir=out,
            log_dir=tmp_path / "logs",
            echo=None,
        )
    )
    report = json.loads((out / "report.json").read_text())
    assert summary["robot_class"] == "RedBot"
    rows = {r["class"]: r for r in report["objects"]}
    assert list(rows) == list(TABLE4_CLASSES)
    for cls, op in TABLE4_OPERATORS.items():
        row = rows[cls]
        assert row["operator"] == op, cls
        assert row.get("refusal") is None, f"{cls}: {row.get('refusal')}"
        assert row["outcome"] == "lifted and held 2 s", f"{cls}: {row['outcome']}"
        assert row["set_down"], f"{cls} was set down: {row['put_down']['reason']}"
    for cls in ("Football", "Watermelon"):
        assert rows[cls]["pick_up"]["details"]["arms"] == 2, f"{cls} held with both arms"
    assert summary["refused"] == []
