"""The executor: a MuJoCo mobile manipulator, its world and its primitive actions."""

import os

# Headless rendering by default (EGL; `MUJOCO_GL=osmesa` also works). MuJoCo reads this when it
# is first imported, so it is set here, before any executor module imports mujoco; a value the
# user exported wins.
os.environ.setdefault("MUJOCO_GL", "egl")
