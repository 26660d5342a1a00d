"""The four artprof services: knowledge, perception, executor, planner."""
