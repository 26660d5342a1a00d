"""A PyRoboSim backend: the executor's action keys and perception's detect, served by one
process over a PyRoboSim world (rooms, doors, openable storage)."""
