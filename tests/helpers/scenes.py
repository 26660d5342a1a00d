"""Pieces of executor scene files (TOML) that several tests write."""

from __future__ import annotations


def cabinet_with_drawer(x_m: float, y_m: float, yaw_deg: float, open_fraction: float) -> str:
    """`cabinet_1` standing at (`x_m`, `y_m`) turned by `yaw_deg`, with its `drawer_1` pulled
    out by `open_fraction` (0 closed, 1 fully out), as `[[furniture]]` tables."""
    return f"""[[furniture]]
id = "cabinet_1"
class = "Cabinet"
template = "cabinet"
x_m = {x_m}
y_m = {y_m}
yaw_deg = {yaw_deg}
[[furniture]]
id = "drawer_1"
class = "Drawer"
template = "drawer"
parent = "cabinet_1"
open_fraction = {open_fraction}
"""
