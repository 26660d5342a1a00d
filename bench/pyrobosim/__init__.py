"""The PyRoboSim executor: tasks on three worlds against a breadth-first full-knowledge oracle."""
