"""The MuJoCo executor: actions, layout, reach, stow, generated rooms, the service."""
