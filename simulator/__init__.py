"""The simulator: the MuJoCo world the executor's robot works in and perception's training
renders are drawn from.

It owns the scene files and the template catalog (`scene.py`, `catalog.py`, `scenes/`,
`assets/`), their composition into one MJCF world per seed (`compose.py`), the MuJoCo names and
ids (`names.py`, `ids.py`), the robot model's arm (`arm.py`), stepping and reading the world
(`world.py`), the camera model and rendering (`camera.py`) and still, hand-posed scenes for
training renders (`still.py`). It knows nothing of the robot's controller, its actions or Zenoh
services (`services/executor`), nor of perception.
"""

import os

# Headless rendering by default (EGL; `MUJOCO_GL=osmesa` also works). MuJoCo reads this when it
# is first imported, so it is set here, before any simulator module imports mujoco; a value the
# user exported wins.
os.environ.setdefault("MUJOCO_GL", "egl")
