"""The executor: the controller of the simulator's mobile manipulator (`simulator/`), its
navigation, reach and primitive actions, and the Zenoh service that runs them."""

import simulator  # noqa: F401  (sets MUJOCO_GL before any executor module imports mujoco)
