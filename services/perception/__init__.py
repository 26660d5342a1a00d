"""Perception: a small CenterNet detector on RGB plus RGB-D geometry, served on Zenoh."""

import os

# Training and evaluation render with MuJoCo (synth.py). MuJoCo reads this when it is first
# imported, so it is set here, before any perception module imports mujoco; a value the user
# exported wins (as in simulator/__init__.py).
os.environ.setdefault("MUJOCO_GL", "egl")
