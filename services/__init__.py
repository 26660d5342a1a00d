"""The artprof services, each a process of its own (`python -m services.<name>`).

- `knowledge`, `perception`, `executor` (the MuJoCo robot), `planner`: the four processes of a
  run;
- `pyrobosim`: a PyRoboSim world behind the executor's keys and perception's `detect`, one
  process in place of those two (`artprof run --world FILE.yaml`);
- `backend` and `events`: not services, but what both executors share (refusals, busy, faults,
  the world's thread and caches; when world events trigger).
"""
