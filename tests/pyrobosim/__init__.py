"""The PyRoboSim executor: the world, the category mapping, the service, tasks."""
